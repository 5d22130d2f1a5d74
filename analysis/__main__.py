"""``python -m analysis report RUN_OR_BATCH_DIR [--out DIR] [--mc-min-p-star X]``: a Markdown
report with tables and PNG figures (default ``DIR/report/report.md``). ``python -m analysis
study DIR [--out DIR] [--mc-min-p-star X] [--diameter M --surface-tension N/M --young PA ...]``:
the study's tables from a sweep folder, and in geomechanics units when a grain and a liquid
are given. Both draw the Mohr-Coulomb line by one rule (``analysis.study``: through the Eq. 10
limits of the finite P* >= X, default 1). ``python -m analysis accuracy
DIR``: mu*, Phi, z_c against the time step, N and damping, and the cost of 1% on mu*. ``python -m analysis
export-vtk RUN [--out DIR]``: the run's snapshots as VTK files for ParaView (default ``RUN/vtk``).
``python -m analysis stop-coverage [--series N --workers W --out DIR]``: the coverage of the
error-target stop's reported errors on synthetic series (``analysis.stop_coverage``).
``python -m analysis stop-replay DIR [--out DIR]``: the stop of this checkout replayed on a
folder's recorded runs, and their replicas' chi-square (``analysis.stop_replay``).
``python -m analysis finite-size DIR [DIR ...] --out DIR``: mu* and Phi against N at the state
points the folders' runs share, and the 1/N trend (``analysis.finite_size``).
``report`` and ``study`` add a section in a material card's units (``--card CARD``, or the
folder's own ``card.toml``), with ``--data FILE.csv`` (the user's tests) beside it."""
import argparse
import os
import sys

from yade_scripts.core import card as cards
from yade_scripts.core import program

from .accuracy import accuracy_report
from .card_report import find_card
from .card_results import read_lab_data
from .finite_size_report import finite_size_report
from .geomechanics import Material
from .report import report
from .study import MOHR_COULOMB_MIN_P_STAR
from .stop_coverage import coverage_report
from .stop_replay import replay_report
from .study_report import study_report
from .vtk_export import export


