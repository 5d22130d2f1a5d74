"""Does one Dask worker dying break the other connections? Over TCP and over TLS, on this
machine's Python, OpenSSL and distributed (why the sweep's ``--tls`` is off by default).

    capillary_law/yade-env python3 -m yade_scripts.testing.tls_check [--rounds 4] [--workers 3]

A ``LocalCluster`` on 127.0.0.1 (TLS: ``Security.temporary()``) gets one task per worker;
each round SIGKILLs one worker mid-task, waits for the nanny to restart it, and counts the
workers that left besides the one killed, the tasks lost, and the rounds that failed
(workers not back, or the client's connection lost). On Debian 13's stack (Python 3.13.5,
distributed 2024.12.1), 4 rounds: TCP lost nothing, and every TLS round failed. With dask
and distributed 2026.11.0 nothing was lost over either, yet SLURM jobs' TLS connections
still broke without a kill (docs/sweeps-and-clusters.md): this check does not see that.
"""
import argparse
import logging
import os
import signal
import time

SETTLE = 10.0  # seconds a round waits for its workers to come back


def _round(client, workers):
    """Kill one worker mid-task: (workers that left besides it, tasks that failed)."""
    futures = [client.submit(time.sleep, 2, pure=False) for _ in range(workers)]
    time.sleep(1)
    pids = client.run(os.getpid)
    before = set(pids)
    victim = min(pids, key=pids.get)
    os.kill(pids[victim], signal.SIGKILL)
    failed = 0
    for f in futures:
        try:
            f.result(timeout=60)
        except Exception:
            failed += 1
    end = time.time() + SETTLE
    while time.time() < end and len(client.scheduler_info()["workers"]) < workers:
        time.sleep(0.2)
    time.sleep(1)
    left = len(before - set(client.scheduler_info()["workers"])) - 1  # the killed one's address goes anyway
    return max(left, 0), failed


def check(protocol, rounds, workers):
    """{'others': workers lost besides the killed ones, 'tasks': tasks lost, 'failed': rounds
    that failed (the workers not all back within SETTLE seconds, or the client's connection
    lost)} over ``rounds`` worker kills."""
    from distributed import Client, LocalCluster
    from distributed.security import Security
    tls = dict(security=Security.temporary(), protocol="tls://") if protocol == "tls" else {}
    lost = dict(others=0, tasks=0, failed=0)
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, **tls) as cluster, Client(cluster) as client:
        for _ in range(rounds):
            try:
                client.wait_for_workers(workers, timeout=SETTLE)
                others, tasks = _round(client, workers)
                lost["others"] += others
                lost["tasks"] += tasks
            except Exception:  # the workers did not come back, or the client lost the scheduler
                lost["failed"] += 1
    return lost


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--workers", type=int, default=3)
    args = parser.parse_args(argv)
    print(f"{args.rounds} rounds, {args.workers} workers, one killed per round")
    logging.getLogger("distributed").setLevel(logging.CRITICAL)  # the lost connections' tracebacks
    print("protocol | other workers lost | tasks lost | rounds failed")
    for protocol in ("tcp", "tls"):
        lost = check(protocol, args.rounds, args.workers)
        print(f"{protocol:8} | {lost['others']:18} | {lost['tasks']:10} | {lost['failed']}", flush=True)


if __name__ == "__main__":
    main()
