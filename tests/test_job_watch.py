"""The sweep's watch on a job-queue cluster (yade_scripts.job_watch), with a hand-driven clock."""
import logging

from yade_scripts import job_watch


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def _refusal():
    return RuntimeError(f"{job_watch.SUBMIT_ERROR}.\nExit code: 1\nCommand:\nsbatch job.sh\nstdout:\n\nstderr:\n"
                        "sbatch: error: Memory specification can not be satisfied")


def test_a_refusal_logged_by_tornado_stops_at_once_with_its_message():
    watch = job_watch.Watch(wait=3600, clock=Clock())
    log = logging.getLogger("tornado.application")
    was = log.propagate
    log.propagate = False  # as distributed's logging configuration leaves it
    try:
        try:
            raise _refusal()
        except RuntimeError:
            log.error("Exception in callback", exc_info=True)
    finally:
        log.propagate = was
        watch.close()
    assert "Memory specification can not be satisfied" in watch.problem(0)
    assert watch.problem(1) is None  # a worker there: nothing to stop for


def test_errors_that_are_not_refusals_are_left_alone():
    watch = job_watch.Watch(wait=3600, clock=Clock())
    try:
        try:
            raise ValueError("something else")
        except ValueError:
            logging.getLogger("tornado.application").error("boom", exc_info=True)
    finally:
        watch.close()
    assert watch.refused.messages == [] and watch.problem(0) is None


def test_no_worker_for_the_wait_stops_and_a_worker_resets_the_wait():
    clock = Clock()
    watch = job_watch.Watch(wait=60, clock=clock)
    watch.close()
    clock.t = 59
    assert watch.problem(0) is None
    clock.t = 70
    assert watch.problem(2) is None  # workers came: the wait starts again from here
    clock.t = 129
    assert watch.problem(0) is None
    clock.t = 130
    assert "no worker for 60 s" in watch.problem(0)
