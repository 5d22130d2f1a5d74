"""The study's results from a table of runs (one row per run, as
``yade_scripts.core.collect.batch_table`` gives: parameters, steady-state values ``<name>``
with absolute errors ``<name>_error``, ``cpu`` seconds, and ``family`` from
``yade_scripts.core.study.family``): the one home of every number both reports show.

Plain functions, one result each, no I/O, keyed by float P*; ``analysis.study_report``
(``python -m analysis study``) and the batch report (``python -m analysis report``) lay
them out. The rules they follow, each stated once here:

* which runs count: the main runs (``main_runs``: the standard model, family ``main``),
  variants never (they are compared with the main run at their state point instead); runs
  that ended ``unsteady`` or ``localised`` (the error-target stop, ``core.stopping``) never
  count, and ``left_out`` lists them with why;
* Eq. 10 per P*: fitted to the state points, the replicas of each (runs that differ in
  ``seed`` only) combined first (``state_points``: ``analysis.replicas``, whose error is the
  larger of the within- and between-replica errors); needs 4 state points with error bars
  (``MIN_FIT_POINTS``);
* the Mohr-Coulomb line: through the fitted mu_0(P*) of the finite P* >=
  ``MOHR_COULOMB_MIN_P_STAR`` (the study's choice: below P* = 1 the flow localises and the
  yield locus bends), and only with 3 such fits; with fewer there is no line, and the
  reports say why (no fall-back to other runs). Change the bound with
  ``min_p_star`` (the reports' ``--mc-min-p-star``);
* Eq. 17 and beta: beta of the main run at the smallest I of each P*.

Units: stresses in units of the imposed sigma_22 = P, or of F0/a^2 where said (then
sigma_22 = P*).

References: Khamseh, Roux & Chevoir, Phys. Rev. E 92, 022201 (2015), Eq. 1, 5, 10, 16, 17.
"""
import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from yade_scripts.core import states

from . import fits, liquid, replicas, stress


class SeriesFit(NamedTuple):
    """Eq. 10 fitted to the state points of one P*: ``friction`` (mu_0, c, alpha) and
    ``dilatancy`` (Phi_0, e, nu) as ``fits.PowerLawFit``, None with ``note`` saying why."""
    p_star: float
    points: int         # state points with error bars (each the combined replicas there)
    runs: int           # the runs behind them
    cpu: float          # CPU seconds of the runs behind the fits
    friction: object
    dilatancy: object
    note: str


def _usable(rows, names):
    ok = np.ones(len(rows), bool)
    for n in names:
        e = rows[f"{n}_error"].to_numpy(dtype=float)
        ok &= np.isfinite(rows[n].to_numpy(dtype=float)) & np.isfinite(e) & (e > 0)
    return rows[ok]


LEFT_OUT_STATES = (states.UNSTEADY, states.LOCALISED)  # values, but not a steady homogeneous flow


def counted(table):
    """Mask of the rows with steady-state values whose state lets them count."""
    if "mu_star" not in table:
        return np.zeros(len(table), bool)
    status = table["status"] if "status" in table else ""
    return (table["mu_star"].notna() & ~pd.Series(status, index=table.index).isin(LEFT_OUT_STATES)).to_numpy()


def main_runs(table):
    """The runs of the standard model (``family == 'main'``) with steady-state values, in a
    state that counts (not ``LEFT_OUT_STATES``)."""
    return table[(table["family"] == "main").to_numpy() & counted(table)].sort_values(["P_star", "I"])


def left_out(table):
    """The runs no fit or table of results uses: without steady-state values, or ended in
    ``LEFT_OUT_STATES``; with ``why`` (the failure, the problem, or what drifted)."""
    out = table[~counted(table)].copy()
    out["why"] = [why(r) for _, r in out.iterrows()]
    return out


def why(row):
    """Why a run (a row of the table) is not a complete, counted result, in words."""
    for key in ("failure", "problem"):
        if isinstance(row.get(key), str) and row.get(key):
            return row[key]
    if row.get("status") == states.UNSTEADY:
        return f"still drifting at its largest strain ({row.get('drifting') or 'too short a window to tell'})"
    if row.get("status") == states.LOCALISED:
        return f"steady but localised (Delta = {row.get('Delta', float('nan')):.3g} > 0.1)"
    return ""


