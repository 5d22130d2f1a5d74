"""Steady-state averages of a shear run's time series, and how their error bars shrink with cost.

The time series is a DataFrame with one row per record (columns of
``yade_scripts.core.runfolder.TS_COLUMNS``): ``strain``, compression-positive stresses ``s11 ... s23``
and parts ``<part>_11 ...``, ``Phi``, ``z_c``, ``z_d``, ``Delta``, ``wall``, ``cpu``.
"""
from typing import NamedTuple

import numpy as np
import pandas as pd

from . import autocorrelation
from .blocking import MIN_BLOCKS, MIN_RECORDS, blocking
from .model import is_homogeneous, mu_star, normal_stress_differences
from .registry import STRESS_PARTS

TARGETS = {"mu_star": 0.01, "Phi": 0.001}  # relative error bars whose run time a summary states


class Estimate(NamedTuple):
    mean: float
    error: float
    converged: bool  # the blocking reached its plateau (False: the error bar is a lower bound)
    tau_int: float = np.nan  # integrated autocorrelation time over the window, in strain
    sigma: float = np.nan  # standard deviation of the records


def derived_series(ts):
    """Per-record dimensionless series: mu_star = |s12|/s22, N1/s22, N2/s22, Phi, z_c, z_d, Delta,
    the servo's relative sigma_22 error ``err22`` (when recorded), and each stress part of s22
    and s12 as a fraction of the total."""
    n1, n2 = normal_stress_differences(ts["s11"], ts["s22"], ts["s33"])
    out = pd.DataFrame({"mu_star": mu_star(ts["s12"], ts["s22"]), "N1": n1 / ts["s22"], "N2": n2 / ts["s22"],
                        "Phi": ts["Phi"], "z_c": ts["z_c"], "z_d": ts["z_d"], "Delta": ts["Delta"]})
    if "err22" in ts:
        out["err22"] = ts["err22"]
    for part in STRESS_PARTS:
        if f"{part}_22" in ts:
            out[f"{part}_22"] = ts[f"{part}_22"] / ts["s22"]
            out[f"{part}_12"] = ts[f"{part}_12"] / ts["s12"]
    return out


