"""The integrated autocorrelation time and the error bar it predicts, on AR(1) series of
known correlation: x_t = phi x_(t-1) + noise has rho(t) = phi^t, tau_int = (1 + phi) / (2 (1 - phi))."""
import numpy as np
import pandas as pd
import pytest

from yade_scripts.core import autocorrelation, steady


def _ar1(phi, n, rng, count=None):
    shape = (n,) if count is None else (count, n)
    noise = rng.normal(size=shape)
    x = np.empty(shape)
    x[..., 0] = noise[..., 0] / np.sqrt(1 - phi**2)  # stationary from the start
    for t in range(1, n):
        x[..., t] = phi * x[..., t - 1] + noise[..., t]
    return x


def _tau(phi):
    return (1 + phi) / (2 * (1 - phi))


@pytest.mark.parametrize("phi", [0.0, 0.5, 0.9, 0.98])
def test_tau_int_of_ar1_series(phi):
    rng = np.random.default_rng(int(phi * 100))
    t = autocorrelation.integrated_time(_ar1(phi, 100_000, rng))
    assert t.tau == pytest.approx(_tau(phi), rel=0.2)
    assert abs(t.tau - _tau(phi)) < 4 * t.error + 0.05 * _tau(phi)  # the stated error is about right


def test_predicted_error_against_the_spread_of_many_series():
    # 400 series of 4000 records, tau_int = 9.5: the spread of their means is the error bar
    # a single series should quote; the prediction from each series' own sigma and tau_int
    # agrees with it to the scatter of 400 samples (~4%) plus the estimator's noise.
    phi, n = 0.9, 4000
    x = _ar1(phi, n, np.random.default_rng(5), count=400)
    spread = x.mean(axis=1).std(ddof=1)
    exact = autocorrelation.predicted_error(1 / np.sqrt(1 - phi**2), _tau(phi), n)
    assert spread == pytest.approx(exact, rel=0.1)
    own = [autocorrelation.predicted_error(t.sigma, t.tau, n) for t in map(autocorrelation.integrated_time, x[:100])]
    assert np.mean(own) == pytest.approx(spread, rel=0.15)


def test_records_for_a_target_error():
    # 2 tau (sigma / (r mean))^2: sigma 0.02, mean 0.5, tau 10 records, r = 1% -> 320 records.
    assert autocorrelation.records_for(0.01, 0.5, 0.02, 10.0) == pytest.approx(320.0)


def test_summary_states_tau_int_and_the_run_time_of_the_targets():
    # An AR(1) 'run': mu* and Phi series, a record per 0.01 strain at 2 CPU-s per record.
    rng = np.random.default_rng(3)
    n, phi = 3000, 0.9
    mu = 0.5 + 0.02 * np.sqrt(1 - phi**2) * _ar1(phi, n, rng)
    ts = pd.DataFrame(dict(strain=0.01 * np.arange(1, n + 1), cpu=2.0 * np.arange(1, n + 1), wall=np.arange(n) * 1.0,
                           s12=-mu, s22=np.ones(n), s11=np.ones(n), s33=np.ones(n), Phi=0.6 + 1e-4 * rng.normal(size=n),
                           z_c=np.full(n, 4.0), z_d=np.zeros(n), Delta=np.zeros(n)))
    s = steady.steady_state_summary(ts, 0.0)
    assert s["values"]["mu_star"].tau_int == pytest.approx(0.01 * _tau(phi), rel=0.2)
    need = s["targets"]["mu_star"]  # 2 * 9.5 * (0.02 / 0.005)^2 = 304 records = 3.04 strain = 608 CPU-s
    assert need["strain"] == pytest.approx(3.04, rel=0.25) and need["cpu"] == pytest.approx(200 * need["strain"], rel=1e-3)
    cost = steady.error_against_cost(ts, 0.0)
    last = cost.iloc[-1]
    assert last["mu_star_predicted"] == pytest.approx(last["mu_star_error"], rel=0.3)
    assert last["window_cpu"] == pytest.approx(2.0 * (n - 1))


@pytest.mark.parametrize("phi, n", [(0.8, 300), (0.9, 1000)])
def test_the_widened_error_of_one_series_covers_its_mean(phi, n):
    # 1000 AR(1) series (tau_int 4.5 and 9.5, true mean 0): subtracting each series' mean
    # lowers the windowed sum by about (2M + 1)/n, and the estimate is noisy (5-20 degrees of
    # freedom). The corrected, widened error covers 95 % (1000 series: +-1.7 points at 2.5
    # binomial errors); the bare sigma sqrt(2 tau / n) of the uncorrected tau_int covers
    # 91-92 % here. Series with fewer than MIN_DOF degrees of freedom give no error.
    x = _ar1(phi, n, np.random.default_rng(8), count=1000)
    t = [autocorrelation.integrated_time(s) for s in x]
    miss = np.abs(x.mean(axis=1))
    bare = np.array([e.sigma * np.sqrt(2 * e.tau * (1 - (2 * e.window + 1) / n) / n) for e in t])
    widened = np.array([autocorrelation.widened_error(s, n) for s in x])
    given = np.isfinite(widened)
    assert given.mean() > 0.8
    assert np.mean(miss[given] <= 1.96 * widened[given]) == pytest.approx(0.95, abs=0.017)
    assert np.mean(miss <= 1.96 * bare) < 0.935
    assert np.median([e.tau for e in t]) == pytest.approx(_tau(phi), rel=0.06)


def test_student_factor_against_the_table():
    # t(0.975) = 2.5706 for 5 degrees of freedom, 2.2281 for 10, 1.96 for infinitely many
    assert autocorrelation.student_factor(5) == pytest.approx(2.5706 / 1.95996, rel=1e-4)
    assert autocorrelation.student_factor(10) == pytest.approx(2.2281 / 1.95996, rel=1e-4)
    assert autocorrelation.student_factor(np.inf) == pytest.approx(1.0)
    assert autocorrelation.student_factor(0.5) == np.inf
