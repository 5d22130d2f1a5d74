"""Markdown reports with tables and PNG figures, from a run folder or a batch folder.

This module lays reports out: it reads a run through ``analysis.runs`` (and so
``runfolder``), calls the measurement functions, and writes ``report.md`` and its figures
through ``runfolder`` (by default into the run's ``report/``). A batch folder's numbers (Eq.
10 fits, the Mohr-Coulomb line, Eq. 17) come from ``analysis.study``, the same as the study
report's. A missing input skips its section with a note. Units: lengths in grain
diameters a, stresses in units of the imposed sigma_22 = P, forces in a^2 P (so F0 = 1/P*),
ages and lifetimes in strain.
"""
import math
import os

import numpy as np
import pandas as pd

from yade_scripts.core import collect, model, runfolder, steady, summary, units
from yade_scripts.core.blocking import MIN_RECORDS, blocking
from yade_scripts.core.registry import STRESS_PARTS

from . import ages, card_report, clusters, figures, liquid, profiles, stress, structure, study, study_report
from .markdown import figure as _figure, pm as _pm, table as _table, write
from .runs import averaging_start as _start, is_wet, load_run, read_snapshot, run_lifetimes, window_snapshots

CLUSTER_THRESHOLDS = np.concatenate([[0.0], np.geomspace(0.01, 10, 25)])


# ---- run sections ----------------------------------------------------------------------
def _parameters(run, out, ctx):
    p = run.params
    names = ["N", "I", "P_star", "V", "D0", "kappa", "mu", "hysteresis", "force_model", "damping", "seed", "strain"]
    rows = [(n, p.get(n) if n != "D0" else f"{p['rupture_distance']:.4g}") for n in names]
    md = ["## Parameters", ""] + _table(["parameter", "value"], rows)
    ts = run.ts
    md += [f"Recorded: {len(ts)} rows to strain {ts['strain'].iloc[-1]:.3g}, {int(ts['iter'].iloc[-1])} steps, "
           f"{ts['wall'].iloc[-1]:.0f} s wall-clock, {ts['cpu'].iloc[-1]:.0f} s CPU. Units: {p.get('units', '')}.", ""]
    changes = (run.summary or {}).get("changes", [])
    if changes:
        md += ["**Parameters changed mid-run** (this report uses the values above throughout): "
               + "; ".join(f"{c['name']} = {c['value']} from strain {c['strain']:.3g}" for c in changes) + ".", ""]
    return md


