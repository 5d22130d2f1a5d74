"""Faults on small assemblies: a killed job, corrupted checkpoints, a diverging state, two
jobs needing one packing, and a summary that cannot be computed."""
import hashlib
import io
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
from yade import Vector3

from yade_scripts import packing, shear
from yade_scripts.core import collect, runfolder
from yade_scripts.core.params import ShearParams

pytestmark = pytest.mark.yade

O = shear.O
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(cache, out, **kw):
    return shear.ShearRun.create(ShearParams(**kw), str(out), cache=cache, log=open(os.devnull, "w"))


def _wait_for(condition, proc, timeout=300):
    deadline = time.time() + timeout
    while not condition():
        assert proc.poll() is None, proc.communicate()[1][-3000:]
        assert time.time() < deadline
        time.sleep(0.05)


@pytest.mark.slow
def test_kill_9_then_resume_loses_and_repeats_nothing(cache, tmp_path):
    out = tmp_path / "run"
    code = (f"from yade_scripts.shear import ShearRun\nfrom yade_scripts.core.params import ShearParams\n"
            f"ShearRun.create(ShearParams(N=200, P_star=1.0, strain=1.5, record_every=0.01, checkpoint_every=0.2, "
            f"snapshot_every=0.1, endings=True), {str(out)!r}, cache={cache!r}).run()\n")
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))

    def past_second_checkpoint():
        try:
            ckpt = json.loads((out / "checkpoint.json").read_text())
        except (OSError, ValueError):
            return False
        return ckpt["strain"] > 0.35 and pd.read_csv(out / "timeseries.csv")["strain"].max() > ckpt["strain"] + 0.05

    try:
        _wait_for(past_second_checkpoint, proc)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    before = pd.read_csv(out / "timeseries.csv")
    ckpt_iter = json.loads((out / "checkpoint.json").read_text())["iter"]
    assert before["iter"].max() > ckpt_iter  # rows after the checkpoint were written, then the job died

    summary = shear.ShearRun.resume(str(out), log=open(os.devnull, "w")).run()
    ts = pd.read_csv(out / "timeseries.csv")
    assert (np.diff(ts["strain"]) > 0).all()
    steps = np.diff(ts["iter"])
    assert (steps == steps[0]).all()  # one row per record_every: none lost, none twice
    assert ts["strain"].iloc[-1] == pytest.approx(1.5, abs=0.011)
    kept = before[before["iter"] < ckpt_iter]
    pd.testing.assert_frame_equal(ts.iloc[: len(kept)], kept)
    folder = runfolder.RunFolder(out)
    index = folder.snapshot_index()
    assert (np.diff(index["iter"]) > 0).all() and len(index) == 15  # one per 0.1 strain, none twice
    assert all(len(folder.snapshot(row)[0]) == 200 for _, row in index.iterrows())
    ends = pd.read_csv(out / "endings.csv")
    assert len(ends) > 0 and not ends.duplicated(["id1", "id2", "kind", "start_iter"]).any()
    assert (ends["end_iter"] < summary["steps"]).all() and summary["status"] == "complete"


@pytest.mark.slow
def test_a_checkpoint_holds_every_ending_so_far(cache, tmp_path):
    run = _run(cache, tmp_path, N=64, P_star=1.0, strain=1.0, record_every=0.5, endings=True, checkpoint_every=0)
    O.run(3000, True)  # before the first record (every ~5000 steps)
    assert run.law.nEndings > 0  # endings since the last record, not yet written
    run.checkpoint()
    assert run.law.nEndings == 0  # written before the scene was saved: a resume cannot lose them


def test_a_job_killed_between_the_two_checkpoint_files_resumes_from_the_scene(cache, tmp_path):
    run = _run(cache, tmp_path, N=64, strain=0.2, record_every=0.005, checkpoint_every=0)
    O.run(800, True)
    run.checkpoint()
    old_json = (tmp_path / "checkpoint.json").read_text()
    O.run(800, True)
    run.checkpoint()
    (tmp_path / "checkpoint.json").write_text(old_json)  # the new scene was saved, its json not yet
    log = io.StringIO()
    run = shear.ShearRun.resume(str(tmp_path), log=log)
    assert O.iter == json.loads(O.tags[shear.CHECKPOINT_TAG])["iter"] > json.loads(old_json)["iter"]
    assert "using the scene's metadata" in log.getvalue()
    run.run()
    steps = np.diff(pd.read_csv(tmp_path / "timeseries.csv")["iter"])
    assert (steps == steps[0]).all()


