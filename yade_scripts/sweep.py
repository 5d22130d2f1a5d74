"""Parameter sweeps on Dask: one run per table line, each in its own OS process.

    capillary_law/yade-env python3 -m yade_scripts.sweep TABLE --out DIR
        [--workers N] [--scheduler ADDRESS | --cluster slurm|pbs --jobs N [--worker-wait S]] [--tries 3]
        [--tls] [--dashboard] [--continuation]

The table is a ``yade-batch`` table (``yade_scripts.core.table``), checked whole first:
on any problem nothing starts. Each line runs in ``DIR/<description>/`` (the folder
``yade-batch`` through ``cli/batch_job.py`` uses too) as a child process
(``python3 -m yade_scripts.sweep --child``) of a Dask worker, with one thread.

Engine: Dask distributed. With nothing configured, a ``LocalCluster`` of one
single-threaded worker process per core, listening on 127.0.0.1 only (the dashboard only
with ``--dashboard``, on 127.0.0.1:8787). ``--scheduler ADDRESS`` sends the runs to a
running Dask scheduler; ``--cluster slurm|pbs`` starts dask-jobqueue's ``SLURMCluster`` or
``PBSCluster`` from the Dask configuration (``jobqueue.slurm`` / ``jobqueue.pbs``, e.g.
``yade_scripts/tables/dask-jobqueue.yaml``) and keeps ``--jobs`` jobs (``adapt`` with that
minimum: a job cancelled, pre-empted or over its walltime is replaced, and its run is tried
again from its checkpoint). A refused submission stops the sweep at once with the batch
system's message, and so does ``--worker-wait`` seconds without any worker
(``job_watch``); the runs keep their state and the same command resumes them. Workers
elsewhere must run inside the package's environment (the configuration's ``python`` setting).

Restartable, with the state of each run in its own folder (``core.runfolder``; nothing
else keeps it): a run in a final state (``core.states``: complete, failed, ...) is skipped;
a run with a checkpoint is resumed; the rest start. One retry policy: a run is tried at
most ``--tries`` times in all, counted in its folder's ``attempts.json`` across restarts of
the sweep (a try a STOP ended does not count); a try whose process or worker died is tried
again, resuming its checkpoint, and after the last one the sweep writes the run a
``failed`` summary naming its log (``DIR/<name>/run.log``). A run that diverged is failed
at once. Failed runs are left alone by later starts unless ``--retry-failed``. Ctrl-C or
SIGTERM writes ``DIR/STOP``: each running run checkpoints and stops, the queued ones do not
start, and a second start finishes only what is missing. ``DIR`` holds the table
(``table.txt``) and ``summary.csv`` (``core.collect``), rewritten as runs end; a material
card there (``DIR/card.toml``, from ``cli/card.py``) is copied into each run folder.

``--continuation`` (the study's tables use it): lines that differ only in I and the run's
own settings (``core.params.RUN_SETTINGS``) form a chain, run from high I to low; each
starts from the last checkpoint of the run above it (``ShearRun.continue_from``: the whole
scene, pairs, tangential forces and bridges), once that run has ended. Chains run in
parallel. A run whose run above ended without a state to continue from (failed) starts
from a fresh packing, and its log says so.
"""
import argparse
import importlib.util
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

from . import job_watch
from .core import chains as chains_of
from .core import collect, processes, runfolder, states
from .core.card import CARD_FILE
from .core import plan as costs
from .core.params import ShearParams

STOP = "STOP"
CONNECTION_LOST = "scheduler-connection-lost"  # distributed's reason for futures cancelled by a lost connection
TLS_FOLDER = ".tls"  # --tls: the sweep's temporary credentials, for the jobs to read (shared file system)
POLL = 0.5  # seconds between a task's looks at its child and at the stop file


def tries_spent(folder):
    """The tries of the run in ``folder`` that count: all but those a STOP ended."""
    return sum(1 for a in folder.attempts() if a.get("outcome") != states.STOPPED)


def give_up(folder, record, why):
    """Mark the run failed (its summary says why) after its last try; returns the state."""
    folder.write_summary(dict(params=record, status=states.FAILED, failure=why, tries=tries_spent(folder)))
    return states.FAILED


