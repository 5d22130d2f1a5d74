"""Error bars of time averages by the blocking method (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461, 1989)."""
from typing import NamedTuple

import numpy as np


class BlockingResult(NamedTuple):
    mean: float
    error: float           # standard error of the mean at the plateau
    curve: np.ndarray      # standard-error estimate after each blocking transformation
    curve_error: np.ndarray


def blocking(x, min_blocks=8):
    """Mean and standard error of a correlated series.

    Pairs of neighbours are averaged repeatedly; the estimate
    ``sqrt(var / (n - 1))`` of each level rises to a plateau once blocks are longer
    than the correlation time. The error reported is the largest estimate over
    the levels with at least ``min_blocks`` blocks (a conservative plateau).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or len(x) < 2:
        raise ValueError("blocking needs a 1-d series of at least 2 values")
    mean, curve, curve_err = float(x.mean()), [], []
    while len(x) >= min_blocks:
        n = len(x)
        se = np.sqrt(x.var() / (n - 1))
        curve.append(se)
        curve_err.append(se / np.sqrt(2 * (n - 1)))
        x = 0.5 * (x[: n // 2 * 2 : 2] + x[1 : n // 2 * 2 : 2])
    if not curve:
        raise ValueError(f"series too short for {min_blocks} blocks")
    curve = np.array(curve)
    return BlockingResult(mean, float(curve.max()), curve, np.array(curve_err))