def _steady(run, out, ctx):
    ts, start = run.ts, _start(run)
    md = ["## Steady state", ""]
    if (ts["strain"] >= start).sum() < MIN_RECORDS:
        return md + [f"*Skipped: fewer than {MIN_RECORDS} records after strain {start:g}.*", ""]
    s, cost = summary.steady_summary(ts, start, out)  # the numbers and figures of the run's summary.json
    ctx["summary"] = s
    d = steady.derived_series(ts)
    detected = max(steady.steady_start(ts["strain"], d[n]) for n in ("mu_star", "Phi")) if len(ts) >= 20 else math.nan
    v = s["values"]
    md += [f"Averaged over strain {s['window'][0]:.3g} to {s['window'][1]:.3g} ({s['window'][2]} records); "
           f"MSER-5 on mu* and Phi puts the end of the transient at strain {detected:.3g}"
           + (" (later than the window's start: lengthen the run or move `steady_from`)."
              if detected > start + steady.record_spacing(ts["strain"]) / 2 else "."),
           ""]
    names = [("mu_star", "mu* = abs(s12)/s22"), ("Phi", "Phi"), ("N1", "N1/P"), ("N2", "N2/P"), ("z_c", "z_c"),
             ("z_d", "z_d"), ("Delta", "Delta (Eq. 8, grains binned by centre)"), ("err22", "sigma_22/P - 1 (the feedback's error)")]
    md += _table(["quantity", "mean ± blocking error"],
                 [(label, _pm(v[n].mean, v[n].error, converged=v[n].converged)) for n, label in names if n in v])
    md += ["(no plateau): the blocking of that series reached no plateau (Lee et al. 2011 criterion), so its "
           "error bar is a lower bound; a longer window is needed.", ""]
    md += [f"Homogeneous flow (Delta <= {profiles.HOMOGENEOUS_DELTA}): **{s['homogeneous']}**.", ""]
    md += _figure(os.path.join(out, "timeseries.png"), "mu*, Phi and the sigma_22 error against strain; "
                  "grey: averaging window")
    w = d[ts["strain"] >= start]
    curves = {n: blocking(w[n].to_numpy()) for n in ("mu_star", "Phi") if len(w) >= MIN_RECORDS}
    md += _figure(figures.blocking_curves(curves, os.path.join(out, "blocking.png")),
                  "Blocking analysis (Flyvbjerg-Petersen): filled, the level the plateau criterion of "
                  "Lee et al. (2011) picks for the error bar")
    md += ["### Error against run time", ""]
    mark = lambda e, ok: f"{e:.2g}" + ("" if ok else " (no plateau)")  # noqa: E731
    md += _table(["strain", "CPU of the window (s)", "rel. error mu* (predicted)", "rel. error Phi (predicted)"],
                 [(f"{r.strain:.3g}", f"{r.window_cpu:.0f}", f"{mark(r.mu_star_error, r.mu_star_converged)} "
                   f"({r.mu_star_predicted:.2g})", f"{mark(r.Phi_error, r.Phi_converged)} ({r.Phi_predicted:.2g})")
                  for r in cost.itertuples()])
    tau = {n: v[n].tau_int for n in ("mu_star", "Phi")}
    need = s["targets"]
    md += [f"Integrated autocorrelation times over the window: mu* {tau['mu_star']:.3g}, Phi {tau['Phi']:.3g} "
           f"(strain); predicted error sigma sqrt(2 tau_int / n). At this state point "
           + " and ".join(f"{100 * t['target']:g}% on {n} needs an averaging window of {t['strain']:.3g} strain, "
                          f"{t['cpu']:.3g} CPU-s" for n, t in need.items()) + ".", ""]
    md += _figure(os.path.join(out, "cost.png"), "Relative error bars of growing windows against their CPU time: "
                  "blocking (open: no plateau) and the tau_int prediction")
    return md


def _partitions(run, out, ctx):
    md = ["## Stress partitions (Eq. 13, 14, kinetic part)", ""]
    if "summary" not in ctx:
        return md + ["*Skipped: no steady-state window.*", ""]
    v = ctx["summary"]["values"]
    parts = [p for p in STRESS_PARTS if f"{p}_22" in v]
    if not parts:  # reference data (core.reference) keep the total stress only
        return md + ["*Skipped: the time series holds no stress parts.*", ""]
    md += _table(["part", "share of sigma_22", "share of sigma_12"],
                 [(p, _pm(v[f"{p}_22"].mean, v[f"{p}_22"].error, 3), _pm(v[f"{p}_12"].mean, v[f"{p}_12"].error, 3))
                  for p in parts])
    md += ["contact + distant + kinetic = 1 and capillary + elastic + viscous + tangential + kinetic = 1.", ""]
    md += _figure(figures.bars({p: v[f"{p}_22"].mean for p in parts}, {p: v[f"{p}_22"].error for p in parts},
                               r"share of $\sigma_{22}$", os.path.join(out, "partitions.png")),
                  "Stress parts as fractions of sigma_22")
    if is_wet(run):
        ps = float(run.params["P_star"])
        beta = -v["capillary_22"].mean
        low, high = stress.rumpf_bounds(v["Phi"].mean, v["z_c"].mean, v["z_c"].mean + v["z_d"].mean, ps)
        md += [f"beta = -sigma_22^cap/sigma_22 = {_pm(beta, v['capillary_22'].error, 3)}; Rumpf bounds (Eq. 16): "
               f"{low:.3g} <= beta <= {high:.3g} ({'inside' if low <= beta <= high else 'outside'}).", ""]
    return md


def _liquid(run, out, ctx):
    p = run.params
    md = ["## Liquid", ""]
    if not is_wet(run) or "summary" not in ctx:
        return md + ["*Skipped: dry grains or no steady state.*", ""]
    v = ctx["summary"]["values"]
    z = v["z_c"].mean + v["z_d"].mean  # with hysteresis every contact holds a bridge
    sat = liquid.saturation(z, v["Phi"].mean, p["V"])
    return md + [f"Saturation (Eq. 5): S = {sat:.3g} with z = {z:.3g} bridges per grain. "
                 f"{liquid.pendular_check(p['V']).note}.", ""]


