"""One shear run per line of a parameter table
(``yade-batch --log 'results/batch/@.log' TABLE yade_scripts/batch_job.py``).

Columns are ShearParams names (``N I P_star V ...``; strings quoted, ``inf`` allowed);
missing columns keep their defaults. Each run writes to
``$WETGRAN_BATCH_OUT/<table>-l<line>/`` (default ``results/batch``); gather the
summaries with ``python3 -m yade_scripts.collect results/batch``. Run outside a
batch (no YADE_BATCH), it does one run with the defaults.
"""
import dataclasses
import os
import re

from yade import utils
from yade.wrapper import Omega

from yade_scripts.params import ShearParams
from yade_scripts.shear import ShearRun


def main():
    O = Omega()
    defaults = {f.name: f.default for f in dataclasses.fields(ShearParams)}
    utils.readParamsFromTable(noTableOk=True, **defaults)
    from yade.params import table
    params = ShearParams.from_mapping({k: getattr(table, k) for k in defaults})
    batch = os.environ.get("YADE_BATCH", "")
    name = (os.path.basename(batch.split(":")[0]) + "-" + O.tags["line"]) if batch else "single"
    out = os.path.join(os.environ.get("WETGRAN_BATCH_OUT", os.path.join("results", "batch")), re.sub(r"[^\w.-]", "_", name))
    ShearRun.create(params, out).run()


main()
