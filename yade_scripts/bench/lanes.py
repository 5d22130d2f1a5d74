"""``make bench-lanes``: what PendularLoop's ``lanes`` (persisting contacts four at a time in
AVX2 lanes, ``capillary_law/src/PairLanes.hpp``) gain on the whole step (issue 32).

Dry and wet at I = 0.1, N = 4000 (``BENCH_N``), each from its own steady state
(``bench.states``), on the fast route with ``lanes`` on and off, one thread. Each round is
a child process that times every case once, on before off in even rounds and off before on
in odd ones, over ``BENCH_ROUNDS`` = 3 rounds (``bench.rounds``; ``--quick``: N = 1000,
short): the host's drift then falls on both. Printed per case: steps/s with and without
the lanes, the contacts the lanes took, and the ratio per round with its median and range.
On a CPU without AVX2 the lanes do not run, and the bench says so.
"""
import json
import os
import sys
import time

from yade_scripts.bench import common, rounds, states

CASES = [(wet, lanes) for wet in (False, True) for lanes in (True, False)]
I = 0.1


def run_case(N, wet, lanes, warmup, steps):
    from yade_scripts import shear
    states.start(N, wet, I, "fast", os.path.join(common.OUT, "bench-lanes-run"))
    O = shear.O
    loop = next(e for e in O.engines if type(e).__name__ == "PendularLoop")
    loop.lanes = lanes
    O.run(warmup, True)
    t = time.perf_counter()
    O.run(steps, True)
    rate = steps / (time.perf_counter() - t)
    return dict(case="wet" if wet else "dry", lanes=lanes, steps_per_s=rate, in_lanes=loop.laneContacts,
                real=sum(1 for i in O.interactions if i.isReal), available=loop.lanesAvailable)


def main():
    N, warmup, steps = rounds.sizes(sys.argv, 1500)
    os.makedirs(common.OUT, exist_ok=True)
    if "--child" in sys.argv:
        odd = int(os.environ.get("BENCH_LANES_ODD", "0"))
        order = [c for c in CASES if c[1] != odd] + [c for c in CASES if c[1] == odd]  # on first in even rounds
        json.dump([run_case(N, *case, warmup, steps) for case in sorted(order, key=lambda c: c[0])], sys.stdout)
        return
    for wet in (False, True):
        states.ensure(N, wet, I)
    rows = []
    for k in range(common.env_int("BENCH_ROUNDS", 3)):
        rows += [dict(r, round=k) for r in rounds.alternate("yade_scripts.bench.lanes", 1, threads=(1,), env=dict(BENCH_LANES_ODD=str(k % 2)))]
    lines = [f"# bench-lanes: N = {N}, I = {I}, one thread, {len({r['round'] for r in rows})} rounds of {steps} steps, "
             "lanes on and off alternated", ""]
    if not rows[0]["available"]:
        lines.append("This CPU has no AVX2 (or YADE's Real is not a double): the lanes do not run here.")
    lines += ["| case | steps/s, lanes on (median) | lanes off | contacts in lanes | real pairs |", "|---|---|---|---|---|"]
    rates = rounds.summarise([dict(r, case=(r["case"], r["lanes"])) for r in rows], "case")
    for case in ("dry", "wet"):
        on = next(r for r in rows if r["case"] == case and r["lanes"])
        lines.append(f"| {case} | {rates[((case, True), 1)][0]:.1f} | {rates[((case, False), 1)][0]:.1f} | {on['in_lanes']} | {on['real']} |")
    lines.append("")
    for case in ("dry", "wet"):
        lines.append(f"- {case}, lanes on / off, steps/s: "
                     + rounds.verdict(rounds.ratios(rows, "case", dict(case=case, lanes=True), dict(case=case, lanes=False)), 1.0))
    common.publish(lines, os.path.join(common.OUT, "bench-lanes.md"))


if __name__ == "__main__":
    main()
