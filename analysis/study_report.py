"""``python -m analysis study DIR``: the study's tables and figures from a folder of runs
(a sweep of ``yade_scripts/tables/study*.table``), laid out as Khamseh et al. (2015) lay
theirs, each value with its error bar and the CPU time behind it; with ``--diameter``,
``--surface-tension`` and ``--young`` the same results in geomechanics units.

This module lays the report out (``report.md``, ``study.csv``, PNG figures, written
through ``runfolder``); the numbers come from ``analysis.study`` (the same as the batch
report's), ``analysis.ages``, ``analysis.structure`` and ``analysis.geomechanics``.
"""
import math
import os

import numpy as np

from yade_scripts.core import collect, model, runfolder, units
from yade_scripts.core import study as grid

from . import ages, card_report, figures, geomechanics, liquid, replicas, structure, study
from .markdown import figure as _figure, hours as _hours, pm as _pm, table as _table, write
from .runs import load_run, read_snapshot, run_lifetimes, window_snapshots

AGE_FIT_STARTS = {"contact": (0.5, 1.0, 2.0), "bridge": (1.0, 2.0, 3.0)}  # MODEL.md's first, then later starts
MAX_SNAPSHOTS = 20  # per run, for z(D0): evenly spread over the window


def _label(ps):
    return f"P* = {ps:g}"


def _runs(path):
    table = collect.batch_table(path)
    if table.empty:
        raise FileNotFoundError(f"no run folders (*/params.json) under {path}")
    return table


def _overview(table, path):
    rows = []
    for fam, g in table.groupby("family"):
        rows.append((fam, len(g), int((g["status"] == "complete").sum()), int(g["mu_star"].notna().sum())
                     if "mu_star" in g else 0, _hours(g["cpu"].fillna(0).sum())))
    md = [f"# The study from `{os.path.basename(os.path.abspath(path))}`: {len(table)} runs, "
          f"{_hours(table['cpu'].fillna(0).sum())} CPU hours", ""]
    md += ["Runs by part of the study (`yade_scripts.core.study.family`):", ""]
    md += _table(["part", "runs", "complete", "with steady-state values", "CPU hours"], rows)
    bad = table[(table["status"] != "complete").to_numpy() | ~study.counted(table)]
    if len(bad):
        md += ["Runs not complete, or left out of the results (`analysis.study.left_out`):", ""]
        md += _table(["run", "status", "why"], [(r["run"], r["status"], study.why(r)) for _, r in bad.iterrows()])
    return md


def _fits(table, series, out):
    md = ["## Eq. 10 fits per P* (the study's Table I)", ""]
    rows = []
    for f in series:
        if f.friction is None:
            rows.append((_label(f.p_star), f"{f.points} ({f.runs})") + ("",) * 6 + (f.note, _hours(f.cpu)))
            continue
        rows.append((_label(f.p_star), f"{f.points} ({f.runs})", *(_pm(v, e, 3) for v, e in zip(f.friction.values, f.friction.errors)),
                     *(_pm(v, e, 4 if k == 0 else 3) for k, (v, e) in enumerate(zip(f.dilatancy.values, f.dilatancy.errors))),
                     f"{f.friction.p_value:.2g} / {f.dilatancy.p_value:.2g} ({f.friction.dof} dof)", _hours(f.cpu)))
    md += _table(["series", "state points (runs)", "mu_0", "c", "alpha", "Phi_0", "e", "nu", "fit p-values mu / Phi", "CPU hours"], rows)
    points = study.state_points(study.main_runs(table))
    widened = [f"{n} by {points.loc[points[f'{n}_scale'] > 1, f'{n}_scale'].iloc[0]:.2f}"
               for n in study.FIT_NAMES if f"{n}_scale" in points and (points[f"{n}_scale"] > 1).any()]
    md += ["Weighted least squares over the state points (`analysis.fits`), the replicas at each combined "
           "first (`analysis.study.state_points`): a point's error bar is the larger of its replicas' own "
           "errors and their scatter; a point run once has its own, widened by the replicated points' scale "
           "factor where their scatter shows the errors too small (`analysis.replicas.scale_lone`"
           + (f": {', '.join(widened)}" if widened else ": none needed") + "). A p-value below 0.05 says the form "
           "or the error bars do not fit.", ""]
    curves = study.fit_curves(points, series)
    for name, k, label in (("mu_star", 1, r"$\mu^*$"), ("Phi", 2, r"$\Phi$")):
        groups = {_label(ps): v for ps, v in study.series_by_p_star(points, name).items()}
        fitted = {_label(ps): (c[0], c[k]) for ps, c in curves.items()}
        if groups:
            md += _figure(figures.against_inertial_number(groups, label, os.path.join(out, f"{name}_of_I.png"), fitted),
                          f"{name} against I per P*, lines: Eq. 10")
    return md


