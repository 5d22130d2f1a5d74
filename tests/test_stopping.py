"""The error-target stop (yade_scripts.core.stopping) on synthetic AR(1) series with known
error bars, drifts, localised flow and transients; the driver's use of it on a small run."""
import numpy as np
import pandas as pd
import pytest

from yade_scripts.core import autocorrelation, states, stopping
from yade_scripts.core.params import ShearParams

PHI = 0.8  # AR(1) coefficient: tau_int = (1 + PHI) / (2 (1 - PHI)) = 4.5 records
TAU = (1 + PHI) / (2 * (1 - PHI))


def ar1(n, sigma, rng, phi=PHI):
    x = np.empty(n)
    x[0] = rng.normal(0, sigma)
    kick = rng.normal(0, sigma * np.sqrt(1 - phi**2), n)
    for t in range(1, n):
        x[t] = phi * x[t - 1] + kick[t]
    return x


def series(n=2000, seed=1, mu=0.5, phi_mean=0.6, delta=0.05, every=0.01, drift_phi=0.0):
    """A time series with stationary AR(1) mu* (sigma 0.02), Phi (sigma 0.002) and Delta
    (sigma 0.01) about the given means; ``drift_phi``: Phi's linear change over the series."""
    rng = np.random.default_rng(seed)
    s22 = np.ones(n)
    ts = pd.DataFrame(dict(strain=every * np.arange(1, n + 1), s11=s22, s22=s22, s33=s22, s13=0 * s22, s23=0 * s22,
                           s12=mu + ar1(n, 0.02, rng), Phi=phi_mean + ar1(n, 0.002, rng) + drift_phi * np.linspace(-.5, .5, n),
                           z_c=4 + ar1(n, 0.05, rng), z_d=0 * s22, Delta=delta + ar1(n, 0.01, rng)))
    return ts


TARGETS = {"mu_star": 0.01, "Phi": 0.001}


