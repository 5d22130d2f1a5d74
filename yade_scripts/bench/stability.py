"""``make stability``: the stiff and extreme cases, each a short stretch from the dense
packing with energy tracking, and a verdict per case (``analysis.stability``).

Cases: kappa in {8400, 39000, 1e5} x P* in {0.1, inf} x V/a^3 in {1e-6, 1e-2} (wet only)
x I in {1e-4, 0.562}: 18 runs of N = 256 (``STABILITY_N``), each warmed up for half of
``STABILITY_STEPS`` = 6000 steps or up to strain 2 (the start-up dilation at I = 0.562),
whichever is longer but at most ``WARM_UP_CAP`` ``STABILITY_STEPS`` (strain 2 at I = 1e-4 would
take 2e7 steps; at I = 0.562 and kappa = 1e5 the collision limit of the step makes it 6.6e4),
then measured over the other half: the largest overlap over a, the
steps per oscillation period of the stiffest contact, the sigma_22 error, and the energy
balance (``analysis.energy``). Resumable: a case already in ``results/stability/cases.csv`` is
not run again. Writes that table and ``report.md``. ``--impact`` (``make stability-impact``):
instead the collision limit's ``impact_fraction`` 0.015, 0.03 and 0.06 at kappa 8400, P* = 1
and dry, I = 0.1 and 0.01 (``IMPACT_CASES``), into ``results/stability-impact``.
"""
import math
import os
import sys

import numpy as np
import pandas as pd

from analysis import energy, stability
from yade_scripts import shear
from yade_scripts.core.params import ShearParams

OUT = os.path.join("results", "stability")
CASES = [dict(kappa=k, P_star=p, V=v, I=i) for k in (8400.0, 39000.0, 1e5) for p in (0.1, math.inf)
         for v in ((1e-6, 1e-2) if math.isfinite(p) else (1e-3,)) for i in (1e-4, 0.562)]
# --impact (make stability-impact, issue 32): the collision limit's fraction against the energy
# balance where the study's steps cost most, kappa 8400, P* = 1 and dry, I = 0.1 and 0.01
IMPACT_OUT = os.path.join("results", "stability-impact")
IMPACT_CASES = [dict(kappa=8400.0, P_star=p, V=1e-3, I=i, impact_fraction=f) for p in (1.0, math.inf)
                for i in (0.1, 0.01) for f in (0.015, 0.03, 0.06)]
SAMPLES = 30
WARM_UP_STRAIN = 2.0
WARM_UP_CAP = 20


def _probe(O):
    """(largest overlap, largest normal stiffness) over the real contacts now."""
    pen = [(i.geom.penetrationDepth, i.phys.kn) for i in O.interactions if i.isReal and i.geom.penetrationDepth > 0]
    return (max(p for p, _ in pen), max(k for _, k in pen)) if pen else (0.0, 0.0)


def case_name(case):
    name = "kappa{kappa:g}-P{P_star:g}-V{V:g}-I{I:g}".format(**case)
    return name + (f"-impact{case['impact_fraction']:g}" if "impact_fraction" in case else "")


def run_case(case, N, steps):
    name = case_name(case)
    p = ShearParams(N=N, strain=1e3, checkpoint_every=0, **case)
    run = shear.ShearRun.create(p, os.path.join(OUT, name), log=open(os.devnull, "w"))
    run.record_every_steps(steps // 100)
    O = shear.O
    to_strain = int(WARM_UP_STRAIN / (run.servo.shearRate * O.dt))
    O.run(max(steps // 2, min(to_strain, WARM_UP_CAP * steps)), True)
    O.trackEnergy = True
    O.step()
    start, probes, errors = dict(O.energy.items()), [], []
    for _ in range(SAMPLES):
        O.run(max(1, steps // 2 // SAMPLES), True)
        probes.append(_probe(O))
        errors.append(run.servo.stressError)
        if run.guard.diverged:
            break
    b = energy.balance(start, dict(O.energy.items()))
    run.recorder.close()
    overlap, k_max = np.max(probes, axis=0)
    mass = O.bodies[0].state.mass
    period = 2 * math.pi * math.sqrt(0.5 * mass / k_max) if k_max > 0 else math.inf  # m* = m/2
    return dict(case=name, **case, N=N, steps=steps, dt=O.dt, strain=run.servo.strain, diverged=bool(run.guard.diverged),
                max_overlap=overlap, steps_per_period=period / O.dt, err22_mean=float(np.mean(errors)),
                err22_max=float(np.max(np.abs(errors))), work=b.work, dissipated=b.dissipated,
                imbalance=b.imbalance)


def main(argv=()):
    N, steps = int(os.environ.get("STABILITY_N", 256)), int(os.environ.get("STABILITY_STEPS", 6000))
    cases, out = (IMPACT_CASES, IMPACT_OUT) if "--impact" in argv else (CASES, OUT)
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "cases.csv")
    done = pd.read_csv(path) if os.path.exists(path) else pd.DataFrame(columns=["case"])
    for k, case in enumerate(cases):
        name = case_name(case)
        if name in set(done["case"]):
            continue
        row = run_case(case, N, steps)
        done = pd.concat([done, pd.DataFrame([row])], ignore_index=True)
        done.to_csv(path, index=False)
        print(f"stability: {k + 1}/{len(cases)} {name}: {stability.verdict(row).summary}", flush=True)
    report = stability.report_lines(done)
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(report) + "\n")
    print("\n".join(report))


if __name__ == "__main__":
    main(sys.argv[1:])
