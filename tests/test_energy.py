"""Energy accounting of the law, the servo and Newton: closed balances on two grains and on a
stiff sheared packing (``analysis.energy``)."""
import math
import os

import pytest
from yade import Vector3

from analysis import energy
from tests import pair
from yade_scripts import shear
from yade_scripts.core.params import ShearParams
from yade_scripts.pendular import capillary_physics

pytestmark = pytest.mark.yade

O = pair.O


def _collide(ip2, velocity, dt, duration=0.4):
    """Two free grains, grain 2 thrown at grain 1 from a gap of 0.01: (largest drift of
    O.energy.total() over the initial kinetic energy, final tracker readings)."""
    _, b2, _ = pair.pair_scene(ip2, 0.01, free=True, dt=dt, friction=0.3)
    O.trackEnergy = True
    b2.state.vel = Vector3(*velocity)
    e0 = 0.5 * b2.state.mass * sum(v * v for v in velocity)
    drift = 0.0
    for _ in range(int(duration / dt)):
        O.step()
        drift = max(drift, abs(O.energy.total() - e0))
    return drift / e0, dict(O.energy.items())


WET = dict(surface_tension=0.5, volume_ratio=1e-3, damping_ratio=0.5)


def test_wet_collision_balance_closes_to_first_order_in_dt():
    # Head-on: Hertz, damping, a bridge that forms at contact and holds the grains together.
    drifts = [_collide(capillary_physics(**WET), (-0.3, 0, 0), dt)[0] for dt in (4e-5, 2e-5)]
    _, e = _collide(capillary_physics(**WET), (-0.3, 0, 0), 2e-5)
    assert e["capFormation"] > 0 and e["capPotential"] < 0 and e["viscDissip"] > 0
    # Measured 1.6e-3 and 0.8e-3: the leapfrog's half-step kinetic energy, first order.
    assert drifts[1] < 1.5e-3
    assert 1.6 < drifts[0] / drifts[1] < 2.5


@pytest.mark.parametrize("liquid", [dict(force_model="none", damping_ratio=0.5), WET])
def test_sliding_collision_balance_closes(liquid):
    # Oblique: the contact slides (Coulomb), the stiffness changes as it loads and unloads.
    drift, e = _collide(capillary_physics(**liquid), (-0.3, 0.25, 0.1), 2e-5)
    assert e["plastDissip"] > 0.02 * e["viscDissip"] and e["tangStiffDissip"] > 0
    assert drift < 1.5e-3


@pytest.mark.slow
def test_stiff_sheared_packing_balance_within_the_stated_tolerance(tmp_path):
    p = ShearParams(N=256, kappa=1e5, I=0.1, P_star=1.0, strain=1.0, checkpoint_every=0)
    run = shear.ShearRun.create(p, str(tmp_path / "run"), cache=str(tmp_path / "packings"), log=open(os.devnull, "w"))
    O.run(int(0.3 / (run.servo.shearRate * O.dt)), True)
    O.trackEnergy = True
    O.step()
    start = dict(O.energy.items())
    O.run(int(0.2 / (run.servo.shearRate * O.dt)), True)
    b = energy.balance(start, dict(O.energy.items()))
    assert b.work > 0 and b.parts["plastDissip"] > 0.3 * b.work  # friction takes most of it
    assert abs(b.imbalance) < energy.TOLERANCE
    assert math.isfinite(b.stored)
