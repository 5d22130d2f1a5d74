"""Stiff and extreme settings at the documented time step: kappa = 39000, V = 1e-6 a^3,
P* = 0.1 (units a = 1, m = 1, P = 1). Runs stay finite and the mechanical energy
(kinetic + Hertz + tangential + capillary potentials) never grows."""
import math
import random

import numpy as np
import pytest
from yade import Matrix3, Vector3, utils, wrapper

from tests.pair import O
from yade_scripts.pendular import capillary_physics, contact_engines
from yade_scripts.core.timestep import time_step

pytestmark = pytest.mark.yade

KAPPA, V, PSTAR, POISSON = 39000.0, 1e-6, 0.1, 0.3
ET = KAPPA**1.5
YOUNG = ET * (1 - POISSON**2)
F0 = 1.0 / PSTAR
GAMMA = F0 / math.pi
DENSITY = 6 / math.pi  # m = 1
D0 = V ** (1 / 3)
S = math.sqrt(4 * V / math.pi)  # Maugis length of the default (radius) form: s^2 = 4V/(pi a)


def capillary_potential(h):
    """U(h) with F = -dU/dh and U(D0) = 0, for the default Maugis law."""
    u0 = -F0 * (D0 - math.sqrt(D0**2 + S**2) + S)
    if h <= 0:
        return u0 + F0 * h
    return -F0 * (D0 - h - math.sqrt(D0**2 + S**2) + math.sqrt(h**2 + S**2))


def mechanical_energy():
    e = 0.0
    for b in O.bodies:
        e += 0.5 * b.state.mass * b.state.vel.squaredNorm() + 0.5 * b.state.inertia[0] * b.state.angVel.squaredNorm()
    for i in O.interactions:
        p, h = i.phys, -i.geom.penetrationDepth
        if p.isContact:
            e += 0.4 * p.kno * (-h) ** 2.5
            if p.ks > 0:
                e += p.shearForce.squaredNorm() / (2 * p.ks)
        if p.bridge:
            e += capillary_potential(h)
    return e


def setup_scene(bodies, periodic_size=None):
    O.reset()
    if periodic_size:
        O.periodic = True
        O.cell.hSize = Matrix3(periodic_size, 0, 0, 0, periodic_size, 0, 0, 0, periodic_size)
    mat = wrapper.FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=math.atan(0.3), density=DENSITY)
    O.materials.append(mat)
    ip2 = capillary_physics(surface_tension=GAMMA, volume_ratio=V)
    engines, _ = contact_engines(ip2, 0.5, O.materials)
    O.engines = [wrapper.ForceResetter()] + engines + [wrapper.NewtonIntegrator(damping=0)]
    for pos, vel in bodies:
        b = utils.sphere(pos, 0.5, material=mat)
        b.state.vel = vel
        O.bodies.append(b)
    O.dt = time_step(1.0, YOUNG, POISSON, 1.0, 1.0, capillary_slope=ip2.contactSlope(0.5, 0.5))
    return ip2


def run_and_watch(chunks, chunk):
    O.step()  # bridges of touching pairs form in the first step
    e0, energies = mechanical_energy(), []
    for _ in range(chunks):
        O.run(chunk, True)
        assert all(math.isfinite(c) for b in O.bodies for c in list(b.state.pos) + list(b.state.vel))
        energies.append(mechanical_energy())
    return e0, np.array(energies)


def test_time_step_rule_resolves_the_steeper_stiffness():
    ip2 = capillary_physics(surface_tension=GAMMA, volume_ratio=V)
    slope = ip2.contactSlope(0.5, 0.5)
    assert slope == pytest.approx(F0 / S, rel=1e-12)
    dry = time_step(1.0, YOUNG, POISSON, 1.0, 1.0)
    assert time_step(1.0, YOUNG, POISSON, 1.0, 1.0, capillary_slope=1e3 * slope) < dry  # a steeper bridge wins
    assert time_step(1.0, YOUNG, POISSON, 1.0, 1.0, capillary_slope=slope) <= dry


def test_two_grains_bounce_and_stick():
    setup_scene([(Vector3(5, 5, 5), Vector3(0.2, 0.01, 0)), (Vector3(6.001, 5, 5), Vector3(-0.2, 0, 0.01))])
    e0, energies = run_and_watch(40, 250)
    scale = abs(e0) + abs(capillary_potential(0.0))
    assert energies.max() <= e0 + 1e-3 * scale
    i = O.interactions[0, 1]
    assert i.isReal and i.phys.bridge  # the bridge holds the damped pair together


def test_small_dense_assembly():
    random.seed(3)
    n, spacing = 4, 1 - 1 / KAPPA  # simple cubic, overlap ~ a/kappa
    bodies = [(Vector3(i + 0.5, j + 0.5, k + 0.5) * spacing,
               Vector3(random.gauss(0, 0.05), random.gauss(0, 0.05), random.gauss(0, 0.05)))
              for i in range(n) for j in range(n) for k in range(n)]
    setup_scene(bodies, periodic_size=n * spacing)
    kinetic0 = sum(0.5 * v.squaredNorm() for _, v in bodies)
    e0, energies = run_and_watch(20, 100)
    assert energies.max() <= e0 + 1e-2 * max(abs(e0), kinetic0)
    assert max(b.state.vel.norm() for b in O.bodies) < 1.0