def _standard_error(samples):
    """Standard error of the mean over the first axis (None with fewer than 2 samples)."""
    return np.nanstd(samples, axis=0, ddof=1) / np.sqrt(len(samples)) if len(samples) > 1 else None


def _snapshot_section(title, run):
    """The section's heading and the snapshots of the averaging window (None: a skip note)."""
    idx = window_snapshots(run)
    md = [f"## {title}", ""]
    if idx is None:
        md += ["*Skipped: no snapshots in the averaging window (set `snapshot_every`).*", ""]
    return md, idx


def mean_fabrics(snapshot_fabrics):
    """Fabric tensors of contacts and of distant bridges (``structure.pair_fabrics`` of each
    snapshot) averaged over snapshots, with the standard error of F12 between them:
    ``{kind: (tensor, f12_error)}``."""
    tensors = {"contact": [], "distant": []}
    for fabrics in snapshot_fabrics:
        for kind, f in fabrics.items():
            if f.count:
                tensors[kind].append(f.tensor)
    out = {}
    for k, t in tensors.items():
        if t:
            err = _standard_error([x[0, 1] for x in t])
            out[k] = (np.mean(t, axis=0), np.nan if err is None else float(err))
    return out


def _structure(run, out, ctx):
    md, idx = _snapshot_section("Structure: coordination, pressure check, fabric", run)
    if idx is None:
        return md
    n, wet = int(run.params["N"]), is_wet(run)
    d0 = run.params["rupture_distance"] if wet else None
    rows, zh, fabrics = [], [], []
    h_grid = np.linspace(0, 2 * d0 if wet else 0.1, 41)
    for _, r in idx.iterrows():
        grains, pairs, h = read_snapshot(run, r)
        vol = abs(np.linalg.det(h))
        c, pc = structure.coordination(pairs, n), stress.pressure_check(pairs, n, vol, units.DIAMETER)
        rows.append(dict(z_c=c.z_c, z_d=c.z_d, rattlers=structure.rattler_fraction(pairs, n), direct=pc.direct,
                         predicted=pc.predicted, distant_term=pc.distant))
        fabrics.append(structure.pair_fabrics(pairs))
        gaps = structure.neighbour_gaps(grains[["x", "y", "z"]].to_numpy(), h, units.DIAMETER, h_grid[-1])
        zh.append(structure.neighbours_within(gaps, n, h_grid))
    t = pd.DataFrame(rows)
    z_curve = np.mean(zh, axis=0)
    rows = [("z_c", f"{t.z_c.mean():.4g}"), ("z_d", f"{t.z_d.mean():.4g}")]
    if wet:
        z_d0 = float(np.interp(d0, h_grid, z_curve))
        ratio = structure.distant_bridge_ratio(t.z_d.mean(), z_d0, t.z_c.mean()) if z_d0 > t.z_c.mean() else np.nan
        rows += [("z(D0) (neighbours at gap <= D0)", f"{z_d0:.4g}"), ("z_d / (z(D0) - z_c)", f"{ratio:.3g}")]
    rows += [("rattler fraction", f"{t.rattlers.mean():.3g}"),
             ("pressure of the pairs, trace/3 (units of P)", f"{t.direct.mean():.4g}"),
             ("Eq. 12 prediction (distant-bridge term)", f"{t.predicted.mean():.4g} ({t.distant_term.mean():.3g})")]
    md += _table(["quantity", f"mean over {len(t)} snapshots"], rows)
    md += _figure(figures.curve(h_grid, z_curve, r"gap $h/a$", r"$z(h)$", os.path.join(out, "z_of_h.png"),
                                marks=[("$D_0$", d0)] if wet else ()),
                  "Neighbours per grain closer than h (z(0) = z_c)")
    rows = [(kind, f"{f[0, 0]:.3f}", f"{f[1, 1]:.3f}", f"{f[2, 2]:.3f}", _pm(f[0, 1], e, 3))
            for kind, (f, e) in mean_fabrics(fabrics).items()]
    md += ["### Fabric (Eq. 20)", ""] + _table(["pairs", "F11", "F22", "F33", "F12"], rows)
    return md


