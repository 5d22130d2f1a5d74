"""Finite size: how a state point's mu* and Phi move with the number of grains N in the
periodic cell, and whether the N the quasistatic chains run at is close enough to large N.

A cell average of N grains departs from its large-N value by a term of order 1/N (the
fluctuations of a sum of N correlated parts, and the cell's own wavelength cut-off, both
scale so in a periodic cell at fixed shape), so at each state point

    y(N) = y_inf + b / N

is fitted by weighted least squares (``fits.line_fit`` in x = 1/N) to the state points of
three or more sizes, each the combination of its replicas (``analysis.study.state_points``:
its error the larger of their own errors and their scatter). The size ``reference`` (the
chains' N) is within tolerance when its relative departure from the trend,
``b / (reference y_inf)``, is below ``TOLERANCE`` (the study's targets: 1 % on mu*, 0.1 % on
Phi) with 1.96 of its errors to spare; beyond it when above by as much; undecided otherwise.
"""
from typing import NamedTuple

import numpy as np
import pandas as pd

from yade_scripts.core import study as grid
from yade_scripts.core.steady import TARGETS as TOLERANCE

from . import fits

MIN_SIZES = 3  # a line with a goodness-of-fit test
Z = 1.96


class SizeTrend(NamedTuple):
    P_star: float
    I: float
    name: str
    sizes: tuple          # the N fitted, increasing
    large_n: float        # y_inf
    large_n_error: float
    departure: float      # (y(reference) - y_inf) / y_inf from the fit: b / (reference y_inf)
    departure_error: float
    p_value: float        # the line's goodness of fit (NaN for two sizes)
    verdict: str          # "within", "beyond" or "undecided" (TOLERANCE[name] at the reference N)


def verdict(departure, error, tolerance):
    """``within`` when ``|departure| + Z error <= tolerance``, ``beyond`` when
    ``|departure| - Z error > tolerance``, else ``undecided``."""
    if abs(departure) + Z * error <= tolerance:
        return "within"
    if abs(departure) - Z * error > tolerance:
        return "beyond"
    return "undecided"


def replicas_to_decide(departure, error, tolerance):
    """How many times today's replicas, at every size, would decide an ``undecided``
    verdict if the departure stayed as measured (the errors shrink as one over the root of
    the replicas): 1 when already decided, inf when ``|departure|`` equals ``tolerance``."""
    if verdict(departure, error, tolerance) != "undecided":
        return 1.0
    room = abs(abs(departure) - tolerance) / Z  # the error that would decide it
    return float((error / room) ** 2) if room > 0 else np.inf


def trend(n, y, error, reference, tolerance):
    """(y_inf, its error, the relative departure at ``reference`` grains, its error,
    p-value, verdict) of ``y(N) = y_inf + b / N`` through ``MIN_SIZES`` or more sizes."""
    n, y, error = (np.asarray(v, dtype=float) for v in (n, y, error))
    line = fits.line_fit(1 / n, y, error)
    e0, eb = line.errors
    rel = line.slope / (reference * line.intercept)
    # the ratio's error, with the intercept-slope covariance of the fit
    grad = np.array([-line.slope / (reference * line.intercept**2), 1 / (reference * line.intercept)])
    rel_error = float(np.sqrt(grad @ line.cov @ grad))
    return line.intercept, e0, rel, rel_error, line.p_value, verdict(rel, rel_error, tolerance)


def size_trends(points, names=("mu_star", "Phi"), reference=grid.QUASISTATIC["N"]):
    """One ``SizeTrend`` per (P*, I, name) of the state points ``points`` (one row per N
    there, with ``<name>`` and ``<name>_error``) that have ``MIN_SIZES`` sizes or more,
    ordered by P*, I and name."""
    out = []
    for (ps, i), g in points.groupby(["P_star", "I"]):
        for name in names:
            use = g[np.isfinite(g[name]) & (g[f"{name}_error"] > 0)].sort_values("N")
            if use["N"].nunique() < MIN_SIZES or use["N"].nunique() < len(use):
                continue
            out.append(SizeTrend(float(ps), float(i), name, tuple(int(v) for v in use["N"]),
                                 *trend(use["N"], use[name], use[f"{name}_error"], reference, TOLERANCE[name])))
    return out


def as_frame(trends):
    """The trends as a DataFrame, one row each."""
    return pd.DataFrame([t._asdict() for t in trends])
