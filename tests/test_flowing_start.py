"""A new scene started from a sheared state keeps that state's velocities: YADE's Newton adds
the new cell's mean flow on the first step, so it must not be in the velocities twice."""
import numpy as np
import pytest
from yade import Matrix3, wrapper

from yade_scripts import scene
from yade_scripts.core import scene_spec

pytestmark = pytest.mark.yade

O = scene.O


def test_first_step_gives_back_the_saved_absolute_velocities():
    h = np.diag([20.0, 20.0, 20.0])
    h[0, 1] = 3.0
    L = np.zeros((3, 3))
    L[0, 1], L[1, 1] = 0.01, -1e-4  # shear and the servo's compaction
    rng = np.random.default_rng(3)
    pos = rng.uniform(1, 19, (4, 3)) + np.array([[0, 0, 0], [0, 40, 0], [0, -20, 0], [0, 0, 0]])  # some unwrapped
    pos[:, 0] = [2.0, 7.0, 12.0, 17.0]  # far apart: no contact, no force
    fluctuation = rng.normal(0, 1e-3, (4, 3))
    vel = pos @ L.T + fluctuation
    spin = rng.normal(0, 1e-3, (4, 3))
    scene.new_periodic_scene(Matrix3(*h.flatten()), pos, scene.grain_material(scene_spec.material(8400.0, 0.3, 0.3)))
    scene.set_flowing_state(vel, spin, L)
    O.engines = [wrapper.ForceResetter(), wrapper.NewtonIntegrator(damping=0)]
    O.cell.velGrad = Matrix3(*L.flatten())
    O.dt = 1e-3
    O.step()
    got = np.array([tuple(b.state.vel) for b in O.bodies])
    assert np.abs(got - vel).max() < 1e-12 * np.abs(vel).max()
    assert np.allclose([tuple(b.state.angVel) for b in O.bodies], spin, rtol=0, atol=1e-15)  # spins too
