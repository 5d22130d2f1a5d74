"""``python3 -m tests.loop_agreement CACHE START OUT``: the fast route (PendularLoop's table,
SphereNewtonIntegrator, PendularSync) against the generic one (InteractionLoop,
NewtonIntegrator) from one sheared wet packing (N = 1000), dry and wet, in this process's
OpenMP thread count (YADE reads OMP_NUM_THREADS at start-up only, so each count needs its
own process). Prints one JSON line: per P*, for one step, 1000 steps, and 1000 steps with a
checkpoint and resume after 500, the largest force, torque and pair-force differences over
the largest force, whether pairs, contact and bridge states, ages and endings are
identical, and how many of the potential pairs' checks the fast route's last step skipped; writes the generic route's 1000-step forces to ``OUT/generic-P*.npy`` (the test
compares them across thread counts, from the same start: the sheared state is made once,
and kept in ``START``)."""
import json
import math
import os
import sys

import numpy as np
from yade import wrapper

from yade_scripts import pendular, shear
from yade_scripts.core import runfolder
from yade_scripts.core.params import ShearParams

O = shear.O
N, STEPS = 1000, 1000


def sheared_start(cache, path, out):
    """A wet packing sheared to strain 0.3 (tangential forces, bridges across gaps), made once
    and kept at ``path``."""
    if not os.path.exists(path):
        run = shear.ShearRun.create(ShearParams(N=N, I=0.1, P_star=1.0, strain=1.0, checkpoint_every=0), out,
                                    cache=cache, log=open(os.devnull, "w"))
        O.run(int(0.3 / (run.servo.shearRate * O.dt)), True)
        np.savez(path, positions=[tuple(b.state.pos) for b in O.bodies], velocities=[tuple(b.state.vel) for b in O.bodies],
                 angular_velocities=[tuple(b.state.angVel) for b in O.bodies], hsize=np.array(O.cell.hSize),
                 velgrad=np.array(O.cell.velGrad))
    with np.load(path) as f:
        return {k: f[k] for k in f.files}


def _nan_none(t):
    return None if math.isnan(t) else t  # NaN: no such state (NaN != NaN would fail the comparison)


def state_after(start, loop, p_star, out, steps, resume_at=None):
    """Forces and torques per body, the pairs' forces and states, and the endings after
    ``steps`` steps (with a checkpoint and ``ShearRun.resume`` after ``resume_at``)."""
    p = ShearParams(N=N, I=0.1, P_star=p_star, strain=1.0, checkpoint_every=0, endings=True, loop=loop)
    log = open(os.devnull, "w")
    run = shear.ShearRun.create(p, out, log=log, start=start)
    kind = wrapper.PendularLoop if loop == "fast" else wrapper.InteractionLoop
    assert isinstance(pendular.interaction_loop(O.engines), kind)
    if resume_at:
        O.run(resume_at, True)
        run.checkpoint()
        run = shear.ShearRun.resume(out, log=log)
        steps -= resume_at
    O.run(steps, True)
    run.recorder.close()  # the endings of the law's buffer too
    logged = runfolder.RunFolder(out).endings()
    endings = [] if logged is None else [tuple(r) for r in logged[["id1", "id2", "kind", "start", "end"]].itertuples(index=False)]
    pairs = {(i.id1, i.id2): ((*i.phys.shearForce, i.phys.fElastic, i.phys.fViscous, i.phys.fCap),
                              (i.phys.isContact, i.phys.bridge, _nan_none(i.phys.contactStart), _nan_none(i.phys.bridgeStart)))
             for i in O.interactions if i.isReal}
    forces = np.array([tuple(O.forces.f(b.id)) + tuple(O.forces.t(b.id)) for b in O.bodies])
    engine = pendular.interaction_loop(O.engines)
    checks = dict(skipped=engine.skippedChecks if loop == "fast" else 0, potential=sum(1 for i in O.interactions if not i.isReal))
    return forces, pairs, sorted(endings), checks


def differences(fast, generic):
    scale = float(np.abs(generic[0]).max())
    same_pairs = fast[1].keys() == generic[1].keys()
    pair_diff = max((float(np.abs(np.subtract(fast[1][k][0], generic[1][k][0])).max()) for k in generic[1]),
                    default=0.0) if same_pairs else math.inf
    return dict(force=float(np.abs(fast[0] - generic[0]).max()) / scale, pair_force=pair_diff / scale, same_pairs=same_pairs,
                same_states=same_pairs and all(fast[1][k][1] == generic[1][k][1] for k in generic[1]),
                same_endings=fast[2] == generic[2], endings=len(generic[2]),
                distant_bridges=sum(1 for v in generic[1].values() if v[1][1] and not v[1][0]),
                skipped_checks=fast[3]["skipped"], potential_pairs=fast[3]["potential"])


def compare(cache, start_path, out):
    start = sheared_start(cache, start_path, os.path.join(out, "start"))
    result = {}
    for p_star in (math.inf, 1.0):
        run = lambda loop, steps, **kw: state_after(start, loop, p_star, os.path.join(out, f"{loop}-{p_star:g}"), steps, **kw)  # noqa: E731
        generic = run("generic", STEPS)
        np.save(os.path.join(out, f"generic-P{p_star:g}.npy"), generic[0])
        result[f"{p_star:g}"] = dict(one_step=differences(run("fast", 1), run("generic", 1)),
                                     steps=differences(run("fast", STEPS), generic),
                                     resumed=differences(run("fast", STEPS, resume_at=STEPS // 2), generic))
    return result


if __name__ == "__main__":
    print(json.dumps(compare(*sys.argv[1:4])))
