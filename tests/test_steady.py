"""Steady-state summaries on hand-built series (no YADE)."""
import numpy as np
import pandas as pd
import pytest

from yade_scripts.core import steady


def _series(n=4000, seed=0, mu=0.4, phi=0.58):
    rng = np.random.default_rng(seed)
    strain = np.arange(n) * 0.01
    s22 = 1 + 0.1 * rng.standard_normal(n)
    ts = pd.DataFrame(dict(strain=strain, s22=s22, s12=-mu * s22 * (1 + 0.05 * rng.standard_normal(n)),
                           s11=s22 * 1.02, s33=s22 * 0.9, Phi=phi + 0.002 * rng.standard_normal(n),
                           z_c=3.5 + 0 * s22, z_d=0 * s22, Delta=0.02 + 0 * s22, wall=strain * 3, cpu=strain * 6))
    ts["contact_22"], ts["contact_12"] = 0.7 * ts["s22"], 0.7 * ts["s12"]
    ts["kinetic_22"], ts["kinetic_12"] = 0.3 * ts["s22"], 0.3 * ts["s12"]
    return ts


def test_steady_summary_recovers_known_means_with_sane_error_bars():
    ts = _series()
    s = steady.steady_state_summary(ts, start=10.0)
    v = s["values"]
    n = (ts["strain"] >= 10).sum()
    assert s["window"][2] == n and s["homogeneous"]
    assert abs(v["mu_star"].mean - 0.4) < 4 * v["mu_star"].error
    # White noise: sigma/sqrt(n). The plateau is the largest level estimate (conservative); its
    # last levels have 8-15 blocks, i.e. a relative uncertainty ~ 1/sqrt(2*7) = 27% each.
    assert 0.9 < v["mu_star"].error / (0.4 * 0.05 / np.sqrt(n)) < 1.6
    assert v["N1"].mean == pytest.approx(0.02, abs=1e-12)
    assert v["N2"].mean == pytest.approx(0.1, abs=1e-12)
    assert v["contact_22"].mean + v["kinetic_22"].mean == pytest.approx(1.0, abs=1e-12)


def test_error_against_cost_shrinks_like_one_over_sqrt_time():
    cost = steady.error_against_cost(_series(8000), start=0.0)
    assert list(cost["wall"]) == sorted(cost["wall"])
    slope = np.polyfit(np.log(cost["wall"]), np.log(cost["mu_star_error"]), 1)[0]
    assert slope == pytest.approx(-0.5, abs=0.15)


@pytest.mark.parametrize("decay", [0.3, 1.0])
def test_steady_start_cuts_the_transient(decay):
    # mu*(gamma) = 0.5 + 0.4 exp(-gamma/decay) + noise 0.02: the transient is below the noise
    # after gamma ~ decay ln(0.4/0.02) = 3 decay; MSER should cut near there, and keep the rest.
    rng = np.random.default_rng(5)
    strain = np.arange(0, 20, 0.01)
    x = 0.5 + 0.4 * np.exp(-strain / decay) + rng.normal(0, 0.02, len(strain))
    start = steady.steady_start(strain, x)
    assert 1.5 * decay < start < 6 * decay + 0.5
    assert abs(x[strain >= start].mean() - 0.5) < 0.003
    assert steady.steady_start(strain, 0.5 + rng.normal(0, 0.02, len(strain))) < 2.0  # stationary: keep almost all
