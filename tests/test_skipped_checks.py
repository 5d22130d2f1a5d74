"""PendularLoop skips the distance check of a potential pair found apart by more than the
bodies can have moved since (``skippedChecks``): its gap can shrink by at most the two bodies'
displacements, each no more than the largest in the scene. Two spheres closing head on, each
at the scene's largest speed, close their gap exactly as fast as that bound allows: the skip
must end in time for the contact to be made on the step the generic loop makes it."""
import pytest
from yade import Vector3, wrapper

from tests.pair import O, pair_scene
from yade_scripts.pendular import capillary_physics, interaction_loop

pytestmark = pytest.mark.yade
GAP, SPEED, DT = 0.05, 1.0, 1e-4  # the gap closes by 2e-4 a step: contact after 250 steps


def closing(loop):
    """(the step the pair became real on, the checks the fast loop's 100th step skipped)."""
    b1, b2, _ = pair_scene(capillary_physics(), gap=GAP, dt=DT, loop=loop)
    b1.state.vel, b2.state.vel = Vector3(SPEED, 0, 0), Vector3(-SPEED, 0, 0)
    O.engines = O.engines + [wrapper.PendularSync()]  # marks the sync points: skipping needs them
    O.run(100, True)  # the end of a run is a sync point: the skip starts again from there
    engine = interaction_loop(O.engines)
    skipped = engine.skippedChecks if loop == "fast" else None
    O.run(300, True)
    return O.interactions[0, 1].iterMadeReal, skipped


def test_a_closing_pair_touches_on_the_generic_loops_step():
    made, skipped = closing("fast")
    assert skipped == 1  # the pair was skipped while it could not have touched
    assert made == closing("generic")[0]
    assert abs(made - GAP / (2 * SPEED * DT)) <= 1
