"""The fast path (PendularLoop) against YADE's generic InteractionLoop on a sheared wet
periodic packing (``tests/loop_agreement.py``, one process per thread count)."""
import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from yade import utils, wrapper

from yade_scripts import pendular

pytestmark = pytest.mark.yade

O = pendular.wrapper.Omega()


@pytest.fixture(scope="module")
def agreement(cache, tmp_path_factory):
    """``tests.loop_agreement`` on 1 and 2 threads from one sheared state, and the generic
    route's own difference between its 1- and 2-thread runs after 1000 steps (per P*)."""
    root = tmp_path_factory.mktemp("agreement")
    results = {}
    for threads in (1, 2):
        out = root / str(threads)
        out.mkdir()
        done = subprocess.run([sys.executable, "-m", "tests.loop_agreement", cache, str(root / "start.npz"), str(out)],
                              check=True, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
        results[threads] = json.loads(done.stdout.strip().splitlines()[-1])
    own = {}
    for p_star in results[1]:
        a, b = (np.load(root / str(t) / f"generic-P{p_star}.npy") for t in (1, 2))
        own[p_star] = float(np.abs(a - b).max() / np.abs(a).max())
    return results, own


def _same_pairs_and_states(r):
    return r["same_pairs"] and r["same_states"] and r["same_endings"]  # states and ages: identical


@pytest.mark.slow
def test_one_thread_gives_the_generic_route_bit_for_bit(agreement):
    # The same arithmetic in the same order (the geometry of Ig2_Sphere_Sphere_ScGeom and
    # ScGeom, the one law template, NewtonIntegrator's leap-frog, the forces summed per body in
    # the container's order): the same numbers, one step and 1000 steps (strain 0.1) on.
    results, _ = agreement
    for p_star, r in results[1].items():
        for case in ("one_step", "steps"):
            assert r[case]["force"] == 0 and r[case]["pair_force"] == 0, (p_star, case, r[case])
            assert _same_pairs_and_states(r[case]), (p_star, case, r[case])
        # Resumed from a checkpoint after 500 steps: YADE's container holds the potential pairs
        # again in the collider's order, so forces are summed in another order (measured 7e-11,
        # 2e-10 of the largest force); 1e-6 is the bound for round-off grown by chaos.
        assert r["resumed"]["force"] <= 1e-6 and r["resumed"]["pair_force"] <= 1e-6, (p_star, r["resumed"])
        assert _same_pairs_and_states(r["resumed"]), (p_star, r["resumed"])
        assert r["steps"]["endings"] > 0
        # ...with the distance checks of the potential pairs found apart by more than the bodies
        # have moved since skipped (the last step skipped 53 % dry and 80 % wet at N = 4000).
        assert r["steps"]["skipped_checks"] > 0.3 * r["steps"]["potential_pairs"], (p_star, r["steps"])
    assert results[1]["1"]["steps"]["distant_bridges"] > 0  # the wet case had bridges across gaps


@pytest.mark.slow
def test_two_threads_stay_within_ten_times_the_generic_routes_own_spread(agreement):
    # Two threads are not reproducible even generic against generic (OpenMP sums a grain's
    # forces in an order that changes with the partition of the pairs); that spread, 1 thread
    # against 2 after 1000 steps, is measured here (about 1e-9 of the largest force).
    results, own = agreement
    for p_star, r in results[2].items():
        for case in ("steps", "resumed"):
            assert r[case]["force"] <= 10 * own[p_star] and r[case]["pair_force"] <= 10 * own[p_star], (p_star, case, r[case], own)
            assert _same_pairs_and_states(r[case]), (p_star, case, r[case])
        assert r["one_step"]["force"] <= 1e-12, (p_star, r["one_step"])


def test_the_fast_path_refuses_other_shapes():
    O.reset()
    engines, _ = pendular.contact_engines(pendular.capillary_physics(force_model="none"), 0.5)
    engines[0].boundDispatcher.functors = list(engines[0].boundDispatcher.functors) + [wrapper.Bo1_Box_Aabb()]
    O.engines = [wrapper.ForceResetter()] + engines + [wrapper.NewtonIntegrator()]
    O.bodies.append([utils.sphere((0, 0, 0), 0.5), utils.box((0.9, 0, 0), (0.5, 0.5, 0.5))])
    O.dt = 1e-5
    # O.step(), not O.run(1, True): YADE's O.wait() returns without raising when the worker
    # thread threw and stopped before wait() looked (seen on a busy machine).
    with pytest.raises(Exception, match="spheres only"):
        O.step()


def test_a_scene_with_other_shapes_gets_the_generic_loop_and_says_so():
    O.reset()
    O.bodies.append([utils.sphere((0, 0, 0), 0.5), utils.box((0.9, 0, 0), (0.5, 0.5, 0.5))])
    log = io.StringIO()
    engines, _ = pendular.contact_engines(pendular.capillary_physics(force_model="none"), 0.5, log=log)
    assert isinstance(engines[1], wrapper.InteractionLoop)
    assert "body 1 is a Box" in log.getvalue() and "generic InteractionLoop" in log.getvalue()
    O.reset()
    O.bodies.append([utils.sphere((0, 0, 0), 0.5)])
    engines, _ = pendular.contact_engines(pendular.capillary_physics(force_model="none"), 0.5)
    assert isinstance(engines[1], wrapper.PendularLoop)


def test_an_unknown_loop_is_refused():
    with pytest.raises(ValueError, match="loop"):
        pendular.contact_engines(pendular.capillary_physics(), 0.5, loop="turbo")
