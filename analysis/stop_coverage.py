"""Does the error-target stop's reported error bar cover the truth? Synthetic series with
known means passed through the stop *sequentially*, as a run uses it
(``yade_scripts.core.stopping``: judged every ``CHECK_RECORDS`` records from the start,
stopping the first time the targets are met, else at the largest strain).

A case (``Case``) gives mu*, Phi and Delta series per record (``record_every`` strain), the
targets, and each target's true mean. ``run_case`` passes ``series`` such series through
the stop and returns one row per series (``sequential``): where it stopped, and per target
the mean, the reported error and its method. ``coverage`` counts, per case and target, how
often ``|mean - truth| <= z error`` for z = 1 and 1.96 (the goal: 63-73 % and 93-97 %),
with the binomial error of each fraction.

The cases (``CASES``) are the ones issue 30 names: AR(1) with tau_int of 2-30 records, two
time scales (a fast mode with a slow one as long as a third of the window), exponential
transients (0.5-2 strain, as after a continuation, strain counted from 0), and mu* and Phi
with the windows and correlation times of N = 1000 and 4000 runs.
"""
import os
from typing import Callable, NamedTuple

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from yade_scripts.core import runfolder, stopping

RECORD_EVERY = 0.01  # strain between records, as ShearParams.record_every
MAX_STRAIN = 8.0     # as the quasistatic tables' strain
Z = (1.0, 1.96)


def ar1(n, tau, rng):
    """Unit-variance AR(1) of ``n`` records with integrated autocorrelation time ``tau``
    records: coefficient ``a = (2 tau - 1)/(2 tau + 1)``, since ``tau = (1 + a)/(2 (1 - a))``."""
    a = (2 * tau - 1) / (2 * tau + 1)
    kicks = rng.normal(size=n) * np.sqrt(1 - a * a)
    kicks[0] = rng.normal()  # the stationary start
    return lfilter([1.0], [1.0, -a], kicks)


def sigma_for(target, mean, tau, records):
    """The records' standard deviation for which ``records`` records of correlation time
    ``tau`` give the relative error ``target`` on ``mean``: ``target |mean| sqrt(n / 2 tau)``."""
    return target * abs(mean) * np.sqrt(records / (2 * tau))


class Case(NamedTuple):
    name: str
    make: Callable        # (rng, n) -> {"mu_star": ..., "Phi": ..., "Delta": ...}
    targets: dict         # name -> relative error wanted
    truth: dict           # name -> true mean


def _quiet(rng, n):
    """Phi and Delta that never hold a stop up: white noise well inside Phi's 0.1 %."""
    return {"Phi": 0.6 + 1e-4 * rng.normal(size=n), "Delta": 0.03 + 0.005 * rng.normal(size=n)}


def _mu_case(name, mu):
    """A case whose mu* is ``mu(rng, n)`` about 1, with a 1 % target; Phi and Delta quiet."""
    return Case(name, lambda rng, n: dict(_quiet(rng, n), mu_star=mu(rng, n)), {"mu_star": 0.01}, {"mu_star": 1.0})


def _ar1_case(tau, records=400):
    s = sigma_for(0.01, 1.0, tau, records)
    return _mu_case(f"AR(1) tau {tau:g}", lambda rng, n: 1.0 + s * ar1(n, tau, rng))


def _two_scales(fast, slow, slow_share, records=400):
    """A fast mode plus a slow one carrying ``slow_share`` of the variance of the mean."""
    s_f = sigma_for(0.01, 1.0, fast, records) * np.sqrt(1 - slow_share)
    s_s = sigma_for(0.01, 1.0, slow, records) * np.sqrt(slow_share)
    return _mu_case(f"two scales {fast:g}+{slow:g} ({100 * slow_share:g} % slow)",
                    lambda rng, n: 1.0 + s_f * ar1(n, fast, rng) + s_s * ar1(n, slow, rng))


def _transient(relax, tau=8, records=400, size=4.0):
    """AR(1) plus ``size`` standard deviations decaying with ``relax`` strain from strain 0."""
    s = sigma_for(0.01, 1.0, tau, records)
    return _mu_case(f"transient {relax:g} strain", lambda rng, n: 1.0 + s * (
        ar1(n, tau, rng) + size * np.exp(-RECORD_EVERY * np.arange(1, n + 1) / relax)))


def _run_case(name, mu_sigma, mu_tau, phi_sigma, phi_tau):
    """mu* (mean 0.35) and Phi (mean 0.59) with a run's standard deviations and correlation
    times (records), both targets (1 %, 0.1 %), and Delta quiet."""
    def make(rng, n):
        return {"mu_star": 0.35 + mu_sigma * ar1(n, mu_tau, rng), "Phi": 0.59 + phi_sigma * ar1(n, phi_tau, rng),
                "Delta": 0.03 + 0.005 * rng.normal(size=n)}
    return Case(name, make, {"mu_star": 0.01, "Phi": 0.001}, {"mu_star": 0.35, "Phi": 0.59})


