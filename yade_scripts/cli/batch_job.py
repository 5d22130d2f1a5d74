"""One shear run per line of a parameter table
(``yade-batch --log 'results/batch/@.log' TABLE yade_scripts/cli/batch_job.py``).

Columns are ShearParams names (``N I P_star V ...``; strings quoted, ``inf`` allowed);
missing columns keep their defaults. Each run writes to ``$WETGRAN_BATCH_OUT/<description>/``
(default ``results/batch``; ``table.run_name``, the folder the sweep uses too). The whole
table is checked first (``yade_scripts.core.table``): on any problem of any line no run
starts, and the job's log lists them all. Gather the summaries with ``python3 -m
yade_scripts.cli.collect results/batch``. Run outside a batch (no YADE_BATCH), it does one
run with the defaults.
"""
import dataclasses
import os

from yade import utils
from yade.wrapper import Omega

from yade_scripts.core import table as param_table
from yade_scripts.core.params import ShearParams
from yade_scripts.shear import ShearRun


def main():
    O = Omega()
    batch = os.environ.get("YADE_BATCH", "")
    found = param_table.problems(batch.split(":")[0]) if batch else []
    if found:
        raise SystemExit("batch_job: no run starts, the table has problems:\n  " + "\n  ".join(found))
    defaults = {f.name: f.default for f in dataclasses.fields(ShearParams)}
    utils.readParamsFromTable(noTableOk=True, **defaults)
    from yade.params import table
    params = ShearParams.from_mapping({k: getattr(table, k) for k in defaults})
    name = param_table.run_name(O.tags["description"]) if batch else "single"
    out = os.path.join(os.environ.get("WETGRAN_BATCH_OUT", os.path.join("results", "batch")), name)
    ShearRun.create(params, out).run()


main()
