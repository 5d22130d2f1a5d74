"""The fast path (PendularLoop) against YADE's generic InteractionLoop on a sheared wet
periodic packing (``tests/loop_agreement.py``, one process per thread count)."""
import json
import os
import subprocess
import sys

import pytest
from yade import utils, wrapper

from yade_scripts import pendular

pytestmark = pytest.mark.yade

O = pendular.wrapper.Omega()


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.slow
def test_fast_path_agrees_with_the_generic_loop(cache, tmp_path, threads):
    out = subprocess.run([sys.executable, "-m", "tests.loop_agreement", cache, str(tmp_path)], check=True,
                         capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS=str(threads))).stdout
    result = json.loads(out.strip().splitlines()[-1])
    # One thread: the same operations in the same order, so the same numbers (measured: 0).
    # Two threads: OpenMP's per-thread force buffers add a grain's forces in an order that
    # changes from run to run (1e-16 relative), and the packing's chaotic dynamics amplify
    # that over 1000 steps (strain 0.09): measured 1.4e-9 of the largest force (2.6e-9 on
    # the pair forces). 1e-6 leaves that room and still catches any difference of physics.
    tol = 0.0 if threads == 1 else 1e-6
    for p_star, r in result.items():
        assert r["force"] <= tol and r["pair_force"] <= tol, (p_star, r)
        assert r["same_pairs"] and r["same_states"] and r["same_endings"], (p_star, r)  # states and ages: identical
        assert r["endings"] > 0
    assert result["1"]["distant_bridges"] > 0  # the wet case had bridges across gaps


def test_the_fast_path_refuses_other_shapes():
    O.reset()
    engines, _ = pendular.contact_engines(pendular.capillary_physics(force_model="none"), 0.5)
    engines[0].boundDispatcher.functors = list(engines[0].boundDispatcher.functors) + [wrapper.Bo1_Box_Aabb()]
    O.engines = [wrapper.ForceResetter()] + engines + [wrapper.NewtonIntegrator()]
    O.bodies.append([utils.sphere((0, 0, 0), 0.5), utils.box((0.9, 0, 0), (0.5, 0.5, 0.5))])
    O.dt = 1e-5
    with pytest.raises(Exception, match="spheres only"):
        O.run(1, True)


def test_a_scene_with_other_shapes_gets_the_generic_loop():
    O.reset()
    O.bodies.append([utils.sphere((0, 0, 0), 0.5), utils.box((0.9, 0, 0), (0.5, 0.5, 0.5))])
    engines, _ = pendular.contact_engines(pendular.capillary_physics(force_model="none"), 0.5)
    assert isinstance(engines[1], wrapper.InteractionLoop)
    O.reset()
    O.bodies.append([utils.sphere((0, 0, 0), 0.5)])
    engines, _ = pendular.contact_engines(pendular.capillary_physics(force_model="none"), 0.5)
    assert isinstance(engines[1], wrapper.PendularLoop)


def test_an_unknown_loop_is_refused():
    with pytest.raises(ValueError, match="loop"):
        pendular.contact_engines(pendular.capillary_physics(), 0.5, loop="turbo")
