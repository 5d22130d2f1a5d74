"""``python3 -m tests.loop_agreement CACHE OUT``: PendularLoop against InteractionLoop from
one sheared wet packing, dry and wet, in this process's OpenMP thread count (YADE reads
OMP_NUM_THREADS at start-up only, so each count needs its own process). Prints one JSON
line: per P*, the largest force, torque and pair-force differences over the largest force,
and whether pairs, contact and bridge states, ages and endings are identical."""
import json
import math
import os
import sys

import numpy as np
from yade import wrapper

from yade_scripts import pendular, shear
from yade_scripts.core.params import ShearParams

O = shear.O
STEPS = 1000


def sheared_start(cache, out):
    """A wet packing (N = 256) sheared to strain 0.3: tangential forces, bridges across gaps."""
    run = shear.ShearRun.create(ShearParams(N=256, I=0.1, P_star=1.0, strain=1.0, checkpoint_every=0), out,
                                cache=cache, log=open(os.devnull, "w"))
    O.run(int(0.3 / (run.servo.shearRate * O.dt)), True)
    return dict(positions=[tuple(b.state.pos) for b in O.bodies], velocities=[tuple(b.state.vel) for b in O.bodies],
                angular_velocities=[tuple(b.state.angVel) for b in O.bodies], hsize=np.array(O.cell.hSize),
                velgrad=np.array(O.cell.velGrad))


def _nan_none(t):
    return None if math.isnan(t) else t  # NaN: no such state (NaN != NaN would fail the comparison)


def state_after(start, loop, p_star, out):
    p = ShearParams(N=256, I=0.1, P_star=p_star, strain=1.0, checkpoint_every=0, endings=True, loop=loop)
    run = shear.ShearRun.create(p, out, log=open(os.devnull, "w"), start=start)
    kind = wrapper.PendularLoop if loop == "fast" else wrapper.InteractionLoop
    assert isinstance(pendular.interaction_loop(O.engines), kind)
    O.run(STEPS, True)
    pairs = {(i.id1, i.id2): ((*i.phys.shearForce, i.phys.fElastic, i.phys.fViscous, i.phys.fCap),
                              (i.phys.isContact, i.phys.bridge, _nan_none(i.phys.contactStart), _nan_none(i.phys.bridgeStart)))
             for i in O.interactions if i.isReal}
    forces = np.array([tuple(O.forces.f(b.id)) + tuple(O.forces.t(b.id)) for b in O.bodies])
    return forces, pairs, sorted(run.law.takeEndings())


def compare(cache, out):
    start = sheared_start(cache, os.path.join(out, "start"))
    result = {}
    for p_star in (math.inf, 1.0):
        fast, generic = (state_after(start, loop, p_star, os.path.join(out, f"{loop}-{p_star:g}")) for loop in ("fast", "generic"))
        scale = float(np.abs(generic[0]).max())
        same_pairs = fast[1].keys() == generic[1].keys()
        pair_diff = max((float(np.abs(np.subtract(fast[1][k][0], generic[1][k][0])).max()) for k in generic[1]),
                        default=0.0) if same_pairs else math.inf
        result[f"{p_star:g}"] = dict(
            force=float(np.abs(fast[0] - generic[0]).max()) / scale, pair_force=pair_diff / scale, same_pairs=same_pairs,
            same_states=same_pairs and all(fast[1][k][1] == generic[1][k][1] for k in generic[1]),
            same_endings=fast[2] == generic[2], endings=len(generic[2]),
            distant_bridges=sum(1 for v in generic[1].values() if v[1][1] and not v[1][0]))
    return result


if __name__ == "__main__":
    print(json.dumps(compare(sys.argv[1], sys.argv[2])))
