"""The shear driver on small assemblies: stress bookkeeping, feedback, scene contents, resume, batch."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from yade import utils, wrapper

from yade_scripts import pendular, shear
from yade_scripts.core import runfolder, scene_spec, units
from yade_scripts.core.params import ShearParams

pytestmark = pytest.mark.yade

O = shear.O
N = 256


def _run(cache, out, **kw):
    kw.setdefault("N", N)
    return shear.ShearRun.create(ShearParams(**kw), str(out), cache=cache, log=open(os.devnull, "w"))


@pytest.mark.slow
def test_stress_parts_add_up(cache, tmp_path):
    run = _run(cache, tmp_path, P_star=1.0, strain=0.05)
    O.run(600, True)
    d = {k: (runfolder.as_array(v) if hasattr(v, "trace") else v) for k, v in run.recorder.measure.stressParts().items()}
    contact = runfolder.as_array(run.servo.contactStress())
    scale = np.abs(contact).max()
    assert d["nDistant"] > 0 and d["nContacts"] > 0  # both kinds present
    np.testing.assert_allclose(d["contact"] + d["distant"], contact, atol=1e-12 * scale)
    np.testing.assert_allclose(runfolder.as_array(utils.getStress()), contact, atol=1e-12 * scale)
    by_force = d["capillary"] + d["elastic"] + d["viscous"] + d["tangential"]
    np.testing.assert_allclose(by_force, contact, atol=1e-10 * scale)
    L = runfolder.as_array(O.cell.velGrad)
    kin = np.zeros((3, 3))
    for b in O.bodies:
        v = np.array(b.state.vel) - L @ np.array(b.state.pos)
        kin -= b.state.mass * np.outer(v, v)
    np.testing.assert_allclose(d["kinetic"], kin / O.cell.volume, rtol=1e-9)
    assert d["capillary"][1, 1] > 0  # attraction is tension (YADE's sign) ...
    assert runfolder.compression(run.recorder.measure.stressParts()["capillary"])[1, 1] < 0  # ... negative once converted


@pytest.mark.parametrize("p_star", [math.inf, 1.0])
@pytest.mark.slow
def test_feedback_holds_sigma22_and_the_inertial_number(cache, tmp_path, p_star):
    # The servo ties the mean error to the net change of L2 over the window, |<e>| ~
    # |ln(L2 end/start)| / (G/gdot * window), G/gdot ~ 0.5-0.8 here: it falls as 1/window.
    # Measured on 8 packings (seeds 1-4, dry and P* = 1): windows of strain 3 gave <e> of
    # -1.3% ... +1.1% (sd 0.7%), windows of 6 gave -0.37% ... +0.13% (sd 0.17%, mean -0.18%).
    # The window starts once the initial dilation (Phi 0.63 -> 0.575) is over.
    run = _run(cache, tmp_path, I=0.1, P_star=p_star, strain=9.0, steady_from=3.0, checkpoint_every=0)
    s = run.run()
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    w = ts[ts["strain"] >= 3.0]
    s22 = w["s22"].mean()
    assert abs(s22 / units.PRESSURE - 1) < 0.01
    inertial = run.servo.shearRate * math.sqrt(units.MASS / (units.DIAMETER * s22))
    assert inertial == pytest.approx(0.1, rel=0.01)
    v = s["values"]
    assert s["homogeneous"] and v["Delta"]["mean"] < 0.1
    if math.isinf(p_star):
        assert 0.3 < v["mu_star"]["mean"] < 0.6 and 0.54 < v["Phi"]["mean"] < 0.62  # dry, I = 0.1
        assert v["z_d"]["mean"] == 0
    else:
        assert v["z_d"]["mean"] > 0 and v["capillary_22"]["mean"] < 0


def test_dry_scene_has_no_capillary_machinery(cache, tmp_path):
    _run(cache, tmp_path, N=64, strain=0.01)
    ig2, ip2, law = pendular.functors(pendular.interaction_loop(O.engines))
    collider = next(e for e in O.engines if isinstance(e, wrapper.InsertionSortCollider))
    assert ip2.forceModel == "none"
    assert ig2.interactionDetectionFactor == 1
    assert collider.boundDispatcher.functors[0].aabbEnlargeFactor <= 0  # unset: no enlargement
    assert not law.recordEndings
    assert [e.label for e in O.engines if isinstance(e, wrapper.PyRunner)] == ["recorder"]
    O.run(200, True)
    assert not any(i.phys.wet for i in O.interactions if i.isReal)


def test_resume_continues_the_series(cache, tmp_path):
    run = _run(cache, tmp_path, N=64, strain=0.25, checkpoint_every=0.1, record_every=0.01)
    run.run()
    before = pd.read_csv(tmp_path / "timeseries.csv")
    ckpt_iter = pd.read_json(tmp_path / "checkpoint.json", typ="series")["iter"]
    run = shear.ShearRun.resume(str(tmp_path), strain=0.4, log=open(os.devnull, "w"))
    assert O.iter == ckpt_iter
    run.run()
    after = pd.read_csv(tmp_path / "timeseries.csv")
    steps = np.diff(after["iter"])
    assert (steps == steps[0]).all()  # no row lost or written twice
    kept = before[before["iter"] < ckpt_iter]
    pd.testing.assert_frame_equal(after.iloc[: len(kept)], kept)
    assert after["strain"].iloc[-1] == pytest.approx(0.4, abs=0.011)
    assert (np.diff(after["wall"]) > 0).all()


@pytest.mark.slow
def test_an_old_folder_resumes_and_reports_with_the_law_it_ran(cache, tmp_path):
    # A folder of law version 1 ran the printed form under the name "maugis": resuming it
    # or reporting on it must keep the printed form, not switch to today's "maugis".
    run = _run(cache, tmp_path, N=64, P_star=1.0, force_model="maugis_printed", strain=0.1, checkpoint_every=0)
    run.run()
    ip2 = pendular.functors(pendular.interaction_loop(O.engines))[1]
    ip2.forceModel = "maugis"  # what the old checkpoint holds: the old name, pairs with printed coefficients
    run.checkpoint()
    for name, key in (("checkpoint.json", "params"), ("params.json", None), ("summary.json", "params")):
        d = json.loads((tmp_path / name).read_text())
        record = d[key] if key else d
        del record["law_version"]
        record["force_model"] = "maugis"
        (tmp_path / name).write_text(json.dumps(d))
    with pytest.warns(UserWarning, match="'maugis_printed'"):
        run = shear.ShearRun.resume(str(tmp_path), strain=0.15, log=open(os.devnull, "w"))
    ip2 = pendular.functors(pendular.interaction_loop(O.engines))[1]
    assert run.params.force_model == ip2.forceModel == "maugis_printed"
    wet = [i.phys for i in O.interactions if i.isReal and i.phys.wet]
    printed_s2 = 1e-3 / (2 * math.pi * 0.25)  # V/(2 pi R* h^2) times h^2, R* = a/4
    assert wet and all(p.bridgeCoefs[1] == pytest.approx(printed_s2, rel=1e-14) for p in wet)
    summary = run.run()
    assert summary["params"]["force_model"] == "maugis_printed" and summary["params"]["law_version"] == 2
    from analysis import runs
    with pytest.warns(UserWarning, match="law version 1"):
        assert runs.load_run(str(tmp_path)).params["force_model"] == "maugis_printed"


@pytest.mark.parametrize("I", [0.562, 1e-4])
@pytest.mark.slow
def test_extreme_settings_run_without_nan_or_runaway(cache, tmp_path, I):
    # About one record per 100 steps (gdot dt ~ 3e-4 I here).
    _run(cache, tmp_path, N=128, kappa=39000.0, V=1e-6, P_star=0.1, I=I, strain=1.0, record_every=0.03 * I)
    h0 = O.cell.hSize[1, 1]
    O.run(4000, True)
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    assert len(ts) > 10 and np.isfinite(ts.drop(columns="Delta").to_numpy()).all()
    assert 0.8 < O.cell.hSize[1, 1] / h0 < 1.25
    assert all(math.isfinite(c) for b in O.bodies for c in b.state.pos)


@pytest.mark.slow
def test_a_two_line_batch_table_gives_two_rows(cache, tmp_path):
    table = tmp_path / "table.txt"
    table.write_text("N I strain record_every\n64 0.1 0.1 0.005\n64 0.05 0.05 0.005\n")
    env = dict(os.environ, WETGRAN_PACKINGS=cache, WETGRAN_BATCH_OUT=str(tmp_path / "batch"))
    script = os.path.join(os.path.dirname(shear.__file__), "cli", "batch_job.py")
    for line in (2, 3):
        subprocess.run([sys.executable, script], env=dict(env, YADE_BATCH=f"{table}:{line}"), check=True,
                       capture_output=True)
    out = subprocess.run([sys.executable, "-m", "yade_scripts.cli.collect", str(tmp_path / "batch")], env=env,
                         check=True, capture_output=True, text=True)
    rows = pd.read_csv(tmp_path / "batch" / "summary.csv")
    assert len(rows) == 2 and sorted(rows["I"]) == [0.05, 0.1], out.stdout
    assert (rows["mu"] == 0.3).all() and rows["mu_star"].notna().all()  # friction and mu* kept apart


def test_snapshots_and_endings_only_when_asked(cache, tmp_path):
    run = _run(cache, tmp_path, N=64, P_star=1.0, strain=0.3, snapshot_every=0.1, endings=True, checkpoint_every=0)
    run.run()
    folder = runfolder.RunFolder(tmp_path)
    index = folder.snapshot_index()
    assert len(index) == 3 and (np.diff(index["strain"]) == pytest.approx(0.1, abs=0.002))
    assert (index["shear_rate"] == run.servo.shearRate).all() and (index["h11"] > 0).all()
    grains, pairs, _ = folder.snapshot(index.iloc[-1])
    assert len(grains) == 64 and (pairs["id1"] < pairs["id2"]).all()
    # Equal grains of diameter 1: the branch vector's length is 1 + gap, up to one step of
    # relative motion (gaps come from the step's force computation, positions from its end).
    vmax = np.sqrt(grains["vx"] ** 2 + grains["vy"] ** 2 + grains["vz"] ** 2).max()
    branch = np.sqrt(pairs["bx"] ** 2 + pairs["by"] ** 2 + pairs["bz"] ** 2)
    np.testing.assert_allclose(branch, 1 + pairs["gap"], atol=2 * vmax * O.dt)
    assert ((pairs["gap"] <= 0) == (pairs["is_contact"] == 1)).all()
    ends = pd.read_csv(tmp_path / "endings.csv")
    assert len(ends) > 0 and set(ends["kind"]) <= {"contact", "bridge"}
    np.testing.assert_allclose(ends["lifetime_strain"], (ends["end"] - ends["start"]) * run.servo.shearRate, rtol=1e-12)
    assert (ends.loc[ends["kind"] == "bridge", "end"] >= ends.loc[ends["kind"] == "bridge", "start"]).all()


def _wet_pairs():
    return [i for i in O.interactions if i.isReal and i.phys.wet]


@pytest.mark.slow
def test_changing_P_star_mid_run_keeps_the_contact_network(cache, tmp_path):
    # the static limits of the step alone (no collision limit), so that the bridges' slope can set it
    run = _run(cache, tmp_path, N=128, P_star=1.0, strain=1.0, checkpoint_every=0, impact_fraction=0.0)
    O.run(300, True)
    contacts = {(i.id1, i.id2): tuple(i.phys.shearForce) for i in O.interactions if i.isReal and i.phys.isContact}
    ages = {(i.id1, i.id2): i.phys.bridgeStart for i in _wet_pairs() if i.phys.bridge}
    dt_wet, ip2 = O.dt, pendular.functors(O.engines[2])[1]
    slope = ip2.contactSlope(0.5, 0.5)  # ~ Gamma; below the Hertz stiffness that sets dt at P* >= 0.01
    run.set_reduced_pressure(0.5)  # Gamma and F0 = pi Gamma a doubled
    np.testing.assert_allclose([i.phys.F0 for i in _wet_pairs()], 2 * units.PRESSURE * units.DIAMETER**2, rtol=1e-14)
    assert contacts == {(i.id1, i.id2): tuple(i.phys.shearForce) for i in O.interactions if i.isReal and i.phys.isContact}
    assert ages == {(i.id1, i.id2): i.phys.bridgeStart for i in _wet_pairs() if i.phys.bridge}
    assert O.dt == dt_wet
    run.set_reduced_pressure(0.002)  # the capillary slope now sets the step
    assert O.dt == pytest.approx(run.params.dt_factor * math.sqrt(units.MASS / (500 * slope)), rel=1e-12)
    run.set_reduced_pressure(math.inf)
    assert not _wet_pairs() and not any(i.phys.bridge or i.phys.fCap for i in O.interactions if i.isReal)
    assert O.dt == dt_wet
    O.run(300, True)
    assert run.recorder.measure.stressParts()["nDistant"] == 0 and run.recorder.measure.stressParts()["capillary"].trace() == 0
    run.set_reduced_pressure(1.0)  # wet again: bridges form on the pairs in contact at the next step
    O.run(1, True)
    touching = [i for i in O.interactions if i.isReal and i.phys.isContact]
    assert touching and all(i.phys.bridge and i.phys.bridgeStart == O.time - O.dt for i in touching)
    with pytest.warns(DeprecationWarning, match="set_reduced_pressure"):
        run.set_capillary_number(1.0)  # the old name, one release more
    assert [c["name"] for c in run.finish()["changes"]] == ["P_star"] * 5
    from analysis import report
    assert "Parameters changed mid-run" in open(report.run_report(str(tmp_path))).read()


def test_a_run_goes_on_after_its_summary(cache, tmp_path):
    run = _run(cache, tmp_path, N=64, strain=0.05, record_every=0.01, checkpoint_every=0)
    run.run()
    rows = len(pd.read_csv(tmp_path / "timeseries.csv"))
    dt = O.dt
    run.set_inertial_number(0.05)
    # the collision limit follows the flow: (0.1 / 0.05)^(3/20) longer (v_c ~ I^(3/4), t_H ~ v^(-1/5))
    assert O.dt == pytest.approx(scene_spec.time_step(run.params), rel=1e-12)
    assert O.dt / dt == pytest.approx(2 ** 0.15, rel=1e-9)
    run.params = shear.dataclasses.replace(run.params, strain=0.1)
    run.run()
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    assert len(ts) > rows and ts["strain"].iloc[-1] == pytest.approx(0.1, abs=0.011)
    assert ts["iter"].is_monotonic_increasing


def test_the_shell_helper_in_the_yade_launcher(cache, tmp_path):
    # What a user types in the yade shell, run by the launcher itself (-n: no GUI, -x: exit after).
    script = tmp_path / "shell.py"
    script.write_text(f"""
