"""The integrated autocorrelation time of a stationary series, and what it predicts for the
error bar of a time average and the run time a target error costs.

For a series with standard deviation ``sigma`` and normalised autocorrelation ``rho(t)``
(t in records), the mean of ``n`` records has the variance ``2 tau_int sigma^2 / n`` with

    tau_int = 1/2 + sum_{t >= 1} rho(t)

(Sokal, "Monte Carlo methods in statistical mechanics", 1997, Eq. 2.20; ``tau_int = 1/2``
for uncorrelated records). The sum is cut at the smallest window ``M >= c tau_int(M)``
(Sokal's automatic windowing, c = 5), which keeps the noise of the estimate small, its
relative variance ``2 (2M + 1) / n``, at a bias of order ``exp(-c)``.

Two corrections matter at the windows runs have (a few hundred records, tau of 5-30):

* **The mean is the series' own.** Subtracting it lowers every autocovariance by about the
  variance of the mean, ``2 tau sigma^2 / n``, so the windowed sum of 2M + 1 lags comes out
  low by the factor ``1 - (2M + 1)/n`` (25-40 % for tau = 5-10 and n = 130-500); ``tau``
  here is divided by it.
* **The estimate is noisy.** Its relative variance ``2 (2M + 1)/n`` makes the squared error
  bar an estimate with ``dof = n / (2M + 1)`` degrees of freedom (Satterthwaite), so a
  95 % interval is Student's t quantile of ``dof`` times it, not 1.96: ``student_factor``
  is their ratio, by which an error bar is widened.
"""
from typing import NamedTuple

import numpy as np
from scipy.stats import t as student

from .blocking import MIN_RECORDS

WINDOW_FACTOR = 5.0
# Degrees of freedom (n / (2M + 1)) an error bar needs: below about 5, Student's tails, and
# the Satterthwaite count itself, are too uncertain to widen by.
MIN_DOF = 5.0


class IntegratedTime(NamedTuple):
    tau: float      # tau_int in records, corrected for the subtraction of the series' mean
    error: float    # its statistical error, tau sqrt(2 (2M + 1) / n)
    window: int     # M, the last lag summed
    sigma: float    # standard deviation of the series
    dof: float = np.inf  # degrees of freedom of the error bar it predicts, n / (2M + 1)


def autocorrelation(x):
    """Normalised autocorrelation ``rho(t)``, t = 0 ... n-1, by FFT (zero-padded, no wrap)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = len(x)
    f = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n] / n
    return acf / acf[0] if acf[0] > 0 else np.zeros(n)


def integrated_time(x, c=WINDOW_FACTOR, window=None):
    """``IntegratedTime`` of the series ``x`` (needs ``MIN_RECORDS``; a constant series has
    ``tau = 0.5`` and ``sigma = 0``). A window that takes in the whole series (a correlation
    as long as the series) has ``tau`` inf and ``dof`` 0. ``window``: sum to this M instead
    of Sokal's self-consistent one (e.g. a window chosen on other records, so that this
    estimate is not selected by its own noise)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    n = len(x)
    if n < MIN_RECORDS:
        raise ValueError(f"an autocorrelation time needs >= {MIN_RECORDS} records, got {n}")
    rho = autocorrelation(x)
    taus = np.cumsum(rho) - 0.5  # tau_int(M) = 1/2 + sum_{t=1}^{M} rho(t)
    if window is None:
        ok = np.nonzero(np.arange(n) >= c * taus)[0]
        m = int(ok[0]) if len(ok) else n - 1
    else:
        m = min(int(window), n - 1)
    kept = 1 - (2 * m + 1) / n  # what the mean's subtraction leaves of the windowed sum
    tau = max(float(taus[m]), 0.5) / kept if kept > 0 else np.inf
    return IntegratedTime(tau, tau * np.sqrt(2 * (2 * m + 1) / n), m, float(np.std(x)), n / (2 * m + 1))


def student_factor(dof):
    """Student's 97.5 % quantile for ``dof`` degrees of freedom over the normal one (1.96):
    the widening that makes ``+-1.96`` error bars 95 % intervals (inf below 1 dof)."""
    return float(student.ppf(0.975, dof) / student.ppf(0.975, np.inf)) if dof >= 1 else np.inf


def widened_error(x, n):
    """The standard error of the mean of ``n`` records predicted from the records ``x``
    (``sigma sqrt(2 tau_int / n)``, tau_int corrected for the subtracted mean), widened by
    ``student_factor`` of their degrees of freedom; NaN below ``MIN_RECORDS`` records or
    ``MIN_DOF`` degrees of freedom."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return widened(integrated_time(x), n) if len(x) >= MIN_RECORDS else np.nan


def widened(t, n):
    """``widened_error`` from the records' ``IntegratedTime`` ``t`` already at hand."""
    return float(predicted_error(t.sigma, t.tau, n)) * student_factor(t.dof) if t.dof >= MIN_DOF else np.nan


def predicted_error(sigma, tau, n):
    """Standard error of the mean of ``n`` records: ``sigma sqrt(2 tau / n)``."""
    return sigma * np.sqrt(2 * tau / np.asarray(n, dtype=float))


def records_for(relative_error, mean, sigma, tau):
    """Records needed for a relative error bar ``relative_error`` on the mean (strain, when
    ``tau`` is in strain):
    ``2 tau (sigma / (relative_error |mean|))^2``."""
    return 2 * tau * (sigma / (relative_error * abs(mean))) ** 2