# ---- one run (on a Dask worker) ----------------------------------------------------------
def _try(out, folder, record, above):
    """One try of the run: its process, watched for the stop file. Returns (state after it,
    whether a STOP ended it, the process's exit status)."""
    folder.record_attempt(started=time.time(), host=socket.gethostname(), worker_pid=os.getpid())
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with folder.open_log() as log:
        child = subprocess.Popen([sys.executable, "-m", "yade_scripts.sweep", "--child", folder.path, json.dumps(record)]
                                 + ([os.path.join(out, above)] if above else []),
                                 stdout=log, stderr=subprocess.STDOUT, env=env, preexec_fn=processes.die_with_parent)
        stopping = False
        while True:
            try:
                child.wait(timeout=POLL)  # returns as soon as the run ends
                break
            except subprocess.TimeoutExpired:
                if not stopping and os.path.exists(os.path.join(out, STOP)):
                    child.send_signal(signal.SIGTERM)  # the run checkpoints and stops
                    stopping = True
    state = folder.state()
    folder.record_attempt(ended=time.time(), returncode=child.returncode, outcome=state)
    return state, stopping, child.returncode


def run_task(out, name, record, max_tries, above=None):
    """Run (or resume, or skip) one line until it reaches a final state, a STOP ends it, or
    its tries run out; returns its state. A worker that dies mid-try loses the task to Dask,
    which gives it to another worker: the killed try counts (it never ended). ``above``: the
    run (name) of the chain whose state this one continues from (``--continuation``), ended
    before this task starts."""
    folder = runfolder.RunFolder(os.path.join(out, name))
    while True:
        state = folder.state()
        if state in states.FINAL or os.path.exists(os.path.join(out, STOP)):
            return state
        if tries_spent(folder) >= max_tries:
            return give_up(folder, record, f"{max_tries} tries ended without a summary; see {folder.file(runfolder.RUN_LOG)}")
        state, stopping, code = _try(out, folder, record, above)
        if state in states.FINAL or stopping:
            return state
        with folder.open_log() as log:
            print(f"sweep: the run's process ended with status {code} and state {state}; trying again", file=log)


def child_main(folder, record, above=None):
    """The run itself, in its own process: resume when there is a checkpoint; else continue
    from the state of the run ``above`` (a folder) when it ended with one (``core.chains.CONTINUABLE``),
    else start from a fresh packing, saying why when there was a run above. One process per
    folder at a time (its lock): a retry waits for a dying try to checkpoint."""
    from .shear import ShearRun
    f = runfolder.RunFolder(folder)
    params = ShearParams.from_record(record)
    with f.lock():
        if f.exists(runfolder.CHECKPOINT_META) and f.state() not in states.FINAL:
            print(f"sweep: resuming {folder}", flush=True)
            ShearRun.resume(folder).run()
            return
        if above is not None:
            up = runfolder.RunFolder(above)
            if up.state() in chains_of.CONTINUABLE and up.exists(runfolder.CHECKPOINT_META):
                ShearRun.continue_from(above, params, folder).run()
                return
            print(f"sweep: the run above, {above}, is {up.state()} without a state to continue from: "
                  f"starting from a fresh packing", flush=True)
        ShearRun.create(params, folder).run()


# ---- the sweep ---------------------------------------------------------------------------
def _client(args):
    from dask.distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), None
    if args.cluster:
        import dask_jobqueue
        import dask
        kind = {"slurm": dask_jobqueue.SLURMCluster, "pbs": dask_jobqueue.PBSCluster}[args.cluster]
        # The dashboard only when asked for, and on loopback (reach it through ssh -L).
        options = dict(dask.config.get(f"jobqueue.{args.cluster}.scheduler-options", {}) or {},
                       dashboard_address="127.0.0.1:8787" if args.dashboard else None)
        tls = {}
        if args.tls:  # temporary credentials, handed to the jobs through a folder of the sweep's (shared FS)
            tls = dict(security=True, shared_temp_directory=os.path.join(os.path.abspath(args.out), TLS_FOLDER))
            os.makedirs(tls["shared_temp_directory"], mode=0o700, exist_ok=True)
        cluster = kind(scheduler_options=options, **tls)
        cluster.adapt(minimum_jobs=args.jobs, maximum_jobs=args.jobs)  # a job that ends is replaced
        print(f"sweep: scheduler at {cluster.scheduler_address}, keeping {args.jobs} {args.cluster} job(s)", flush=True)
        return Client(cluster), cluster
    cluster = LocalCluster(n_workers=args.workers or os.cpu_count(), threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address="127.0.0.1:8787" if args.dashboard else None)
    if args.dashboard:
        print(f"sweep: dashboard at {cluster.dashboard_link}", flush=True)
    return Client(cluster), cluster


