"""A checkpoint that an earlier build of the plugin wrote loads, and its run goes on, with this
build: the quasistatic chains continue from stored states (``make campaign-restore``), and
the users' own checkpoints outlive upgrades. A new attribute saved into checkpoints once
broke loading every older one ("basic_string::_M_replace_aux", PendularLoop.lanes before it
was ``Attr::noSave``); the plugin's own tests write and read their checkpoints with one
build and cannot see that."""
import json
import os
import shutil

import pytest

from yade_scripts import shear
from yade_scripts.core import runfolder
from yade_scripts.core.params import ShearParams

pytestmark = [pytest.mark.yade, pytest.mark.slow]
O = shear.O
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# A wet run, N = 200, P* = 1, I = 0.1, to strain 1, written at 849e0c2 (before the lanes,
# bd0ae94) by the campaign's worktree: ShearRun.create(ShearParams(N=200, I=0.1, P_star=1.0,
# strain=1.0, record_every=0.01, checkpoint_every=0.5), ...).run(). Kept here, not taken from
# analysis/reference, whose chain states come and go as the campaign saves.
STORED = os.path.join(REPO, "tests", "data", "checkpoint-849e0c2")


def _within(value, series, sd=4):
    """``value`` within ``sd`` standard deviations of ``series``' mean (the stored run's
    fluctuation at steady state): the loaded state goes on, it does not start again."""
    return abs(value - series.mean()) < sd * series.std()


def test_an_older_checkpoint_loads_and_runs_on(tmp_path):
    above = tmp_path / "stored"
    shutil.copytree(STORED, above)  # the reference folder itself stays untouched
    meta = json.loads((above / "checkpoint.json").read_text())
    stored = runfolder.RunFolder(str(above)).timeseries().iloc[-40:]  # its last 0.4 strain
    params = ShearParams.from_record(dict(meta["params"], strain=0.02))
    run = shear.ShearRun.continue_from(str(above), params, str(tmp_path / "on"), log=open(os.devnull, "w"))
    assert O.iter == meta["iter"] and len(O.bodies) == meta["params"]["N"]
    loop = next(e for e in O.engines if type(e).__name__ == "PendularLoop")
    assert loop.lanes  # not saved: the default of this build, whatever the file's build had
    assert _within(sum(1 for i in O.interactions if i.isReal), stored["n_real"])
    s = run.run()
    assert s["status"] == "complete"
    ts = runfolder.RunFolder(str(tmp_path / "on")).timeseries()
    assert len(ts) >= 2
    first = ts.iloc[0]
    assert _within(first["s12"] / first["s22"], stored["s12"] / stored["s22"])
    assert _within(first["Phi"], stored["Phi"])
    assert _within(first["s22"], stored["s22"])
