"""The integrated autocorrelation time of a stationary series, and what it predicts for the
error bar of a time average and the run time a target error costs.

For a series with standard deviation ``sigma`` and normalised autocorrelation ``rho(t)``
(t in records), the mean of ``n`` records has the variance ``2 tau_int sigma^2 / n`` with

    tau_int = 1/2 + sum_{t >= 1} rho(t)

(Sokal, "Monte Carlo methods in statistical mechanics", 1997, Eq. 2.20; ``tau_int = 1/2``
for uncorrelated records). The sum is cut at the smallest window ``M >= c tau_int(M)``
(Sokal's automatic windowing, c = 5), which keeps the noise of the estimate small, its
relative variance ``2 (2M + 1) / n``, at a bias of order ``exp(-c)``.
"""
from typing import NamedTuple

import numpy as np

from .blocking import MIN_RECORDS

WINDOW_FACTOR = 5.0


class IntegratedTime(NamedTuple):
    tau: float      # tau_int in records
    error: float    # its statistical error, tau sqrt(2 (2M + 1) / n)
    window: int     # M, the last lag summed
    sigma: float    # standard deviation of the series


def autocorrelation(x):
    """Normalised autocorrelation ``rho(t)``, t = 0 ... n-1, by FFT (zero-padded, no wrap)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = len(x)
    f = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n] / n
    return acf / acf[0] if acf[0] > 0 else np.zeros(n)


def integrated_time(x, c=WINDOW_FACTOR):
    """``IntegratedTime`` of the series ``x`` (needs ``MIN_RECORDS``; a constant series has
    ``tau = 0.5`` and ``sigma = 0``)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    n = len(x)
    if n < MIN_RECORDS:
        raise ValueError(f"an autocorrelation time needs >= {MIN_RECORDS} records, got {n}")
    rho = autocorrelation(x)
    taus = np.cumsum(rho) - 0.5  # tau_int(M) = 1/2 + sum_{t=1}^{M} rho(t)
    ok = np.nonzero(np.arange(n) >= c * taus)[0]
    m = int(ok[0]) if len(ok) else n - 1
    tau = max(float(taus[m]), 0.5)
    return IntegratedTime(tau, tau * np.sqrt(2 * (2 * m + 1) / n), m, float(np.std(x)))


def predicted_error(sigma, tau, n):
    """Standard error of the mean of ``n`` records: ``sigma sqrt(2 tau / n)``."""
    return sigma * np.sqrt(2 * tau / np.asarray(n, dtype=float))


def records_for(relative_error, mean, sigma, tau):
    """Records needed for a relative error bar ``relative_error`` on the mean (strain, when
    ``tau`` is in strain):
    ``2 tau (sigma / (relative_error |mean|))^2``."""
    return 2 * tau * (sigma / (relative_error * abs(mean))) ** 2