class NoWorkers(RuntimeError):
    """The cluster has no worker and will not get one (``job_watch.Watch``)."""


def _completed(queue, check, poll=1.0):
    """The futures of ``queue`` (``as_completed``) as they finish; between them, every
    ``poll`` seconds, ``check()`` (None: no check) may name a reason to stop (``NoWorkers``)."""
    while not queue.is_empty():
        batch = queue.next_batch(block=False) if check is not None else [next(queue)]
        if not batch:
            problem = check()
            if problem:
                raise NoWorkers(problem)
            time.sleep(poll)
        yield from batch


def _workers(client):
    """Worker threads the cluster has now (0 while a job queue has started none)."""
    return sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())


def _reopen(folder):
    """``--retry-failed``: a failed run gets its tries anew (``run.log`` keeps the history)."""
    s = folder.summary() or {}
    with folder.open_log() as log:
        print(f"sweep: failed before ({s.get('failure')}); tried again (--retry-failed)", file=log)
    folder.reopen()


def _store_card(out, folder):
    """A material card in the sweep folder (``cli/card.py``) goes into each run folder, so
    that a report on the run alone finds the card's units."""
    card = os.path.join(out, CARD_FILE)
    if os.path.exists(card):
        with open(card) as fh:
            folder.store_card(fh.read())


def sweep(args):
    try:
        runs = chains_of.table_runs(args.table)
    except ValueError as e:
        raise SystemExit(f"sweep: nothing starts, {e}")
    out = args.out
    os.makedirs(out, exist_ok=True)
    copy = os.path.join(out, "table.txt")
    if not (os.path.exists(copy) and os.path.samefile(args.table, copy)):  # DIR/table.txt: the sweep goes on
        shutil.copyfile(args.table, copy)
    if os.path.exists(os.path.join(out, STOP)):
        os.remove(os.path.join(out, STOP))
    moved = runfolder.migrate_sweep_v2(out, [name for name, _ in runs])
    if moved:
        print(f"sweep: the run states of {moved} (format 2) moved into the run folders", flush=True)
    todo, failed, done = [], [], 0
    for name, record in runs:
        folder = runfolder.RunFolder(os.path.join(out, name))
        state = folder.state()
        if state == states.FAILED and args.retry_failed:
            _reopen(folder)
            state = folder.state()
        if state == states.FAILED:
            failed.append(name)
        elif state in states.FINAL:
            done += 1
        else:
            todo.append((name, record))
            _store_card(out, folder)
    if failed:
        print(f"sweep: {len(failed)} run(s) failed before and are left alone (--retry-failed tries them again): "
              + ", ".join(failed), flush=True)
    print(f"sweep: {len(runs)} runs, {done} done already, {len(todo)} to run", flush=True)
    if not todo:
        collect.write_summary_csv(out)
        return 0
    stop = lambda signum, frame: open(os.path.join(out, STOP), "w").close()  # noqa: E731
    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    import dask
    from dask.distributed import as_completed
    from distributed.client import FutureCancelledError
    # Dask gives a task whose worker died to another one; the run's own tries decide when
    # to give up (run_task), so Dask's own limit must not come first (a scheduler started
    # here: with --scheduler, that scheduler's setting holds).
    dask.config.set({"distributed.scheduler.allowed-failures": args.tries})
    watch = job_watch.Watch(args.worker_wait) if args.cluster else None
    client, cluster = _client(args)
    t0, finished, spent = time.time(), {}, []
    try:
        above = chains_of.chains(runs) if args.continuation else {}
        records, waiting, futures, queue, resubmitted = dict(todo), {}, {}, as_completed(), {}
        work = {name: costs.work(ShearParams.from_record(r), continued=above.get(name) is not None) for name, r in todo}

        def submit(name):
            future = client.submit(run_task, out, name, records[name], args.tries, above.get(name),
                                   key=f"run-{name}", pure=False)
            futures[future] = name
            queue.add(future)

        for name, _ in todo:  # a run waits for the run above it while that one is still to run
            if above.get(name) in records:
                waiting.setdefault(above[name], []).append(name)
            else:
                submit(name)
        for future in _completed(queue, watch and (lambda: watch.problem(_workers(client)))):
            name = futures[future]
            folder = runfolder.RunFolder(os.path.join(out, name))
            try:
                status = future.result()
            except Exception as e:  # the worker kept dying, or the client lost the scheduler
                # A lost connection (a network fault; with --tls, a worker's connection dying
                # broke the others) is not the run's fault: it is submitted again.
                if isinstance(e, FutureCancelledError) and e.reason == CONNECTION_LOST \
                        and resubmitted.get(name, 0) < args.tries and not os.path.exists(os.path.join(out, STOP)):
                    resubmitted[name] = resubmitted.get(name, 0) + 1
                    print(f"sweep: {name}: the connection to the scheduler was lost; submitted again", flush=True)
                    submit(name)
                    continue
                status = give_up(folder, records[name], f"{type(e).__name__}: {e}")
            finished[name] = status
            if not os.path.exists(os.path.join(out, STOP)):
                for below in waiting.pop(name, []):
                    submit(below)
            if status == states.COMPLETE:
                spent.append((sum(a["ended"] - a["started"] for a in folder.attempts() if "ended" in a), work[name]))
            left = sum(work[n] for n in records if n not in finished)
            workers = _workers(client)
            # seconds per unit of the planner's work (steps x grains) of the finished runs, times what is left
            eta = (f"~{sum(c for c, _ in spent) / sum(w for _, w in spent) * left / workers:.0f} s left on {workers} "
                   f"worker(s)" if spent and left and workers else f"{workers} worker(s)")
            print(f"sweep: {name}: {status} ({len(finished)}/{len(todo)}; "
                  f"{sum(s == states.COMPLETE for s in finished.values())} complete, "
                  f"{sum(s == states.FAILED for s in finished.values())} failed; {eta})", flush=True)
            collect.write_summary_csv(out)
    except NoWorkers as e:
        print(f"sweep: stopped: {e}\nsweep: the runs keep their state; the same command resumes them", flush=True)
        client.cancel(list(futures))
        open(os.path.join(out, STOP), "w").close()
    finally:
        if watch is not None:
            watch.close()
        client.close()
        if cluster is not None:
            cluster.close()
        for s, h in old.items():
            signal.signal(s, h)
    stopped = os.path.exists(os.path.join(out, STOP))
    print(f"sweep: {'stopped' if stopped else 'finished'} in {time.time() - t0:.0f} s; "
          + ("start it again to finish the rest" if stopped else f"summary in {os.path.join(out, 'summary.csv')}"),
          flush=True)
    return 1 if any(s == states.FAILED for s in finished.values()) or stopped else 0


