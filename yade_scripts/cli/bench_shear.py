"""``make bench-shear``: speed of the whole shear driver on N = 4000 (``BENCH_N``).

Starts from bench-law's sheared dry state (strain 2 at I = 0.1, cached) and runs
ShearRun scenes, dry and wet (V = 1e-3 a^3, P* = 1), at I = 0.1 and I = 1e-3, with
1 and 2 OpenMP threads. At I = 1e-3 the state is the I = 0.1 one with the shear rate
lowered: per-step costs are those of a dense sheared packing, not of a steady state
at that I. Thread counts alternate over ``BENCH_ROUNDS`` = 3 rounds of child processes
(``bench_rounds``; ``--quick``: N = 1000, short). Printed per case: median steps/s with its
spread, microseconds per grain-step, real interactions, the fraction of steps on which the
collider ran, each engine's share of the time (``O.timingEnabled``), the driver's cost
(servo + recorder) relative to the bare engine loop, and the 2-thread speed-up per round.
"""
import json
import math
import os
import sys
import time

from yade_scripts.cli import bench_law, bench_rounds

CASES = [(wet, I, loop) for wet in (False, True) for I in (0.1, 1e-3) for loop in ("fast", "generic")]


def run_case(state, wet, I, loop, warmup, steps):
    from yade import timing
    from yade_scripts import shear
    bench_law.shear_run(state, os.path.join(bench_law.OUT, "bench-shear-run"), I=I, P_star=1.0 if wet else math.inf, loop=loop)
    O = shear.O
    O.run(warmup, True)
    O.timingEnabled = True
    timing.reset()
    collider = next(e for e in O.engines if e.__class__.__name__ == "InsertionSortCollider")
    n0, t = collider.numAction, time.time()
    O.run(steps, True)
    wall = time.time() - t
    O.timingEnabled = False
    times = {(e.label or e.__class__.__name__): e.execTime for e in O.engines}  # the loop: PendularLoop or InteractionLoop
    total = sum(times.values())
    driver = times.get("servo", 0) + times.get("recorder", 0)
    return dict(case=f"{'wet' if wet else 'dry'} I={I:g} {loop}", wet=wet, I=I, loop=loop, steps_per_s=steps / wall,
                real=sum(1 for i in O.interactions if i.isReal), collider_fraction=(collider.numAction - n0) / steps,
                shares={k: v / total for k, v in times.items()}, driver_cost=driver / (total - driver))


def main():
    bench_rounds.quick_environment(sys.argv)
    N, strain = bench_law.env_int("BENCH_N", 4000), float(os.environ.get("BENCH_STRAIN", 2.0))
    warmup, steps = bench_law.env_int("BENCH_WARMUP", 200), bench_law.env_int("BENCH_STEPS", 1000)
    state = bench_law.sheared_state(N, strain)
    if "--child" in sys.argv:
        json.dump([run_case(state, wet, I, loop, warmup, steps) for wet, I, loop in CASES], sys.stdout)
        return
    rows = bench_rounds.alternate("yade_scripts.cli.bench_shear", bench_law.env_int("BENCH_ROUNDS", 3))
    rates = bench_rounds.summarise(rows, "case")
    lines = [f"# bench-shear: N = {N}, {len({r['round'] for r in rows})} alternated rounds", "",
             "| case | threads | steps/s (median) | spread | us per grain-step | real | collider runs/step | driver cost | "
             "largest time shares |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["round"] == 0:
            rate, spread = rates[(r["case"], r["threads"])]
            top = ", ".join(f"{k} {100 * v:.0f}%" for k, v in sorted(r["shares"].items(), key=lambda kv: -kv[1])[:4])
            lines.append(f"| {r['case']} | {r['threads']} | {rate:.1f} | {100 * spread:.0f}% | {1e6 / (rate * N):.3g} | "
                         f"{r['real']} | {r['collider_fraction']:.3f} | {100 * r['driver_cost']:.1f}% | {top} |")
    lines.append("")
    lines += bench_rounds.speedup_lines(rows, "case")
    for c in dict.fromkeys(r["case"] for r in rows if r["loop"] == "fast"):
        for n in (1, 2):
            lines.append(f"- fast path / generic loop, {c[:-5]}, {n} thread(s): " + bench_rounds.verdict(
                bench_rounds.ratios(rows, "case", dict(case=c, threads=n), dict(case=c[:-4] + "generic", threads=n)), 2.0))
    bench_law.publish(lines, os.path.join(bench_law.OUT, "bench-shear.md"))


if __name__ == "__main__":
    main()
