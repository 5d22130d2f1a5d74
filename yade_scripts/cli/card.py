"""``python3 -m yade_scripts.cli.card CARD --out DIR [--plan --cores C]``: a material card
(``core.card``) checked and turned into runs.

Writes into ``DIR``:

* ``card.table``: the runs, a parameter table the table checker passes (one line per
  normal stress, or per stress and I when quasistatic: then run the sweep with
  ``--continuation``);
* ``card.toml``: the card itself; the sweep stores it in each run folder, so that
  ``python -m analysis study DIR`` reports in the card's units with no flags;
* ``card.md``: the card's values in both unit systems (each stress's P*, kappa, I, V/a^3,
  water content and what one internal unit is there), the kappa policy, how the rate and
  the liquid were turned into the model's numbers, and the warnings;
* with ``--plan``: ``plan.md``, the planner's cost of the table on ``--cores`` cores.

Then: ``capillary_law/yade-env python3 -m yade_scripts.sweep DIR/card.table --out DIR``.
"""
import argparse
import os
import shutil
import subprocess
import sys

from yade_scripts.core import card as cards
from yade_scripts.core import program, study, table

COLUMNS = ("description", "N", "kappa", "mu", "poisson", "I", "P_star", "V", "D0", "hysteresis", "liquid_every",
           "liquid_total", "strain", "target_mu", "target_phi", "seed")
TABLE, REPORT, PLAN = "card.table", "card.md", "plan.md"


def table_rows(card):
    """Rows (column -> value) of the card's runs, for ``study.table_text``."""
    rows = []
    for point in card.points():
        for name, params in point.params:
            values = params.as_dict()
            rows.append(dict({c: values[c] for c in COLUMNS[1:]}, description=name))
    return rows


def report_lines(card):
    """``card.md``: the card in both unit systems."""
    md = ["# Material card", "",
          f"Grain: a = {card.diameter * 1e3:g} mm, rho_s = {card.grain_density:g} kg/m^3, E = {card.young / 1e9:g} GPa, "
          f"nu = {card.poisson:g}, mu = {card.friction:g}.",
          (f"Liquid: Gamma = {card.surface_tension:g} N/m, rho_l = {card.liquid_density:g} kg/m^3; "
           f"{card.liquid_given}: V/a^3 = {card.volume_ratio:.4g}"
           + ("." if card.model.get("liquid_total") else ", fixed per bridge in each run.") if card.wet
           else "Dry grains (no liquid section): P* = inf."),
          f"Rate: {card.rate_note}.", f"{cards.policy_note(card)}.", ""]
    md += ["| sigma_22 (kPa) | P* | kappa of the grains | kappa run | I | V/a^3 | w at z = "
           f"{cards.BRIDGES_PER_GRAIN:g} (%) | runs |", "|---|---|---|---|---|---|---|---|"]
    for p in card.points():
        first = p.params[0][1]
        i = f"{first.I:g}" if p.I is not None else ", ".join(f"{q.I:g}" for _, q in p.params)
        w = f"{100 * card.water_content(cards.BRIDGES_PER_GRAIN):.3g}" if card.wet else "0"
        md.append(f"| {p.sigma / 1e3:g} | {p.p_star:.4g} | {p.kappa_real:.3g} | {first.kappa:.3g} | {i} | "
                  f"{first.V:.4g} | {w} | {', '.join(n for n, _ in p.params)} |")
    md += ["", "One internal unit at each stress (a = 1, P = 1, m = 1e4: `yade_scripts/core/units.py`):", "",
           "| sigma_22 (kPa) | length (m) | stress (Pa) | mass (kg) | time (s) |", "|---|---|---|---|---|"]
    for sigma, u in cards.unit_lines(card):
        md.append(f"| {sigma / 1e3:g} | {u['length_m']:.4g} | {u['stress_pa']:.4g} | {u['mass_kg']:.4g} | {u['time_s']:.4g} |")
    md += [""] + ([f"Warning: {w}." for w in card.warnings] or ["No warnings."]) + [""]
    return md


def write_table(card, path, card_path):
    """The card's runs as a table at ``path``, checked; returns (path, card)."""
    text = study.table_text(table_rows(card), f"Material card {os.path.basename(card_path)}", COLUMNS,
                            source=(f"python3 -m yade_scripts.cli.card {card_path}", card_path))
    with open(path, "w") as fh:
        fh.write(text)
    bad = table.problems(path)
    if bad:  # the card's checks should have caught it: say so rather than keep a bad table
        os.remove(path)
        raise cards.CardError("the card gives a table with problems:\n  " + "\n  ".join(bad))
    return path, card


def write(card_path, out, plan_cores=None):
    """Check the card and write ``DIR``'s files; returns (the table's path, the card)."""
    card = cards.load(card_path)
    os.makedirs(out, exist_ok=True)
    path, _ = write_table(card, os.path.join(out, TABLE), card_path)
    if not os.path.exists(os.path.join(out, cards.CARD_FILE)) or \
            not os.path.samefile(card_path, os.path.join(out, cards.CARD_FILE)):
        shutil.copyfile(card_path, os.path.join(out, cards.CARD_FILE))
    with open(os.path.join(out, REPORT), "w") as fh:
        fh.write("\n".join(report_lines(card)))
    if plan_cores:
        cmd = [sys.executable, "-m", "yade_scripts.cli.plan", path, "--cores", str(plan_cores)] + \
            (["--continuation"] if card.inertial_number is None else [])
        done = subprocess.run(cmd, capture_output=True, text=True)
        with open(os.path.join(out, PLAN), "w") as fh:
            fh.write(done.stdout if done.returncode == 0 else f"The planner failed:\n\n{done.stderr[-2000:]}\n")
    return path, card


def main(argv=None):
    ap = argparse.ArgumentParser(prog=program.name("yade_scripts.cli.card"), description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("card", help="a material card (TOML), e.g. yade_scripts/tables/glass_beads_water.card.toml")
    ap.add_argument("--out", required=True, help="the study's folder (table, card, report; the sweep's --out)")
    ap.add_argument("--plan", action="store_true", help="add the planner's cost (plan.md)")
    ap.add_argument("--cores", type=int, default=os.cpu_count(), help="cores for --plan (default: this machine's)")
    args = ap.parse_args(argv)
    try:
        path, card = write(args.card, args.out, args.cores if args.plan else None)
    except (cards.CardError, OSError) as e:
        raise SystemExit(f"card: {e}")
    print("\n".join(report_lines(card)))
    cont = " --continuation" if card.inertial_number is None else ""
    print(f"card: {path}; run it with: capillary_law/yade-env python3 -m yade_scripts.sweep {path} "
          f"--out {args.out}{cont}")
    if args.plan:
        print(open(os.path.join(args.out, PLAN)).read())
    return 0


if __name__ == "__main__":
    sys.exit(main())
