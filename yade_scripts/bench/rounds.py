"""Benchmark rounds that make thread-count ratios trustworthy on a machine whose speed drifts.

YADE reads OMP_NUM_THREADS only at start-up, so each thread count runs in its own child
process. ``alternate`` runs the children in rounds, 1, 2, 1, 2, ... threads, each child
timing every case once: machine drift then hits both thread counts alike, and each round
gives one sample of every ratio. ``summarise`` reports medians and spreads; ``verdict``
calls a goal met only when every round's ratio meets it, missed when none does.
"""
import json
import os
import subprocess
import sys

import numpy as np

from yade_scripts.bench import common

# At least a second per timing: O.run(n, True) returns with a coarse granularity.
QUICK = dict(BENCH_N="1000", BENCH_WARMUP="100", BENCH_STEPS="1500", BENCH_ROUNDS="2")


def quick_environment(argv):
    """``--quick`` (development): small N, few steps, two rounds, unless set already."""
    if "--quick" in argv:
        for k, v in QUICK.items():
            os.environ.setdefault(k, v)


def sizes(argv, steps):
    """A benchmark's (N, warmup, steps), with ``--quick`` applied first: BENCH_N (default
    4000), BENCH_WARMUP (200) and BENCH_STEPS (``steps``)."""
    quick_environment(argv)
    return common.env_int("BENCH_N", 4000), common.env_int("BENCH_WARMUP", 200), common.env_int("BENCH_STEPS", steps)


def alternate(module, rounds, threads=(1, 2), env=None):
    """Rows (dicts, as the child's JSON last line) of ``python3 -m module --child`` with each
    thread count, alternated over ``rounds`` (``env``: more variables for the children); each
    row gets ``round`` and ``threads``."""
    rows = []
    for k in range(rounds):
        for n in threads:
            out = subprocess.run([sys.executable, "-m", module, "--child"],
                                 env=dict(os.environ, OMP_NUM_THREADS=str(n), **(env or {})), check=True, capture_output=True,
                                 text=True).stdout
            rows += [dict(r, round=k, threads=n) for r in json.loads(out.strip().splitlines()[-1])]
    return rows


def summarise(rows, key, value="steps_per_s"):
    """{(key, threads): (median, spread)} of ``value`` over rounds; spread = (max - min)/median."""
    groups = {}
    for r in rows:
        groups.setdefault((r[key], r["threads"]), []).append(r[value])
    return {k: (float(np.median(v)), float((max(v) - min(v)) / np.median(v))) for k, v in groups.items()}


def ratios(rows, key, num, den, value="steps_per_s"):
    """Per round, ``value`` of the rows matching ``num`` over those matching ``den`` (each a
    dict of column -> value, e.g. {key: case, "threads": 2})."""
    out = []
    for k in sorted({r["round"] for r in rows}):
        pick = lambda sel: [r[value] for r in rows if r["round"] == k and all(r[c] == v for c, v in sel.items())]  # noqa: E731
        a, b = pick(num), pick(den)
        if a and b:
            out.append(a[0] / b[0])
    return out


def verdict(samples, goal):
    """'met' when every round's ratio reaches ``goal``, 'NOT met' when none does, else
    'undecided (spread)'; with the median and range."""
    s = np.asarray(samples, dtype=float)
    word = "met" if (s >= goal).all() else "NOT met" if (s < goal).all() else "undecided (spread)"
    return f"{np.median(s):.2f} (rounds {s.min():.2f}-{s.max():.2f}; goal >= {goal}): {word}"


def speedup_lines(rows, key, goal=1.7):
    """One line per value of ``key``: its 2-thread over 1-thread ``steps_per_s``, per round,
    with the verdict against ``goal``."""
    return [f"- 2-thread speed-up, {c}: " + verdict(ratios(rows, key, {key: c, "threads": 2}, {key: c, "threads": 1}), goal)
            for c in dict.fromkeys(r[key] for r in rows)]