def _critical(crit, out):
    md = ["## Critical states and the Mohr-Coulomb line (Eq. 1)", ""]
    md += _table(["P*", "sigma_22 a^2/F0", "|sigma_12| a^2/F0 = mu_0 P*"],
                 [(f"{p:g}", f"{s:g}", _pm(t, e, 3)) for p, s, t, e in zip(crit.p_star, crit.s22, crit.s12, crit.s12_error)])
    return md + mohr_coulomb(crit, out)


def mohr_coulomb(crit, out):
    """The Mohr-Coulomb line of ``study.critical_states`` with its verdict and figure, or why
    there is none: what both reports print."""
    if crit.line is None:
        return [f"*No line: {crit.note}; a line with a goodness-of-fit test needs {study.MOHR_COULOMB_MIN_STATES}.*", ""]
    mc = crit.line
    md = [f"c = {_pm(mc.cohesion, mc.cohesion_error, 3)} F0/a^2, mu_1 = {_pm(mc.friction, mc.friction_error, 3)}; "
          f"chi2 = {mc.chi2:.3g} for {mc.dof} degree(s) of freedom, p = {mc.p_value:.2g}: the line is "
          f"**{'acceptable' if mc.acceptable else 'rejected'}** (CPU behind it: {_hours(crit.cpu)} h).", ""]
    return md + _figure(figures.yield_locus(crit.s22, crit.s12, crit.s12_error, mc, os.path.join(out, "yield_locus.png")),
                        "Critical states in units of F0/a^2 and the Mohr-Coulomb line")


def _effective(rows):
    md = ["## Effective pressure (Eq. 16, 17)", ""]
    if not rows:
        return md + ["*Skipped: no wet main runs.*", ""]
    md += _table(["P*", "I", "beta = -sigma_22^cap/sigma_22", "Rumpf bounds", "(1 + beta) mu_0(inf)", "fitted mu_0(P*)"],
                 [(f"{r.p_star:g}", f"{r.inertial_number:g}", _pm(r.beta, r.beta_error, 3),
                   f"{r.rumpf_low:.3g} ... {r.rumpf_high:.3g}",
                   _pm(r.predicted, r.predicted_error, 3) if np.isfinite(r.predicted) else "no dry fit",
                   _pm(r.fitted, r.fitted_error, 3) if np.isfinite(r.fitted) else "no fit") for r in rows])
    return md + ["beta from the run at the smallest I of each P*; Eq. 17 predicts the wet mu_0 from the dry one.", ""]


def _volume(table):
    md = ["## Liquid content: saturation, coordination, Phi and mu* against V (P* = 0.436, I = 0.01)", ""]
    t = study.against_volume(table)
    if t.empty:
        return md + ["*Skipped: no runs at P* = 0.436, I = 0.01.*", ""]
    md += _table(["V/a^3", "S (Eq. 5)", "z", "z_c", "z_d", "Phi", "mu*", "CPU hours"],
                 [(f"{r.V:g}", _pm(r.S, r.S_error, 3), _pm(r.z, r.z_error, 3), f"{r.z_c:.3g}", f"{r.z_d:.3g}",
                   _pm(r.Phi, r.Phi_error, 4), _pm(r.mu_star, r.mu_star_error, 3), _hours(r.cpu))
                  for r in t.itertuples()])
    return md


