"""The run report end to end, on a small real run (snapshots checked against the recorded
stresses). The batch report: ``test_batch_report``."""
import os
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from analysis import runs, stress, structure

pytestmark = [pytest.mark.yade, pytest.mark.slow]


@pytest.fixture(scope="module")
def wet_run(tmp_path_factory, cache):
    from yade_scripts import shear
    from yade_scripts.core.params import ShearParams
    out = tmp_path_factory.mktemp("run")
    run = shear.ShearRun.create(ShearParams(N=96, I=0.1, P_star=1.0, strain=1.0, steady_from=0.3, record_every=0.01,
                                            snapshot_every=0.1, endings=True, checkpoint_every=0),
                                str(out), cache=cache, log=open(os.devnull, "w"))
    run.run()
    run.record()  # one record and one snapshot of the same state
    run.snapshot()
    run.finish()
    return out


def test_snapshot_measurements_agree_with_the_recorded_series(wet_run):
    ts = pd.read_csv(wet_run / "timeseries.csv")
    run = runs.load_run(str(wet_run))
    grains, pairs, h = runs.read_snapshot(run, run.snapshots.iloc[-1])
    assert int(run.snapshots.iloc[-1]["iter"]) == ts["iter"].iloc[-1]
    last = ts.iloc[-1]
    s = stress.pair_stresses(pairs, abs(np.linalg.det(h)))
    scale = abs(last["s22"])
    for part in ("contact", "distant", "capillary", "elastic", "viscous", "tangential"):
        for c, (i, j) in {"11": (0, 0), "22": (1, 1), "12": (0, 1), "23": (1, 2)}.items():
            sym = 0.5 * (s[part][i, j] + s[part][j, i])
            assert sym == pytest.approx(last[f"{part}_{c}"], abs=1e-9 * scale), (part, c)
    z = structure.coordination(pairs, len(grains))
    assert (z.z_c, z.z_d) == (pytest.approx(last["z_c"]), pytest.approx(last["z_d"]))
    assert structure.solid_fraction(len(grains), abs(np.linalg.det(h)), 1.0) == pytest.approx(last["Phi"], rel=1e-12)
    from yade_scripts.core import units
    gdot = run.snapshots.iloc[-1]["shear_rate"]
    L = np.zeros((3, 3))
    L[0, 1], L[1, 1] = gdot, last["D22"]
    kin = stress.kinetic_stress(grains[["x", "y", "z"]], grains[["vx", "vy", "vz"]], units.MASS, L,
                                abs(np.linalg.det(h)))
    for c, (i, j) in {"11": (0, 0), "22": (1, 1), "12": (0, 1)}.items():
        assert kin[i, j] == pytest.approx(last[f"kinetic_{c}"], rel=1e-9)  # the same L = (gdot, D22) as the engine


def test_report_of_a_run_has_every_section_and_its_figures(wet_run, tmp_path):
    out = tmp_path / "rep"
    done = subprocess.run([sys.executable, "-m", "analysis", "report", str(wet_run), "--out", str(out)],
                          capture_output=True, text=True, check=True)
    text = (out / "report.md").read_text()
    assert done.stdout.strip() == str(out / "report.md")
    for title in ("Steady state", "Stress partitions", "Liquid", "Structure", "Force distributions",
                  "Velocity and solid-fraction profiles", "Contact and bridge lifetimes", "Clusters"):
        assert f"## {title}" in text
    assert "Skipped" not in text
    for png in re.findall(r"\]\(([^)]+\.png)\)", text):
        assert (out / png).stat().st_size > 5000, png
    z_c = float(re.search(r"\| z_c \| ([0-9.]+) \|", text.split("## Structure")[1]).group(1))
    assert 2 < z_c < 7
