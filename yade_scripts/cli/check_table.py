"""``python3 -m yade_scripts.cli.check_table TABLE [TABLE ...]``: every problem of every line of
parameter tables, before any run starts (exit status 1 when there is one)."""
import sys

from yade_scripts.core import table


def main(argv):
    if not argv:
        raise SystemExit("usage: python3 -m yade_scripts.cli.check_table TABLE [TABLE ...]")
    bad = False
    for path in argv:
        found = table.problems(path)
        for p in found:
            print(f"{path}: {p}", file=sys.stderr)
        if not found:
            print(f"{path}: {len(table.read(path)[1])} runs, no problem")
        bad = bad or bool(found)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
