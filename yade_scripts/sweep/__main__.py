"""``python3 -m yade_scripts.sweep TABLE --out DIR ...``: the sweep's command line (the
package's docstring says what it does); ``--child FOLDER RECORD [ABOVE]`` is a run's own process."""
import argparse
import importlib.util
import json
import sys

from yade_scripts.core import program

from . import __doc__ as package_doc
from . import loop, task


def main(argv):
    if argv[:1] == ["--child"]:
        return task.child_main(argv[1], json.loads(argv[2]), *argv[3:4])
    parser = argparse.ArgumentParser(prog=program.name("yade_scripts.sweep"), description=package_doc,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("table")
    parser.add_argument("--out", required=True, help="the sweep folder (one run folder per line)")
    parser.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    parser.add_argument("--cluster", choices=("slurm", "pbs"), help="start a dask-jobqueue cluster from the Dask config")
    parser.add_argument("--jobs", type=int, default=1,
                        help="with --cluster: batch jobs to keep (one that ends is replaced)")
    parser.add_argument("--worker-wait", type=float, default=3600.0,
                        help="with --cluster: seconds without any worker before the sweep stops (default 3600)")
    parser.add_argument("--tls", action="store_true",
                        help="with --cluster: TLS between the scheduler and the jobs, with temporary credentials "
                             "(see docs/sweeps-and-clusters.md: on Debian 13's Python a worker that dies breaks the others' connections)")
    parser.add_argument("--tries", type=int, default=3, help="tries per run before it is marked failed")
    parser.add_argument("--retry-failed", action="store_true", help="try runs that failed before again")
    parser.add_argument("--dashboard", action="store_true", help="serve the Dask dashboard on 127.0.0.1:8787")
    parser.add_argument("--continuation", action="store_true",
                        help="run the lines that differ only in I (and run settings) as chains from high I to low, "
                             "each from the last state of the one above")
    args = parser.parse_args(argv)
    if args.dashboard and importlib.util.find_spec("bokeh") is None:
        # Without it distributed only logs that it serves no dashboard, and the sweep goes on.
        parser.error("--dashboard needs bokeh, which Debian 13 does not package and yade-env does not install: "
                     "pip install 'bokeh>=3.1' into a folder on PYTHONPATH, or leave --dashboard out")
    return loop.sweep(args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
