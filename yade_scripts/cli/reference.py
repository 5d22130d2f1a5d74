"""``python3 -m yade_scripts.cli.reference SWEEP DEST``: the finished runs of the sweep folder
SWEEP copied into DEST in the small form the repository keeps (``core.reference``: params,
summary, the time series cut and compressed), with the total size. ``make reference-data``
does it for the quasistatic replicas; ``python -m analysis study DEST --out DIR`` then
rebuilds their report. ``--states``: with the checkpoints of the chains still going, so that
the campaign goes on elsewhere; ``--restore``: the other way, DEST's runs put back into
SWEEP (``make campaign-save`` / ``campaign-restore``)."""
import argparse
import os
import sys

from yade_scripts.core import program, reference


def main(argv):
    parser = argparse.ArgumentParser(prog=program.name("yade_scripts.cli.reference"), description=__doc__)
    parser.add_argument("sweep", help="a sweep folder (one run folder per line of its table)")
    parser.add_argument("dest", help="the reference folder, e.g. analysis/reference/quasistatic-replicas")
    parser.add_argument("--commit", help="the package's commit the sweep ran at (recorded in source.json)")
    parser.add_argument("--states", action="store_true",
                        help="keep the checkpoints of the finished runs that unfinished runs of the table continue from")
    parser.add_argument("--table", help="the campaign's whole table, where the sweep last ran part of it "
                        "(default: the sweep's copy of what it ran, SWEEP/table.txt)")
    parser.add_argument("--restore", action="store_true", help="copy DEST's runs back into SWEEP instead")
    args = parser.parse_args(argv)
    if args.restore:
        names = reference.restore(args.dest, args.sweep)
        print(f"reference: {len(names)} runs of {args.dest} put back into {args.sweep}"
              + (f", {sum(os.path.exists(os.path.join(args.sweep, n, reference.STATE_FILES[0])) for n in names)} "
                 "with the checkpoint a chain continues from" if names else ""))
        return
    try:
        names = reference.export(args.sweep, args.dest, args.commit, states_too=args.states, table=args.table)
    except (OSError, ValueError) as e:
        parser.exit(2, f"reference: {e}\n")
    if not names:
        parser.exit(2, f"reference: no finished runs under {args.sweep}\n")
    mb, root = reference.size(args.dest) / 1e6, os.path.dirname(os.path.abspath(args.dest))
    total, limit = reference.size(root) / 1e6, reference.LIMIT_BYTES / 1e6
    print(f"reference: {len(names)} runs in {args.dest}: {mb:.2f} MB; {total:.2f} MB of reference data under {root}"
          + (f", over the {limit:g} MB the repository takes" if total > limit else ""))


if __name__ == "__main__":
    main(sys.argv[1:])
