"""The sweep's watch on a dask-jobqueue cluster (``--cluster slurm|pbs``): it must never wait
forever for workers that will not come.

dask-jobqueue (0.9) submits jobs from an asynchronous callback. A refused submission
(``sbatch: error: ...``) is only logged, by tornado, with the exception that holds the
batch system's own message, and the cluster keeps the job that never started in its
view, so nothing is submitted again. Jobs that end (cancelled, pre-empted, over their
walltime) are replaced by the sweep's ``adapt`` with a minimum, but a replacement can be
refused too. ``Watch.problem`` tells the sweep when to give up:

* a submission was refused and there is no worker: at once, with the message;
* there has been no worker for ``wait`` seconds (jobs queued that long, or never
  submitted): the sweep stops and says how to resume.
"""
import logging
import time

SUBMIT_ERROR = "Command exited with non-zero exit code"  # dask_jobqueue.core.Job._call's RuntimeError
# Where the refusal is logged: tornado's callback errors; distributed's logging configuration
# gives tornado its own handler and stops propagation, so the root logger never sees it.
LOGGERS = ("tornado.application", "asyncio", "")


class RefusedSubmissions(logging.Handler):
    """Collects the messages of refused job submissions logged anywhere (their exception's text)."""

    def __init__(self):
        super().__init__(level=logging.ERROR)
        self.messages = []

    def emit(self, record):
        exc = record.exc_info[1] if record.exc_info else None
        if exc is not None and SUBMIT_ERROR in str(exc) and str(exc).strip() not in self.messages:
            self.messages.append(str(exc).strip())


class Watch:
    """Worker counts over time, and the refused submissions since it started."""

    def __init__(self, wait, clock=time.monotonic):
        """Start it before the cluster: a refusal may come with the first submission."""
        self.wait, self.clock = wait, clock
        self.refused = RefusedSubmissions()
        for name in LOGGERS:
            logging.getLogger(name).addHandler(self.refused)
        self.since = clock()  # the last time a worker was there (or the start)

    def problem(self, workers):
        """Why the sweep should stop now, with ``workers`` workers, or None: checked while
        it waits for runs."""
        if workers > 0:
            self.since = self.clock()
            return None
        if self.refused.messages:
            return f"the batch system refused the job submission:\n{self.refused.messages[-1]}"
        idle = self.clock() - self.since
        if idle >= self.wait:
            return (f"no worker for {idle:.0f} s (--worker-wait {self.wait:g}): the jobs did not start or "
                    f"ended without replacement; see the batch system's queue and the jobs' logs")
        return None

    def close(self):
        for name in LOGGERS:
            logging.getLogger(name).removeHandler(self.refused)