MIN_FIT_POINTS = 4  # Eq. 10 has 3 parameters: a fit with a goodness-of-fit test needs 4 state points
MOHR_COULOMB_MIN_P_STAR = 1.0
MOHR_COULOMB_MIN_STATES = 3  # a line with a goodness-of-fit test needs 3 points
FIT_NAMES = ("mu_star", "Phi")


def state_points(runs):
    """One row per state point of ``runs``: its replicas (runs differing in ``seed`` only)
    combined by ``replicas.combine_table`` (a lone run is its own point, with its own error
    bar, widened by the replicated points' scale factor where that exceeds 1:
    ``replicas.scale_lone``), sorted by P* and I."""
    if runs.empty:
        return runs.assign(replicas=0)  # no rows, and the columns every caller groups by
    points = replicas.scale_lone(replicas.combine_table(runs, FIT_NAMES), FIT_NAMES)
    return points.sort_values(["P_star", "I"]).reset_index(drop=True)


def fits_by_p_star(runs):
    """Eq. 10, ``mu* = mu_0 + c I^alpha`` and ``1/Phi = 1/Phi_0 + e I^nu``, per P* over the
    state points of ``runs`` (``state_points``): weighted least squares with each point's
    error bar, the larger of its replicas' own and their scatter (``analysis.fits``); needs
    ``MIN_FIT_POINTS`` points with error bars per P*. One ``SeriesFit`` per P*, in increasing P*."""
    out = []
    for ps, rows in state_points(runs).groupby("P_star"):
        use = _usable(rows, FIT_NAMES)
        n_runs, cpu = int(use["replicas"].sum()), float(rows["cpu"].sum())
        if len(use) < MIN_FIT_POINTS:
            out.append(SeriesFit(float(ps), len(use), n_runs, cpu, None, None,
                                 f"{len(use)} state point(s) with error bars: Eq. 10 has 3 parameters, a fit "
                                 f"needs {MIN_FIT_POINTS}"))
            continue
        i = use["I"].to_numpy(dtype=float)
        out.append(SeriesFit(float(ps), len(use), n_runs, cpu,
                             fits.friction_law(i, use["mu_star"], use["mu_star_error"]),
                             fits.dilatancy_law(i, use["Phi"], use["Phi_error"]), ""))
    return out


def constitutive_fits(table):
    """``fits_by_p_star`` over the main runs (``main_runs``) of a study table."""
    return fits_by_p_star(main_runs(table))


def fit_curves(runs, series, points=50):
    """Eq. 10's curves over each fitted P*'s range of I: ``{p_star: (I grid, mu*, Phi)}``."""
    out = {}
    for f in series:
        if f.friction is None:
            continue
        i = runs.loc[runs["P_star"] == f.p_star, "I"]
        grid = np.geomspace(i.min(), i.max(), points)
        out[f.p_star] = (grid, fits.friction_curve(f.friction, grid), fits.dilatancy_curve(f.dilatancy, grid))
    return out


def series_by_p_star(runs, name):
    """``{p_star: (I, value, error)}`` of the runs with a value of ``name``, sorted by I."""
    out = {}
    for ps, g in runs.groupby("P_star"):
        g = g[g[name].notna()].sort_values("I")
        if len(g):
            out[float(ps)] = (g["I"].to_numpy(), g[name].to_numpy(), g[f"{name}_error"].to_numpy())
    return out


class CriticalStates(NamedTuple):
    """Critical states (the I -> 0 limits of Eq. 10) in units of F0/a^2 and the Mohr-Coulomb
    line through them (Eq. 1), None with fewer than ``MOHR_COULOMB_MIN_STATES`` states."""
    p_star: np.ndarray
    s22: np.ndarray       # = P*
    s12: np.ndarray       # = mu_0(P*) P*
    s12_error: np.ndarray
    cpu: float
    line: object          # stress.MohrCoulomb or None
    min_p_star: float     # the rule's bound: fits of P* >= min_p_star count
    note: str             # the fits the line goes through (or would, with enough of them)


