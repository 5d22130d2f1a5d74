"""Replicas combined (analysis.replicas) on cases with known answers."""
import math

import numpy as np
import pandas as pd
import pytest

from analysis import replicas


def test_hand_computed_combination():
    """Means 1, 2, 3 with errors 1: mean 2, within 1/sqrt(3), between std/sqrt(3) = 1/sqrt(3),
    chi2 = 2 on 2 degrees of freedom, p = exp(-1)."""
    c = replicas.combine([1, 2, 3], [1, 1, 1])
    assert c.mean == 2 and c.replicas == 3
    assert c.within == pytest.approx(1 / math.sqrt(3)) and c.between == pytest.approx(1 / math.sqrt(3))
    assert c.chi2 == pytest.approx(2) and c.p_value == pytest.approx(math.exp(-1))
    w = replicas.combine([1.0, 3.0], [1.0, 2.0])  # weights 1 and 1/4
    assert w.mean == pytest.approx((1 + 3 / 4) / 1.25) and w.within == pytest.approx(1 / math.sqrt(1.25))


def test_honest_error_bars_agree_with_the_scatter():
    """2000 state points of 8 replicas drawn about 0.6 with their stated errors: the combined
    mean is off by more than 2 errors in ~5% of them, the p-values are uniform."""
    rng = np.random.default_rng(0)
    errors = rng.uniform(0.5e-3, 2e-3, (2000, 8))
    means = 0.6 + rng.normal(0, errors)
    out = [replicas.combine(m, e) for m, e in zip(means, errors)]
    miss = np.mean([abs(c.mean - 0.6) > 2 * c.within for c in out])
    assert miss == pytest.approx(0.0455, abs=0.015)  # binomial sd of 2000 draws: 0.005
    p = np.array([c.p_value for c in out])
    assert np.mean(p < 0.1) == pytest.approx(0.1, abs=0.025)
    ratio = np.median([c.between / c.within for c in out])
    assert ratio == pytest.approx(np.sqrt(6.346 / 7), abs=0.05)  # sqrt of chi2's median on 7 dof over 7


def test_error_bars_too_small_are_seen():
    """Replicas whose stated errors are 3x too small: the between error takes over and the
    p-values are small."""
    rng = np.random.default_rng(1)
    e = np.full(8, 1e-3)
    out = [replicas.combine(0.6 + rng.normal(0, 3e-3, 8), e) for _ in range(200)]
    assert np.median([c.p_value for c in out]) < 1e-6
    assert np.median([c.error for c in out]) == pytest.approx(3e-3 / math.sqrt(8), rel=0.2)


def test_a_table_of_replicas_is_grouped_by_state_point():
    t = pd.DataFrame(dict(run=list("abcd"), seed=[1, 2, 1, 2], I=[0.1, 0.1, 0.01, 0.01], P_star=[1.0] * 4,
                          family=["main"] * 4, mu_star=[0.5, 0.52, 0.4, 0.4], mu_star_error=[0.01] * 4, cpu=[1.0] * 4))
    c = replicas.combine_table(t, names=("mu_star",)).sort_values("I")
    assert list(c["replicas"]) == [2, 2] and list(c["cpu"]) == [2.0, 2.0]
    assert c["mu_star"].tolist() == pytest.approx([0.4, 0.51])


def test_replicas_without_error_bars_are_combined_by_their_scatter():
    # Phi at N = 1000: a run's window too short for its own error bar (method "none", NaN).
    c = replicas.scatter([0.590, 0.592, 0.594, 0.596, 0.598])
    assert c.mean == pytest.approx(0.594) and c.error == pytest.approx(np.std([0, 2, 4, 6, 8], ddof=1) * 1e-3 / np.sqrt(5))
    assert np.isnan(c.within) and c.replicas == 5
    t = pd.DataFrame(dict(run=list("abc"), seed=[1, 2, 3], I=[0.1] * 3, P_star=[1.0] * 3, family=["main"] * 3,
                          Phi=[0.59, 0.60, 0.61], Phi_error=[0.001, np.nan, 0.001], cpu=[1.0] * 3))
    row = replicas.combine_table(t, names=("Phi",)).iloc[0]
    assert row["Phi"] == pytest.approx(0.60) and row["Phi_error"] == pytest.approx(0.01 / np.sqrt(3))


def test_a_bare_replica_borrows_its_partners_error_bars():
    """Two replicas, one without an error bar (N = 2000, P* = 1, I = 0.01: means 0.6177 and
    0.6185, the second +- 0.0041): their scatter, 0.0004, is a tenth of what either run
    knows of itself; the error is the partner's over sqrt(2)."""
    c = replicas.scatter([0.6177, 0.6185], [0.0041])
    assert c.between == pytest.approx(0.0004) and c.within == pytest.approx(0.0041 / np.sqrt(2))
    assert c.error == c.within and c.mean == pytest.approx(0.6181)
    assert c.bare == 1 and replicas.which_error(c.within, c.between, c.p_value, c.bare).startswith("the others' error bars, the larger")
    t = pd.DataFrame(dict(run=list("ab"), seed=[1, 2], I=[0.01] * 2, P_star=[1.0] * 2, family=["main"] * 2,
                          mu_star=[0.6177, 0.6185], mu_star_error=[np.nan, 0.0041], cpu=[1.0] * 2))
    assert replicas.combine_table(t, names=("mu_star",)).iloc[0]["mu_star_error"] == pytest.approx(0.0041 / np.sqrt(2))
    with pytest.raises(ValueError, match="partner"):
        replicas.scatter([0.6, 0.61], [0.001, 0.001])  # every replica has one: combine()


