"""``python3 -m yade_scripts.cli.plan TABLE --cores C [--threads T]``: what a table of runs
will cost (``core.plan``): per line the steps per strain, the strain its targets need, CPU
hours and wall time; then the whole table's CPU hours and its wall time on C cores, chains
of ``--continuation`` included.

Costs per grain-step come from ``--costs FILE`` (JSON ``{"us_per_grain_step": {"wet":
{"threads": us}, "dry": ...}}``; default ``core.plan.COSTS_FILE``, which ``make
bench-shear`` writes from its I = 0.1 fast-route cases on this machine, else the costs
shipped in ``yade_scripts/tables/default_costs.json``), ``--us US`` (one
thread, wet and dry), or ``--calibrate``: a wet and a dry run at the table's N, measured
first (about a minute). ``--measured DIR``: run folders whose
autocorrelation times replace the rule at their state points. ``--check DIR``: the
predicted CPU time of each finished run there (its own strain) against what it measured.
"""
import argparse
import os
import subprocess
import sys
import time

import numpy as np

from yade_scripts.core import chains as chains_of
from yade_scripts.core import collect, plan, program, runfolder
from yade_scripts.core.params import ShearParams, chain_key

def read_costs(args, N):
    if args.calibrate:
        return calibrate(N, args.threads)
    if args.us:
        return plan.Costs({"wet": {1: args.us}}, "--us")
    if args.costs and not os.path.exists(args.costs):
        raise SystemExit(f"plan: no costs: {args.costs} is missing (make bench-shear writes {plan.COSTS_FILE})")
    return plan.read_costs(args.costs)


def calibrate(N, threads, steps=1000, out=os.path.join("results", "plan-calibration")):
    """Costs measured here and now: a wet (P* = 1) and a dry run of N grains at I = 0.1 from
    the cached dense packing, ``steps`` timed steps after as many untimed, on each thread
    count up to ``threads`` (each in a child process: its OpenMP threads are set at start)."""
    us = {"wet": {}, "dry": {}}
    for t in range(1, threads + 1):
        for kind in us:
            r = subprocess.run([sys.executable, "-m", "yade_scripts.cli.plan", "--calibration-child", str(N), kind,
                                str(steps), out], check=True, capture_output=True, text=True,
                               env=dict(os.environ, OMP_NUM_THREADS=str(t)))
            us[kind][t] = float(r.stdout.split()[-1])
    return plan.Costs(us, f"a calibration here (N = {N}, I = 0.1, {steps} steps)")


def _calibration_child(N, kind, steps, out):
    from yade_scripts import shear
    p = ShearParams(N=N, I=0.1, P_star=1.0 if kind == "wet" else float("inf"), strain=1e3, checkpoint_every=0)
    shear.ShearRun.create(p, os.path.join(out, kind), log=open(os.devnull, "w"))
    shear.O.run(steps, True)
    t = time.time()
    shear.O.run(steps, True)
    print(1e6 * (time.time() - t) / (steps * N))


def measured_points(path):
    """{(chain key, I): {name: (mean, sigma, tau_int)}} from the run folders under ``path``."""
    out = {}
    for folder in map(runfolder.RunFolder, collect.run_folders(path)):
        s = folder.summary() or {}
        if "values" not in s:
            continue
        p = ShearParams.from_record(s["params"])
        out[(chain_key(p), p.I)] = {n: (v["mean"], v.get("sigma", np.nan), v.get("tau_int", np.nan))
                                    for n, v in s["values"].items() if n in ("mu_star", "Phi")}
    return out


def check(path, costs, threads, out=sys.stdout):
    """Predicted against measured CPU seconds of the finished runs under ``path``."""
    ratios = []
    print("| run | steps | measured CPU s | predicted CPU s | predicted / measured |\n|---|---|---|---|---|", file=out)
    for folder in map(runfolder.RunFolder, collect.run_folders(path)):
        s = folder.summary() or {}
        if not s.get("cpu") or not s.get("steps"):
            continue
        p = ShearParams.from_record(s["params"])
        steps = s["strain"] * plan.steps_per_strain(p)
        predicted = steps * p.N * costs.per_grain_step(threads, p.wet, p.N) * 1e-6 * threads
        ratios.append(predicted / s["cpu"])
        print(f"| {os.path.basename(folder.path)} | {steps:.0f} ({s['steps']} taken) | {s['cpu']:.0f} | {predicted:.0f} | "
              f"{ratios[-1]:.2f} |", file=out)
    if ratios:
        print(f"\nmedian predicted / measured {np.median(ratios):.2f} over {len(ratios)} runs "
              f"(range {min(ratios):.2f}-{max(ratios):.2f})", file=out)


def main(argv=None):
    ap = argparse.ArgumentParser(prog=program.name("yade_scripts.cli.plan"), description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("table")
    ap.add_argument("--cores", type=int, required=True)
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per run (default 1, as the sweep runs them)")
    ap.add_argument("--costs", help=f"JSON costs per grain-step (default {plan.COSTS_FILE} where make bench-shear "
                                    "wrote it, else the shipped ones)")
    ap.add_argument("--us", type=float, help="microseconds per grain-step on one thread, instead of --costs")
    ap.add_argument("--continuation", action="store_true", help="the sweep runs chains down in I (as make study does)")
    ap.add_argument("--calibrate", action="store_true",
                    help="measure the costs here first (a wet and a dry run at the table's first N, about a minute)")
    ap.add_argument("--measured", help="run folders whose autocorrelation times replace the rule")
    ap.add_argument("--check", help="run folders whose measured CPU time the prediction is compared with")
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--calibration-child"]:
        return _calibration_child(int(argv[1]), argv[2], int(argv[3]), argv[4])
    args = ap.parse_args(argv)
    if args.check:
        first = next((f for f in map(runfolder.RunFolder, collect.run_folders(args.check)) if f.summary()), None)
        if first is None:
            raise SystemExit(f"plan: no finished runs under {args.check}")
        check(args.check, read_costs(args, int(first.summary()["params"]["N"])), args.threads)
        return 0
    try:
        runs = chains_of.table_runs(args.table)
    except ValueError as e:
        raise SystemExit(f"plan: {e}")
    costs = read_costs(args, runs[0][1]["N"])
    above = chains_of.chains(runs) if args.continuation else {name: None for name, _ in runs}
    measured = measured_points(args.measured) if args.measured else {}
    plans = []
    for name, record in runs:
        p = ShearParams.from_record(record)
        plans.append(plan.plan_line(name, p, costs, args.threads, continued=above.get(name) is not None,
                                    measured=measured.get((chain_key(p), p.I))))
    print(f"# Plan of {args.table}: {len(plans)} runs, {args.threads} thread(s) each, costs from {costs.source}\n")
    print("| run | I | steps per strain | strain | window | from | CPU h | wall h |\n|---|---|---|---|---|---|---|---|")
    for q in plans:
        print(f"| {q.name} | {q.I:g} | {q.steps_per_strain:.3g} | {q.strain:.3g} | {q.window:.3g} | {q.source} | "
              f"{q.cpu_hours:.3g} | {q.wall_hours:.3g} |")
    wall, critical = plan.table_wall(plans, above, args.cores, args.threads)
    slowest = max(plans, key=lambda q: q.wall_hours)
    print(f"\nIn all {sum(q.cpu_hours for q in plans):.4g} CPU hours; on {args.cores} cores {wall:.4g} h of wall time "
          f"(critical path {critical:.4g} h{', chains down in I' if args.continuation else ''}); the slowest run, "
          f"{slowest.name}, {slowest.wall_hours:.4g} h.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
