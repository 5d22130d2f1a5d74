"""``python -m analysis report RUN_OR_BATCH_DIR [--out DIR]``: a Markdown report with tables
and PNG figures (default ``DIR/report/report.md``). ``python -m analysis export-vtk RUN
[--out DIR]``: the run's snapshots as VTK files for ParaView (default ``RUN/vtk``)."""
import argparse
import sys

from .report import report
from .vtk_export import export


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("report", help="report on a run folder or a batch folder")
    rep.add_argument("path", help="a run folder (timeseries.csv, params.json) or a folder of runs")
    rep.add_argument("--out", help="where report.md and the figures go (default PATH/report)")
    vtk = sub.add_parser("export-vtk", help="a run's snapshots as .vtu files and a .pvd collection")
    vtk.add_argument("path", help="a run folder with snapshots")
    vtk.add_argument("--out", help="where the files go (default PATH/vtk)")
    args = parser.parse_args(argv)
    try:
        target = (report if args.command == "report" else export)(args.path, args.out)
    except FileNotFoundError as e:
        parser.exit(2, f"python -m analysis {args.command}: {e}\n")
    print(target)


if __name__ == "__main__":
    main(sys.argv[1:])