def _digests(folder):
    return {f: hashlib.sha256((folder / f).read_bytes()).hexdigest() for f in sorted(os.listdir(folder))
            if (folder / f).is_file()}


@pytest.mark.parametrize("name,damage", [("checkpoint.yade.gz", "truncate"), ("checkpoint.json", "truncate"),
                                         ("checkpoint.json", "garbage"), ("checkpoint.yade.gz", "remove")])
def test_a_damaged_checkpoint_is_named_and_nothing_is_overwritten(cache, tmp_path, name, damage):
    _run(cache, tmp_path, N=64, strain=0.1, record_every=0.005, checkpoint_every=0.03).run()
    target = tmp_path / name
    if damage == "truncate":
        target.write_bytes(target.read_bytes()[: target.stat().st_size // 2])
    elif damage == "garbage":
        target.write_text("{not json")
    else:
        target.unlink()
    before = _digests(tmp_path)
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        shear.ShearRun.resume(str(tmp_path), log=open(os.devnull, "w"))
    assert _digests(tmp_path) == before


@pytest.mark.parametrize("fault", ["nan_velocity", "exploded_cell"])
def test_a_diverging_run_stops_within_one_record_and_is_marked_failed(cache, tmp_path, fault):
    runs = tmp_path / "batch"
    log = io.StringIO()
    run = shear.ShearRun.create(ShearParams(N=64, P_star=1.0, strain=1.0, record_every=0.01, checkpoint_every=0.05),
                                str(runs / "bad"), cache=cache, log=log)
    O.run(1500, True)
    run.checkpoint()
    ckpt = (runs / "bad" / "checkpoint.json").read_text()
    strain0 = run.servo.strain
    if fault == "nan_velocity":
        O.bodies[3].state.vel = Vector3(float("nan"), 0, 0)
    else:
        O.cell.hSize = O.cell.hSize * 3.0
    s = run.run()
    ts = pd.read_csv(runs / "bad" / "timeseries.csv")  # readable
    assert s["status"] == "failed" and "values" not in s
    assert ts["strain"].iloc[-1] - strain0 <= run.params.record_every + 1e-9
    expected = "non-finite" if fault == "nan_velocity" else "exploded"
    assert expected in s["failure"] and f"strain {ts['strain'].iloc[-1]:.4g}" in s["failure"]
    assert expected in log.getvalue()
    assert (runs / "bad" / "checkpoint.json").read_text() == ckpt  # the diverged state was not checkpointed
    (runs / "crashed").mkdir()  # a job that died before its summary
    (runs / "crashed" / "params.json").write_text(json.dumps(ShearParams(N=64).to_record()))
    table = collect.batch_table(str(runs)).set_index("run")
    assert table.loc["bad", "status"] == "failed" and expected in table.loc["bad", "failure"]
    assert table.loc["crashed", "status"] == "started"


@pytest.mark.slow
def test_two_jobs_needing_one_packing_prepare_it_once(tmp_path):
    code = ("import hashlib, sys\nfrom yade_scripts import packing\nfrom yade_scripts.core import scene_spec\n"
            "from yade_scripts.core.params import ShearParams\n"
            f"p = packing.load_or_prepare({str(tmp_path)!r}, scene_spec.spec(ShearParams(N=96, seed=3)).packing)\n"
            "print('DIGEST', hashlib.sha256(p['positions'].tobytes()).hexdigest())\n")
    procs = [subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    logs = "".join(err for _, err in outs)
    assert logs.count("packing: N=96") == 1, logs  # prepared once
    assert len({out.split("DIGEST")[1] for out, _ in outs}) == 1  # both read the same, whole file
    assert [f for f in os.listdir(tmp_path) if f.endswith(".npz")] == [os.path.basename(
        packing.packing_path(str(tmp_path), 96, 3, 8400.0, 0.3, 1.0))]


def test_a_summary_that_cannot_be_computed_says_why(cache, tmp_path):
    # What a shell user did: a run to the default strain 10, parameters changed early, finish().
    log = io.StringIO()
    run = shear.ShearRun.create(ShearParams(N=64, P_star=1.0), str(tmp_path), cache=cache, log=log)
    O.run(2000, True)
    run.set_inertial_number(0.05)
    run.set_reduced_pressure(2.0)
    O.run(500, True)
    s = run.finish()
    assert "values" not in s and s["status"] == "partial"
    assert "averaging start at strain 5" in s["problem"] and "half the target strain 10" in s["problem"]
    assert s["problem"] in log.getvalue()
    assert json.loads((tmp_path / "summary.json").read_text())["problem"] == s["problem"]
