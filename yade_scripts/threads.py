"""Threads that help, never hurt: a run asked for more OpenMP threads than the machine has
idle cores is told so at its start, and runs on the idle ones.

Every parallel region of a step ends in a barrier: with a thread on a core that another
process holds, each barrier waits for the moment that core runs it again (measured here: a
2-thread preparation beside a busy core at 30-43 steps/s, 20 times slower than alone).
"""
import os
import time

from yade import wrapper


def requested():
    """The OpenMP threads this process was started with (``OMP_NUM_THREADS``, else one per core)."""
    return int(os.environ.get("OMP_NUM_THREADS", len(os.sched_getaffinity(0))))


def _cpu_times():
    with open("/proc/stat") as fh:
        values = [int(v) for v in fh.readline().split()[1:]]
    return values[3] + values[4], sum(values[:8])  # idle + iowait, all but guest time


def idle_cores(window=0.1):
    """Cores left idle by the other processes, measured over ``window`` seconds while this one waits."""
    idle0, total0 = _cpu_times()
    time.sleep(window)
    idle1, total1 = _cpu_times()
    return len(os.sched_getaffinity(0)) * (idle1 - idle0) / max(1, total1 - total0)


def fit_to_idle_cores(engines, log, window=0.1):
    """With more threads asked for than cores idle, say so on ``log`` and let the scene's
    PendularLoop (and collider) run on the idle cores (at least one). Returns the thread
    count the run gets."""
    n = requested()
    if n <= 1:
        return n
    idle = idle_cores(window)
    if n <= idle + 0.5:
        return n
    fit = max(1, int(idle + 0.5))
    loop = next((e for e in engines if isinstance(e, wrapper.PendularLoop)), None)
    if loop is None:
        print(f"threads: {n} OpenMP threads asked for, {idle:.1f} cores idle: each parallel region will wait for the "
              f"busy cores (set OMP_NUM_THREADS={fit})", file=log, flush=True)
        return n
    print(f"threads: {n} OpenMP threads asked for, {idle:.1f} cores idle: the run goes on {fit}", file=log, flush=True)
    loop.threads = fit
    for e in engines:
        if isinstance(e, wrapper.InsertionSortCollider):
            e.ompThreads = fit
    return fit
