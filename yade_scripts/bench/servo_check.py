"""``make servo-check``: the feedback over the study's range, I = 1e-4 ... 0.562 and P* = 0.1 ... inf.

Each case (N = 256 by default, ``CHECK_N``) starts from the dense packing and runs a
fixed number of steps (``CHECK_STEPS`` = 20000), too few to reach steady state at
small I but enough to see whether the loop rings or runs away. Printed per case over
the second half: the mean and spread of sigma_22/P - 1, the spread of D_22/gdot, the
range of the cell height, and the strain reached.
"""
import math
import os

import numpy as np
import pandas as pd

from yade_scripts import shear
from yade_scripts.core.params import ShearParams

OUT = os.path.join("results", "servo-check")


def check(I, p_star, N, steps):
    out = os.path.join(OUT, f"I{I:g}-P{p_star:g}")
    # About 200 records over the stretch.
    run = shear.ShearRun.create(ShearParams(N=N, I=I, P_star=p_star, strain=1e3, checkpoint_every=0), out,
                                log=open(os.devnull, "w"))
    gdot, h0 = run.servo.shearRate, shear.O.cell.hSize[1, 1]
    run.record_every_steps(steps // 200)
    shear.O.run(steps, True)
    run.recorder.close()
    ts = pd.read_csv(os.path.join(out, "timeseries.csv"))
    w = ts.iloc[len(ts) // 2:]
    return dict(I=I, P_star=p_star, strain=float(ts["strain"].iloc[-1]), err_mean=w["err22"].mean(),
                err_std=w["err22"].std(), d22_std=(w["D22"] / gdot).std(),
                height=(ts["L2"].min() / h0, ts["L2"].max() / h0), finite=bool(np.isfinite(ts.drop(columns="Delta")).all().all()))


def main():
    N, steps = int(os.environ.get("CHECK_N", 256)), int(os.environ.get("CHECK_STEPS", 20000))
    os.makedirs(OUT, exist_ok=True)
    lines = [f"# servo-check: N = {N}, {steps} steps per case (statistics over the second half)", "",
             "| I | P* | strain reached | <sigma22/P - 1> | spread | spread of D22/gdot | L2/L2(0) range | finite |",
             "|---|---|---|---|---|---|---|---|"]
    for I in (0.562, 0.1, 1e-2, 1e-3, 1e-4):
        for p_star in (math.inf, 1.0, 0.1):
            r = check(I, p_star, N, steps)
            lines.append(f"| {I:g} | {p_star:g} | {r['strain']:.3g} | {r['err_mean']:+.3f} | {r['err_std']:.3f} | "
                         f"{r['d22_std']:.3f} | {r['height'][0]:.3f}-{r['height'][1]:.3f} | {r['finite']} |")
            print(lines[-1], flush=True)
    with open(os.path.join(OUT, "servo-check.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
