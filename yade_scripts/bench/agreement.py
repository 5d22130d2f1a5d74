"""``make bench-agreement``: the fast route against the generic one where it matters, on the
numbers a run reports. Two runs of N = 1000 (``BENCH_N``), wet (P* = 1) at I = 0.1 from the
same dense packing, sheared to strain 6 and averaged from 2, one on the fast route
(PendularLoop), one on the generic (InteractionLoop), on ``OMP_NUM_THREADS`` threads
(default 1 here); mu*, Phi and z_c of each with their blocking error bars, and whether they
agree within their combined error (two standard errors). Their trajectories part at the
rounding of summation orders, so their averages are two samples of one steady state.
"""
import math
import os
import sys

OUT = os.path.join("results", "bench-agreement")


def main():
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from yade_scripts.core.params import ShearParams
    from yade_scripts.shear import ShearRun
    N = int(os.environ.get("BENCH_N", 1000))
    values = {}
    for loop in ("fast", "generic"):
        p = ShearParams(N=N, I=0.1, P_star=1.0, strain=6.0, steady_from=2.0, checkpoint_every=0, loop=loop)
        s = ShearRun.create(p, os.path.join(OUT, loop), log=open(os.devnull, "w")).run()
        values[loop] = (s["values"], s["cpu"])
    lines = [f"# bench-agreement: N = {N}, P* = 1, I = 0.1, strain 2-6, {os.environ['OMP_NUM_THREADS']} thread(s)", "",
             "| quantity | fast route | generic route | difference / combined error | within 2 sigma |", "|---|---|---|---|---|"]
    for name in ("mu_star", "Phi", "z_c"):
        a, b = values["fast"][0][name], values["generic"][0][name]
        sigma = math.hypot(a["error"], b["error"])
        z = abs(a["mean"] - b["mean"]) / sigma
        lines.append(f"| {name} | {a['mean']:.4f} ± {a['error']:.2g} | {b['mean']:.4f} ± {b['error']:.2g} | {z:.2f} | "
                     f"{'yes' if z <= 2 else 'NO'} |")
    lines += ["", f"CPU: fast {values['fast'][1]:.0f} s, generic {values['generic'][1]:.0f} s "
              f"({values['generic'][1] / values['fast'][1]:.2f}x)."]
    text = "\n".join(lines)
    print(text)
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "agreement.md"), "w") as fh:
        fh.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
