"""The report end to end: on a small real run (snapshots checked against the recorded
stresses) and on a hand-made batch of summaries with known constitutive laws."""
import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from analysis import report, stress, structure


@pytest.fixture(scope="module")
def wet_run(tmp_path_factory):
    from yade_scripts import shear
    from yade_scripts.common.params import ShearParams
    out = tmp_path_factory.mktemp("run")
    cache = str(tmp_path_factory.mktemp("packings"))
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
    run = report.load_run(str(wet_run))
    grains, pairs, h = report.read_snapshot(run, run.snapshots.iloc[-1])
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
    from yade_scripts.common import units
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


def _fake_batch(root):
    """Runs at 3 P* and inf, I = 1e-3 ... 0.316, obeying Eq. 10 with known parameters."""
    truth = {math.inf: (0.30, 0.70, 0.6, 0.60, 0.5, 0.8), 1.0: (0.45, 0.70, 0.6, 0.57, 0.5, 0.8),
             2.0: (0.38, 0.70, 0.6, 0.58, 0.5, 0.8), 5.0: (0.33, 0.7, 0.6, 0.59, 0.5, 0.8)}
    rng = np.random.default_rng(3)
    for ps, (mu0, c, alpha, phi0, e, nu) in truth.items():
        for k, i in enumerate(10.0 ** np.arange(-3, -0.4, 0.5)):
            mu = mu0 + c * i**alpha + rng.normal(0, 0.003)
            phi = 1 / (1 / phi0 + e * i**nu) + rng.normal(0, 3e-4)
            values = dict(mu_star=dict(mean=mu, error=0.003), Phi=dict(mean=phi, error=3e-4),
                          z_c=dict(mean=4.0, error=0.01), z_d=dict(mean=1.0, error=0.01),
                          capillary_22=dict(mean=-(mu0 / 0.30 - 1), error=0.01))
            d = root / f"run-{ps}-{k}"
            d.mkdir()
            (d / "summary.json").write_text(json.dumps(dict(params=dict(N=4000, I=i, P_star=ps, V=1e-3), wall=1.0,
                                                            values=values)))
    return truth


def test_batch_report_fits_the_laws_and_the_yield_locus(tmp_path):
    truth = _fake_batch(tmp_path)
    target = report.report(str(tmp_path))
    text = open(target).read()
    runs = pd.read_csv(tmp_path / "report" / "runs.csv")
    assert len(runs) == 4 * 6
    fits_block = text.split("## Constitutive fits")[1]
    for ps, (mu0, *_rest) in truth.items():
        row = next(line for line in fits_block.splitlines() if line.startswith(f"| P* = {ps:g} |"))
        fitted, err = map(float, re.search(r"\| ([0-9.]+) ± ([0-9.e-]+),", row).groups())
        assert abs(fitted - mu0) < 4 * err, row
    assert "Mohr-Coulomb" in text and (tmp_path / "report" / "yield_locus.png").exists()
    assert (tmp_path / "report" / "mu_star_vs_I.png").exists() and "Effective pressure" in text


def test_analysis_imports_without_yade():
    # YADE made unimportable: the analysis package (and the YADE-free parameter module it
    # shares with the driver) must load and pull in no yade module.
    code = ("import sys\n"
            "class NoYade:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'yade' or name.startswith('yade.'):\n"
            "            raise ImportError('YADE is blocked in this test')\n"
            "sys.meta_path.insert(0, NoYade())\n"
            "import analysis.report, analysis.bench\n"
            "print(sorted(m for m in sys.modules if m == 'yade' or m.startswith('yade.')))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
