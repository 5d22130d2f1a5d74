"""analysis.ages: censored lifetimes of known exponential law."""
import numpy as np
import pandas as pd
import pytest

from analysis import ages


def _censored_exponential(rng, n=20000, tau0=2.0, window=5.0):
    """Pairs born uniformly in [0, window), lifetimes exp(tau0); those alive at 'window' are censored."""
    born = rng.uniform(0, window, n)
    life = rng.exponential(tau0, n)
    ended = born + life < window
    endings = pd.DataFrame(dict(kind="bridge", start=born[ended], end=(born + life)[ended]))
    return endings, born[~ended], window


def test_tail_fit_recovers_the_decay_with_censoring_and_not_without():
    rng = np.random.default_rng(21)
    endings, alive, now = _censored_exponential(rng)
    gdot = 1.0
    life = ages.lifetimes(endings, "bridge", gdot, alive_starts=alive, now=now)
    assert (~life.observed).sum() == len(alive) > 1000  # a large censored share
    tail = ages.exponential_tail(life, threshold=1.0)
    assert abs(tail.tau0 - 2.0) < 3 * tail.error and tail.error < 0.05
    dropped = ages.exponential_tail(ages.lifetimes(endings, "bridge", gdot), threshold=1.0)
    assert dropped.tau0 < 2.0 - 5 * dropped.error  # dropping the living biases the decay low


def test_kaplan_meier_and_mean_without_censoring_are_the_plain_ones():
    t = np.array([0.5, 1.0, 1.0, 2.0, 4.0])
    life = ages.Lifetimes(t, np.ones(5, bool))
    km = ages.kaplan_meier(life)
    np.testing.assert_allclose(km.times, [0.5, 1.0, 2.0, 4.0])
    np.testing.assert_allclose(km.survival, [0.8, 0.4, 0.2, 0.0])
    assert ages.mean_lifetime(life) == pytest.approx(t.mean())


def test_kaplan_meier_mean_with_censoring_matches_the_exponential():
    rng = np.random.default_rng(22)
    endings, alive, now = _censored_exponential(rng, window=20.0)
    life = ages.lifetimes(endings, "bridge", 1.0, alive_starts=alive, now=now)
    # restricted mean of exp(2) up to the longest observation ~ 2 (1 - exp(-t_max/2))
    assert ages.mean_lifetime(life) == pytest.approx(2.0, rel=0.03)


def test_lifetimes_in_strain_units_kinds_apart_and_ages():
    endings = pd.DataFrame(dict(kind=["contact", "bridge", "contact"], start=[0.0, 1.0, 2.0], end=[1.0, 4.0, 2.5]))
    life = ages.lifetimes(endings, "contact", 0.1, alive_starts=[3.0, np.nan], now=5.0)
    np.testing.assert_allclose(life.durations, [0.1, 0.05, 0.2])
    np.testing.assert_array_equal(life.observed, [True, True, False])
    assert len(ages.lifetimes(endings, "contact", 0.1, since=1.0).durations) == 1
    assert len(ages.lifetimes(endings, "contact", 0.1, alive_starts=[2.0], now=2.2).durations) == 2  # 2.5 is later
    np.testing.assert_allclose(ages.ages([1.0, np.nan, 4.0], 5.0, 0.1), [0.4, 0.1])
    with pytest.raises(ValueError):
        ages.lifetimes(endings, "contact", 0.1, alive_starts=[3.0])
