"""Analysis helpers against cases with known answers (no YADE needed)."""
import numpy as np
import pytest

from yade_scripts.core import model
from yade_scripts.core.blocking import blocking


def ar1(n, r, seed=7):
    """x_t = r x_{t-1} + e_t, unit noise, stationary start: correlation time (1+r)/(1-r) records."""
    e = np.random.default_rng(seed).normal(size=n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1 - r * r)
    for t in range(1, n):
        x[t] = r * x[t - 1] + e[t]
    return x


def test_blocking_recovers_ar1_standard_error():
    # AR(1): the standard error of the mean is sigma_e / (1 - r) / sqrt(n) for long series
    n, r = 2**16, 0.9
    res = blocking(ar1(n, r))
    true = 1.0 / (1 - r) / np.sqrt(n)
    assert res.converged and res.error == pytest.approx(true, rel=0.2)
    assert res.curve[0] < 0.5 * true  # the naive estimate is far too small: blocking matters


@pytest.mark.parametrize("n,r,plateau", [(2**12, 0.9, True), (2**12, 0.0, True), (2**12, 0.999, False),
                                         (2**10, 0.99, False)])
def test_blocking_says_whether_it_reached_a_plateau(n, r, plateau):
    # Correlation time 19 records in 4096: a plateau; 1999 in 4096 or 199 in 1024: none
    # (the estimate then stays below the true error: 0.3-0.6 of it here).
    flags = [blocking(ar1(n, r, seed)).converged for seed in range(10)]
    assert flags == [plateau] * 10
    assert not blocking(np.cumsum(ar1(4096, 0.0))).converged  # a random walk has no mean to converge to


def test_blocking_rejects_short_series():
    with pytest.raises(ValueError):
        blocking([1.0, 2.0, 3.0])


@pytest.mark.parametrize("pressure,kappa", [(1e5, 8400), (1e4, 39000)])
def test_stiffness_number_of_glass_beads(pressure, kappa):
    # MODEL.md: glass beads (E = 70 GPa, nu = 0.3) give 8400 at 100 kPa and 39000 at 10 kPa
    assert model.stiffness_number(70e9, 0.3, pressure) == pytest.approx(kappa, rel=0.01)
