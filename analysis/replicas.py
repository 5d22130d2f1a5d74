"""Replicas of one state point combined into one mean and error bar.

Replicas are independent runs (chains from different packings: table lines that differ in
``seed`` only), each with its own mean ``m_i`` and blocking error ``e_i``:

* mean: the inverse-variance weighted mean ``sum(m_i / e_i^2) / sum(1 / e_i^2)``;
* within-replica error ``1 / sqrt(sum 1 / e_i^2)``: what the replicas' own error bars
  give;
* between-replica error ``within sqrt(chi2 / (K - 1))``, the external error of the
  weighted mean (``std(m_i) / sqrt(K)`` for equal error bars): what the replicas' scatter
  gives, with no trust in the error bars' size (its relative uncertainty is about
  ``1 / sqrt(2 (K - 1))``);
* consistency: ``chi2 = sum((m_i - mean)^2 / e_i^2)`` on ``K - 1`` degrees of freedom and
  its p-value. A small p-value says the error bars are too small (correlation longer than
  the windows, or a replica not steady).

The error bar reported is the larger of the two errors. A state point run once has only its
own error bar; where the replicated points of the same table show the errors too small
(their pooled scale factor ``S = sqrt(sum chi2 / sum (K - 1))`` above 1, the Particle Data
Group's rule for inconsistent measurements), ``scale_lone`` widens a lone run's by ``S``.
Replicas without error bars of their own (a stop that gives none where a run's window is too short for its correlation
time, ``core.stopping``) are combined by their scatter (``scatter``): the plain mean and
``std(m_i) / sqrt(K)``; ``combine_table`` does so for a state point where any replica has
none. Where some of them do have one, the root mean square of theirs stands in for each
bare replica's, and the error is the larger of the scatter and that ``rms / sqrt(K)``: a
bare replica is at least as uncertain as its partners, and the scatter of a few replicas
alone can be far too small (two replicas: one degree of freedom, below a tenth of the true
error in 8 % of draws, and ``+-1.96`` of it covers the truth in 70 %).
"""
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy import stats


# the columns that make a state point (replicas share them, and differ in seed)
STATE_POINT = ("family", "N", "aspect", "kappa", "I", "P_star", "V", "D0", "hysteresis", "force_model", "liquid_every")


class Combined(NamedTuple):
    mean: float
    error: float      # max(within, between)
    within: float
    between: float    # NaN for one replica
    chi2: float
    p_value: float    # NaN for one replica, or when some replicas have no error bar (``scatter``)
    replicas: int
    bare: int = 0     # replicas without an error bar of their own (``scatter``; 0: ``combine``)


def combine(means, errors):
    """``Combined`` estimate of replicas with ``means`` and absolute ``errors`` (> 0)."""
    m, e = np.asarray(means, dtype=float), np.asarray(errors, dtype=float)
    if m.ndim != 1 or len(m) == 0 or m.shape != e.shape:
        raise ValueError("combine needs equal, non-empty 1-d sequences of means and errors")
    if not np.all(e > 0):
        raise ValueError(f"every replica needs a positive error bar, got {e.tolist()}")
    w = 1.0 / e**2
    mean = float(np.sum(w * m) / np.sum(w))
    within = float(1.0 / np.sqrt(np.sum(w)))
    k = len(m)
    if k == 1:
        return Combined(mean, within, within, np.nan, 0.0, np.nan, 1)
    chi2 = float(np.sum(w * (m - mean) ** 2))
    between = within * float(np.sqrt(chi2 / (k - 1)))
    return Combined(mean, max(within, between), within, between, chi2, float(stats.chi2.sf(chi2, k - 1)), k)


def scatter(means, partner_errors=()):
    """``Combined`` estimate of replicas with ``means``, some or all without error bars of
    their own: the plain mean, its error ``std(ddof=1) / sqrt(K)`` (``between``; NaN for one
    replica), or, where ``partner_errors`` (the error bars of those that have one) are
    given, the larger of it and ``within = rms(partner_errors) / sqrt(K)``."""
    m, e = np.asarray(means, dtype=float), np.asarray(partner_errors, dtype=float)
    if m.ndim != 1 or len(m) == 0 or not np.all(np.isfinite(m)):
        raise ValueError("scatter needs a non-empty 1-d sequence of finite means")
    if len(e) >= len(m) or not np.all(e > 0):
        raise ValueError(f"partner errors are the positive error bars of some of the replicas, got {e.tolist()}")
    k = len(m)
    between = float(np.std(m, ddof=1) / np.sqrt(k)) if k > 1 else np.nan
    within = float(np.sqrt(np.mean(e**2)) / np.sqrt(k)) if len(e) else np.nan
    error = float(np.nanmax([within, between])) if k > 1 else np.nan  # k = 1: no partners either
    return Combined(float(m.mean()), error, within, between, np.nan, np.nan, k, k - len(e))


