"""One run of a sweep, on a Dask worker: its tries, each in its own process, watched for the
sweep's stop file; and the run itself in that process (``child_main``)."""
import json
import os
import signal
import socket
import subprocess
import sys
import time

from ..core import chains as chains_of
from ..core import processes, runfolder, states
from ..core.params import ShearParams

STOP = "STOP"  # DIR/STOP: every running run checkpoints and stops, the queued ones do not start
POLL = 0.5  # seconds between a task's looks at its child and at the stop file


def tries_spent(folder):
    """The tries of the run in ``folder`` that count: all but those a STOP ended."""
    return sum(1 for a in folder.attempts() if a.get("outcome") != states.STOPPED)


def give_up(folder, record, why):
    """Mark the run failed (its summary says why) after its last try; returns the state."""
    folder.write_summary(dict(params=record, status=states.FAILED, failure=why, tries=tries_spent(folder)))
    return states.FAILED


def try_once(out, folder, record, above):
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
        state, stopping, code = try_once(out, folder, record, above)
        if state in states.FINAL or stopping:
            return state
        with folder.open_log() as log:
            print(f"sweep: the run's process ended with status {code} and state {state}; trying again", file=log)


def continuable(folder):
    """A run below may start from ``folder``'s run (a ``runfolder.RunFolder``): it ended in a
    ``core.chains.CONTINUABLE`` state and kept its checkpoint."""
    return folder.state() in chains_of.CONTINUABLE and folder.exists(runfolder.CHECKPOINT_META)


def child_main(folder, record, above=None):
    """The run itself, in its own process: resume when there is a checkpoint; else continue
    from the state of the run ``above`` (a folder) when it ended with one (``core.chains.CONTINUABLE``),
    else start from a fresh packing, saying why when there was a run above. One process per
    folder at a time (its lock): a retry waits for a dying try to checkpoint."""
    from ..shear import ShearRun
    f = runfolder.RunFolder(folder)
    params = ShearParams.from_record(record)
    with f.lock():
        if f.exists(runfolder.CHECKPOINT_META) and f.state() not in states.FINAL:
            print(f"sweep: resuming {folder}", flush=True)
            ShearRun.resume(folder).run()
            return
        if above is not None:
            up = runfolder.RunFolder(above)
            if continuable(up):
                ShearRun.continue_from(above, params, folder).run()
                return
            print(f"sweep: the run above, {above}, is {up.state()} without a state to continue from: "
                  f"starting from a fresh packing", flush=True)
        ShearRun.create(params, folder).run()
