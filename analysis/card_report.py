"""The report's section in a material card's units (``analysis.card_results``), and where
a folder's card is found: ``DIR/card.toml``, else the first run folder's (the sweep stores
it in each)."""
import os

from yade_scripts.core import card as cards
from yade_scripts.core import collect

from . import card_results as cr
from . import figures, geomechanics, study
from .markdown import figure as _figure, pm as _pm, table as _table

VARIABLES = {"simple shear": (r"$\sigma_n = \sigma_{22}$ (kPa)", r"$\tau = \sigma_{12}$ (kPa)"),
             "Mohr circles": (r"$(\sigma_1 + \sigma_3)/2$ (kPa)", r"$(\sigma_1 - \sigma_3)/2$ (kPa)")}


def find_card(path):
    """The card of a sweep or run folder, or None."""
    for folder in [path] + sorted(collect.run_folders(path)):
        f = os.path.join(folder, cards.CARD_FILE)
        if os.path.exists(f):
            return cards.load(f)
    return None


def section(table, path, out, card=None, data=None, min_p_star=study.MOHR_COULOMB_MIN_P_STAR):
    """The card section of a report on ``path`` (``card_section``), with ``card`` or the
    folder's own; [] when there is none. Only the runs that count (``study.counted``: not
    unsteady or localised) enter it; the card's runs left out are listed with why."""
    card = card or find_card(path)
    if card is None:
        return []
    mine = table[table["run"].isin(list(card.run_stresses()))]
    gone = study.left_out(mine)
    md = card_section(table[study.counted(table)], card, out, data, min_p_star)
    if len(gone):
        md += ["Card runs left out (`analysis.study.left_out`): "
               + "; ".join(f"{r['run']} ({r['why'] or r['status']})" for _, r in gone.iterrows()) + ".", ""]
    return md


def _line(s):
    return (f"c = {_pm(s.cohesion / 1e3, s.cohesion_error / 1e3, 3)} kPa, phi = {_pm(s.angle, s.angle_error, 3)} deg "
            f"(chi2/dof = {s.fit.chi2:.3g}/{s.fit.dof})")


def card_section(table, card, out, data=None, min_p_star=study.MOHR_COULOMB_MIN_P_STAR):
    """Markdown lines: strength against normal stress in kPa, the friction angle and cohesion
    by both criteria, the p-q plane, the liquid each run ended with, the Rumpf strength;
    with ``data`` (``card_results.LabData``) the user's points and line beside them. The
    strength lines follow the Mohr-Coulomb line's rule (``study.critical_states``): runs at
    a finite P* below ``min_p_star`` are shown but left out of the lines."""
    md = ["## In the card's units", "", f"{card.rate_note}; {cards.policy_note(card)}.", ""]
    if card.inertial_number is None:  # a chain per stress: Eq. 10's limit mu_0 stands for it
        limits, why = cr.quasistatic_limits(table, card)
        md += ["Quasistatic card: sigma_12 = mu_0 sigma_22 with Eq. 10's mu_0 of each stress's chain (I = 0 "
               "below); N1, N2, Phi and z of its lowest-I run."
               + "".join(f" {run}'s stress left out: {w}." for run, w in why.items()), ""]
        st = cr.stresses(limits, card) if len(limits) else limits
    else:
        st = cr.stresses(table, card)
    if st.empty:
        return md + ["No run of this folder is one of the card's (or, quasistatic, none with a fit).", ""]
    liquid = cr.ended_liquid(table, card).set_index("run")
    mat = geomechanics.Material(card.diameter, card.surface_tension or 1.0, card.young, card.poisson,
                                card.grain_density, card.liquid_density)
    rows, pq = [], []
    for r in st.itertuples():
        p, q = geomechanics.p_q(r.s11, r.s22, r.s33, r.s12)
        pq.append((float(p), float(q), r.run))
        lq = liquid.loc[r.run]
        rumpf = geomechanics.rumpf_tensile_strength(float(table.loc[table["run"] == r.run, "Phi"].iloc[0]), lq.z, mat)
        rows.append((r.run, f"{r.I:g}", f"{r.s22 / 1e3:.4g}", _pm(r.s12 / 1e3, r.s12_error / 1e3, 3),
                     f"{float(p) / 1e3:.4g}", f"{float(q) / 1e3:.4g}", f"{r.sigma_1 / 1e3:.4g}", f"{r.sigma_3 / 1e3:.4g}",
                     f"{100 * lq.w:.3g}" if card.wet else "0", f"{lq.S:.3g}" if card.wet else "0",
                     f"{rumpf / 1e3:.3g}" if card.wet else "-"))
    md += _table(["run", "I", "sigma_22 (kPa)", "tau = sigma_12 (kPa)", "p (kPa)", "q (kPa)", "sigma_1 (kPa)",
                  "sigma_3 (kPa)", "w ended (%)", "S ended", "Rumpf (kPa)"], rows)
    md += [f"w and S from each run's own z (z_c + z_d) at V/a^3 = {card.volume_ratio:.4g}; the card's "
           f"{card.liquid_given}. Rumpf: Phi z F0/(pi a^2).", ""]
    below = st["P_star"] < min_p_star  # a dry card's P* is inf
    if below.any():
        md += [f"The strength lines keep every stress of the card, also those below the Mohr-Coulomb line's bound "
               f"P* >= {min_p_star:g} (`analysis.study`): {', '.join(f'{r.run} (P* = {r.P_star:.3g})' for r in st[below].itertuples())}. "
               "A card's line is compared with tests over the same stresses, so it spans them all; but there the "
               "study finds the locus bending (the flow localises below P* = 1), so read its cohesion as a fit over "
               "this range, not as the study's critical-state line.", ""]
    tests = ("simple shear", "triaxial") if data is None else (data.test,)
    for test in tests:
        try:
            sim = cr.simulated_strength(st, test)
        except ValueError as e:
            md += [f"No {test} line: {e}.", ""]
            continue
        crit = sim.criterion
        md += [f"**{crit}** ({'atan(sigma_12/sigma_22) on the shear plane' if crit == 'simple shear' else 'the envelope of the Mohr circles of the principal stresses'}): {_line(sim)}.", ""]
        xy = (st["s22"], st["s12"], st["s12_error"]) if crit == "simple shear" else \
            (st["center"], st["radius"], st["radius_error"])
        shown, line = None, None
        if data is not None:
            lab = cr.lab_strength(data)
            md += [f"**The data ({data.test}, compared as {crit})**: {_line(lab)}; Mahalanobis distance between the "
                   f"lines {cr.mahalanobis(sim.fit, lab.fit):.3g} (about 1 or less: they agree).", ""]
            shown = (data.x, data.y, data.error) if crit == "simple shear" else \
                ((data.y + data.x) / 2, (data.y - data.x) / 2, None if data.error is None else data.error / 2)
            line = (lab.fit.intercept, lab.fit.slope)
        f = figures.strength_locus(xy, (sim.fit.intercept, sim.fit.slope), os.path.join(out, f"strength_{test.replace(' ', '_')}.png"),
                                   shown, line, *VARIABLES[crit])
        md += _figure(f, f"Strength, {crit}, in kPa" + (" with the data" if data is not None else ""))
    md += _figure(figures.pq_plane(pq, os.path.join(out, "card_p_q.png")), "The runs in the (p, q) plane, kPa")
    return md
