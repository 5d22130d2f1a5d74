"""Error bars of time averages by the blocking method (Flyvbjerg & Petersen, J. Chem. Phys. 91,
461, 1989), with the plateau criterion of Lee et al. (Phys. Rev. E 83, 066706, 2011)."""
from typing import NamedTuple

import numpy as np

MIN_BLOCKS = 8  # the fewest blocks a level may have to count
# The fewest records an error bar needs: MIN_BLOCKS blocks of two at the first blocking
# level; the integrated autocorrelation time and the run summary's error bars use it too.
MIN_RECORDS = 2 * MIN_BLOCKS


class BlockingResult(NamedTuple):
    mean: float
    error: float           # standard error of the mean: at the optimal level, or the largest estimate
    converged: bool        # True when a level meets the plateau criterion
    level: int             # blocking level of ``error`` (block length 2**level records)
    curve: np.ndarray      # standard-error estimate after each blocking transformation
    curve_error: np.ndarray


def blocking(x, min_blocks=MIN_BLOCKS):
    """Mean and standard error of a correlated series.

    Pairs of neighbours are averaged repeatedly; the estimate ``s_k = sqrt(var_k/(n_k - 1))``
    of level ``k`` (blocks of ``B = 2**k`` records, ``n_k`` blocks) rises to a plateau once
    blocks are longer than the correlation time. The optimal level (Lee et al. 2011) is the
    smallest ``k`` with

        B**3 > 2 n (s_k / s_0)**4,

    ``n`` the number of records: blocks long against the correlation time the ratio
    ``(s_k/s_0)**2`` estimates, short enough to leave many blocks. Levels with fewer than
    ``min_blocks`` blocks are not used. When no level meets the criterion the series is too
    short for its correlation time: ``converged`` is False and ``error`` the largest
    estimate (a lower bound, not an error bar to trust).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or len(x) < 2:
        raise ValueError("blocking needs a 1-d series of at least 2 values")
    n_records, mean, curve, curve_err = len(x), float(x.mean()), [], []
    while len(x) >= min_blocks:
        n = len(x)
        se = np.sqrt(x.var() / (n - 1))
        curve.append(se)
        curve_err.append(se / np.sqrt(2 * (n - 1)))
        x = 0.5 * (x[: n // 2 * 2 : 2] + x[1 : n // 2 * 2 : 2])
    if not curve:
        raise ValueError(f"series too short for {min_blocks} blocks")
    curve = np.array(curve)
    if curve[0] == 0:  # a constant series: its mean is exact
        return BlockingResult(mean, 0.0, True, 0, curve, np.array(curve_err))
    meets = [k for k in range(len(curve)) if (2.0**k) ** 3 > 2 * n_records * (curve[k] / curve[0]) ** 4]
    if meets:
        return BlockingResult(mean, float(curve[meets[0]]), True, meets[0], curve, np.array(curve_err))
    k = int(np.argmax(curve))
    return BlockingResult(mean, float(curve[k]), False, k, curve, np.array(curve_err))