def test_two_replicas_one_bare_cover_the_truth():
    """4000 state points of two replicas drawn about 0.6 with sd s, the second stating s, the
    first none. The scatter alone (one degree of freedom) covers the truth with +-1.96 of
    it in 2 arctan(1.96) / pi = 70 % of them; with the partner's error bar standing in,
    P(|Z| < 1.96 max(1, |W|)) for independent normals Z, W: 96.2 % (binomial sd 0.3 %)."""
    rng = np.random.default_rng(3)
    s = 0.004
    means = 0.6 + rng.normal(0, s, (4000, 2))
    alone = np.mean([abs(replicas.scatter(m).mean - 0.6) < 1.96 * replicas.scatter(m).error for m in means])
    assert alone == pytest.approx(2 * np.arctan(1.96) / np.pi, abs=0.025)
    cover = np.mean([abs(c.mean - 0.6) < 1.96 * c.error for c in (replicas.scatter(m, [s]) for m in means)])
    assert cover == pytest.approx(0.962, abs=0.01)


def test_bad_input():
    with pytest.raises(ValueError, match="positive"):
        replicas.combine([1, 2], [1, 0])
    with pytest.raises(ValueError):
        replicas.combine([], [])


def test_the_error_reported_is_named_with_why():
    assert replicas.which_error(np.nan, 0.01, np.nan, 3) == "the scatter (no replica has an error bar of its own)"
    # how the replicas were combined is said, not read from which numbers are NaN
    assert replicas.which_error(0.002, 0.003, np.nan, 1).startswith("the scatter, the larger (1 replica(s) without")
    assert replicas.scatter([0.6, 0.61, 0.62]).bare == 3 and replicas.combine([0.6, 0.61], [0.01, 0.01]).bare == 0
    mixed = replicas.estimate([0.6, 0.61, 0.62], [0.01, np.nan, 0.0])  # two without: the third's stands in
    alone = replicas.scatter([0.6, 0.61, 0.62], [0.01])
    assert mixed.bare == 2 and (mixed.mean, mixed.error, mixed.within) == (alone.mean, alone.error, alone.within)
    assert replicas.estimate([0.6, 0.61], [0.01, 0.02]) == replicas.combine([0.6, 0.61], [0.01, 0.02])
    assert replicas.which_error(0.01, np.nan, np.nan) == "the error bar (one replica)"
    assert replicas.which_error(0.0002, 0.0005, 5e-5) == "the scatter: the error bars are too small for it (p 5e-05)"
    assert replicas.which_error(0.002, 0.003, 0.3).startswith("the scatter, consistent")
    assert replicas.which_error(0.003, 0.001, 0.9).startswith("the error bars, consistent")
    # combine() picks the same one: the larger
    c = replicas.combine([1.0, 1.1, 0.9, 1.05], [0.01] * 4)
    assert c.error == c.between and "too small" in replicas.which_error(c.within, c.between, c.p_value)


def test_a_lone_run_is_widened_by_the_replicated_points_scale_factor():
    # Two replicated points whose scatter is too large for their error bars, and one lone run:
    # its error is widened by their pooled scale factor; a quantity whose replicas agree
    # (S < 1) is left as it is.
    rows = []
    for i, means in ((0.1, (1.0, 1.04)), (0.01, (2.0, 2.02, 1.98))):
        for k, m in enumerate(means):
            rows.append(dict(family="main", N=1000, I=i, P_star=1.0, seed=k, cpu=1.0, Phi=m, Phi_error=None, mu_star=0.5,
                             mu_star_error=0.01))
    t = pd.DataFrame(rows)
    # errors: for 2 replicas |d| = 0.04, chi2 = 2 (0.02/e)^2 -> e = 0.01 gives 8 on 1 dof; for 3 at
    # 2, 2.02, 1.98: chi2 = 2 (0.02/e)^2 -> e = 0.01: 8 on 2 dof; pooled S = sqrt(16/3)
    t["Phi_error"] = 0.01
    lone = dict(rows[0], I=0.001, seed=0, Phi=3.0, Phi_error=0.01)
    combined = replicas.combine_table(pd.concat([t, pd.DataFrame([lone])], ignore_index=True), ("mu_star", "Phi"))
    s = replicas.scale_factor(combined, "Phi")
    assert s == pytest.approx(np.sqrt(16 / 3), rel=1e-9)
    scaled = replicas.scale_lone(combined, ("mu_star", "Phi")).set_index("I")
    assert scaled.loc[0.001, "Phi_error"] == pytest.approx(0.01 * s, rel=1e-9) and scaled.loc[0.001, "Phi_scale"] == s
    assert scaled.loc[0.1, "Phi_error"] == pytest.approx(combined.set_index("I").loc[0.1, "Phi_error"])  # replicated: as combined
    assert scaled.loc[0.001, "mu_star_error"] == pytest.approx(0.01)  # mu*: all equal, S = 0, left alone
