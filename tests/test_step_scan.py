"""The time-step scan's comparison (analysis.step_scan) on series with known answers."""
import numpy as np
import pandas as pd
import pytest
from scipy import stats

from analysis import step_scan
from analysis.stop_coverage import ar1


def _ts(strain, mu, phi, z):
    """A time series with mu* = s12/s22 = mu (s22 = 1), Phi and z_c given."""
    n = len(strain)
    return pd.DataFrame(dict(strain=strain, s11=np.ones(n), s22=np.ones(n), s33=np.ones(n), s12=-np.asarray(mu),
                             Phi=phi, z_c=z, z_d=z, Delta=np.zeros(n)))


def _pair(shift, noise, common=0.02, n=2000, seed=0):
    """Reference and test runs sharing a slow AR(1) part (``common``) with independent
    white noise of ``noise`` each; the test's mean is ``1 + shift`` times the reference's."""
    rng = np.random.default_rng(seed)
    slow = np.zeros(n)
    for k in range(1, n):
        slow[k] = 0.98 * slow[k - 1] + rng.normal(0, common * 0.2)
    strain = np.arange(n) * 0.01
    runs = {}
    for label, s in (("ref", 0.0), ("test", shift)):
        e = rng.normal(0, noise, (3, n))
        runs[label] = _ts(strain, 0.6 * (1 + s) + 0.6 * (slow + e[0]), 0.56 * (1 + s / 10) + 0.56 * (slow + e[1]) / 10,
                          5.0 * (1 + s) + 5 * (slow + e[2]))
    return runs


def test_no_shift_and_little_noise_passes():
    t = step_scan.scan_table(_pair(0.0, 0.002), "ref", start=0.0)
    assert t["passes"].all()
    assert step_scan.largest_passing(t) == "test"


def test_a_shift_beyond_the_target_fails():
    """A 2 % shift of mu* and z_c (0.2 % of Phi): every 95 % interval lies beyond its target."""
    t = step_scan.scan_table(_pair(0.02, 0.002), "ref", start=0.0).set_index("quantity")
    assert not t["passes"].any()
    assert t.loc["mu_star", "low"] > 0.01 and t.loc["Phi", "low"] > 0.001
    assert t.loc["mu_star", "difference"] / t.loc["mu_star", "reference"] == pytest.approx(0.02, abs=0.002)


def test_a_noisy_comparison_does_not_pass_by_being_noisy():
    """No shift, but noise so large that the interval is wider than the target: fails."""
    t = step_scan.scan_table(_pair(0.0, 0.5, n=200), "ref", start=0.0).set_index("quantity")
    assert not t.loc["mu_star", "passes"]
    assert t.loc["mu_star", "high"] - t.loc["mu_star", "low"] > 0.02


def test_pairing_takes_out_the_shared_fluctuations():
    """The shared slow part dominates each run's error bar; the paired difference's error
    is that of the independent noise alone: sqrt(2) * 0.002 * 0.6 / sqrt(n) for white noise."""
    runs = _pair(0.0, 0.002, common=0.05)
    d = step_scan.difference(runs["ref"], runs["test"], "mu_star", start=0.0)
    assert d.error == pytest.approx(np.sqrt(2) * 0.002 * 0.6 / np.sqrt(2000), rel=0.25)


def test_runs_recorded_at_other_strains_are_interpolated_onto_the_reference():
    strain = np.linspace(0, 10, 1001)
    ref = _ts(strain, 0.5 + 0.01 * strain, np.full_like(strain, 0.56), np.full_like(strain, 5.0))
    s2 = np.linspace(0, 10, 700)
    test = _ts(s2, 0.51 + 0.01 * s2, np.full_like(s2, 0.56), np.full_like(s2, 5.0))
    d = step_scan.difference(ref, test, "mu_star", start=2.0)
    assert d.difference == pytest.approx(0.01, rel=1e-9)


def test_the_largest_passing_step_needs_every_smaller_one_to_pass():
    t = pd.DataFrame(dict(setting=["a", "a", "b", "c"], passes=[True, True, False, True]))
    assert step_scan.largest_passing(t) == "a"
    assert step_scan.largest_passing(t.assign(passes=False)) is None


def test_a_missing_reference_is_refused():
    with pytest.raises(ValueError, match="reference"):
        step_scan.scan_table(_pair(0.0, 0.01), "dt0.05", start=0.0)


def test_a_series_too_short_for_the_stops_error_gets_a_rough_one_with_students_interval():
    """A slow difference series (tau_int 100 records in 800: too few degrees of freedom for
    the stop's error bar) gets the spread of 4 batch means, 3 degrees of freedom."""
    rng = np.random.default_rng(3)
    strain = np.arange(800) * 0.01
    mu, phi, z = np.full(800, 0.6), np.full(800, 0.56), np.full(800, 5.0)
    ref, test = _ts(strain, mu, phi, z), _ts(strain, mu, phi + 0.001 * ar1(800, 100, rng), z)
    d = step_scan.difference(ref, test, "Phi", start=0.0)
    assert d.method == step_scan.ROUGH and d.dof == 3 and np.isfinite(d.error)
    low, high = d.interval
    assert (high - low) * d.reference / 2 == pytest.approx(3.182446 * d.error, rel=1e-6)  # t(0.975, 3)


def test_the_rough_interval_covers_the_true_mean_95_percent_of_the_time():
    """Blocks of 20 correlation times (AR(1), tau 10 records, 800 records): +-t(3) of the
    4-block error covers the true mean 0 in 92-97 % of 3000 series (blocks that long are all
    but independent; what correlation is left costs about 1 %)."""
    rng = np.random.default_rng(7)
    q = stats.t.ppf(0.975, step_scan.ROUGH_BLOCKS - 1)
    hits = [abs(x.mean()) < q * step_scan.batch_means_error(x) for x in (ar1(800, 10, rng) for _ in range(3000))]
    assert 0.92 <= np.mean(hits) <= 0.97