from yade import plot
from yade_scripts import pendular, shear
run = shear.scene_for_shell({str(tmp_path / 'out')!r}, N=64, P_star=1.0, strain=0.05, record_every=0.005)
O.run(1500, True)
rows = len(plot.data["strain"])
loop = pendular.interaction_loop(O.engines)

def same_as_table():
    # What a shell user reads of the pairs is what PendularLoop's table holds.
    for i in O.interactions:
        if not i.isReal:
            continue
        t = loop.tableState(i.id1, i.id2)
        if t is None or t["normal"] != i.geom.normal or t["shearForce"] != i.phys.shearForce or t["fCap"] != i.phys.fCap \
                or t["normalForce"] != i.phys.normalForce or t["bridge"] != i.phys.bridge:
            return False
    return True

checks = [same_as_table()]
O.step()
checks.append(same_as_table())
O.run()
import time
time.sleep(0.5)
shear.pause()  # O.pause() and O.wait() return before the step in progress ends (shear.pause)
checks.append(same_as_table())
run.set_inertial_number(0.05)
run.set_reduced_pressure(2.0)
O.run(1500, True)
checks.append(same_as_table())
changes = [c["name"] for c in run.finish()["changes"]]
print("SHELL", rows, len(plot.data["strain"]), changes, checks)
""")
    yade = os.path.join(os.environ["YADE_PREFIX"], "bin", "yade-double")
    done = subprocess.run([yade, "-n", "-x", str(script)], env=dict(os.environ, WETGRAN_PACKINGS=cache),
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    line = next((ln for ln in done.stdout.splitlines() if ln.startswith("SHELL")), None)
    assert line is not None, done.stdout[-2000:] + done.stderr[-2000:]
    _, before, after, changes = line.split(" ", 3)
    assert 5 <= int(before) < int(after) and changes == "['I', 'P_star'] [True, True, True, True]"


def test_a_checkpoint_loaded_with_O_load_alone_records_into_its_run(cache, tmp_path):
    # The saved scene names its folder, not a module global: a fresh process that only
    # loads it and steps goes on recording into the run, as ShearRun.resume would.
    run = _run(cache, tmp_path, N=64, strain=0.25, checkpoint_every=0.1, record_every=0.01)
    run.run()
    ckpt_iter = json.loads((tmp_path / "checkpoint.json").read_text())["iter"]
    code = ("from yade.wrapper import Omega\nO = Omega()\n"
            f"O.load({str(tmp_path / 'checkpoint.yade.gz')!r})\nO.run(2000, True)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and "binding it to" in done.stderr, done.stderr[-2000:]
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    steps = np.diff(ts["iter"])
    assert (steps == steps[0]).all() and ts["iter"].iloc[-1] > ckpt_iter + 1000  # cut back to it, then on
