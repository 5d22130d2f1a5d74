"""The same pair across a periodic boundary, in a fixed and in a sheared cell,
feels the same forces as its free-space twin."""
import numpy as np
import pytest
from yade import Matrix3, Vector3

from yade_scripts.core import model
from tests.pair import O, pair_scene, phys
from yade_scripts.pendular import capillary_physics

pytestmark = pytest.mark.yade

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
    # cell shearing at rate gdot: each step the law must see the image of sphere 2 at
    # pos2 + hSize e_2 with the cell YADE uses in that step (updated before the engines)
    gdot = 0.05
    _, b2, _ = pair_scene(capillary_physics(surface_tension=1.0, volume_ratio=1e-3), gap=-2e-3, periodic=True,
                          vel_grad=Matrix3(0, gdot, 0, 0, 0, 0, 0, 0, 0), centre=(5, L - 0.3, 5),
                          direction=DIRECTION, offset=(0, -L, 0))
    b2.state.vel = VEL
    checked = 0
    for _ in range(1500):
        x1, x2 = O.bodies[0].state.pos, O.bodies[1].state.pos
        O.step()
        p = phys()
        if p is None:
            break
        branch = x2 + O.cell.hSize * Vector3(0, 1, 0) - x1
        h = branch.norm() - 1.0
        assert -O.interactions[0, 1].geom.penetrationDepth == pytest.approx(h, abs=1e-12)
        assert p.fCap == pytest.approx(float(model.maugis_force(h, 1.0, 1e-3, 1.0, 0.1)), rel=1e-9)
        assert p.normalForce.normalized().cross(branch.normalized()).norm() < 1e-12  # along the line of centres
        checked += 1
    assert checked > 500 and O.cell.hSize[0, 1] > 0  # many bridged steps in a tilting cell