def main(argv=None):
    parser = argparse.ArgumentParser(prog=program.name("analysis"), description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("report", help="report on a run folder or a batch folder")
    rep.add_argument("path", help="a run folder (timeseries.csv, params.json) or a folder of runs")
    rep.add_argument("--out", help="where report.md and the figures go (default PATH/report)")
    st = sub.add_parser("study", help="the study's tables and figures from a sweep folder")
    st.add_argument("path", help="a folder of run folders (e.g. make study-local's results/study-local)")
    st.add_argument("--out", help="where report.md and the figures go (default PATH/report)")
    for p in (rep, st):
        p.add_argument("--mc-min-p-star", type=float, default=MOHR_COULOMB_MIN_P_STAR,
                       help="the Mohr-Coulomb line goes through the fits of the finite P* >= this "
                            f"(default {MOHR_COULOMB_MIN_P_STAR:g}, the study's)")
        p.add_argument("--card", help="a material card (TOML): results in its units (default: the folder's card.toml)")
        p.add_argument("--data", help="CSV of the user's own tests beside the simulation (analysis.card_results)")
        p.add_argument("--data-units", help="the data's stress unit when its header names none (Pa, kPa, MPa)")
    units = st.add_argument_group("geomechanics units (all SI; --diameter, --surface-tension and --young together)")
    units.add_argument("--diameter", type=float, help="grain diameter a, m (e.g. 1e-4)")
    units.add_argument("--surface-tension", type=float, help="Gamma, N/m (water: 0.073)")
    units.add_argument("--young", type=float, help="grain Young modulus, Pa (glass: 70e9)")
    units.add_argument("--poisson", type=float, default=0.3, help="grain Poisson ratio (default 0.3)")
    units.add_argument("--grain-density", type=float, default=2500.0, help="kg/m^3 (default 2500, glass)")
    units.add_argument("--liquid-density", type=float, default=1000.0, help="kg/m^3 (default 1000, water)")
    acc = sub.add_parser("accuracy", help="systematic error against cost from a make accuracy folder")
    acc.add_argument("path", help="the sweep folder of yade_scripts/tables/accuracy*.table")
    acc.add_argument("--out", help="where report.md and the figures go (default PATH/report)")
    cov = sub.add_parser("stop-coverage", help="how often the error-target stop's errors cover the truth (synthetic)")
    cov.add_argument("--out", default=os.path.join("results", "stop-coverage"), help="default results/stop-coverage")
    cov.add_argument("--series", type=int, default=1000, help="series per case (default 1000)")
    cov.add_argument("--workers", type=int, default=1, help="processes, one case each (default 1: one core)")
    fs = sub.add_parser("finite-size", help="mu* and Phi against N, pooled from folders of runs, and the 1/N trend")
    fs.add_argument("paths", nargs="+", help="folders of run folders (e.g. results/finite-size and the N = 1000 replicas)")
    fs.add_argument("--out", default=os.path.join("results", "finite-size-report"),
                    help="default results/finite-size-report")
    rp = sub.add_parser("stop-replay", help="the stop of this checkout replayed on recorded runs, replicas checked")
    rp.add_argument("path", help="a folder of run folders with error targets (e.g. analysis/reference/quasistatic-replicas)")
    rp.add_argument("--out", help="where report.md and replay.csv go (default PATH/report/stop-replay)")
    vtk = sub.add_parser("export-vtk", help="a run's snapshots as .vtu files and a .pvd collection")
    vtk.add_argument("path", help="a run folder with snapshots")
    vtk.add_argument("--out", help="where the files go (default PATH/vtk)")
    args = parser.parse_args(argv)
    try:
        card, data = _card_and_data(parser, args)
        if args.command == "study":
            target = study_report(args.path, args.out, _material(parser, args), args.mc_min_p_star, card, data)
        elif args.command == "report":
            target = report(args.path, args.out, args.mc_min_p_star, card, data)
        elif args.command == "accuracy":
            target = accuracy_report(args.path, args.out)
        elif args.command == "stop-replay":
            target = replay_report(args.path, args.out)
        elif args.command == "finite-size":
            target = finite_size_report(args.paths, args.out)
        elif args.command == "stop-coverage":
            target = coverage_report(args.out, args.series, workers=args.workers)
        else:
            target = export(args.path, args.out)
    except FileNotFoundError as e:
        parser.exit(2, f"python -m analysis {args.command}: {e}\n")
    print(target)


def _card_and_data(parser, args):
    """``--card`` and ``--data``, read (or the parser's error naming what is wrong)."""
    if args.command not in ("study", "report"):
        return None, None
    try:
        card = cards.load(args.card) if args.card else None
        if args.data and card is None:
            card = find_card(args.path)
            if card is None:
                parser.error("--data needs a card: --card, or a folder with card.toml")
        return card, read_lab_data(args.data, args.data_units) if args.data else None
    except (ValueError, OSError) as e:  # CardError is a ValueError
        parser.error(str(e))


def _material(parser, args):
    given = [args.diameter, args.surface_tension, args.young]
    if all(v is None for v in given):
        return None
    if any(v is None for v in given):
        parser.error("geomechanics units need --diameter, --surface-tension and --young together")
    bad = [n for n, v in zip(("--diameter", "--surface-tension", "--young", "--grain-density", "--liquid-density"),
                             given + [args.grain_density, args.liquid_density]) if not v > 0]
    if bad or not -1 < args.poisson <= 0.5:
        parser.error(f"needs positive {', '.join(bad) or 'values'} and -1 < --poisson <= 0.5")
    return Material(args.diameter, args.surface_tension, args.young, args.poisson, args.grain_density,
                    args.liquid_density)


if __name__ == "__main__":
    main(sys.argv[1:])