def _with_snapshots(folder):
    """(run, snapshot index of its window), or (None, None) without either."""
    try:
        run = load_run(folder)
    except FileNotFoundError:
        return None, None
    idx = window_snapshots(run)
    return (run, idx) if idx is not None else (None, None)


def _z_at_rupture(folder, d0):
    """Mean z(D0) over (at most MAX_SNAPSHOTS of) the window's snapshots, or NaN."""
    run, idx = _with_snapshots(folder)
    if run is None:
        return np.nan
    idx = idx.iloc[np.unique(np.linspace(0, len(idx) - 1, MAX_SNAPSHOTS).astype(int))]
    n, z = int(run.params["N"]), []
    for _, r in idx.iterrows():
        grains, _, h = read_snapshot(run, r)
        gaps = structure.neighbour_gaps(grains[["x", "y", "z"]].to_numpy(), h, units.DIAMETER, d0)
        z.append(structure.neighbours_within(gaps, n, d0))
    return float(np.mean(z))


def _coordination(table, path):
    md = ["## Distant bridges at small and large I: z_d and z_d/(z(D0) - z_c)", ""]
    t = study.extreme_inertial_numbers(table)
    if t.empty:
        return md + ["*Skipped: no wet main runs.*", ""]
    rows = []
    for r in t.itertuples():
        d0 = model.rupture_distance(float(r.V))  # main runs: the default D0
        z_d0 = _z_at_rupture(os.path.join(path, r.run), d0)
        ratio = structure.distant_bridge_ratio(r.z_d, z_d0, r.z_c) if z_d0 > r.z_c else np.nan
        rows.append((f"{r.P_star:g}", f"{r.I:g}", _pm(r.z_c, r.z_c_error, 4), _pm(r.z_d, r.z_d_error, 3),
                     f"{z_d0:.4g}" if np.isfinite(z_d0) else "no snapshots", f"{ratio:.3g}" if np.isfinite(ratio) else "n/a",
                     _hours(r.cpu)))
    return md + _table(["P*", "I", "z_c", "z_d", "z(D0)", "z_d/(z(D0) - z_c)", "CPU hours"], rows)


def _ages(table, path):
    md = [f"## Contact and bridge ages at I = {grid.AGES_AT:g}", ""]
    t = study.main_runs(table)
    t = t[np.isclose(t["I"].astype(float), grid.AGES_AT)]
    rows, sensitivity = [], []
    for r in t.itertuples():
        run, idx = _with_snapshots(os.path.join(path, r.run))
        if run is None:
            continue
        found, _ = run_lifetimes(run) if run.endings is not None else ({}, False)
        kinds = ["contact"] + (["bridge"] if math.isfinite(r.P_star) else [])
        snap = {k: [] for k in kinds}
        for _, s in idx.iterrows():
            pairs = read_snapshot(run, s)[1]
            for k in kinds:
                snap[k].append(ages.ages(ages.alive_starts(pairs, k), float(s["time"]), float(s["shear_rate"])))
        for k in kinds:
            starts = AGE_FIT_STARTS[k]
            tails = [ages.age_tail(snap[k], x) for x in starts]
            life = found.get(k, (None,))[0]
            lt = [ages.exponential_tail(life, x) for x in starts] if life is not None and len(life.durations) else []
            rows.append((f"{r.P_star:g}", k, _pm(tails[0].tau0, tails[0].error, 3), f"{tails[0].mean:.3g}",
                         _pm(lt[0].tau0, lt[0].error, 3) if lt else "no endings",
                         f"{ages.mean_lifetime(life):.3g}" if lt else "", _hours(r.cpu)))
            sensitivity.append((f"{r.P_star:g}", k, *(f"{x:g}: {_pm(a.tau0, a.error, 3)}" for x, a in zip(starts, tails)),
                                *((f"{x:g}: {_pm(a.tau0, a.error, 3)}" for x, a in zip(starts, lt)) if lt else ("",) * 3)))
    if not rows:
        return md + [f"*Skipped: no main run at I = {grid.AGES_AT:g} with snapshots in its window.*", ""]
    md += _table(["P*", "pairs", "tau_0 gdot, pdf of ages in snapshots (the study's)", "mean age (strain)",
                  "tau_0 gdot, lifetimes (censored ML)", "mean lifetime (KM)", "CPU hours"], rows)
    md += ["The study's estimate fits an exponential to the pdf of the ages of the pairs present in snapshots "
           "beyond 0.5 strain (contacts) and 1 (bridges); error bars from the scatter between 4 blocks of "
           "snapshots. The lifetime estimate is the censored maximum likelihood of the exponential tail of "
           "completed lifetimes (`analysis.ages.exponential_tail`). Mean age and mean lifetime differ by design "
           "(a snapshot sees long-lived pairs more often).", ""]
    md += ["Sensitivity of tau_0 gdot to where the fit starts (start: value):", ""]
    md += _table(["P*", "pairs", "ages 1", "ages 2", "ages 3", "lifetimes 1", "lifetimes 2", "lifetimes 3"], sensitivity)
    return md