def estimate(means, errors):
    """``Combined`` estimate of replicas whatever their error bars: ``combine`` where every
    replica has one of its own (an error > 0), else ``scatter``, the others' standing in."""
    m, e = np.asarray(means, dtype=float), np.asarray(errors, dtype=float)
    has = e > 0  # NaN or 0: no error bar of its own
    return combine(m, e) if has.all() else scatter(m, e[has])


CONSISTENT_P = 0.05  # a chi-square p-value below this: the error bars do not cover the scatter


def which_error(within, between, p_value, bare=0):
    """Which error a combination reports, and why, in words: the replicas' own error bars
    (``within``) or their scatter (``between``), the larger; whether they disagree
    (chi-square p below ``CONSISTENT_P``); and, where ``bare`` replicas had no error bar of
    their own (``scatter``), whose stood in for theirs."""
    if bare:
        if not np.isfinite(within):
            return "the scatter (no replica has an error bar of its own)"
        larger = "the scatter" if between >= within else "the others' error bars"
        return f"{larger}, the larger ({bare} replica(s) without an error bar of their own: the others' stand in)"
    if not np.isfinite(between):
        return "the error bar (one replica)"
    if p_value < CONSISTENT_P:
        return f"the scatter: the error bars are too small for it (p {p_value:.2g})"
    if between > within:
        return f"the scatter, consistent with the error bars (p {p_value:.2g})"
    return f"the error bars, consistent with the scatter (p {p_value:.2g})"


def combine_table(table, names=("mu_star", "Phi", "z_c")):
    """One row per state point of a run table (``collect.batch_table``): the runs that differ
    in ``seed`` only, combined (``estimate``); columns
    ``<name>``, ``<name>_error``, ``<name>_within``,
    ``<name>_between``, ``<name>_p``, ``<name>_bare`` (replicas without an error bar),
    ``replicas``, ``cpu`` (summed), and the parameters."""
    keys = [c for c in STATE_POINT if c in table.columns]
    rows = []
    for key, g in table.groupby(keys, dropna=False):
        row = dict(zip(keys, key if isinstance(key, tuple) else (key,)), replicas=len(g),
                   cpu=float(g["cpu"].sum()) if "cpu" in g else np.nan)
        for n in names:
            means = g[n].dropna()
            if len(means):
                c = estimate(means, g.loc[means.index, f"{n}_error"])
                row.update({n: c.mean, f"{n}_error": c.error, f"{n}_within": c.within, f"{n}_between": c.between,
                            f"{n}_chi2": c.chi2, f"{n}_p": c.p_value, f"{n}_bare": c.bare})
        rows.append(row)
    return pd.DataFrame(rows)


def pooled_chi2(combined, name):
    """(chi-square, degrees of freedom) of ``name`` summed over the replicated state points
    of a ``combine_table`` result: the points of two or more replicas that all have error
    bars (a point combined by its scatter alone has no chi-square; a name no run gave, none)."""
    if f"{name}_chi2" not in combined:
        return 0.0, 0
    ok = (combined["replicas"] >= 2) & np.isfinite(combined[f"{name}_chi2"])
    return float(combined.loc[ok, f"{name}_chi2"].sum()), int((combined.loc[ok, "replicas"] - 1).sum())


def scale_factor(combined, name):
    """The pooled scale factor ``sqrt(sum chi2 / sum (K - 1))`` of ``name`` over the
    replicated state points (``pooled_chi2``); NaN when there are none."""
    chi2, dof = pooled_chi2(combined, name)
    return float(np.sqrt(chi2 / dof)) if dof > 0 else np.nan


def scale_lone(combined, names):
    """``combined`` with each lone run's (one replica) error of every ``name`` widened by
    ``max(1, scale_factor)``, and the factor applied in ``<name>_scale`` (1 elsewhere)."""
    out = combined.copy()
    for n in names:
        if f"{n}_error" not in out:
            continue
        s = scale_factor(out, n)
        factor = s if s > 1 else 1.0  # NaN (nothing replicated) is not > 1
        lone = out["replicas"] == 1
        out[f"{n}_scale"] = np.where(lone, factor, 1.0)
        out.loc[lone, f"{n}_error"] = out.loc[lone, f"{n}_error"] * factor
    return out
