"""``python3 -m tests.lanes_agreement CACHE OUT P_STAR STEPS``: N = 64 sheared at I = 0.1 for
STEPS steps in one ``O.run`` with PendularLoop's ``lanes`` on, then from the same start with
them off, in this process's OpenMP thread count (one, for ``tests/test_pair_lanes.py``). Prints
one JSON line: whether the machine runs the lanes, the contacts the last lane step took, and
the largest position and force differences between the two runs."""
import json
import os
import sys

import numpy as np

from yade_scripts import shear
from yade_scripts.core.params import ShearParams

O = shear.O


def sheared(cache, out, lanes, p_star, steps):
    p = ShearParams(N=64, I=0.1, P_star=p_star, strain=5.0, record_every=5.0, checkpoint_every=0)
    shear.ShearRun.create(p, out, cache=cache, log=open(os.devnull, "w"))
    loop = next(e for e in O.engines if type(e).__name__ == "PendularLoop")
    loop.lanes = lanes
    O.run(steps, True)
    return {"available": loop.lanesAvailable, "in_lanes": loop.laneContacts,
            "pos": np.array([tuple(b.state.pos) for b in O.bodies]),
            "force": np.array([tuple(O.forces.f(b.id)) for b in O.bodies])}


def compare(cache, out, p_star, steps):
    on = sheared(cache, os.path.join(out, "on"), True, p_star, steps)
    off = sheared(cache, os.path.join(out, "off"), False, p_star, steps)
    return {"available": on["available"], "in_lanes": [on["in_lanes"], off["in_lanes"]],
            "pos": float(np.abs(on["pos"] - off["pos"]).max()), "force": float(np.abs(on["force"] - off["force"]).max())}


if __name__ == "__main__":
    print(json.dumps(compare(sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]))))
