"""``make demo``: a small wet assembly (N = 400, P* = 1, V = 1e-3 a^3, I = 0.1) sheared
to a strain of 6, averaged from strain 2; prints mu* and Phi with error bars and writes
the time series, summary, figures, snapshots every 0.25 strain and the endings log to
results/demo/, then the report (``python -m analysis report``) to results/demo/report/."""
import os
import sys
import time

from analysis import report
from yade_scripts.core.params import ShearParams
from yade_scripts.shear import ShearRun

OUT = os.path.join("results", "demo")
PARAMS = ShearParams(N=400, I=0.1, P_star=1.0, V=1e-3, strain=6.0, steady_from=2.0, checkpoint_every=2.0,
                     snapshot_every=0.25, endings=True)


def main():
    t0 = time.time()
    params = PARAMS
    s = ShearRun.create(params, OUT).run()
    v = s["values"]
    print(f"\nwet assembly, N = {params.N}, P* = {params.P_star:g}, V = {params.V:g} a^3, I = {params.I:g};"
          f" average over strain {s['window'][0]:.2f}-{s['window'][1]:.2f}:")
    for name, label in (("mu_star", "mu*"), ("Phi", "Phi"), ("z_c", "z_c"), ("z_d", "z_d"), ("capillary_22", "sigma22_cap/sigma22")):
        print(f"  {label:20s} = {v[name]['mean']:.4f} +- {v[name]['error']:.4f}")
    print(f"  homogeneous (Delta <= 0.1): {s['homogeneous']}  (Delta = {v['Delta']['mean']:.3f})")
    print(f"{s['steps']} steps in {s['wall']:.0f} s of shear ({time.time() - t0:.0f} s in all); files in {OUT}/",
          file=sys.stderr)
    print(f"report: {report.run_report(OUT)}")


if __name__ == "__main__":
    main()