def test_stationary_series_meets_targets_with_the_ar1_error_bars():
    """2000 records: the expected error of the mean is sigma sqrt(2 tau / n), 0.27% on mu*
    and 0.02% on Phi, widened by Student's factor of the second half's degrees of freedom
    (about 20: 1.06); that half's estimate is about 16% noisy, so 40% is over two of them."""
    v = stopping.judge(series(), TARGETS)
    assert v.met and not v.drifting and v.homogeneous and not v.unresolved
    assert stopping.verdict_state(v) == states.COMPLETE
    for name, sigma in (("mu_star", 0.02), ("Phi", 0.002)):
        e = v.errors[name]
        assert e.method == "tau_int"
        dof = (v.records // 2) / (2 * 5 * TAU + 1)  # M about 5 tau
        expected = sigma * np.sqrt(2 * TAU / v.records) * autocorrelation.student_factor(dof)
        assert e.error == pytest.approx(expected, rel=0.4) and e.decision == pytest.approx(expected, rel=0.4)
    # MSER-5 of stationary noise drops little: the latest of three starts within a quarter
    assert 0.5 <= v.start <= 5.0


def test_error_bar_methods():
    rng = np.random.default_rng(3)
    assert stopping.error_bar(ar1(10, 1.0, rng)).method == "none"  # below MIN_RECORDS
    # tau 4.5, M about 23: a first half needs MIN_DOF (2M + 1), about 235 records, for an
    # error bar; one of 60 would need M <= 5
    assert stopping.error_bar(ar1(120, 1.0, rng)).method == "none"
    e = stopping.error_bar(ar1(1000, 1.0, rng))
    assert e.method == "tau_int"
    expected = np.sqrt(2 * TAU / 1000) * autocorrelation.student_factor(500 / 47)
    assert e.error == pytest.approx(expected, rel=0.5)  # a half of 500 records: ~25% noise


def test_the_first_half_decides_and_the_second_reports():
    # The halves differ only in their noise (sigma 1 then 3): the decision is the first
    # half's prediction for the whole window, the reported error the second half's.
    rng = np.random.default_rng(4)
    x = np.concatenate([ar1(1000, 1.0, rng), ar1(1000, 3.0, rng)])
    e = stopping.error_bar(x)
    assert e.error / e.decision == pytest.approx(3.0, rel=0.35)
    first = autocorrelation.integrated_time(x[:1000])
    second = autocorrelation.integrated_time(x[1000:], window=first.window)  # summed to the first half's M
    for t, got in ((first, e.decision), (second, e.error)):
        assert got == pytest.approx(t.sigma * np.sqrt(2 * t.tau / 2000) * autocorrelation.student_factor(t.dof))


def test_the_first_half_alone_decides_whether_there_is_an_error_bar():
    # White noise then AR(1) with tau 30: the second half's own window (M about 150 on 400
    # records: 1.3 degrees of freedom) would give no error bar; summed to the first half's
    # (M about 3) it gives one, from its own records. Swapped, the first half has none to give.
    rng = np.random.default_rng(6)
    white, slow = rng.normal(size=400), ar1(400, 1.0, rng, phi=59 / 61)  # tau_int (1 + phi)/(2 (1 - phi)) = 30
    assert not autocorrelation.integrated_time(slow).dof >= autocorrelation.MIN_DOF
    e = stopping.error_bar(np.concatenate([white, slow]))
    m = autocorrelation.integrated_time(white).window
    assert e.method == "tau_int" and e.error == pytest.approx(
        autocorrelation.widened(autocorrelation.integrated_time(slow, window=m), 800))
    assert stopping.error_bar(np.concatenate([slow, white])).method == "none"


def test_a_window_given_sums_to_it():
    # integrated_time at its own self-consistent window is the same estimate; a window given
    # is summed to, whatever the records say
    rng = np.random.default_rng(7)
    x = ar1(2000, 5.0, rng)
    t = autocorrelation.integrated_time(x)
    assert autocorrelation.integrated_time(x, window=t.window) == t
    rho = autocorrelation.autocorrelation(x)
    assert autocorrelation.integrated_time(x, window=7).tau == pytest.approx((0.5 + rho[1:8].sum()) / (1 - 15 / 2000))


def test_a_transient_still_going_at_the_search_limit_is_not_steady():
    """mu* relaxing by 50 sigma with an e-folding of 1.5 strain in a 6-strain run: still 10
    sigma above its mean at the latest start MSER may return (2.42: MSER reads the 275
    records from 0.5 to 3.24, and searches the first 0.7 of them), so its best start is at
    that limit; the transient is not over and the run may not stop."""
    ts = series(n=600)
    ts["s12"] += 1.0 * np.exp(-ts["strain"] / 1.5)
    v = stopping.judge(ts, TARGETS | {"mu_star": 0.05})
    assert "mu_star" in v.unresolved and "mu_star" in v.drifting and not v.met
    assert "transient not over (MSER start at its search limit): mu_star" in v.describe()
    assert v.as_record()["unresolved"] == ["mu_star"]


def test_the_records_whose_error_is_reported_do_not_choose_the_start():
    """The second half of the records after the earliest start (where the window's second
    half, the one that reports, always lies) replaced by other records, higher by 2.5
    sigma: the same start, as MSER reads only what comes before them, and another reported
    error."""
    ts = series()
    ts["s12"] += 0.2 * np.exp(-ts["strain"] / 0.5)
    other = ts.copy()
    late = other.index[other["strain"] >= 0.5 + (20.0 - 0.5) / 2]
    other.loc[late, ["s12", "Phi", "Delta"]] = series(seed=7).loc[late, ["s12", "Phi", "Delta"]]
    other.loc[late, "s12"] += 0.05  # a step MSER reading the whole series would move its start for
    v, w = stopping.judge(ts, TARGETS), stopping.judge(other, TARGETS)
    assert v.start == w.start and v.start > 0.5 and v.unresolved == w.unresolved == ()
    assert np.isfinite(v.errors["mu_star"].error) and v.errors["mu_star"].error != w.errors["mu_star"].error
    assert "mu_star" in w.drifting and not v.drifting  # the step is the drift test's to see


def test_a_drift_beyond_the_error_is_seen_and_ends_the_run_unsteady():
    """Phi changing by 0.003 over the window (1.5 sigma of its records): its halves differ
    by 0.0015, 5.5 times the 0.00027 the noise alone gives their difference (the trend
    lengthens tau_int and widens sigma, which shrinks that ratio or leaves too few
    independent records to tell: drifting either way)."""
    v = stopping.judge(series(drift_phi=0.003), TARGETS)
    assert "Phi" in v.drifting and not v.met
    assert stopping.verdict_state(v) == states.UNSTEADY
    note = stopping.ending_note(v, "strain")
    assert "Phi drifting" in note and ("Phi (halves" in note or "to tell if steady: Phi" in note)


def test_stationary_halves_do_not_drift():
    """|z| of two halves of a stationary series exceeds 3 in about 0.3% of series; 20 seeds
    of three series each should see none."""
    drifts = [z for seed in range(20) for z in stopping.judge(series(seed=seed), TARGETS).drifts.values()]
    assert max(drifts) < stopping.DRIFT_SIGMAS


def test_localised_flow_meets_targets_but_ends_localised():
    v = stopping.judge(series(delta=0.25), TARGETS)
    assert v.met and not v.homogeneous
    assert stopping.verdict_state(v) == states.LOCALISED


def test_the_averaging_start_drops_a_transient():
    """mu* relaxing from 0.9 to 0.5 over the first 4 strains (e-folding 0.5 strain)."""
    ts = series()
    ts["s12"] += 0.4 * np.exp(-ts["strain"] / 0.5)
    start = stopping.averaging_start(ts)
    v = stopping.judge(ts, TARGETS)
    assert v.start == start and start >= 1.0  # the excess is 0.4 e^-2 = 0.05 (2.7 sigma) at strain 1
    # what is left of the transient biases the mean by less than its error bar
    same = series()
    same = same[same["strain"] >= start]
    bias = v.errors["mu_star"].mean - float(same["s12"].mean())
    assert abs(bias) < v.errors["mu_star"].error


def test_too_short_a_window_meets_nothing():
    v = stopping.judge(series(n=40), TARGETS)
    assert not v.met and set(v.drifting) == set(stopping.STEADY_SERIES)
    assert "too few independent records to tell if steady: mu_star, Phi, Delta" in v.describe()


def test_unmet_targets_are_named():
    v = stopping.judge(series(n=2000), {"mu_star": 0.001})
    assert not v.met and "mu_star above target" in stopping.ending_note(v, "strain")
    v = stopping.judge(series(n=120), {"mu_star": 0.001})  # a first half of 35 records: M <= 3 for 5 dof
    assert "mu_star without an error bar" in stopping.ending_note(v, "strain")


def test_target_parameters():
    p = ShearParams(strain=10, target_mu=0.01, target_phi=0.001)
    assert p.targets == {"mu_star": 0.01, "Phi": 0.001} and p.averaging_start == 0.5
    assert ShearParams(strain=10, target_mu=0.01, steady_from=2).averaging_start == 2
    assert ShearParams(strain=10).targets == {} and ShearParams(strain=10).averaging_start == 5
    with pytest.raises(ValueError, match="target_mu"):
        ShearParams(target_mu=-0.1)


def test_a_stop_needs_a_long_enough_window():
    """The errors of 800 records of mu* (sigma 0.02) meet 5% long before the window spans
    one strain; a localised flow needs three."""
    short = stopping.judge(series(n=1300, every=0.001), {"mu_star": 0.05})  # <= 0.8 strain after the minimum start
    assert not short.met and short.errors["mu_star"].error / 0.5 < 0.05 and "too short" in short.describe()
    banded = stopping.judge(series(n=3000, every=0.001, delta=0.25), TARGETS | {"Phi": 0.01})  # ~2.5 strain window
    assert 1.0 < banded.span < stopping.LOCALISED_WINDOW and not banded.met
    homogeneous = stopping.judge(series(n=3000, every=0.001), TARGETS | {"Phi": 0.01})
    assert homogeneous.met
