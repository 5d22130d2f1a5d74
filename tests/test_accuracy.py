"""The accuracy report on a synthetic folder: shifts from the reference, their significance,
and the cheapest setting that gives 1% on mu*."""
import math
import os

import numpy as np
import pandas as pd
import pytest

from analysis import accuracy
from yade_scripts.core import collect, runfolder
from yade_scripts.core import study as grid
from yade_scripts.core.params import ShearParams

CPU_PER_STRAIN_AT_N1000_DT01 = 100.0


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """Every line of the quick accuracy table with exact values: mu* = 0.5 everywhere but
    dt factor 0.3 (+0.05), error bar 0.5% of mu* at N = 1000 (as 1/sqrt(N)); CPU per
    strain proportional to N / dt."""
    root = tmp_path_factory.mktemp("accuracy")
    for row in grid.accuracy_grid(quick=True):
        p = ShearParams(**{k: v for k, v in row.items() if k != "description"})
        mu = 0.5 + (0.05 if p.dt_factor == 0.3 else 0.0)
        cpu = CPU_PER_STRAIN_AT_N1000_DT01 * p.N / 1000 * 0.1 / p.dt_factor * p.strain
        values = dict(mu_star=(mu, 0.0025 * math.sqrt(1000 / p.N)), Phi=(0.58, 0.0005), z_c=(4.0, 0.01))
        f = runfolder.RunFolder(str(root / row["description"]))
        f.start(dict(p.to_record(), averaging_start=p.steady_from, rupture_distance=p.rupture_distance))
        f.write_summary(dict(params=p.to_record(), status="complete", cpu=cpu, wall=cpu, steps=1, strain=p.strain,
                             values={k: dict(mean=m, error=e, converged=True) for k, (m, e) in values.items()}))
    return str(root)


def test_shifts_and_the_cheapest_setting(folder):
    t = accuracy.cost_for_target(accuracy.settings_table(collect.batch_table(folder)))
    dt = t[(t["setting"] == "dt_factor") & (t["P_star"] == 1.0)].set_index("value")
    assert dt.loc[0.3, "mu_star_shift"] == pytest.approx(0.05)
    assert dt.loc[0.3, "mu_star_significance"] == pytest.approx(0.05 / (math.sqrt(2) * 0.0025))
    assert not dt.loc[0.3, "unbiased"] and dt.loc[0.2, "unbiased"]
    # 0.5% over a 4-strain window: 1% needs 1 strain, plus the transient of 2: 3 strains.
    ref = t[t["setting"] == "reference"].iloc[0]
    assert ref["cpu_for_target"] == pytest.approx(3 * CPU_PER_STRAIN_AT_N1000_DT01)
    best = accuracy.cheapest(t)
    assert len(best) == 2  # one per state point (P* = 1 and dry at I = 0.1)
    for r in best.itertuples():  # dt 0.2 halves the cost; N = 500 halves it per strain but needs twice the window
        assert (r.setting, r.value) == ("dt_factor", 0.2)
        assert r.cpu_for_target == pytest.approx(1.5 * CPU_PER_STRAIN_AT_N1000_DT01)


def test_the_report(folder, tmp_path):
    text = open(accuracy.accuracy_report(folder, str(tmp_path))).read()
    assert "Which setting gives 1% on mu* at least cost" in text
    assert os.path.exists(tmp_path / "P1-I0.1-dt_factor.png")
    assert "16 runs" in text and np.isfinite(pd.read_csv(tmp_path / "accuracy.csv")["cpu_for_target"]).all()
