"""Folders written by the previous format (version 2, stored in ``data/format2-folders.tar.gz``,
written by the package at commit 98c6e52) go on with today's code: a run killed after a
checkpoint, whose scene's recorders call the module global ``s.ACTIVE``, and a sweep folder
that kept its runs' states in ``state/<name>.json`` (a: complete; b: its process killed
mid-run, one try; c: given up after 3 tries)."""
import json
import os
import subprocess
import sys
import tarfile

import numpy as np
import pandas as pd
import pytest

from tests.conftest import REPO

pytestmark = [pytest.mark.yade, pytest.mark.slow]
STORED = os.path.join(REPO, "tests", "data", "format2-folders.tar.gz")


@pytest.fixture
def stored(tmp_path):
    with tarfile.open(STORED) as tar:
        tar.extractall(tmp_path, filter="data")
    return tmp_path / "v2"


def test_a_format2_checkpoint_resumes_with_todays_recorders(stored):
    from yade import wrapper

    from yade_scripts import shear
    from yade_scripts.core import runfolder
    run_dir = stored / "run"
    before = pd.read_csv(run_dir / "timeseries.csv")
    ckpt = json.loads((run_dir / "checkpoint.json").read_text())["iter"]
    run = shear.ShearRun.resume(str(run_dir), log=open(os.devnull, "w"))
    commands = {r.label: r.command for r in shear.O.engines if isinstance(r, wrapper.PyRunner)}
    assert set(commands) == {"recorder", "snapshotter"} and all("bound_run()" in c for c in commands.values())
    summary = run.run()
    assert summary["status"] == "complete" and "mu_star" in summary["values"]
    after = pd.read_csv(run_dir / "timeseries.csv")
    kept = before[before["iter"] < ckpt]
    pd.testing.assert_frame_equal(after.iloc[: len(kept)], kept)
    steps = np.diff(after["iter"])
    assert (steps == steps[0]).all()  # no row lost or written twice
    folder = runfolder.RunFolder(str(run_dir))
    assert folder.format_version() == runfolder.FORMAT_VERSION
    frames = folder.snapshot_index()["iter"]
    assert frames.is_monotonic_increasing and frames.is_unique


def _sweep(out, cache, *extra):
    return subprocess.run([sys.executable, "-m", "yade_scripts.sweep", str(out / "table.txt"), "--out", str(out),
                           "--workers", "2", *extra], cwd=REPO, capture_output=True, text=True, timeout=600,
                          env=dict(os.environ, WETGRAN_PACKINGS=cache))


def test_a_format2_sweep_folder_goes_on_from_its_state_files(stored, cache):
    out = stored / "sweep"
    a_summary = (out / "a" / "summary.json").read_text()
    done = _sweep(out, cache)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "1 run(s) failed before and are left alone" in done.stdout and "1 done already, 1 to run" in done.stdout
    assert not (out / "state").exists()
    assert (out / "a" / "summary.json").read_text() == a_summary  # complete: not run again
    b = json.loads((out / "b" / "summary.json").read_text())
    assert b["status"] == "complete"
    assert "resuming" in (out / "b" / "run.log").read_text()
    tries = json.loads((out / "b" / "attempts.json").read_text())
    assert len(tries) == 2 and "ended" not in tries[0] and tries[1]["outcome"] == "complete"  # the killed try counts
    c = json.loads((out / "c" / "summary.json").read_text())
    assert c["status"] == "failed" and "status -9" in c["failure"] and c["tries"] == 3
    rows = pd.read_csv(out / "summary.csv").set_index("run")
    assert rows.loc["b", "status"] == "complete" and rows.loc["c", "status"] == "failed"
    again = _sweep(out, cache, "--retry-failed")
    assert again.returncode == 0, again.stdout[-3000:] + again.stderr[-3000:]
    assert json.loads((out / "c" / "summary.json").read_text())["status"] == "complete"
    assert "tried again (--retry-failed)" in (out / "c" / "run.log").read_text()
