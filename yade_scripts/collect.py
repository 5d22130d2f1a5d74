"""``python3 -m yade_scripts.collect DIR``: one row per run folder under DIR (its summary.json),
written to ``DIR/summary.csv`` and printed."""
import glob
import json
import os
import sys

from analysis.steady import summary_table


def main(argv):
    if len(argv) != 1:
        raise SystemExit("usage: python3 -m yade_scripts.collect BATCH_DIR")
    paths = sorted(glob.glob(os.path.join(argv[0], "*", "summary.json")))
    if not paths:
        raise SystemExit(f"collect: no */summary.json under {argv[0]}")
    summaries = []
    for p in paths:
        with open(p) as fh:
            summaries.append(dict(json.load(fh), run=os.path.basename(os.path.dirname(p))))
    table = summary_table(summaries)
    table.to_csv(os.path.join(argv[0], "summary.csv"), index=False)
    print(table.to_string(index=False))


if __name__ == "__main__":
    main(sys.argv[1:])