def _replicas(table):
    """State points run as several replicas (seeds): combined (``analysis.replicas``)."""
    runs = table[study.counted(table)]
    if "seed" not in runs or runs.empty:
        return []
    combined = replicas.combine_table(runs)
    combined = combined[combined["replicas"] > 1]
    if combined.empty:
        return []
    md = ["## Replicas", "", "State points run as independent chains from different packings, combined "
          "(`analysis.replicas`: weighted mean; error the larger of within- and between-replica; p of their "
          "chi-square), and which error each reports:", ""]
    names = ("mu_star", "Phi")
    rows = [(f"{r['P_star']:g}", f"{r['I']:g}", int(r["replicas"]),
             *(f"{_pm(r[n], r[f'{n}_error'])} ({r[f'{n}_within']:.2g} / {r[f'{n}_between']:.2g}; p {r[f'{n}_p']:.2g})"
               for n in names),
             "; ".join(f"{label}: {replicas.which_error(r[f'{n}_within'], r[f'{n}_between'], r[f'{n}_p'], r[f'{n}_bare'])}"
                       for n, label in zip(names, ("mu*", "Phi"))),
             _hours(r["cpu"])) for _, r in combined.iterrows()]
    return md + _table(["P*", "I", "replicas", "mu* (within / between; p)", "Phi (within / between; p)", "error reported",
                        "CPU hours"], rows)


def _variants(table):
    md = ["## Variants against the standard model at the same state point", ""]
    main = study.main_runs(table)
    rows = []
    for r in table[(table["family"] != "main") & table["mu_star"].notna()].sort_values(["family", "P_star", "I"]).itertuples():
        ref = main[np.isclose(main["P_star"].astype(float), r.P_star) & np.isclose(main["I"].astype(float), r.I)]
        d = (lambda n: f"{getattr(r, n) - ref[n].iloc[0]:+.3g}" if len(ref) else "")  # noqa: E731
        rows.append((r.run, r.family, f"{r.P_star:g}", f"{r.I:g}", _pm(r.mu_star, r.mu_star_error, 3), d("mu_star"),
                     _pm(r.Phi, r.Phi_error, 4), d("Phi"), f"{r.z_c + r.z_d:.3g}", _hours(r.cpu)))
    if not rows:
        return md + ["*No variant runs.*", ""]
    return md + _table(["run", "variant", "P*", "I", "mu*", "minus main", "Phi", "minus main", "z", "CPU hours"], rows)


