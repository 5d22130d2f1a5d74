"""Parameter sweeps on Dask: one run per table line, each in its own OS process.

    capillary_law/yade-env python3 -m yade_scripts.sweep TABLE --out DIR
        [--workers N] [--scheduler ADDRESS | --cluster slurm|pbs --jobs N] [--tries 3] [--dashboard]

The table is a ``yade-batch`` table (``yade_scripts.common.table``), checked whole first:
on any problem nothing starts. Each line runs in ``DIR/<description>/`` (the folder
``yade-batch`` through ``cli/batch_job.py`` uses too) as a child process
(``python3 -m yade_scripts.sweep --child``) of a Dask worker, with one thread.

Engine: Dask distributed. With nothing configured, a ``LocalCluster`` of one
single-threaded worker process per core, listening on 127.0.0.1 only (the dashboard only
with ``--dashboard``, on 127.0.0.1:8787). ``--scheduler ADDRESS`` sends the runs to a
running Dask scheduler; ``--cluster slurm|pbs`` starts dask-jobqueue's ``SLURMCluster`` or
``PBSCluster`` from the Dask configuration (``jobqueue.slurm`` / ``jobqueue.pbs``, e.g.
``yade_scripts/tables/dask-jobqueue.yaml``) and asks for ``--jobs`` jobs. Workers elsewhere
must run inside the package's environment (the configuration's ``python`` setting).

Restartable: a run whose summary is complete is skipped; a run with a checkpoint and no
complete summary is resumed; a run whose process or worker died is tried again, up to
``--tries`` times, then marked failed with its log kept (``DIR/<name>/run.log``); a run
that diverged is failed at once; failed runs are left alone by later starts unless
``--retry-failed``. Ctrl-C or SIGTERM writes ``DIR/STOP``: each running run checkpoints and stops, the
queued ones do not start, and a second start finishes only what is missing. ``DIR`` holds
the table (``table.txt``), a state file per run (``state/<name>.json``: status pending,
running, done, failed, with host, times, tries) and ``summary.csv``, rewritten as runs end.
"""
import argparse
import fcntl
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

from .common import runfolder
from .common import table as param_table

STOP = "STOP"
POLL = 0.5  # seconds between a task's looks at its child and at the stop file


class RunDied(RuntimeError):
    """A run's process ended without a summary: Dask tries the task again."""


# ---- state files ----------------------------------------------------------------------
def state_path(out, name):
    return os.path.join(out, "state", f"{name}.json")


def read_state(out, name):
    try:
        with open(state_path(out, name)) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return dict(status="pending", tries=0)


def write_state(out, name, **changes):
    state = dict(read_state(out, name), **changes)
    os.makedirs(os.path.join(out, "state"), exist_ok=True)
    runfolder.write_json(state_path(out, name), state)
    return state


def is_complete(folder):
    return (runfolder.RunFolder(folder).summary() or {}).get("status") == "complete"


# ---- one run (on a Dask worker) ----------------------------------------------------------
def _die_with_parent():
    """In the child: SIGTERM when the worker process dies (Linux), so that the run
    checkpoints instead of going on unwatched."""
    import ctypes
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def run_task(out, name, record, max_tries):
    """Run (or resume, or skip) one line; returns its final status. Raises RunDied when the
    run's process died, so that Dask retries it (the next try resumes its checkpoint)."""
    folder = os.path.join(out, name)
    if is_complete(folder):
        write_state(out, name, status="done")
        return "done"
    if os.path.exists(os.path.join(out, STOP)):
        return "pending"
    state = write_state(out, name, status="running", host=socket.gethostname(), worker_pid=os.getpid(),
                        started=time.time(), tries=read_state(out, name).get("tries", 0) + 1)
    os.makedirs(folder, exist_ok=True)
    log = open(os.path.join(folder, "run.log"), "a")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    child = subprocess.Popen([sys.executable, "-m", "yade_scripts.sweep", "--child", folder, json.dumps(record)],
                             stdout=log, stderr=subprocess.STDOUT, env=env, preexec_fn=_die_with_parent)
    write_state(out, name, child_pid=child.pid)
    stopping = False
    while True:
        try:
            child.wait(timeout=POLL)  # returns as soon as the run ends
            break
        except subprocess.TimeoutExpired:
            if not stopping and os.path.exists(os.path.join(out, STOP)):
                child.send_signal(signal.SIGTERM)  # the run checkpoints and stops
                stopping = True
    log.close()
    summary = runfolder.RunFolder(folder).summary() or {}
    status = summary.get("status")
    ended = dict(ended=time.time(), returncode=child.returncode)
    if status == "complete":
        return write_state(out, name, status="done", **ended)["status"]
    if status == "failed":  # diverged: trying again would diverge again
        return write_state(out, name, status="failed", failure=summary.get("failure"), **ended)["status"]
    if status == "stopped" and stopping:
        return write_state(out, name, status="pending", **ended)["status"]
    why = f"the run's process ended with status {child.returncode} and summary status {status}; see {log.name}"
    if state["tries"] >= max_tries:
        return write_state(out, name, status="failed", failure=why, **ended)["status"]
    write_state(out, name, status="pending", last_error=why, **ended)
    raise RunDied(why)