def main(argv):
    if argv[:1] == ["--child"]:
        return child_main(argv[1], json.loads(argv[2]), *argv[3:4])
    parser = argparse.ArgumentParser(prog="python3 -m yade_scripts.sweep", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("table")
    parser.add_argument("--out", required=True, help="the sweep folder (one run folder per line)")
    parser.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    parser.add_argument("--cluster", choices=("slurm", "pbs"), help="start a dask-jobqueue cluster from the Dask config")
    parser.add_argument("--jobs", type=int, default=1,
                        help="with --cluster: batch jobs to keep (one that ends is replaced)")
    parser.add_argument("--worker-wait", type=float, default=3600.0,
                        help="with --cluster: seconds without any worker before the sweep stops (default 3600)")
    parser.add_argument("--tls", action="store_true",
                        help="with --cluster: TLS between the scheduler and the jobs, with temporary credentials "
                             "(see docs/sweeps-and-clusters.md: on Debian 13's Python a worker that dies breaks the others' connections)")
    parser.add_argument("--tries", type=int, default=3, help="tries per run before it is marked failed")
    parser.add_argument("--retry-failed", action="store_true", help="try runs that failed before again")
    parser.add_argument("--dashboard", action="store_true", help="serve the Dask dashboard on 127.0.0.1:8787")
    parser.add_argument("--continuation", action="store_true",
                        help="run the lines that differ only in I (and run settings) as chains from high I to low, "
                             "each from the last state of the one above")
    args = parser.parse_args(argv)
    if args.dashboard and importlib.util.find_spec("bokeh") is None:
        # Without it distributed only logs that it serves no dashboard, and the sweep goes on.
        parser.error("--dashboard needs bokeh, which Debian 13 does not package and yade-env does not install: "
                     "pip install 'bokeh>=3.1' into a folder on PYTHONPATH, or leave --dashboard out")
    return sweep(args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
