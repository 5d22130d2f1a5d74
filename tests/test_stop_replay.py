"""The stop replayed on recorded runs (``analysis.stop_replay``): hand-built replicas of
known means, consistent with one another or shifted apart, and the chi-square that tells
the two; the command line on such a folder."""
import numpy as np
import pandas as pd
import pytest

from analysis import __main__ as cli
from analysis import stop_replay
from analysis.stop_coverage import ar1
from yade_scripts.core import runfolder
from yade_scripts.core.params import ShearParams

RECORDS = 800  # 8 strains at 0.01
TAU = 3.0      # records
MU, SIGMA = 0.4, 0.02  # record sd: 400 records give 0.4 % on mu*, a 2 % target stops early


def _replica(root, name, seed, offset, rng):
    p = ShearParams(N=1000, I=0.01, P_star=float("inf"), strain=8, seed=seed, target_mu=0.02)
    strain = 0.01 * np.arange(1, RECORDS + 1)
    mu = MU + offset + SIGMA * ar1(RECORDS, TAU, rng)
    ts = pd.DataFrame(dict(strain=strain, s11=1.0, s22=1.0, s33=1.0, s12=-mu,
                           Phi=0.59 + 2e-4 * ar1(RECORDS, TAU, rng), z_c=4.0, z_d=0.0,
                           Delta=0.03 + 0.005 * rng.normal(size=RECORDS)))
    f = runfolder.RunFolder(str(root / name))
    f.start(p.to_record())
    ts.to_csv(f.file(runfolder.TIMESERIES), index=False)
    f.write_summary(dict(params=p.to_record(), status="complete", cpu=1.0, wall=1.0, steps=1,
                         values=dict(mu_star=dict(mean=float(mu[50:].mean()), error=0.002, converged=True))))


def _folder(root, offsets, rng):
    for k, off in enumerate(offsets):
        _replica(root, f"qs-Pinf-I0.01-seed{k + 1}", k + 1, off, rng)
    return stop_replay.replay(str(root))


def test_consistent_replicas_pass_and_shifted_ones_fail(tmp_path):
    rng = np.random.default_rng(4)
    same = _folder(tmp_path / "same", [0.0] * 6, rng)
    assert len(same) == 6 and same["stopped"].all()      # a 2 % target is met inside 8 strains
    assert (same["end"] < same["recorded"]).all()         # ... before the last record
    assert np.all(np.abs(same["mu_star"] - MU) < 5 * same["mu_star_error"])
    chi2, dof, p = stop_replay.consistency(same, "mu_star")
    assert dof == 5 and p > 1e-3
    # each replica 8 of its own error bars (about 0.5 % of mu*, from the window it stopped on) apart
    shift = 8 * float(same["mu_star_error"].mean())
    apart = _folder(tmp_path / "apart", [shift * k for k in range(6)], rng)
    chi2, dof, p = stop_replay.consistency(apart, "mu_star")
    assert dof == 5 and p < 1e-6


def test_a_run_without_targets_is_refused():
    with pytest.raises(ValueError, match="no stop to replay"):
        stop_replay.replay_run(pd.DataFrame(dict(strain=[0.1])), ShearParams(strain=8).to_record())


def test_the_command_line_writes_the_report(tmp_path):
    rng = np.random.default_rng(5)
    _folder(tmp_path / "runs", [0.0] * 3, rng)
    cli.main(["stop-replay", str(tmp_path / "runs"), "--out", str(tmp_path / "out")])
    text = (tmp_path / "out" / "report.md").read_text()
    assert "replayed on 3 runs" in text and "3 would have stopped there" in text
    assert len(pd.read_csv(tmp_path / "out" / "replay.csv")) == 3
