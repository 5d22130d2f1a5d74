"""The fast route through a flip of the periodic cell, against the generic route.

A sheared cell is re-based once its tilt passes 1/2 (``Cell.flipFlippable``, in the prologue
of a step). The flip clears the collider's bounds, so the collider runs in that step whatever
the integrator's ``maxVelocitySq`` says. SphereNewtonIntegrator lets ``State`` lag its own copy
of the bodies between sync points and writes it before each step the collider runs in: it
must see the flip coming too, or the collider builds its bounds (and the potential pairs)
from positions several steps old. Found on 2026-12-24: the fast route had left the generic one
at the first flip, at round-off that the flow's chaos then grew; the two now agree bit for bit
through it. Here N = 64, dry and wet, sheared past the first flip in one ``O.run`` on each route.
"""
import math
import os

import numpy as np
import pytest

from yade_scripts import shear
from yade_scripts.core.params import ShearParams

pytestmark = pytest.mark.yade

O = shear.O
STRAIN = 0.7  # from an untilted cell: the first flip at 0.5, the tilt then 0.7 - 1


def _sheared(cache, out, loop, p_star):
    p = ShearParams(N=64, I=0.1, P_star=p_star, strain=5.0, record_every=5.0, checkpoint_every=0, loop=loop)
    run = shear.ShearRun.create(p, str(out), cache=cache, log=open(os.devnull, "w"))
    tilt = O.cell.hSize[0, 1] / O.cell.hSize[1, 1]
    O.run(int((STRAIN - tilt) / (run.servo.shearRate * O.dt)), True)
    newton = next(e for e in O.engines if e.label == "newton")
    return {"tilt": O.cell.hSize[0, 1] / O.cell.hSize[1, 1], "iter": O.iter,
            "stale": getattr(newton, "staleColliderRuns", 0),
            "pos": np.array([tuple(b.state.pos) for b in O.bodies]),
            "force": np.array([tuple(O.forces.f(b.id)) for b in O.bodies])}


@pytest.mark.slow
@pytest.mark.parametrize("p_star", [math.inf, 1.0], ids=["dry", "wet"])
def test_the_fast_route_stays_the_generic_one_through_a_flip_of_the_cell(cache, tmp_path, p_star):
    fast = _sheared(cache, tmp_path / "fast", "fast", p_star)
    generic = _sheared(cache, tmp_path / "generic", "generic", p_star)
    assert fast["iter"] == generic["iter"]
    assert -0.5 < fast["tilt"] < 0, f"no flip: tilt {fast['tilt']:.3f}"  # re-based once on the way
    assert fast["stale"] == 0, f"the collider ran {fast['stale']} time(s) on State held back"
    assert np.array_equal(fast["pos"], generic["pos"]), np.abs(fast["pos"] - generic["pos"]).max()
    assert np.array_equal(fast["force"], generic["force"]), np.abs(fast["force"] - generic["force"]).max()