# The windows and correlation times of the N = 1000 quasistatic runs (issue 30: mu* stated
# about +-0.0035 on 130-500 records with tau_int 5-10 records; Phi's tau_int of the order of
# a strain), and N = 4000 with the standard deviations halved.
CASES = ([_ar1_case(t) for t in (2, 5, 10, 20, 30)]
         + [_two_scales(5, 60, 0.3), _two_scales(5, 150, 0.5)]
         + [_transient(r) for r in (0.5, 1.0, 2.0)]
         + [_run_case("N = 1000 (mu* tau 8, Phi tau 60)", 0.015, 8, 0.002, 60),
            _run_case("N = 4000 (mu* tau 8, Phi tau 60)", 0.0075, 8, 0.001, 60)])


def sequential(strain, series, targets, minimum=0.5, judge=None):
    """The stop as a run applies it: judged every ``CHECK_RECORDS`` records, stopping at the
    first verdict that meets the targets, else judged at the last record.
    Returns (verdict, stopped by the targets)."""
    judge = judge or stopping.judge_series
    every = stopping.CHECK_RECORDS
    for end in range(every, len(strain) + 1, every):
        v = judge(strain[:end], {k: x[:end] for k, x in series.items()}, targets, minimum)
        if v.met:
            return v, True
    return judge(strain, series, targets, minimum), False


def run_case(case, n_series, seed=0, max_strain=MAX_STRAIN, judge=None):
    """One row per series: ``stopped`` (by the targets), ``strain`` (where it ended) and per
    target ``<name>``, ``<name>_error`` and ``<name>_method``."""
    rng = np.random.default_rng(seed)
    n = int(round(max_strain / RECORD_EVERY))
    strain = RECORD_EVERY * np.arange(1, n + 1)
    rows = []
    for _ in range(n_series):
        v, stopped = sequential(strain, case.make(rng, n), case.targets, judge=judge)
        row = dict(stopped=stopped, strain=v.start + v.span)
        for name in case.targets:
            e = v.errors[name]
            row.update({name: e.mean, f"{name}_error": e.error, f"{name}_method": e.method})
        rows.append(row)
    return pd.DataFrame(rows)


def coverage(case, rows):
    """Per target of ``case``: how often the reported error covers the truth. A DataFrame
    with ``case``, ``target``, ``series``, ``with_error`` (fraction of series reporting an
    error), ``cover_1``/``cover_1.96`` (fractions of those) and their binomial errors,
    ``stopped`` (fraction stopped by the targets), ``strain`` (mean end) and
    ``error_ratio`` (rms |mean - truth| over rms reported error)."""
    out = []
    for name, truth in case.truth.items():
        err = rows[f"{name}_error"].to_numpy(dtype=float)
        has = np.isfinite(err)
        miss = np.abs(rows[name].to_numpy(dtype=float) - truth)[has]
        row = dict(case=case.name, target=name, series=len(rows), with_error=has.mean(),
                   stopped=rows["stopped"].mean(), strain=rows["strain"].mean(),
                   error_ratio=np.sqrt(np.mean(miss**2) / np.mean(err[has] ** 2)) if has.any() else np.nan)
        for z in Z:
            p = np.mean(miss <= z * err[has]) if has.any() else np.nan
            row[f"cover_{z:g}"], row[f"cover_{z:g}_error"] = p, np.sqrt(p * (1 - p) / max(has.sum(), 1))
        out.append(row)
    return pd.DataFrame(out)


def coverage_table(cases=CASES, n_series=1000, seed=0, judge=None):
    """``coverage`` of every case, one row per case and target."""
    return pd.concat([coverage(c, run_case(c, n_series, seed + i, judge=judge)) for i, c in enumerate(cases)],
                     ignore_index=True)


def _one(args):
    index, n_series, seed = args  # a case by its index: its generators are closures, which do not pickle
    return coverage(CASES[index], run_case(CASES[index], n_series, seed))


def coverage_report(out, n_series=1000, seed=0, workers=1):
    """``coverage_table`` of ``CASES`` (on ``workers`` processes, one case each) as
    ``out/coverage.csv`` and ``out/report.md``; returns the report's path."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from . import markdown
    jobs = [(i, n_series, seed + i) for i in range(len(CASES))]
    if workers > 1:
        # spawned, not forked: a caller with threads (BLAS, a Dask client, pytest's) may deadlock a fork
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            parts = list(pool.map(_one, jobs))
    else:
        parts = [_one(j) for j in jobs]
    table = pd.concat(parts, ignore_index=True)
    os.makedirs(out, exist_ok=True)
    runfolder.write_text(os.path.join(out, "coverage.csv"), table.to_csv(index=False))
    rows = [(r.case, r.target, f"{r.with_error:.2f}", f"{r.stopped:.2f}", f"{r.strain:.2f}",
             f"{r.cover_1:.3f} ± {r.cover_1_error:.3f}", f"{r['cover_1.96']:.3f} ± {r['cover_1.96_error']:.3f}",
             f"{r.error_ratio:.2f}") for _, r in table.iterrows()]
    lines = [f"# Coverage of the stop's reported errors ({n_series} series per case)", "",
             "Goal: +-1 e covers 63-73 %, +-1.96 e 93-97 %. `with error`: the fraction of series that "
             "report an error (coverage counts those); `stopped`: by the targets (else at strain "
             f"{MAX_STRAIN:g}); `error ratio`: rms |mean - truth| over rms reported error.", ""]
    lines += markdown.table(["case", "target", "with error", "stopped", "mean end strain", "cover +-1 e",
                             "cover +-1.96 e", "error ratio"], rows)
    return markdown.write(out, lines)