def average(x, min_blocks=MIN_BLOCKS, spacing=np.nan):
    """Mean and blocking error bar of a series, with the plateau flag (NaN error and not
    converged when too short to block), the integrated autocorrelation time in units of
    ``spacing`` (the strain between records; NaN if not given) and the records' standard
    deviation. Without a plateau blocking's largest level is a lower bound: the error is
    then the larger of it and ``autocorrelation.widened_error`` (inflated, and still
    marked not converged)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) < 2 * min_blocks:
        return Estimate(float(np.mean(x)) if len(x) else np.nan, np.nan, False)
    r, t = blocking(x, min_blocks=min_blocks), autocorrelation.integrated_time(x)
    error = r.error if r.converged else float(np.nanmax([r.error, autocorrelation.widened(t, len(x))]))
    return Estimate(r.mean, error, r.converged, t.tau * spacing, t.sigma)


def record_spacing(strain):
    """Strain between records (the median step)."""
    return float(np.median(np.diff(np.asarray(strain, dtype=float)))) if len(strain) > 1 else np.nan


def mser_candidates(records, batch=5, max_fraction=0.5):
    """The latest truncation (in batches) ``steady_start`` searches for ``records`` records."""
    return int(max_fraction * (records // batch))


def steady_start(strain, series, batch=5, max_fraction=0.5):
    """Strain from which ``series`` is stationary, by MSER-5 (White, Simulation 69, 323, 1997).

    Records are grouped in batches of ``batch``; the truncation ``d`` (in batches) kept is
    the one minimising ``var(x[d:]) / (n - d)``, the squared naive error of the mean of
    what is left: dropping a transient lowers it, dropping stationary data raises it.
    ``d`` is searched over the first ``max_fraction`` of the series.
    """
    x = np.asarray(series, dtype=float)
    n = len(x) // batch
    if n < 4:
        raise ValueError(f"steady_start needs at least {4 * batch} records, got {len(x)}")
    means = x[: n * batch].reshape(n, batch).mean(axis=1)
    d = np.arange(mser_candidates(len(x), batch, max_fraction) + 1)
    left = n - d  # batches kept; suffix sums give every candidate's variance at once
    s1, s2 = np.cumsum(means[::-1])[::-1][d], np.cumsum((means - means.mean())[::-1] ** 2)[::-1][d]
    centred = s1 / left - means.mean()
    score = (s2 / left - centred**2) / left
    return float(np.asarray(strain)[int(np.argmin(score)) * batch])


def steady_state_summary(ts, start):
    """Every derived series averaged over ``strain >= start``, with its error bar.

    Returns a dict: ``window`` (first and last strain, number of records),
    ``values`` (name -> Estimate), ``homogeneous`` (mean Delta <= 0.1) and ``targets``
    (``run_time_for``).
    """
    w = ts[ts["strain"] >= start]
    if len(w) < 2:
        raise ValueError(f"fewer than 2 records after strain {start} (last strain {ts['strain'].max():.3g})")
    d, spacing = derived_series(w), record_spacing(w["strain"])
    values = {name: average(col, spacing=spacing) for name, col in d.items()}
    return dict(window=(float(w["strain"].iloc[0]), float(w["strain"].iloc[-1]), len(w)),
                values=values, homogeneous=is_homogeneous(values["Delta"].mean), targets=run_time_for(w, values))


def run_time_for(window, values, targets=TARGETS):
    """The averaging window (strain, and CPU seconds at the window's cost per strain) that
    gives each relative error bar of ``targets`` (name -> e.g. 0.01), predicted from the
    window's estimates (``values``: name -> Estimate) as ``2 tau_int (sigma/(target mean))^2``
    with tau_int in strain: ``{name: {target, strain, cpu}}`` (NaN below ``MIN_RECORDS`` records)."""
    span = float(window["strain"].iloc[-1] - window["strain"].iloc[0])
    cpu_per_strain = float(window["cpu"].iloc[-1] - window["cpu"].iloc[0]) / span if span > 0 else np.nan
    out = {}
    for name, target in targets.items():
        e = values[name]
        strain = float(autocorrelation.records_for(target, e.mean, e.sigma, e.tau_int))
        out[name] = dict(target=target, strain=strain, cpu=strain * cpu_per_strain)
    return out


def error_against_cost(ts, start, names=("mu_star", "Phi"), points=8):
    """Error bars of ``names`` over growing stretches of the averaging window, against the
    wall-clock and CPU time the run had spent when each stretch ended.

    Returns a DataFrame with columns ``strain``, ``wall``, ``cpu``, ``records``,
    ``window_cpu`` (CPU seconds since the window began) and, per name, ``<name>``,
    ``<name>_error`` (relative error |error/mean|), ``<name>_converged`` (the blocking of
    that stretch reached its plateau) and ``<name>_predicted``: the relative error
    ``sigma sqrt(2 tau_int / n)`` that sigma and tau_int of the whole window predict for
    the stretch's ``n`` records.
    """
    w = ts[ts["strain"] >= start]
    before = ts.loc[ts["strain"] < start, "cpu"]
    cpu0 = float(before.iloc[-1]) if len(before) else float(w["cpu"].iloc[0]) if len(w) else 0.0
    d = derived_series(w)
    whole = {name: autocorrelation.integrated_time(d[name]) if d[name].notna().sum() >= MIN_RECORDS else None for name in names}
    ends = np.unique(np.geomspace(min(32, len(w)), len(w), points).astype(int)) if len(w) >= 2 else []
    rows = []
    for n in ends:
        row = dict(strain=float(w["strain"].iloc[n - 1]), wall=float(w["wall"].iloc[n - 1]),
                   cpu=float(w["cpu"].iloc[n - 1]), records=int(n),
                   window_cpu=float(w["cpu"].iloc[n - 1]) - cpu0)
        for name in names:
            e = average(d[name].iloc[:n])
            row[name], row[f"{name}_error"] = e.mean, abs(e.error / e.mean) if e.mean else np.nan
            row[f"{name}_converged"] = e.converged
            t = whole[name]
            row[f"{name}_predicted"] = (float(autocorrelation.predicted_error(t.sigma, t.tau, n) / abs(d[name].mean()))
                                        if t is not None else np.nan)
        rows.append(row)
    return pd.DataFrame(rows)