def _forces(run, out, ctx):
    md, idx = _snapshot_section("Force distributions", run)
    if idx is None:
        return md
    pooled = {}
    for _, r in idx.iterrows():
        for k, f in structure.normal_forces(read_snapshot(run, r)[1]).items():
            pooled.setdefault(k, []).append(f)
    pooled = {k: np.concatenate(v) for k, v in pooled.items()}
    mean_all = pooled["all"].mean()
    dists = {k: structure.force_distribution(pooled[k], scale=mean_all, bins=40) for k in ("contact", "distant",
                                                                                           "elastic") if len(pooled[k])}
    md += [f"<F_N> = {mean_all:.4g} a^2 P over {len(pooled['all'])} pair forces (positive repulsive).", ""]
    md += _figure(figures.distributions(dists, r"$F_N/\langle F_N\rangle$", os.path.join(out, "forces_mean.png")),
                  "Normal forces over their mean: contacts, distant bridges, elastic forces of contacts")
    if is_wet(run):
        ps = float(run.params["P_star"])
        f0 = model.tensile_strength(units.surface_tension(ps), units.DIAMETER)  # 1/P* in a^2 P
        dists = {k: structure.force_distribution(pooled[k], scale=f0, bins=40) for k in ("contact", "distant")
                 if len(pooled[k])}
        md += _figure(figures.distributions(dists, r"$F_N/F_0$", os.path.join(out, "forces_f0.png")),
                      "Normal forces over the capillary strength F0 (-1: a bridge at contact)")
    return md


def _profiles(run, out, ctx):
    md, idx = _snapshot_section("Velocity and solid-fraction profiles", run)
    if idx is None:
        return md
    vel, phi, deltas = [], [], []
    for _, r in idx.iterrows():
        grains, _, h = read_snapshot(run, r)
        l2, gdot = h[1, 1], r["shear_rate"]
        area = np.linalg.norm(np.cross(h[:, 0], h[:, 2]))
        u = profiles.velocity_profile(grains["y"], grains["vx"], gdot, units.RADIUS, l2)
        vel.append(u.values / (gdot * l2))
        phi.append(profiles.solid_fraction_profile(grains["y"], units.RADIUS, l2, area).values)
        deltas.append(profiles.deviation_from_linear(u.values, gdot * l2))
    x = u.centres / l2
    mean_u = np.nanmean(vel, axis=0)
    mean_u -= np.nanmean(mean_u)  # a uniform drift of the assembly is no part of the profile
    delta = profiles.deviation_from_linear(mean_u, 1.0)
    homogeneous = profiles.is_homogeneous(delta)
    md += [f"Delta_vol (Eq. 8 on the volume-weighted profile; the time series' Delta bins grain centres) of the "
           f"profile averaged over {len(vel)} snapshots: {delta:.3g} (single snapshots: mean "
           f"{np.mean(deltas):.3g}); homogeneous: **{homogeneous}**"
           + ("." if homogeneous else f"; a band holding all the shear would be "
              f"{profiles.band_thickness(min(delta, 1.0), 1.0):.2f} L2 thick."), ""]
    md += _figure(figures.profiles(x, mean_u + x - 0.5, np.nanmean(phi, axis=0), os.path.join(out, "profiles.png"),
                                   _standard_error(vel), _standard_error(phi)),
                  "Mean velocity and solid fraction in slices of 0.01 L2 (grain volumes split exactly)")
    return md


def _ages(run, out, ctx):
    md = ["## Contact and bridge lifetimes", ""]
    if run.endings is None:
        return md + ["*Skipped: no endings log (set `endings`).*", ""]
    found, snapshot = run_lifetimes(run)
    rows, curves = [], {}
    for kind, (life, now_ages) in found.items():
        if len(life.durations) == 0:
            continue
        tail = ages.exponential_tail(life, ages.TAIL_FROM[kind])
        curves[kind] = (ages.kaplan_meier(life), tail)
        rows.append((kind, int(life.observed.sum()), int((~life.observed).sum()), f"{ages.mean_lifetime(life):.3g}",
                     _pm(tail.tau0, tail.error, 3), f"{now_ages.mean():.3g}" if len(now_ages) else "n/a"))
    if not snapshot:
        md += ["*No snapshot: pairs alive at the end are not counted (lifetimes biased short).*", ""]
    md += _table(["kind", "ended", "alive (censored)", "mean lifetime (KM, strain)", "tail tau0 gdot",
                  "mean age now (strain)"], rows)
    if curves:
        md += _figure(figures.survival(curves, os.path.join(out, "lifetimes.png")),
                      "Survival of contacts and bridges born in the window (Kaplan-Meier, censored pairs kept)")
    return md


