"""Dry contact mechanics of the law: Hertz, Mindlin tangential force, Coulomb, damping."""
import numpy as np
import pytest
from yade import Vector3

from yade_scripts.core import model
from tests.pair import O, POISSON, YOUNG, gap, pair_scene, phys
from yade_scripts.pendular import capillary_physics

pytestmark = pytest.mark.yade

MU = 0.3


@pytest.mark.parametrize("deflection", np.logspace(-5, -2, 7))
def test_hertz_force_against_eq2(deflection):
    pair_scene(capillary_physics(), gap=-deflection)
    O.step()
    p = phys()
    ref = float(model.hertz_force(-gap(), YOUNG, POISSON, 1.0))
    assert p.fElastic == pytest.approx(ref, rel=1e-12)
    assert p.kn == pytest.approx(float(model.hertz_stiffness(-gap(), YOUNG, POISSON, 1.0)), rel=1e-12)
    assert O.forces.f(1)[0] == pytest.approx(ref, rel=1e-12)  # repulsive on sphere 2 (+x)


def drive(body, velocity, steps):
    body.state.vel = Vector3(*velocity)
    for _ in range(steps):
        O.step()


def test_tangential_loading_to_coulomb_and_sliding():
    _, b2, _ = pair_scene(capillary_physics(damping_ratio=0), gap=-1e-3, friction=MU)
    O.step()
    p = phys()
    kt = p.kn * model.tangential_stiffness_ratio(POISSON)
    assert p.ks == pytest.approx(kt, rel=1e-12)
    speed, ft = 2e-2, []
    b2.state.vel = Vector3(0, speed, 0)
    for _ in range(400):
        O.step()
        ft.append((phys().shearForce.norm(), phys().fElastic, phys().isSliding))
    ft = np.array(ft)
    # elastic part: F_T = K_T u; YADE's ratcheting-free kinematics (Ig2 default) scale the
    # slip by alpha = (r1+r2)/(r1+r2-deflection)
    alpha = 1 / (1 - 1e-3)
    u = alpha * speed * O.dt * np.arange(1, 6)
    assert ft[:5, 0] == pytest.approx(kt * u, rel=1e-4)
    sliding = ft[ft[:, 2] == 1]
    assert len(sliding) > 100
    assert sliding[:, 0] == pytest.approx(MU * sliding[:, 1], rel=1e-12)


def tangential_work_of_cycle(rescale_legs):
    """Closed path (d1, 0) -> (d1, u) -> (d2, u) -> (d2, 0) -> (d1, 0) in (deflection, slip)."""
    _, b2, _ = pair_scene(capillary_physics(damping_ratio=0), gap=-2e-3, friction=5.0)
    O.step()
    v, vn, n_leg, work = 1e-3, 5e-2, 200, 0.0  # slip 2e-5, normal unloading 1e-3 (half the deflection)
    k1 = phys().ks
    legs = [(0, v, 0), (vn, 0, 0), (0, -v, 0), (-vn, 0, 0)] if rescale_legs else [(0, v, 0), (0, -v, 0)]
    for vel in legs:
        b2.state.vel = Vector3(*vel)
        for _ in range(n_leg):
            f_before = Vector3(phys().shearForce)  # a copy: the attribute is updated in place
            O.step()
            f_after = Vector3(phys().shearForce)
            dx = Vector3(*vel) * O.dt
            # work done BY the driver ON the pair = -(contact force on 2) . dx
            work -= 0.5 * (f_before + f_after).dot(dx)
        if vel == (0, -v, 0):  # stiffness during the return slip, at deflection d2
            k2 = phys().ks
    u = v * O.dt * n_leg
    return work, k1, (k2 if rescale_legs else k1), u


def test_closed_cycle_creates_no_energy():
    work, k1, k2, u = tangential_work_of_cycle(True)
    assert k2 < 0.9 * k1  # the normal unloading really softened the contact
    # for this path the rescaling dissipates (K1 - K2) u^2/2 and nothing is created; YADE's
    # slip is alpha = 1/(1 - deflection) times the displacement (deflections 2e-3, then 1e-3)
    a1, a2 = 1 / (1 - 2e-3), 1 / (1 - 1e-3)
    assert work == pytest.approx(0.5 * u * u * (k1 * a1 - k2 * (2 * a1 - a2)), rel=2e-3)
    assert work == pytest.approx(0.5 * (k1 - k2) * u * u, rel=2e-2)
    assert work >= 0


def test_purely_tangential_cycle_is_elastic():
    work, k1, _, u = tangential_work_of_cycle(False)
    assert abs(work) < 1e-6 * k1 * u * u


def test_normal_collision_restitution_below_0_1():
    b1, b2, _ = pair_scene(capillary_physics(), gap=0.01, free=True, dt=1e-5)
    v0 = 0.1
    b1.state.vel, b2.state.vel = Vector3(v0 / 2, 0, 0), Vector3(-v0 / 2, 0, 0)
    O.run(30000, True)
    assert phys() is None  # separated (or never stuck)
    v_after = (b2.state.vel - b1.state.vel)[0]
    assert 0 <= v_after / v0 < 0.1


def test_undamped_collision_is_elastic():
    # a check that the restitution test can fail: without damping e = 1
    b1, b2, _ = pair_scene(capillary_physics(damping_ratio=0), gap=0.01, free=True, dt=1e-5)
    b1.state.vel, b2.state.vel = Vector3(0.05, 0, 0), Vector3(-0.05, 0, 0)
    O.run(30000, True)
    assert (b2.state.vel - b1.state.vel)[0] / 0.1 == pytest.approx(1.0, rel=1e-3)
