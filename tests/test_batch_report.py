"""The batch report on hand-made batches of summaries with known constitutive laws, and the
one rule it shares with the study report (``analysis.study``)."""
import json
import math
import re

import numpy as np
import pandas as pd
import pytest

from analysis import report, study_report
from yade_scripts.core import runfolder
from yade_scripts.core.params import ShearParams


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


def _study_folder(root, p_stars):
    """Main runs at each P* of ``p_stars`` (6 I each) obeying Eq. 10 with mu_0 = 0.35 + 0.4/P*,
    and a variant run (V = 1e-2) that no fit may use."""
    rng = np.random.default_rng(7)
    for ps in p_stars:
        for i in (0.01, 0.0316, 0.1, 0.178, 0.316, 0.562):
            mu = 0.35 + 0.4 / ps + 0.6 * i**0.7 + rng.normal(0, 0.004)
            phi = 1 / (1 / 0.59 + 0.4 * i**0.8) + rng.normal(0, 8e-4)
            _summary(root / f"main-P{ps:g}-I{i:g}", ShearParams(N=4000, I=i, P_star=ps, strain=10, steady_from=4),
                     mu, phi, -0.3 / ps if math.isfinite(ps) else 0.0)
    _summary(root / "volume-P1-I0.01", ShearParams(N=4000, I=0.01, P_star=1.0, V=1e-2, strain=10, steady_from=4),
             2.0, 0.5, -0.9)


def _summary(path, p, mu, phi, cap):
    values = dict(mu_star=(mu, 0.004), Phi=(phi, 8e-4), z_c=(4.0, 0.01), z_d=(0.5, 0.01), capillary_22=(cap, 0.002),
                  N1=(0.05, 0.01), N2=(0.02, 0.01))
    f = runfolder.RunFolder(str(path))
    f.start(dict(p.to_record(), averaging_start=4.0, rupture_distance=p.rupture_distance))
    f.write_summary(dict(params=p.to_record(), status="complete", cpu=3600.0, wall=1800.0, steps=1,
                         values={k: dict(mean=m, error=e, converged=True) for k, (m, e) in values.items()}))


def _line(text):
    """(c, mu_1) as the report prints them."""
    return re.search(r"c = ([0-9.]+ ± [0-9.e-]+) F0/a\^2, mu_1 = ([0-9.]+ ± [0-9.e-]+)", text).groups()


@pytest.mark.parametrize("min_p_star, states", [(1.0, 3), (0.4, 4)])
def test_the_batch_and_the_study_report_draw_one_mohr_coulomb_line(tmp_path, min_p_star, states):
    # P* = 0.436 has its own fit: the batch report used to put it on the line (every finite
    # P* with a fit), the study report not (P* >= 1). One rule now, and one knob.
    _study_folder(tmp_path, (0.436, 1.0, 2.0, 5.0, math.inf))
    batch = open(report.report(str(tmp_path), str(tmp_path / "batch"), min_p_star)).read()
    full = open(study_report.study_report(str(tmp_path), str(tmp_path / "study"), min_p_star=min_p_star)).read()
    assert _line(batch) == _line(full)
    assert f"the {states} finite P* >= {min_p_star:g} with a fit" in batch
    table = pd.read_csv(tmp_path / "batch" / "runs.csv")
    assert "volume-P1-I0.01" in set(table["run"])  # listed, but in no fit: the line is the same with it


def test_too_few_fits_give_no_line_and_say_why(tmp_path):
    _study_folder(tmp_path, (0.436, 1.0, 2.0, math.inf))
    text = open(report.report(str(tmp_path))).read()
    assert "No line: the Eq. 10 limits mu_0(P*) of the 2 finite P* >= 1 with a fit" in text
    assert "mu_1 =" not in text  # no fall-back to the smallest-I runs