def _clusters(run, out, ctx):
    md, idx = _snapshot_section("Clusters of old bridges (Eq. 19)", run)
    if idx is None:
        return md
    if not is_wet(run):
        return md + ["*Skipped: dry grains.*", ""]
    n, sizes = int(run.params["N"]), []
    for _, r in idx.iterrows():
        pairs = read_snapshot(run, r)[1]
        b = pairs[pairs["bridge"] == 1]
        age = (r["time"] - b["bridge_start"].to_numpy()) * r["shear_rate"]
        sizes.append(clusters.size_against_age(b["id1"], b["id2"], age, n, CLUSTER_THRESHOLDS).sizes)
    s = np.array(sizes)
    err = _standard_error(s)
    md += _figure(figures.curve(CLUSTER_THRESHOLDS[1:], s.mean(axis=0)[1:], r"$\tau_{cl}\dot\gamma$",
                                r"$\langle S\rangle_m$", os.path.join(out, "clusters.png"),
                                yerr=None if err is None else err[1:], logx=True, logy=True),
                  "Mass-averaged size of clusters joined by bridges older than tau_cl")
    md += [f"All bridges (tau_cl = 0): <S>_m = {s.mean(axis=0)[0]:.4g} of N = {n}.", ""]
    return md


RUN_SECTIONS = (_parameters, _steady, _partitions, _liquid, _structure, _forces, _profiles, _ages, _clusters)


def run_report(path, out=None):
    """Write ``report.md`` and its figures for one run folder (default: ``<run>/report``)."""
    run = load_run(path)
    out = out or run.folder.report_dir()
    os.makedirs(out, exist_ok=True)
    md, ctx = [f"# Simple shear run `{os.path.basename(os.path.abspath(path))}`", ""], {}
    for section in RUN_SECTIONS:
        md += section(run, out, ctx)
    return write(out, md)


# ---- batch -----------------------------------------------------------------------------
def _label(ps):
    return f"P* = {ps:g}"


def _labelled(by_p_star):
    return {_label(ps): v for ps, v in by_p_star.items()}


def _fit_section(series):
    md, rows = ["## Constitutive fits (Eq. 10)", "",
                "Main runs only (`analysis.study.main_runs`); variants are left out of every fit. Fitted to "
                "the state points, replicas combined (`analysis.study.state_points`).", ""], []
    for f in series:
        if f.friction is None:
            rows.append((_label(f.p_star), f.note, "", ""))
            continue
        rows.append((_label(f.p_star), ", ".join(_pm(v, e, 3) for v, e in zip(f.friction.values, f.friction.errors)),
                     ", ".join(_pm(v, e, 3) for v, e in zip(f.dilatancy.values, f.dilatancy.errors)),
                     f"{f.friction.p_value:.2g} / {f.dilatancy.p_value:.2g}"))
    return md + _table(["series", "mu_0, c, alpha", "Phi_0, e, nu", "fit p-values"], rows)


