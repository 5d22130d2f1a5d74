"""The same pair across a periodic boundary, in a fixed and in a sheared cell,
feels the same forces as its free-space twin."""
import numpy as np
import pytest
from yade import Matrix3, Vector3

from tests.pair import O, pair_scene, phys
from yade_scripts.pendular import capillary_physics

L = 10.0


def history(velocity, steps=1500, **scene):
    """Touch, then separate beyond D0 along the pair's normal; record the force on sphere 2."""
    _, b2, _ = pair_scene(capillary_physics(surface_tension=1.0, volume_ratio=1e-3), gap=-2e-3, **scene)
    rec = []
    b2.state.vel = Vector3(*velocity)
    for _ in range(steps):
        O.step()
        p = phys()
        rec.append(list(O.forces.f(1)) + [p.fCap if p else 0.0, p.shearForce.norm() if p else 0.0])
    return np.array(rec)


DIRECTION = (0.6, 0.8, 0)
VEL = Vector3(0.6, 0.8, 0.0) * 1.0 + Vector3(0, 0, 0.2)  # separates, with some slip


def test_across_fixed_boundary():
    free = history(VEL, centre=(5, 5, 5), direction=DIRECTION)
    # sphere 1 near the top face, sphere 2 stored one period below, across y = 0
    across = history(VEL, periodic=True, centre=(5, L - 0.3, 5), direction=DIRECTION, offset=(0, -L, 0))
    assert np.abs(free[:, -2]).max() > 1  # bridge force present
    assert across == pytest.approx(free, rel=1e-9, abs=1e-9)


def test_across_sheared_boundary():
    gamma = 0.37  # tilted cell: the image across y carries a shift gamma*L along x
    h = Matrix3(L, gamma * L, 0, 0, L, 0, 0, 0, L)
    free = history(VEL, centre=(5, 5, 5), direction=DIRECTION)
    across = history(VEL, periodic=True, hsize=h, centre=(5, L - 0.3, 5), direction=DIRECTION,
                     offset=(-gamma * L, -L, 0))
    assert across == pytest.approx(free, rel=1e-9, abs=1e-9)


def test_across_boundary_of_shearing_cell():
    # cell shearing at rate gdot: the image across y moves with gdot*L along x, so
    # sphere 2 is given the opposite velocity to keep the same relative motion
    gdot = 0.05
    grad = Matrix3(0, gdot, 0, 0, 0, 0, 0, 0, 0)
    free = history(VEL, centre=(5, 5, 5), direction=DIRECTION)
    across = history(VEL - Vector3(gdot * L, 0, 0), periodic=True, vel_grad=grad, centre=(5, L - 0.3, 5),
                     direction=DIRECTION, offset=(0, -L, 0))
    assert across == pytest.approx(free, rel=1e-6, abs=1e-6)
