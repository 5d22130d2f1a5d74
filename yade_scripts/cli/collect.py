"""``python3 -m yade_scripts.cli.collect DIR``: one row per run folder under DIR (its summary.json),
written to ``DIR/summary.csv`` and printed. ``python -m analysis report DIR`` adds the fits
and figures."""
import os
import sys

from analysis.report import batch_table


def main(argv):
    if len(argv) != 1:
        raise SystemExit("usage: python3 -m yade_scripts.cli.collect BATCH_DIR")
    table = batch_table(argv[0])
    if table.empty:
        raise SystemExit(f"collect: no */summary.json under {argv[0]}")
    table.to_csv(os.path.join(argv[0], "summary.csv"), index=False)
    print(table.to_string(index=False))


if __name__ == "__main__":
    main(sys.argv[1:])
