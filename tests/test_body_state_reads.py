"""What a shell user reads after the fast route ran: ``O.bodies[i].state.pos`` and ``.vel``
and ``O.forces.f(i)`` after ``O.run(n)``, ``O.step()`` and a pause, against the generic route
(InteractionLoop, NewtonIntegrator) run the same number of steps from the same packing.

SphereNewtonIntegrator keeps the bodies in its own array and lets ``State`` lag between sync
points; a read that missed the write-back would be at least one step behind. So each
difference is bounded by a millionth of what one step changes (measured on the generic route),
far above two threads' round-off at these step counts and far below a step's staleness.

The free run is paused a few dozen steps after it started, not after a fixed time: two
threads' round-off grows with the steps (measured at N = 64: 4e-10 of a step's change after
735 steps, 1.2e-7 after 6947), and a time lets a fast machine take thousands."""
import os
import time

import numpy as np
import pytest

from yade_scripts import shear
from yade_scripts.core.params import ShearParams

pytestmark = pytest.mark.yade

O = shear.O
STALE_FRACTION = 1e-6
FREE_STEPS = 30  # the free run's steps before the pause is asked for


def _read():
    """What the shell reads: every body's position, velocity, and force."""
    return {"pos": np.array([tuple(b.state.pos) for b in O.bodies]),
            "vel": np.array([tuple(b.state.vel) for b in O.bodies]),
            "force": np.array([tuple(O.forces.f(b.id)) for b in O.bodies])}


def _create(cache, out, loop):
    p = ShearParams(N=64, I=0.1, P_star=1.0, strain=5.0, record_every=1.0, checkpoint_every=0, loop=loop)
    return shear.ShearRun.create(p, str(out), cache=cache, log=open(os.devnull, "w"))


@pytest.fixture(scope="module")
def fast_reads(cache, tmp_path_factory):
    """The fast route's reads after O.run(200), then O.step(), then a pause of a free run,
    each with the iteration it was read at."""
    _create(cache, tmp_path_factory.mktemp("fast"), "fast")
    reads = []
    O.run(200, True)
    reads.append(("O.run(200)", O.iter, _read()))
    O.step()
    reads.append(("O.step()", O.iter, _read()))
    start = O.iter
    O.run()
    deadline = time.monotonic() + 60
    while O.iter < start + FREE_STEPS and time.monotonic() < deadline:
        time.sleep(1e-4)
    shear.pause()  # O.pause() and the end of the step in progress (O.wait() returns before it)
    reads.append(("pause", O.iter, _read()))
    return reads


@pytest.mark.slow
def test_the_shell_reads_bodies_and_forces_of_the_current_step(cache, tmp_path, fast_reads):
    _create(cache, tmp_path, "generic")
    assert fast_reads[-1][1] >= fast_reads[-2][1] + FREE_STEPS, "the free run was paused before it stepped"
    for case, it, fast in fast_reads:
        if it > O.iter:  # the previous case left the generic run one step on
            O.run(it - O.iter, True)
        assert O.iter == it, case
        generic = _read()
        O.step()
        one_step = {k: np.abs(v - generic[k]).max() for k, v in _read().items()}
        for k in generic:
            assert one_step[k] > 0, (case, k)
            off = np.abs(fast[k] - generic[k]).max()
            assert off <= STALE_FRACTION * one_step[k], (case, k, off, one_step[k])
