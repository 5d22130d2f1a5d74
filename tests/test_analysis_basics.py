"""Analysis helpers against cases with known answers (no YADE needed)."""
import numpy as np
import pytest

from analysis import model
from analysis.blocking import blocking


def test_blocking_recovers_ar1_standard_error():
    # AR(1) x_t = r x_{t-1} + e_t: the standard error of the mean is
    # sigma_e / (1 - r) / sqrt(n) for long series
    rng = np.random.default_rng(7)
    n, r = 2**16, 0.9
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1 - r * r)
    for t in range(1, n):
        x[t] = r * x[t - 1] + e[t]
    res = blocking(x)
    true = 1.0 / (1 - r) / np.sqrt(n)
    assert res.error == pytest.approx(true, rel=0.2)
    assert res.curve[0] < 0.5 * true  # the naive estimate is far too small: blocking matters


def test_blocking_rejects_short_series():
    with pytest.raises(ValueError):
        blocking([1.0, 2.0, 3.0])


@pytest.mark.parametrize("pressure,kappa", [(1e5, 8400), (1e4, 39000)])
def test_stiffness_number_of_glass_beads(pressure, kappa):
    # MODEL.md: glass beads (E = 70 GPa, nu = 0.3) give 8400 at 100 kPa and 39000 at 10 kPa
    assert model.stiffness_number(70e9, 0.3, pressure) == pytest.approx(kappa, rel=0.01)
