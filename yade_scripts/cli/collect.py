"""``python3 -m yade_scripts.cli.collect DIR``: one row per run folder under DIR (its summary.json),
written to ``DIR/summary.csv`` (``core.collect``) and printed. ``python -m analysis report DIR``
adds the fits and figures."""
import sys

from yade_scripts.core import collect


def main(argv):
    if len(argv) != 1:
        raise SystemExit("usage: python3 -m yade_scripts.cli.collect BATCH_DIR")
    table = collect.write_summary_csv(argv[0])
    if table.empty:
        raise SystemExit(f"collect: no */summary.json under {argv[0]}")
    print(table.to_string(index=False))


if __name__ == "__main__":
    main(sys.argv[1:])