def critical_states(series, min_p_star=MOHR_COULOMB_MIN_P_STAR):
    """Mohr-Coulomb ``|sigma_12| = c + mu_1 sigma_22`` through the fitted mu_0(P*) of the
    finite ``P* >= min_p_star`` (default ``MOHR_COULOMB_MIN_P_STAR``, the study's choice:
    below, the flow localises and the yield locus bends), with its chi-square verdict;
    no line with fewer than ``MOHR_COULOMB_MIN_STATES`` such fits."""
    fitted = [f for f in series if f.friction is not None and math.isfinite(f.p_star) and f.p_star >= min_p_star]
    ps = np.array([f.p_star for f in fitted])
    mu = np.array([f.friction.values[0] for f in fitted])
    err = np.array([f.friction.errors[0] for f in fitted])
    enough = len(fitted) >= MOHR_COULOMB_MIN_STATES
    line = stress.mohr_coulomb_fit(ps, mu * ps, err * ps) if enough else None
    note = f"the Eq. 10 limits mu_0(P*) of the {len(fitted)} finite P* >= {min_p_star:g} with a fit"
    return CriticalStates(ps, ps, mu * ps, err * ps, float(sum(f.cpu for f in fitted)), line, float(min_p_star), note)


class EffectivePressure(NamedTuple):
    """Eq. 16 and 17 at one P*: beta = -sigma_22^cap/sigma_22 of the run at the smallest I,
    its Rumpf bounds, the prediction (1 + beta) mu_0(inf) and the fitted mu_0(P*)."""
    p_star: float
    inertial_number: float
    beta: float
    beta_error: float
    rumpf_low: float
    rumpf_high: float
    predicted: float
    predicted_error: float
    fitted: float
    fitted_error: float


def effective_pressure(table, series):
    """One ``EffectivePressure`` per finite P* with main runs (prediction and fit NaN where
    the dry or wet series has no fit)."""
    by_p = {f.p_star: f for f in series if f.friction is not None}
    dry = by_p.get(math.inf)
    out = []
    for ps, rows in main_runs(table).groupby("P_star"):
        if not math.isfinite(ps):
            continue
        r = rows.loc[rows["I"].idxmin()]
        beta, beta_err = -float(r["capillary_22"]), float(r["capillary_22_error"])
        low, high = stress.rumpf_bounds(r["Phi"], r["z_c"], r["z_c"] + r["z_d"], ps)
        mu0d, mu0d_err = (dry.friction.values[0], dry.friction.errors[0]) if dry else (np.nan, np.nan)
        pred = float(stress.effective_pressure_friction(beta, mu0d))
        pred_err = float(math.hypot((1 + beta) * mu0d_err, mu0d * beta_err))
        fit = by_p.get(float(ps))
        out.append(EffectivePressure(float(ps), float(r["I"]), beta, beta_err, float(low), float(high), pred, pred_err,
                                     fit.friction.values[0] if fit else np.nan, fit.friction.errors[0] if fit else np.nan))
    return out


def against_volume(table, p_star=0.436, inertial_number=0.01):
    """Saturation (Eq. 5), coordination, Phi and mu* against V/a^3 at one state point: the
    ``volume`` runs there and the main run there (V = 1e-3). A DataFrame, one row per V, with
    ``S``, ``z`` and their errors (from those of z_c and z_d), sorted by V."""
    t = table[table["family"].isin(("main", "volume")) & np.isclose(table["P_star"].astype(float), p_star)
              & np.isclose(table["I"].astype(float), inertial_number) & table["mu_star"].notna()].copy()
    t["z"] = t["z_c"] + t["z_d"]
    t["z_error"] = np.hypot(t["z_c_error"], t["z_d_error"])
    t["S"] = liquid.saturation(t["z"], t["Phi"], t["V"])
    t["S_error"] = t["S"] * t["z_error"] / t["z"]  # z dominates: Phi is known to 0.1%
    return t.sort_values("V")[["run", "V", "S", "S_error", "z", "z_error", "z_c", "z_d", "Phi", "Phi_error",
                               "mu_star", "mu_star_error", "cpu"]]


def extreme_inertial_numbers(table):
    """The main wet runs at the smallest and the largest I of each P* (where the study
    compares z_d with z(D0) - z_c): a DataFrame sorted by P* and I."""
    wet = main_runs(table)
    wet = wet[np.isfinite(wet["P_star"].astype(float))]
    idx = sorted(set(wet.groupby("P_star")["I"].idxmin()) | set(wet.groupby("P_star")["I"].idxmax()))
    return wet.loc[idx].sort_values(["P_star", "I"])
