"""``make bench-shear``: speed of the whole shear driver on N = 4000 (``BENCH_N``).

Each case starts from its own steady state (``bench.states``: dry or wet, sheared at I = 0.1,
or continued down to I = 1e-3), on the fast route (PendularLoop, SphereNewtonIntegrator,
PendularSync) and on the generic one (InteractionLoop, NewtonIntegrator), with 1 and 2
OpenMP threads; one more case runs the wet I = 0.1 fast route beside a busy core (a
process spinning on one core), where the run fits its threads to the idle cores
(``threads.fit_to_idle_cores``). Thread counts alternate over ``BENCH_ROUNDS`` = 3 rounds of
child processes (``bench.rounds``; ``--quick``: N = 1000, short). Printed per case: median
steps/s with its spread, microseconds per grain-step, real interactions, the fraction of
steps on which the collider ran, syncs per 1000 steps and table bytes per pair (fast
route), OpenMP parallel regions per step (when ``capillary_law/tools/omp_regions.so`` is
built: ``make omp-regions``), the core-to-core latency (``make core-latency``), each
engine's share of the time (``O.timingEnabled``), the driver's cost (servo + recorder +
sync) relative to the rest, and the ratios against their goals. The I = 0.1 fast route's
microseconds per grain-step, wet and dry, by thread count go to
``results/bench-law/costs.json``, the costs the planner (``cli.plan``) reads.
"""
import ctypes
import json
import os
import subprocess
import sys
import time

from yade_scripts.bench import common, rounds, states
from yade_scripts.core import plan, runfolder

CASES = [(wet, I, loop, False) for wet in (False, True) for I in (0.1, 1e-3) for loop in ("fast", "generic")]
CASES.append((True, 0.1, "fast", True))  # beside a busy core
COSTS = plan.COSTS_FILE  # what the planner reads: us per grain-step by threads
TOOLS = os.path.join(os.path.dirname(__file__), "..", "..", "capillary_law", "tools")
REGIONS = os.path.join(TOOLS, "omp_regions.so")
LATENCY = os.path.join(TOOLS, "core_latency")  # make core-latency
TWO_THREADS_GOAL = 1.8  # issue 32: two threads against one, wet N = 4000 (bench-law keeps issue 14's 1.7)


def case_name(wet, I, loop, busy):
    return f"{'wet' if wet else 'dry'} I={I:g} {loop}" + (" busy core" if busy else "")


def _regions():
    """OpenMP parallel regions this process has started (the omp_regions preload), or None."""
    count = getattr(ctypes.CDLL(None), "omp_regions_count", None)
    if count is None:
        return None
    count.restype = ctypes.c_long
    return count()


def core_latency_line():
    """The core-to-core latency of CPUs 0 and 1 (``make core-latency``), measured now, as a
    line of the report; none on one CPU or without the tool."""
    if (os.cpu_count() or 1) < 2 or not os.path.exists(LATENCY):
        return []
    done = subprocess.run([LATENCY], capture_output=True, text=True, timeout=120)
    if done.returncode:
        return [f"- core-to-core latency: not measured ({done.stderr.strip()})"]
    return [f"- core-to-core latency, CPUs 0 and 1: {float(done.stdout):.0f} ns one way (`make core-latency`; "
            "published figures for two cores of one Zen 3 CCX are 20-30 ns): what a cache line the two threads share costs"]


def run_case(N, wet, I, loop, busy, warmup, steps):
    from yade import timing, wrapper
    from yade_scripts import shear, threads
    name = case_name(wet, I, loop, busy)
    states.start(N, wet, I, loop, os.path.join(common.OUT, "bench-shear-run"))
    O = shear.O
    spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
    try:
        if busy:
            time.sleep(0.5)  # the spinner holds its core
            threads.fit_to_idle_cores(O.engines, sys.stderr)
        O.run(warmup, True)
        O.timingEnabled = True
        timing.reset()
        collider = next(e for e in O.engines if isinstance(e, wrapper.InsertionSortCollider))
        fast = next((e for e in O.engines if isinstance(e, wrapper.PendularLoop)), None)
        n0, s0, r0, t = collider.numAction, fast.syncs if fast else 0, _regions(), time.time()
        O.run(steps, True)
        wall = time.time() - t
        r1 = _regions()
    finally:
        if spinner:
            spinner.kill()
    O.timingEnabled = False
    times = {(e.label or e.__class__.__name__): e.execTime for e in O.engines}  # the loop: PendularLoop or InteractionLoop
    total = sum(times.values())
    driver = times.get("servo", 0) + times.get("recorder", 0) + times.get("sync", 0)
    return dict(case=name, wet=wet, I=I, loop=loop, busy=busy, steps_per_s=steps / wall,
                real=sum(1 for i in O.interactions if i.isReal), collider_fraction=(collider.numAction - n0) / steps,
                syncs_per_1000=1000 * (fast.syncs - s0) / steps if fast else None,
                bytes_per_pair=fast.bytesPerPair if fast else None,
                regions_per_step=(r1 - r0) / steps if r0 is not None else None,
                shares={k: v / total for k, v in times.items()}, driver_cost=driver / (total - driver))


