"""``make bench-shear``: speed of the whole shear driver on N = 4000 (``BENCH_N``).

Starts from bench-law's sheared dry state (strain 2 at I = 0.1, cached) and runs
ShearRun scenes, dry and wet (V = 1e-3 a^3, P* = 1), at I = 0.1 and I = 1e-3, with
1 and 2 OpenMP threads. At I = 1e-3 the state is the I = 0.1 one with the shear rate
lowered: per-step costs are those of a dense sheared packing, not of a steady state
at that I. Printed per case: steps/s, real interactions, the fraction of steps on
which the collider ran, each engine's share of the time (``O.timingEnabled``) and the
driver's cost (servo + recorder) relative to the bare engine loop.
"""
import json
import math
import os
import sys
import time

from yade_scripts.cli import bench_law

CASES = [(wet, I) for wet in (False, True) for I in (0.1, 1e-3)]


def run_case(state, wet, I, warmup, steps):
    from yade import timing
    from yade_scripts import shear
    from yade_scripts.common.params import ShearParams
    p = ShearParams(N=len(state["pos"]), I=I, P_star=1.0 if wet else math.inf, strain=1e3, checkpoint_every=0)
    start = dict(positions=state["pos"], hsize=state["hsize"], velocities=state["vel"], angular_velocities=state["angvel"])
    run = shear.ShearRun.create(p, os.path.join(bench_law.OUT, "bench-shear-run"), log=open(os.devnull, "w"),
                                start=start)
    O = shear.O
    O.run(warmup, True)
    O.timingEnabled = True
    timing.reset()
    collider = next(e for e in O.engines if e.__class__.__name__ == "InsertionSortCollider")
    n0, t = collider.numAction, time.time()
    O.run(steps, True)
    wall = time.time() - t
    O.timingEnabled = False
    times = {(e.label or e.__class__.__name__): e.execTime for e in O.engines}
    total = sum(times.values())
    driver = times.get("servo", 0) + times.get("recorder", 0)
    return dict(wet=wet, I=I, threads=int(os.environ.get("OMP_NUM_THREADS", "0")), steps_per_s=steps / wall,
                real=sum(1 for i in O.interactions if i.isReal), collider_fraction=(collider.numAction - n0) / steps,
                shares={k: v / total for k, v in times.items()}, driver_cost=driver / (total - driver))


def main():
    N, strain = bench_law.env_int("BENCH_N", 4000), float(os.environ.get("BENCH_STRAIN", 2.0))
    warmup, steps = bench_law.env_int("BENCH_WARMUP", 200), bench_law.env_int("BENCH_STEPS", 1000)
    state = bench_law.sheared_state(N, strain)
    if "--child" in sys.argv:
        json.dump([run_case(state, wet, I, warmup, steps) for wet, I in CASES], sys.stdout)
        return
    rows = bench_law.per_thread_count("yade_scripts.cli.bench_shear")
    lines = [f"# bench-shear: N = {N}", "", "| liquid | I | threads | steps/s | real | collider runs/step | driver cost | "
             "largest time shares |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        top = ", ".join(f"{k} {100 * v:.0f}%" for k, v in sorted(r["shares"].items(), key=lambda kv: -kv[1])[:4])
        lines.append(f"| {'wet' if r['wet'] else 'dry'} | {r['I']:g} | {r['threads']} | {r['steps_per_s']:.1f} | "
                     f"{r['real']} | {r['collider_fraction']:.3f} | {100 * r['driver_cost']:.1f}% | {top} |")
    one = {(r["wet"], r["I"]): r["steps_per_s"] for r in rows if r["threads"] == 1}
    lines.append("")
    for r in rows:
        if r["threads"] == 2:
            lines.append(f"- 2-thread speed-up, {'wet' if r['wet'] else 'dry'} I = {r['I']:g}: "
                         f"{r['steps_per_s'] / one[(r['wet'], r['I'])]:.2f}")
    bench_law.publish(lines, os.path.join(bench_law.OUT, "bench-shear.md"))


if __name__ == "__main__":
    main()
