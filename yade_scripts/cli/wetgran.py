"""``wetgran COMMAND ...`` (``python3 -m yade_scripts COMMAND ...`` in a checkout): every
entry point of the package under one command. ``wetgran COMMAND --help`` says what each
takes. Commands that run YADE (``YADE`` below) need YADE 2025.2.0 with the plugin: from a
checkout, ``capillary_law/yade-env python3 -m yade_scripts COMMAND ...`` sets both up; the
others need only numpy, pandas, scipy, matplotlib and h5py (``pip install .``). An error
is one line (``WETGRAN_TRACEBACK=1`` shows the traceback)."""
import argparse
import builtins
import importlib.util
import os
import runpy
import sys
from typing import NamedTuple

from yade_scripts.core import data, program


class Command(NamedTuple):
    module: str        # run as ``python -m module`` with the rest of the line
    help: str
    yade: bool = False  # runs YADE
    prefix: tuple = ()  # arguments put before the rest (an analysis subcommand's name)
    takes_args: bool = True  # False: the module reads no arguments (``--help`` is answered here)


ANALYSIS = "analysis"
BENCHES = ("agreement", "instructions", "lammps", "lanes", "law", "profile", "servo_check", "shear", "stability", "sweep")
COMMANDS = {
    "demo": Command("yade_scripts.cli.demo_shear", "400 wet grains sheared to steady state (results/demo)", True,
                    takes_args=False),
    "pair": Command("yade_scripts.cli.demo_pair", "two wet grains: the force against Eq. 4", True, takes_args=False),
    "run": Command("yade_scripts.cli.run", "one shear run into a folder (NAME=VALUE parameters), or its resumption",
                   True),
    "sweep": Command("yade_scripts.sweep", "a parameter table's runs through Dask (local, SLURM, PBS)", True),
    "card": Command("yade_scripts.cli.card", "a material card in physical units -> a table (and --plan its cost)"),
    "plan": Command("yade_scripts.cli.plan", "CPU hours and wall time of a table's runs, before running them"),
    "check": Command("yade_scripts.cli.check_table", "every problem of every line of parameter tables"),
    "collect": Command("yade_scripts.cli.collect", "a batch folder's summary.csv from its run folders"),
    "reference": Command("yade_scripts.cli.reference", "a sweep's finished runs kept as reference data (and back)"),
    "bench": Command("yade_scripts.bench.{}", f"a benchmark: wetgran bench NAME ({', '.join(BENCHES)})", True),
}
for _name, _help in (("report", "the report (tables, figures) of a run or a batch folder"),
                     ("study", "the study's tables and figures from a sweep folder"),
                     ("accuracy", "systematic error against cost (make accuracy's folder)"),
                     ("stop-coverage", "coverage of the error-target stop's errors (synthetic series)"),
                     ("stop-replay", "the stop replayed on recorded runs, replicas checked"),
                     ("finite-size", "mu* and Phi against N, and the 1/N trend"),
                     ("export-vtk", "a run's snapshots as VTK files for ParaView")):
    COMMANDS[_name] = Command(ANALYSIS, _help, prefix=(_name,))


def has_yade():
    """Whether this Python can import YADE."""
    return importlib.util.find_spec("yade") is not None


def environment():
    """``wetgran env``'s lines: the Python, YADE (or how to get it), the package's data."""
    lines = [f"python: {sys.executable} {sys.version.split()[0]}"]
    if has_yade():
        lines.append(f"yade: importable ({importlib.util.find_spec('yade').origin})")
    else:
        lines.append("yade: not importable here; the commands that run YADE go through a checkout's "
                     "capillary_law/yade-env (README, 'The two commands')")
    lines += [f"tables: {data.tables()}", f"reference data: {data.reference()}",
              f"plugin lists: {os.path.dirname(data.plugin_list('StressParts.def'))}"]
    return lines


def parser():
    """The top-level parser: the commands with their lines, and the parsers of the commands
    that take no arguments (the others' arguments go to their own modules' parsers)."""
    p = argparse.ArgumentParser(prog="wetgran", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, c in COMMANDS.items():
        text = c.help + (" [YADE]" if c.yade else "")
        sub.add_parser(name, help=text, description=text, add_help=not c.takes_args)
    text = "where Python, YADE and the package's data are"
    sub.add_parser("env", help=text, description=text)
    return p


def dispatch(command, rest):
    """Run ``command`` with the arguments ``rest``; returns its exit status."""
    if command == "env":
        print("\n".join(environment()))
        return 0
    c = COMMANDS[command]
    module = c.module
    if command == "bench":
        if not rest or rest[0] not in BENCHES:
            raise SystemExit(f"wetgran bench: name one of {', '.join(BENCHES)}")
        module, rest = module.format(rest[0]), rest[1:]
    if c.yade and not has_yade() and not {"-h", "--help"} & set(rest):
        raise SystemExit(f"wetgran {command} runs YADE, which this Python ({sys.executable}) cannot import: from a "
                         f"checkout, run it as capillary_law/yade-env python3 -m yade_scripts {command} ... "
                         "(it sets up YADE 2025.2.0 and the plugin; README, 'The two commands')")
    sys.argv = [module, *c.prefix, *rest]  # runpy puts the module's file in the first slot
    program.called_as(program.WETGRAN if c.prefix else f"{program.WETGRAN} {command}")  # an analysis command's parser adds its name
    try:
        # __builtins__ the module, as in a script's __main__ (YADE's minieigenHP reads its attributes)
        runpy.run_module(module, init_globals={"__builtins__": builtins}, run_name="__main__", alter_sys=True)
    except SystemExit as e:  # the module's own exit: its status, or its message (one line) and 1
        if e.code is None or isinstance(e.code, int):
            return e.code or 0
        print(e.code, file=sys.stderr)
        return 1
    finally:
        program.called_as(None)
    return 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    p = parser()
    c = COMMANDS.get(argv[0]) if argv else None
    if c is not None and c.takes_args:  # the rest, --help included, is the module's
        command, rest = argv[0], argv[1:]
    else:
        command, rest = p.parse_args(argv).command, []
    try:
        return dispatch(command, rest)
    except KeyboardInterrupt:
        return 130
    except SystemExit:
        raise
    except Exception as e:  # one line, not a traceback, unless asked
        if os.environ.get("WETGRAN_TRACEBACK"):
            raise
        print(f"wetgran {command}: {type(e).__name__}: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