def child_main(folder, record):
    """The run itself, in its own process: resume when there is a checkpoint, else start.
    One process per folder at a time (a lock): a retry waits for a dying try to checkpoint."""
    lock = open(os.path.join(folder, ".sweep-lock"), "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
    from .common.params import ShearParams
    from .shear import ShearRun
    if os.path.exists(os.path.join(folder, runfolder.CHECKPOINT_META)) and not is_complete(folder):
        print(f"sweep: resuming {folder}", flush=True)
        ShearRun.resume(folder).run()
    else:
        ShearRun.create(ShearParams.from_record(record), folder).run()


# ---- the sweep ---------------------------------------------------------------------------
def plan(table_path):
    """[(name, params record)] of a table, or SystemExit listing every problem."""
    problems = param_table.problems(table_path)
    if problems:
        raise SystemExit("sweep: nothing starts, the table has problems:\n  " + "\n  ".join(problems))
    _, rows, _ = param_table.read(table_path)
    return [(param_table.run_name(r.description), param_table.parameters(r).to_record()) for r in rows]


def _client(args):
    from dask.distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), None
    if args.cluster:
        import dask_jobqueue
        cluster = {"slurm": dask_jobqueue.SLURMCluster, "pbs": dask_jobqueue.PBSCluster}[args.cluster]()
        cluster.scale(jobs=args.jobs)
        return Client(cluster), cluster
    cluster = LocalCluster(n_workers=args.workers or os.cpu_count(), threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address="127.0.0.1:8787" if args.dashboard else None)
    if args.dashboard:
        print(f"sweep: dashboard at {cluster.dashboard_link}", flush=True)
    return Client(cluster), cluster


def collect(out):
    """``summary.csv`` of the sweep folder (one row per run folder)."""
    from analysis.report import batch_table
    table = batch_table(out)
    if not table.empty:
        table.to_csv(os.path.join(out, "summary.csv"), index=False)


def sweep(args):
    runs = plan(args.table)
    out = args.out
    os.makedirs(out, exist_ok=True)
    shutil.copyfile(args.table, os.path.join(out, "table.txt"))
    if os.path.exists(os.path.join(out, STOP)):
        os.remove(os.path.join(out, STOP))
    todo, failed = [], []
    for name, record in runs:
        if is_complete(os.path.join(out, name)):
            write_state(out, name, status="done")
        elif read_state(out, name)["status"] == "failed" and not args.retry_failed:
            failed.append(name)
        else:
            write_state(out, name, status="pending", **(dict(tries=0) if args.retry_failed else {}))
            todo.append((name, record))
    if failed:
        print(f"sweep: {len(failed)} run(s) failed before and are left alone (--retry-failed tries them again): "
              + ", ".join(failed), flush=True)
    print(f"sweep: {len(runs)} runs, {len(runs) - len(todo)} done already, {len(todo)} to run", flush=True)
    if not todo:
        collect(out)
        return 0
    stop = lambda signum, frame: open(os.path.join(out, STOP), "w").close()  # noqa: E731
    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    client, cluster = _client(args)
    from dask.distributed import as_completed
    t0, finished, costs = time.time(), {}, []
    try:
        futures = {client.submit(run_task, out, name, record, args.tries, key=f"run-{name}", pure=False,
                                 retries=args.tries - 1): name for name, record in todo}
        for future in as_completed(futures):
            name = futures[future]
            try:
                status = future.result()
            except Exception as e:  # the tries ran out, or the worker kept dying
                status = write_state(out, name, status="failed", failure=f"{type(e).__name__}: {e}")["status"]
            finished[name] = status
            state = read_state(out, name)
            if status == "done" and "started" in state and "ended" in state:
                costs.append(state["ended"] - state["started"])
            left = len(futures) - len(finished)
            eta = (sum(costs) / len(costs) * left / (args.workers or os.cpu_count())) if costs and left else 0
            print(f"sweep: {name}: {status} ({len(finished)}/{len(futures)}; "
                  f"{sum(s == 'done' for s in finished.values())} done, "
                  f"{sum(s == 'failed' for s in finished.values())} failed; ~{eta:.0f} s left)", flush=True)
            collect(out)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        for s, h in old.items():
            signal.signal(s, h)
    stopped = os.path.exists(os.path.join(out, STOP))
    print(f"sweep: {'stopped' if stopped else 'finished'} in {time.time() - t0:.0f} s; "
          + ("start it again to finish the rest" if stopped else f"summary in {os.path.join(out, 'summary.csv')}"),
          flush=True)
    return 1 if any(s == "failed" for s in finished.values()) or stopped else 0


def main(argv):
    if argv[:1] == ["--child"]:
        return child_main(argv[1], json.loads(argv[2]))
    parser = argparse.ArgumentParser(prog="python3 -m yade_scripts.sweep", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("table")
    parser.add_argument("--out", required=True, help="the sweep folder (one run folder per line)")
    parser.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    parser.add_argument("--cluster", choices=("slurm", "pbs"), help="start a dask-jobqueue cluster from the Dask config")
    parser.add_argument("--jobs", type=int, default=1, help="with --cluster: batch jobs to ask for")
    parser.add_argument("--tries", type=int, default=3, help="tries per run before it is marked failed")
    parser.add_argument("--retry-failed", action="store_true", help="try runs that failed before again")
    parser.add_argument("--dashboard", action="store_true", help="serve the Dask dashboard on 127.0.0.1:8787")
    return sweep(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
