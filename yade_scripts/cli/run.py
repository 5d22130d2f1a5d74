"""``wetgran run OUT NAME=VALUE ...``: one shear run into the folder OUT, with the parameters
given as a table's cells are (``core.params.ShearParams``' names; values as Python
literals: ``N=1000 I=0.01 P_star=1 V=1e-3 strain=20 target_mu=0.01 force_model='maugis'``).
A folder that holds an unfinished run's checkpoint is resumed instead (the parameters
given must then be the run's own, or none); a finished one is left alone."""
import argparse
import sys

from yade_scripts.core import program, runfolder, states, table
from yade_scripts.core.params import ShearParams


def parse(assignments):
    """ShearParams from ``NAME=VALUE`` strings; ValueError naming every bad one."""
    values, errors = {}, []
    for a in assignments:
        name, eq, cell = a.partition("=")
        if not eq or not name:
            errors.append(f"{a!r} is not NAME=VALUE")
            continue
        try:
            values[name.strip()] = table.evaluate(cell)
        except Exception as e:  # as a table's cell: SyntaxError, NameError (an unquoted string)...
            errors.append(f"{a}: {type(e).__name__}: {e}")
    if errors:
        raise ValueError("; ".join(errors))
    return ShearParams.from_mapping(values)


def main(argv=None):
    ap = argparse.ArgumentParser(prog=program.name("yade_scripts.cli.run"), description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", help="the run folder")
    ap.add_argument("params", nargs="*", metavar="NAME=VALUE", help="ShearParams fields (the rest keep their defaults)")
    args = ap.parse_args(argv)
    try:
        params = parse(args.params)
    except ValueError as e:
        ap.error(str(e))
    folder = runfolder.RunFolder(args.out)
    if folder.state() in states.FINAL:
        print(f"run: {args.out} is {folder.state()} already (its summary: {folder.file(runfolder.SUMMARY)})")
        return 0
    from yade_scripts.shear import ShearRun  # YADE from here on
    if folder.exists(runfolder.CHECKPOINT_META):
        stored = ShearParams.from_record(folder.params())
        if args.params and stored != params:
            ap.error(f"{args.out} holds a run with other parameters: resume it with no NAME=VALUE, or choose another folder")
        summary = ShearRun.resume(args.out).run()
    else:
        summary = ShearRun.create(params, args.out).run()
    print(f"run: {args.out}: {states.of_summary(summary)}; summary in {folder.file(runfolder.SUMMARY)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
