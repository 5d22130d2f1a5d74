"""Threads that never hurt: beside busy cores a run goes on the idle ones, and says so."""
import io
import os
import subprocess
import sys
import time

import pytest
from yade import wrapper

from yade_scripts import threads

pytestmark = pytest.mark.yade


def test_a_run_beside_busy_cores_goes_on_the_idle_ones(monkeypatch):
    cores = len(os.sched_getaffinity(0))
    if cores < 2:
        pytest.skip("needs two cores")
    spinners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(cores - 1)]
    try:
        time.sleep(0.5)  # they hold their cores
        monkeypatch.setenv("OMP_NUM_THREADS", str(cores))
        engines, log = [wrapper.PendularLoop(), wrapper.InsertionSortCollider()], io.StringIO()
        fit = threads.fit_to_idle_cores(engines, log, window=0.5)
    finally:
        for s in spinners:
            s.kill()
    assert fit == 1 and engines[0].threads == 1 and engines[1].ompThreads == 1, log.getvalue()
    assert f"{cores} OpenMP threads asked for" in log.getvalue() and "the run goes on 1" in log.getvalue()


def test_one_thread_is_left_alone(monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    loop, log = wrapper.PendularLoop(), io.StringIO()
    assert threads.fit_to_idle_cores([loop], log) == 1 and loop.threads == 0 and log.getvalue() == ""
