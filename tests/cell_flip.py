"""``python3 -m tests.cell_flip CACHE OUT P_STAR``: N = 64 sheared past the first flip of the
periodic cell in one ``O.run``, on the fast route and then the generic one, in this process's
OpenMP thread count (one, for ``tests/test_cell_flip.py``: two threads sum forces in another
order). Prints one JSON line: the steps, the tilt after, the fast route's collider runs on
held-back State, and the largest position and force differences between the routes."""
import json
import os
import sys

import numpy as np

from yade_scripts import shear
from yade_scripts.core.params import ShearParams

O = shear.O
STRAIN = 0.7  # from an untilted cell: the first flip at 0.5, the tilt then 0.7 - 1


def sheared(cache, out, loop, p_star):
    p = ShearParams(N=64, I=0.1, P_star=p_star, strain=5.0, record_every=5.0, checkpoint_every=0, loop=loop)
    run = shear.ShearRun.create(p, out, cache=cache, log=open(os.devnull, "w"))
    tilt = O.cell.hSize[0, 1] / O.cell.hSize[1, 1]
    O.run(int((STRAIN - tilt) / (run.servo.shearRate * O.dt)), True)
    newton = next(e for e in O.engines if e.label == "newton")
    return {"tilt": O.cell.hSize[0, 1] / O.cell.hSize[1, 1], "iter": O.iter,
            "stale": getattr(newton, "staleColliderRuns", 0),
            "pos": np.array([tuple(b.state.pos) for b in O.bodies]),
            "force": np.array([tuple(O.forces.f(b.id)) for b in O.bodies])}


def compare(cache, out, p_star):
    fast = sheared(cache, os.path.join(out, "fast"), "fast", p_star)
    generic = sheared(cache, os.path.join(out, "generic"), "generic", p_star)
    return {"iter": [fast["iter"], generic["iter"]], "tilt": fast["tilt"], "stale": fast["stale"],
            "pos": float(np.abs(fast["pos"] - generic["pos"]).max()),
            "force": float(np.abs(fast["force"] - generic["force"]).max())}


if __name__ == "__main__":
    print(json.dumps(compare(sys.argv[1], sys.argv[2], float(sys.argv[3]))))
