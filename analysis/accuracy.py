"""Systematic error against cost (``make accuracy``): how mu*, Phi and z_c move with the
time-step factor, N and the damping ratio, each varied alone from the reference setting of
``yade_scripts.core.study.ACCURACY_REFERENCE``, and what 1% on mu* costs with each.

Plain functions on a table of runs (``core.collect.batch_table``); ``accuracy_report`` writes it.
"""
import os

import numpy as np

from yade_scripts.core import collect, runfolder
from yade_scripts.core import study as grid

from . import figures
from .markdown import figure as _figure, pm as _pm, table as _table, write

QUANTITIES = ("mu_star", "Phi", "z_c")
TARGET = 0.01  # relative error on mu* the cost table aims at


def settings_table(table):
    """The runs with their varied ``setting`` and ``value``, the CPU seconds per unit strain
    (over the whole run) and, per quantity, the shift from the reference run of the same
    state point with its error (the two error bars combined) and its significance."""
    t = table[table["mu_star"].notna()].copy()
    t[["setting", "value"]] = [grid.accuracy_setting(r) for r in t.to_dict("records")]
    t["cpu_per_strain"] = t["cpu"] / t["strain"]
    for q in QUANTITIES:
        t[f"{q}_shift"] = t[f"{q}_shift_error"] = np.nan
    for _, g in t.groupby(["P_star", "I"]):
        ref = g[g["setting"] == "reference"]
        if ref.empty:
            continue
        r = ref.iloc[0]
        for q in QUANTITIES:
            t.loc[g.index, f"{q}_shift"] = g[q] - r[q]
            t.loc[g.index, f"{q}_shift_error"] = np.hypot(g[f"{q}_error"], r[f"{q}_error"])
    for q in QUANTITIES:
        t[f"{q}_significance"] = np.abs(t[f"{q}_shift"]) / t[f"{q}_shift_error"]
    return t


def cost_for_target(t, target=TARGET):
    """Per run: the CPU seconds a ``target`` relative error bar on mu* takes with that
    setting (the transient ``steady_from`` plus the window that scales the run's error bar,
    as 1/sqrt(window), to the target), and whether its systematic shift from the
    reference stays below the target (smaller than ``target`` mu*, or within 2 error bars
    of zero)."""
    out = t.copy()
    window = out["strain"] - out["steady_from"]
    needed = window * (out["mu_star_error"] / (target * out["mu_star"])) ** 2
    out["cpu_for_target"] = (needed + out["steady_from"]) * out["cpu_per_strain"]
    bias = np.abs(out["mu_star_shift"])
    out["unbiased"] = (bias < target * out["mu_star"]) | (bias < 2 * out["mu_star_shift_error"])
    return out


def cheapest(costs):
    """Per state point, the unbiased run whose target costs least: a DataFrame."""
    ok = costs[costs["unbiased"] & np.isfinite(costs["cpu_for_target"])]
    if ok.empty:
        return ok
    return ok.loc[ok.groupby(["P_star", "I"])["cpu_for_target"].idxmin()]


def accuracy_report(path, out=None):
    """``report.md`` with one table per state point and figures of each quantity against
    each setting, and the cost table; ``accuracy.csv``."""
    table = collect.batch_table(path)
    if table.empty or "mu_star" not in table:
        raise FileNotFoundError(f"no runs with steady-state values under {path}")
    out = out or os.path.join(path, runfolder.REPORT_DIR)
    os.makedirs(out, exist_ok=True)
    t = cost_for_target(settings_table(table))
    runfolder.write_csv(os.path.join(out, "accuracy.csv"), t)
    md = [f"# Accuracy against cost: {len(t)} runs, {t['cpu'].sum() / 3600:.2f} CPU hours", "",
          f"Reference: {grid.ACCURACY_REFERENCE}; each setting varied alone. Shift: value minus the reference's at "
          f"the same state point, error bars combined; (n sigma) its significance.", ""]
    for (ps, i), g in t.groupby(["P_star", "I"]):
        md += [f"## P* = {ps:g}, I = {i:g}", ""]
        rows = []
        for r in g.sort_values(["setting", "value"]).itertuples():
            shift = lambda q: (f"{getattr(r, q + '_shift'):+.3g} ({getattr(r, q + '_significance'):.1f} sigma)"  # noqa: E731
                               if r.setting != "reference" else "")
            rows.append((r.setting, "" if r.value is None else f"{r.value:g}", _pm(r.mu_star, r.mu_star_error, 4),
                         shift("mu_star"), _pm(r.Phi, r.Phi_error, 4), shift("Phi"), _pm(r.z_c, r.z_c_error, 4),
                         shift("z_c"), f"{r.cpu_per_strain:.3g}", f"{r.cpu_for_target:.3g}"))
        md += _table(["setting", "value", "mu*", "shift", "Phi", "shift", "z_c", "shift", "CPU-s per strain",
                      f"CPU-s for {100 * TARGET:g}% on mu*"], rows)
        for name in grid.ACCURACY_SETTINGS:
            s = g[(g["setting"] == name) | (g["setting"] == "reference")]
            x = np.where(s["setting"] == "reference", grid.ACCURACY_REFERENCE[name], s["value"].astype(float))
            order = np.argsort(x)
            series = {q: (x[order], s[q].to_numpy()[order], s[f"{q}_error"].to_numpy()[order]) for q in ("mu_star", "Phi")}
            label = f"P{ps:g}-I{i:g}-{name}"
            md += _figure(figures.against_setting(series, name, os.path.join(out, f"{label}.png"), logx=name == "N"),
                          f"mu* and Phi against {name} at P* = {ps:g}, I = {i:g}")
    best = cheapest(t)
    md += [f"## Which setting gives {100 * TARGET:g}% on mu* at least cost", ""]
    md += _table(["P*", "I", "setting", "value", "CPU-s for the target", "shift of mu*"],
                 [(f"{r.P_star:g}", f"{r.I:g}", r.setting, "" if r.value is None else f"{r.value:g}",
                   f"{r.cpu_for_target:.3g}", "" if r.setting == "reference" else f"{r.mu_star_shift:+.3g}")
                  for r in best.itertuples()])
    md += ["Cost of the target: the transient (steady_from) plus the window that brings the run's error bar to 1% "
           "(window (error / (0.01 mu*))^2), at the run's CPU per unit strain; a setting qualifies when its shift of mu* from the reference is below 1% of mu* "
           "or within 2 error bars of zero.", ""]
    return write(out, md)