def _geomechanics(table, series, crit, material, out):
    m = material
    md = [f"## In geomechanics units: a = {m.diameter * 1e3:g} mm, Gamma = {m.surface_tension:g} N/m, "
          f"E = {m.young / 1e9:g} GPa, nu = {m.poisson:g}", ""]
    unit = geomechanics.stress_unit(m)
    md += [f"Stress unit F0/a^2 = pi Gamma/a = {unit / 1e3:.4g} kPa.", ""]
    rows = []
    for f in series:
        if not math.isfinite(f.p_star):
            dry = geomechanics.stress_at_stiffness(grid.KAPPA, m)
            rows.append((_label(f.p_star), f"{dry / 1e3:.4g} (dry: where these grains have the runs' kappa)",
                         f"{grid.KAPPA:g}", _angle(f)))
            continue
        s22 = geomechanics.normal_stress(f.p_star, m)
        rows.append((_label(f.p_star), f"{s22 / 1e3:.4g}", f"{geomechanics.stiffness_number(f.p_star, m):.3g}", _angle(f)))
    md += _table(["series", "sigma_22 (kPa)", "kappa of these grains there (runs: 8400)", "arctan mu_0 (deg)"], rows)
    if crit.line is not None:
        mc = crit.line
        apex = mc.cohesion / mc.friction
        md += [f"Mohr-Coulomb: c = {_pm(mc.cohesion * unit / 1e3, mc.cohesion_error * unit / 1e3, 3)} kPa, "
               f"friction angle arctan mu_1 = {_pm(geomechanics.friction_angle(mc.friction), math.degrees(mc.friction_error / (1 + mc.friction**2)), 3)} deg; "
               f"apex of the line (tensile strength in simple shear) c/mu_1 = {apex * unit / 1e3:.3g} kPa.", ""]
    runs = study.main_runs(table)
    wet = runs[np.isfinite(runs["P_star"].astype(float))]
    if len(wet):
        crit_runs = wet.loc[wet.groupby("P_star")["I"].idxmin()]
        rows, pq = [], []
        for r in crit_runs.itertuples():
            s22 = geomechanics.normal_stress(r.P_star, m)
            s11, s33 = (1 + r.N1) * s22, (1 - r.N2) * s22
            p, q = geomechanics.p_q(s11, s22, s33, r.mu_star * s22)
            z = r.z_c + r.z_d
            pq.append((float(p), float(q), _label(r.P_star)))
            rows.append((_label(r.P_star), f"{r.I:g}", f"{p / 1e3:.4g}", f"{q / 1e3:.4g}",
                         f"{geomechanics.rumpf_tensile_strength(r.Phi, z, m) / 1e3:.3g}",
                         f"{100 * geomechanics.water_content(z, r.V, m):.3g}",
                         f"{liquid.saturation(z, r.Phi, r.V):.3g}"))
        md += _table(["series (smallest I)", "I", "p (kPa)", "q (kPa)", "Rumpf tensile strength (kPa)",
                      "water content w (%)", "saturation S"], rows)
        md += [f"Water content for grains of density {m.grain_density:g} and a liquid of density "
               f"{m.liquid_density:g} kg/m^3; Rumpf: Phi z F0/(pi a^2), beside the Mohr-Coulomb apex above.", ""]
        md += _figure(figures.pq_plane(pq, os.path.join(out, "p_q.png")), "Critical states in the (p, q) plane, kPa")
    return md


def _angle(f):
    if f.friction is None:
        return "no fit"
    mu, e = f.friction.values[0], f.friction.errors[0]
    return _pm(geomechanics.friction_angle(mu), math.degrees(e / (1 + mu**2)), 3)


def study_report(path, out=None, material=None, min_p_star=study.MOHR_COULOMB_MIN_P_STAR, card=None, data=None):
    """Write ``report.md`` (and ``study.csv``, the figures) for the study folder ``path``;
    ``material`` (a ``geomechanics.Material``) adds the section in physical units;
    ``min_p_star`` is the Mohr-Coulomb line's bound (``study.critical_states``); ``card``
    (a ``core.card.Card``; default the folder's own, ``card_report.find_card``) the section
    in the card's units, with ``data`` (``card_results.LabData``) beside it."""
    table = _runs(path)
    out = out or os.path.join(path, runfolder.REPORT_DIR)
    os.makedirs(out, exist_ok=True)
    runfolder.write_csv(os.path.join(out, "study.csv"), table)
    series = study.constitutive_fits(table)
    crit = study.critical_states(series, min_p_star)
    md = _overview(table, path) + _fits(table, series, out) + _critical(crit, out)
    md += _effective(study.effective_pressure(table, series)) + _volume(table) + _coordination(table, path)
    md += _ages(table, path) + _variants(table) + _replicas(table)
    if material is not None:
        md += _geomechanics(table, series, crit, material, out)
    md += card_report.section(table, path, out, card, data, min_p_star)  # in a material card's units
    return write(out, md)
