"""Continuation down in I: a run started from the last checkpoint of the run above keeps its
whole scene (pairs, tangential forces, bridges), shears at the new rate, and starts close to
where the run above ended; a sweep runs such chains in order."""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from yade_scripts import shear
from yade_scripts.core import runfolder, units
from yade_scripts.core.params import ShearParams
from yade_scripts.core.chains import chains

pytestmark = [pytest.mark.yade, pytest.mark.slow]
O = shear.O
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _pairs():
    real = [i for i in O.interactions if i.isReal]
    return len(real), sum(1 for i in real if not i.phys.isContact), sum(i.phys.shearForce.norm() for i in real)


def _mean_flow_slope():
    """d<v_x>/dy fitted over every body, with velocities as YADE stores them (mean flow included)."""
    y = np.array([b.state.pos[1] for b in O.bodies])
    vx = np.array([b.state.vel[0] for b in O.bodies])
    return np.polyfit(y, vx, 1)[0]


def test_a_run_continues_from_the_state_above(cache, tmp_path):
    log = open(os.devnull, "w")
    above = tmp_path / "I0.1"
    first = shear.ShearRun.create(ShearParams(N=200, I=0.1, P_star=1.0, strain=0.6, record_every=0.01,
                                              checkpoint_every=0.3), str(above), cache=cache, log=log).run()
    end = _pairs()  # the run saved the state it ended in
    slope_above = _mean_flow_slope()
    ts_above = runfolder.RunFolder(str(above)).timeseries()
    below = tmp_path / "I0.05"
    run = shear.ShearRun.continue_from(str(above), ShearParams(N=200, I=0.05, P_star=1.0, strain=0.3, record_every=0.01),
                                       str(below), log=log)
    assert _pairs() == end  # pairs, distant bridges and tangential forces as they were
    assert _mean_flow_slope() == pytest.approx(slope_above, rel=1e-12)  # and the velocities
    assert run.servo.shearRate == pytest.approx(units.shear_rate(0.05)) and run.servo.strain == 0
    assert json.loads((below / "params.json").read_text())["continued_from"]["I"] == 0.1
    O.run(1, True)
    assert O.cell.velGrad[0, 1] == pytest.approx(units.shear_rate(0.05), rel=1e-12)
    # The mean flow follows the new gradient at once (NewtonIntegrator's homoDeform): the fitted
    # slope drops by the change of gradient. The slope itself is no test: with N = 200 it departs
    # from the imposed rate by 10-30 % of the rate above (seeds 1-26: 0.73-1.16 of it).
    # The tolerance is one step of contact forces (seeds 1-26: 4e-4 of the drop).
    drop = slope_above - _mean_flow_slope()
    assert drop == pytest.approx(units.shear_rate(0.1) - units.shear_rate(0.05), rel=3e-3)
    s = run.run()
    ts = runfolder.RunFolder(str(below)).timeseries()
    # It starts where the run above ended, not from a new transient: its first record lies within
    # 4 sd of the above's records over strain 0.2-0.6 (seeds 1-26: |z| <= 2.6, where a start from
    # rest, at its stress peak, is 4.5-12 sd away).
    mu_above, mu_first = ts_above["s12"] / ts_above["s22"], ts["s12"].iloc[0] / ts["s22"].iloc[0]
    assert abs(mu_first - mu_above.iloc[-40:].mean()) < 4 * mu_above.iloc[-40:].std()
    assert s["status"] == "complete" and s["strain"] == pytest.approx(0.3, abs=0.01)
    assert s["steps"] == O.iter - first["steps"]  # its own steps, not the run above's


def test_other_physics_cannot_continue(cache, tmp_path):
    above = tmp_path / "a"
    shear.ShearRun.create(ShearParams(N=64, I=0.1, P_star=1.0, strain=0.05, record_every=0.01, checkpoint_every=0.05),
                          str(above), cache=cache, log=open(os.devnull, "w")).run()
    with pytest.raises(ValueError, match="P_star"):
        shear.ShearRun.continue_from(str(above), ShearParams(N=64, I=0.05, P_star=2.0), str(tmp_path / "b"))


def test_chains_go_down_in_i():
    rec = lambda **kw: ShearParams(N=64, **kw).to_record()  # noqa: E731
    runs = [("w01", rec(I=0.1, P_star=1.0)), ("w1", rec(I=1.0, P_star=1.0, strain=4)), ("d01", rec(I=0.1)),
            ("w001", rec(I=0.01, P_star=1.0, target_mu=0.01)), ("v01", rec(I=0.1, P_star=1.0, V=1e-2))]
    assert chains(runs) == {"w1": None, "w01": "w1", "w001": "w01", "d01": None, "v01": None}


def test_a_sweep_runs_a_chain_in_order(cache, tmp_path):
    table = tmp_path / "t.table"
    table.write_text("description N I P_star strain record_every checkpoint_every\n"
                     "low 64 0.05 1 0.1 0.01 0.1\nhigh 64 0.1 1 0.1 0.01 0.1\n")
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "yade_scripts.sweep", str(table), "--out", str(out), "--workers", "2",
                        "--continuation"], cwd=REPO, env=dict(os.environ, WETGRAN_PACKINGS=cache), capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    meta = json.loads((out / "low" / "params.json").read_text())
    assert meta["continued_from"]["folder"] == str(out / "high")
    assert "continued_from" not in json.loads((out / "high" / "params.json").read_text())
    assert (pd.read_csv(out / "summary.csv")["status"] == "complete").all()
    # A chain's run kept without its state (as analysis/reference keeps all but the heads):
    # the run below it would start from a fresh packing, so nothing starts, and it says why.
    shutil.rmtree(out / "low")
    for f in (runfolder.CHECKPOINT_META, runfolder.CHECKPOINT_SCENE):
        (out / "high" / f).unlink()
    again = subprocess.run([sys.executable, "-m", "yade_scripts.sweep", str(table), "--out", str(out), "--workers", "1",
                            "--continuation"], cwd=REPO, env=dict(os.environ, WETGRAN_PACKINGS=cache), capture_output=True,
                           text=True, timeout=600)
    assert again.returncode != 0 and "ended without the state" in again.stderr and "high" in again.stderr, again.stderr
    assert not (out / "low").exists()
