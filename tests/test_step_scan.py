"""The time-step scan's comparison (analysis.step_scan) on series with known answers."""
import numpy as np
import pandas as pd
import pytest

from analysis import step_scan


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