def batch_report(path, out=None, min_p_star=study.MOHR_COULOMB_MIN_P_STAR, card=None, data=None):
    """Write ``report.md`` for a batch folder (one run per sub-folder): the table of runs,
    mu*(I), Phi(I) per P* with the fits of Eq. 10, N1, N2, coordination, stress parts,
    the yield locus with its Mohr-Coulomb line and the effective-pressure test of Eq. 17,
    all from ``analysis.study`` (its rules: main runs, the line through the fits of
    ``P* >= min_p_star``)."""
    table = collect.batch_table(path)
    if table.empty:
        raise FileNotFoundError(f"no */summary.json under {path}")
    out = out or os.path.join(path, runfolder.REPORT_DIR)
    os.makedirs(out, exist_ok=True)
    everything, unusable, table = table, study.left_out(table), table[study.counted(table)]
    table = _with_fabrics(table.sort_values(["P_star", "I"]).reset_index(drop=True), path)
    runfolder.write_csv(os.path.join(out, "runs.csv"), table)
    cols = ["run", "N", "I", "P_star", "V", "mu_star", "mu_star_error", "Phi", "Phi_error", "z_c", "z_d", "wall"]
    md = [f"# Batch `{os.path.basename(os.path.abspath(path))}`: {len(table)} runs", ""]
    md += _table(cols, [tuple(f"{v:.4g}" if isinstance(v, float) else v for v in r)
                        for r in table[cols].itertuples(index=False)])
    if len(unusable):
        md += [f"**{len(unusable)} run(s) left out of the fits** (no steady-state values, or not a steady "
               "homogeneous flow: `analysis.study.left_out`):", ""]
        md += _table(["run", "I", "P_star", "status", "why"],
                     [(r["run"], r["I"], r["P_star"], r.get("status"), r["why"]) for _, r in unusable.iterrows()])
    runs = study.main_runs(table)
    series = study.fits_by_p_star(runs)
    md += _fit_section(series)
    points = study.state_points(runs)  # what the fits saw: replicas combined
    curves = study.fit_curves(points, series)
    fitted = {"mu": {_label(ps): (g, mu) for ps, (g, mu, _) in curves.items()},
              "phi": {_label(ps): (g, phi) for ps, (g, _, phi) in curves.items()}}
    for name, label, key in (("mu_star", r"$\mu^*$", "mu"), ("Phi", r"$\Phi$", "phi"), ("N1", r"$N_1/P$", None),
                             ("N2", r"$N_2/P$", None), ("z_c", r"$z_c$", None), ("z_d", r"$z_d$", None),
                             ("capillary_22", r"$\sigma_{22}^{cap}/\sigma_{22}$", None),
                             ("kinetic_22", r"$\sigma_{22}^{kin}/\sigma_{22}$", None),
                             ("F12_contact", r"$F_{12}$ of contacts", None),
                             ("F12_distant", r"$F_{12}$ of distant bridges", None)):
        source = points if key else runs
        if name in source and source[name].notna().any():
            f = figures.against_inertial_number(_labelled(study.series_by_p_star(source, name)), ylabel=label,
                                                path=os.path.join(out, f"{name}_vs_I.png"),
                                                fitted=fitted.get(key) if key else None)
            md += _figure(f, f"{name} against I, one series per P*" + (" (lines: Eq. 10 fits)" if key else ""))
    md += _critical_states(study.critical_states(series, min_p_star), study.effective_pressure(table, series), out)
    md += card_report.section(everything, path, out, card, data, min_p_star)  # it takes the runs that count
    return write(out, md)


def _with_fabrics(table, path):
    """F12 of contacts and distant bridges (and errors) for the runs that took snapshots."""
    for kind in ("contact", "distant"):
        table[f"F12_{kind}"] = table[f"F12_{kind}_error"] = np.nan
    for k, name in table["run"].items():
        folder = os.path.join(path, name)
        if runfolder.RunFolder(folder).timeseries_file() is None:
            continue
        run = load_run(folder)
        idx = window_snapshots(run)
        if idx is None:
            continue
        snapshots = (structure.pair_fabrics(read_snapshot(run, r)[1]) for _, r in idx.iterrows())
        for kind, (f, e) in mean_fabrics(snapshots).items():
            table.loc[k, f"F12_{kind}"], table.loc[k, f"F12_{kind}_error"] = f[0, 1], e
    return table


def _critical_states(crit, effective, out):
    """Yield locus in units of F0/a^2 (sigma_22 = P*, |sigma_12| = mu_0 P*) with the
    Mohr-Coulomb line, and Eq. 17 (``analysis.study``)."""
    md = ["## Yield locus and effective pressure", ""]
    if crit.line is not None:
        md += [f"Mohr-Coulomb (Eq. 1) through {crit.note}:", ""]
    md += study_report.mohr_coulomb(crit, out)
    if effective:
        md += ["Effective pressure (Eq. 17): mu_0*(P*) against (1 + beta) mu_0*(inf), beta at the smallest I:", ""]
        md += _table(["series", "beta", "(1 + beta) mu_0(inf)", "fitted mu_0(P*)"],
                     [(_label(r.p_star), _pm(r.beta, r.beta_error, 3),
                       _pm(r.predicted, r.predicted_error, 3) if np.isfinite(r.predicted) else "no dry fit",
                       _pm(r.fitted, r.fitted_error, 3) if np.isfinite(r.fitted) else "no fit") for r in effective])
    return md


def report(path, out=None, min_p_star=study.MOHR_COULOMB_MIN_P_STAR, card=None, data=None):
    """A run folder (has ``timeseries.csv``) or a batch folder (sub-folders with summaries)."""
    if runfolder.RunFolder(path).timeseries_file() is not None:
        return run_report(path, out)
    return batch_report(path, out, min_p_star, card, data)
