"""Every write under a run folder goes through ``core.runfolder``: watched while it happens
(``write_audit/sitecustomize.py`` in every process), during a demo-sized run with its
report and VTK export, and a 2-run sweep. A static grep could not see computed paths."""
import json
import os
import shutil
import subprocess
import sys

import pytest

from tests.conftest import REPO

pytestmark = [pytest.mark.yade, pytest.mark.slow]
AUDIT = os.path.join(REPO, "tests", "write_audit")

RUN = """
from analysis import report, vtk_export
from yade_scripts.cli.demo_shear import PARAMS
from yade_scripts.shear import ShearRun
import dataclasses
p = dataclasses.replace(PARAMS, strain=0.6, steady_from=0.2, checkpoint_every=0.2, snapshot_every=0.1)
ShearRun.create(p, "demo").run()
report.report("demo")
vtk_export.export("demo")
"""
TABLE = "description N I P_star strain record_every checkpoint_every\na 64 0.1 1 0.2 0.01 0.1\nb 64 0.1 inf 0.2 0.01 0.1\n"


def _run_folders(root):
    return [d for d, _, files in os.walk(root) if "params.json" in files]


def test_every_write_under_a_run_folder_goes_through_runfolder(tmp_path, cache):
    work, log = tmp_path / "work", tmp_path / "audit.log"
    work.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([AUDIT, REPO, os.environ.get("PYTHONPATH", "")]),
               WETGRAN_AUDIT_LOG=str(log), WETGRAN_AUDIT_ROOT=str(work), WETGRAN_PACKINGS=cache,
               OMP_NUM_THREADS="1")
    done = subprocess.run([sys.executable, "-c", RUN], cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    (tmp_path / "t.table").write_text(TABLE)
    (work / "sweep").mkdir()  # a card's sweep: the sweep stores the card in each run folder
    shutil.copyfile(os.path.join(REPO, "yade_scripts", "tables", "glass_beads_water.card.toml"), work / "sweep" / "card.toml")
    done = subprocess.run([sys.executable, "-m", "yade_scripts.sweep", str(tmp_path / "t.table"), "--out", "sweep",
                           "--workers", "2"], cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    runs = [os.path.realpath(d) for d in _run_folders(work)]
    assert len(runs) == 3
    events = [json.loads(line) for line in log.read_text().splitlines()]
    inside = [e for e in events if any(e["path"].startswith(r + os.sep) for r in runs)]
    wrong = [e for e in inside if not e["owner"]]
    assert not wrong, wrong[:10]
    seen = {(e["event"], os.path.basename(e["path"])) for e in inside}
    for expected in (("open", "timeseries.csv"), ("open", "endings.csv"), ("h5py.File", "snapshots.h5"),
                     ("O.save", "checkpoint.yade.gz.tmp.yade.gz"), ("os.replace", "checkpoint.yade.gz"),
                     ("os.replace", "checkpoint.json"), ("os.replace", "summary.json"), ("os.replace", "cost.csv"),
                     ("os.replace", "cost.png"), ("os.replace", "timeseries.png"), ("os.replace", "report.md"),
                     ("os.replace", "snapshots.pvd"), ("open", "run.log"), ("os.replace", "attempts.json"),
                     ("open", ".sweep-lock"), ("os.replace", "card.toml")):
        assert expected in seen, expected  # the audit saw the writes it is about
