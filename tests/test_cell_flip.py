"""The fast route through a flip of the periodic cell, against the generic route.

A sheared cell is re-based once its tilt passes 1/2 (``Cell.flipFlippable``, in the prologue
of a step). The flip clears the collider's bounds, so the collider runs in that step whatever
the integrator's ``maxVelocitySq`` says. SphereNewtonIntegrator lets ``State`` lag its own copy
of the bodies between sync points and writes it before each step the collider runs in: it
must see the flip coming too, or the collider builds its bounds (and the potential pairs)
from positions several steps old. Found on 2026-12-24: the fast route had left the generic one
at the first flip, at round-off that the flow's chaos then grew; on one thread the two now
agree bit for bit through it (``tests/cell_flip.py``, N = 64, dry and wet, in a one-thread
child process).
"""
import json
import math
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.yade


@pytest.mark.slow
@pytest.mark.parametrize("p_star", [math.inf, 1.0], ids=["dry", "wet"])
def test_the_fast_route_stays_the_generic_one_through_a_flip_of_the_cell(cache, tmp_path, p_star):
    done = subprocess.run([sys.executable, "-m", "tests.cell_flip", cache, str(tmp_path), repr(p_star)], check=True,
                          capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["iter"][0] == r["iter"][1]
    assert -0.5 < r["tilt"] < 0, f"no flip: tilt {r['tilt']:.3f}"  # re-based once on the way
    assert r["stale"] == 0, f"the collider ran {r['stale']} time(s) on State held back"
    assert r["pos"] == 0 and r["force"] == 0, r