def main():
    N, warmup, steps = rounds.sizes(sys.argv, 1000)
    os.makedirs(common.OUT, exist_ok=True)
    if "--child" in sys.argv:
        json.dump([run_case(N, *case, warmup, steps) for case in CASES], sys.stdout)
        return
    for wet in (False, True):
        for I in (0.1, 1e-3):
            states.ensure(N, wet, I)
    preload = dict(LD_PRELOAD=os.path.abspath(REGIONS)) if os.path.exists(REGIONS) else {}
    rows = rounds.alternate("yade_scripts.bench.shear", common.env_int("BENCH_ROUNDS", 3), env=preload)
    rates = rounds.summarise(rows, "case")
    lines = [f"# bench-shear: N = {N}, {len({r['round'] for r in rows})} alternated rounds, each case from its own "
             f"steady state", "",
             "| case | threads | steps/s (median) | spread | us per grain-step | real | collider runs/step | syncs/1000 steps | "
             "bytes/pair | parallel regions/step | driver cost | largest time shares |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    fmt = lambda v, f: "" if v is None else format(v, f)  # noqa: E731
    for r in rows:
        if r["round"] == 0:
            rate, spread = rates[(r["case"], r["threads"])]
            top = ", ".join(f"{k} {100 * v:.0f}%" for k, v in sorted(r["shares"].items(), key=lambda kv: -kv[1])[:4])
            lines.append(f"| {r['case']} | {r['threads']} | {rate:.1f} | {100 * spread:.0f}% | {1e6 / (rate * N):.3g} | "
                         f"{r['real']} | {r['collider_fraction']:.3f} | {fmt(r['syncs_per_1000'], '.1f')} | "
                         f"{fmt(r['bytes_per_pair'], 'd')} | {fmt(r['regions_per_step'], '.2f')} | "
                         f"{100 * r['driver_cost']:.1f}% | {top} |")
    lines.append("")
    lines += core_latency_line()
    lines += rounds.speedup_lines([r for r in rows if not r["busy"]], "case", TWO_THREADS_GOAL)
    for c in dict.fromkeys(r["case"] for r in rows if r["loop"] == "fast" and not r["busy"]):
        for n in (1, 2):
            lines.append(f"- fast route / generic route, {c[:-5]}, {n} thread(s): " + rounds.verdict(
                rounds.ratios(rows, "case", dict(case=c, threads=n), dict(case=c[:-4] + "generic", threads=n)), 2.0))
    busy = case_name(True, 0.1, "fast", True)
    lines.append(f"- beside a busy core, {busy}: 2 threads / 1 thread = " + rounds.verdict(
        rounds.ratios(rows, "case", dict(case=busy, threads=2), dict(case=busy, threads=1)), 0.95))
    common.publish(lines, os.path.join(common.OUT, "bench-shear.md"))
    cases = {kind: case_name(kind == "wet", 0.1, "fast", False) for kind in ("wet", "dry")}
    runfolder.write_json(COSTS, dict(what=f"bench-shear: I = 0.1, fast route, N = {N}, medians of "
                                          f"{len({r['round'] for r in rows})} rounds", N=N,
                                     us_per_grain_step={kind: {t: 1e6 / (rates[(c, t)][0] * N) for t in (1, 2)
                                                               if (c, t) in rates} for kind, c in cases.items()}))


if __name__ == "__main__":
    main()
