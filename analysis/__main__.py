"""``python -m analysis report RUN_OR_BATCH_DIR [--out DIR]``: a Markdown report with tables
and PNG figures (default ``DIR/report/report.md``)."""
import argparse
import sys

from .report import report


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("report", help="report on a run folder or a batch folder")
    rep.add_argument("path", help="a run folder (timeseries.csv, params.json) or a folder of runs")
    rep.add_argument("--out", help="where report.md and the figures go (default PATH/report)")
    args = parser.parse_args(argv)
    try:
        target = report(args.path, args.out)
    except FileNotFoundError as e:
        parser.exit(2, f"python -m analysis report: {e}\n")
    print(target)


if __name__ == "__main__":
    main(sys.argv[1:])
