"""The error-target stop's reported error bars against the truth (issue 30): synthetic
series of known mean passed through the stop sequentially, as a run applies it
(``analysis.stop_coverage``). The goal in every case: +-1.96 e covers 93-97 % of the series,
+-1 e 63-73 %. The bounds below widen the goal by 2.5 binomial errors of the fraction
measured (1000 series: 1.7 points at 95 %), so a stop on the goal fails them by chance in
about 1 % of cases, and the stop before issue 30 (38-81 % at +-1.96) fails them by 5 to 20
binomial errors. The seeds are fixed (``make stop-coverage``'s): the outcome is the same on every run. ``make
stop-coverage`` measures the full table (1000 series per case). Where the stop does not reach the goal yet, the case is an expected
failure (strict: it fails the run once it passes), with what is measured in MODEL.md."""
import numpy as np
import pytest

from analysis import stop_coverage as sc

GOAL = {"cover_1.96": (0.93, 0.97), "cover_1": (0.63, 0.73)}
SIGMAS = 2.5


def _check(table):
    off = []
    for _, r in table.iterrows():
        for column, (low, high) in GOAL.items():
            p, n = r[column], r["with_error"] * r["series"]
            se = np.sqrt(0.95 * 0.05 / n) if column == "cover_1.96" else np.sqrt(0.68 * 0.32 / n)
            if not low - SIGMAS * se <= p <= high + SIGMAS * se:
                off.append(f"{r['case']} {r['target']}: {column} {p:.3f} outside {low}-{high} (+-{SIGMAS * se:.3f})")
    return off


def test_ar1_series_have_the_stated_correlation_and_variance():
    # The generator itself: 2000 series of 2000 records with tau_int 10; the spread of their
    # means is sigma sqrt(2 tau / n) and their variance 1 (the stationary start included).
    rng = np.random.default_rng(0)
    x = np.array([sc.ar1(2000, 10.0, rng) for _ in range(2000)])
    assert x.var() == pytest.approx(1.0, rel=0.02)
    assert x.mean(axis=1).std() == pytest.approx(np.sqrt(2 * 10.0 / 2000), rel=0.05)
    assert x[:, 0].std() == pytest.approx(1.0, rel=0.05)


def test_the_report_runs_its_cases_on_several_workers(tmp_path):
    # make stop-coverage WORKERS=2 sends each case to a process; a case's generators are
    # closures, so a worker must get it by index (a pickled case failed before any series ran)
    import pandas as pd
    sc.coverage_report(str(tmp_path), n_series=2, workers=2)
    table = pd.read_csv(tmp_path / "coverage.csv")
    assert list(table["case"].unique()) == [c.name for c in sc.CASES] and (table["series"] == 2).all()


def _case(name):
    return next(c for c in sc.CASES if c.name == name)


@pytest.mark.parametrize("name", ["AR(1) tau 2"])
def test_the_reported_errors_cover_the_truth_fast(name):
    # The fast tier: 200 series of the case the stop before issue 30 came closest in (81 %
    # at +-1.96 from 300 series); at 200 the bounds are +-3.9 points at 95 %.
    case = _case(name)
    table = sc.coverage(case, sc.run_case(case, 200, seed=11))
    table = table[table["target"] == "mu_star"]
    assert (table["with_error"] > 0.5).all()
    assert not _check(table), _check(table)


# Cases that do not reach the goal yet (MODEL.md, "Coverage of the stop"): tau_int 30
# (halves of 5-6 degrees of freedom in an 8-strain run: 15 % of series give a bar, where
# Student's factor falls short once the stop has chosen the moment), a slow mode the window
# cannot see, and transients whose tail MSER leaves inside the window.
SHORT = {"AR(1) tau 30", "two scales 5+60 (30 % slow)", "two scales 5+150 (50 % slow)",
         "transient 0.5 strain", "transient 1 strain", "transient 2 strain"}
CLAIMS = 50  # series with an error bar needed to judge a coverage (fewer: the stop mostly declines)
SERIES = 1000  # as MODEL.md's table: at 300 the bounds (+-4 points) cannot tell 90 % from 93 %


@pytest.mark.slow
@pytest.mark.parametrize("case", sc.CASES, ids=[c.name for c in sc.CASES])
def test_the_reported_errors_cover_the_truth(case):
    # SERIES series per case; a target with fewer than CLAIMS error bars (Phi with tau_int
    # 0.6 strain: an 8-strain run mostly gives none, method "none") is not judged.
    # each case's seed is make stop-coverage's (its index): this judges MODEL.md's table itself
    table = sc.coverage(case, sc.run_case(case, SERIES, seed=sc.CASES.index(case)))
    judged = table[table["with_error"] * table["series"] >= CLAIMS]
    off = _check(judged)
    if case.name in SHORT:
        if not off:
            pytest.fail(f"{case.name} now reaches the goal: take it out of SHORT (and update MODEL.md)")
        pytest.xfail("; ".join(off))
    assert not off, off
