"""The sweep: a table's runs (and chains, ``--continuation``) submitted to the cluster, what is
done skipped, what failed left alone, the progress printed as runs end."""
import os
import shutil
import signal
import time

from .. import job_watch
from ..core import chains as chains_of
from ..core import collect, reference, runfolder, states
from ..core import plan as costs
from ..core.card import CARD_FILE
from ..core.params import ShearParams
from . import cluster as cluster_setup
from . import task
from .task import STOP


def _reopen(folder):
    """``--retry-failed``: a failed run gets its tries anew (``run.log`` keeps the history)."""
    s = folder.summary() or {}
    with folder.open_log() as log:
        print(f"sweep: failed before ({s.get('failure')}); tried again (--retry-failed)", file=log)
    folder.reopen()


def _without_state(out, name, up):
    """The run ``up`` above ``name`` ended as one a run below continues from, but without its
    checkpoint, and ``name`` has none of its own to resume from: it would start afresh."""
    run, above = (runfolder.RunFolder(os.path.join(out, n)) for n in (name, up))
    return (above.state() in chains_of.CONTINUABLE and not task.continuable(above)
            and not run.exists(runfolder.CHECKPOINT_META))


def store_card(out, folder):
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
    copy = os.path.join(out, reference.TABLE)  # the copy reference.chain_heads and restore read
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
            store_card(out, folder)
    if failed:
        print(f"sweep: {len(failed)} run(s) failed before and are left alone (--retry-failed tries them again): "
              + ", ".join(failed), flush=True)
    above = chains_of.chains(runs) if args.continuation else {}
    stateless = sorted({above[name] for name, _ in todo if above.get(name) and _without_state(out, name, above[name])})
    if stateless:
        # Kept reference runs carry the state of their chain's head only: a run below one of
        # the others would start from a fresh packing, not continue the chain.
        raise SystemExit("sweep: nothing starts: these runs ended without the state the next run of their chain "
                         "continues from (runs restored from analysis/reference keep only the chain heads' "
                         "states): " + ", ".join(stateless) + f". Remove their folders from {out} to run them "
                         "again (a run uninterrupted gives the same numbers), or run without --continuation.")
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
    client, cluster = cluster_setup.client(args)
    t0, finished, spent = time.time(), {}, []
    try:
        records, waiting, futures, queue, resubmitted = dict(todo), {}, {}, as_completed(), {}
        work = {name: costs.work(ShearParams.from_record(r), continued=above.get(name) is not None) for name, r in todo}
        depth = chains_of.depths(above)

        def submit(name):
            # the deeper first among the runs the scheduler still holds (chains.depths: what that gives)
            future = client.submit(task.run_task, out, name, records[name], args.tries, above.get(name),
                                   key=f"run-{name}", pure=False, priority=depth.get(name, 0))
            futures[future] = name
            queue.add(future)

        for name, _ in todo:  # a run waits for the run above it while that one is still to run
            if above.get(name) in records:
                waiting.setdefault(above[name], []).append(name)
            else:
                submit(name)
        for future in cluster_setup.completed(queue, watch and (lambda: watch.problem(cluster_setup.workers(client)))):
            name = futures[future]
            folder = runfolder.RunFolder(os.path.join(out, name))
            try:
                status = future.result()
            except Exception as e:  # the worker kept dying, or the client lost the scheduler
                # A lost connection (a network fault; with --tls, a worker's connection dying
                # broke the others) is not the run's fault: it is submitted again.
                if isinstance(e, FutureCancelledError) and e.reason == cluster_setup.CONNECTION_LOST \
                        and resubmitted.get(name, 0) < args.tries and not os.path.exists(os.path.join(out, STOP)):
                    resubmitted[name] = resubmitted.get(name, 0) + 1
                    print(f"sweep: {name}: the connection to the scheduler was lost; submitted again", flush=True)
                    submit(name)
                    continue
                status = task.give_up(folder, records[name], f"{type(e).__name__}: {e}")
            finished[name] = status
            if not os.path.exists(os.path.join(out, STOP)):
                for below in waiting.pop(name, []):
                    submit(below)
            if status == states.COMPLETE:
                spent.append((sum(a["ended"] - a["started"] for a in folder.attempts() if "ended" in a), work[name]))
            left = sum(work[n] for n in records if n not in finished)
            workers = cluster_setup.workers(client)
            # seconds per unit of the planner's work (steps x grains) of the finished runs, times what is left
            eta = (f"~{sum(c for c, _ in spent) / sum(w for _, w in spent) * left / workers:.0f} s left on {workers} "
                   f"worker(s)" if spent and left and workers else f"{workers} worker(s)")
            print(f"sweep: {name}: {status} ({len(finished)}/{len(todo)}; "
                  f"{sum(s == states.COMPLETE for s in finished.values())} complete, "
                  f"{sum(s == states.FAILED for s in finished.values())} failed; {eta})", flush=True)
            collect.write_summary_csv(out)
    except cluster_setup.NoWorkers as e:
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
