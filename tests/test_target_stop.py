"""The error-target stop on small real runs: a run stops once its steady window meets its
targets, with the error bars the summary reports; an unreachable target runs to the
largest strain and says what was missing."""
import json
import os

import pytest

from yade_scripts import shear
from yade_scripts.core import runfolder, states
from yade_scripts.core.params import ShearParams

pytestmark = [pytest.mark.yade, pytest.mark.slow]


def _run(cache, out, **kw):
    p = ShearParams(N=200, I=0.1, P_star=1.0, record_every=0.01, checkpoint_every=1.0, **kw)
    return shear.ShearRun.create(p, str(out), cache=cache, log=open(os.devnull, "w")).run()


def test_a_run_stops_at_its_targets(cache, tmp_path):
    # mu* alone: a half-window needs MIN_DOF (2M + 1) records, about 50 tau_int, and Phi's
    # tau_int is ~0.2 strain here (a 20-strain window), mu*'s ~0.05 (about 5 strains)
    s = _run(cache, tmp_path, strain=12.0, target_mu=0.05)
    check = s["target_check"]
    assert s["stopped_by"] == "targets" and check["met"] and s["strain"] < 12.0
    assert s["status"] == (states.COMPLETE if check["homogeneous"] else states.LOCALISED)
    for name, target in (("mu_star", 0.05),):
        v = s["values"][name]
        # the first half's prediction met the target; the second half's error is reported
        assert check["errors"][name]["decision_relative"] <= target and check["errors"][name]["method"] == "tau_int"
        assert v["error"] == pytest.approx(check["errors"][name]["error"], rel=1e-12) and v["method"] == "tau_int"
        assert check["errors"][name]["mean"] == pytest.approx(v["mean"], rel=1e-12)  # the same window
    assert s["window"][0] == pytest.approx(check["start"])
    assert any(n.startswith("the targets stopped the run") for n in s["notes"])
    meta = json.loads((tmp_path / runfolder.CHECKPOINT_META).read_text())
    assert meta["iter"] == s["steps"]  # the state it ended in is saved: a continuation starts there


def test_an_unreachable_target_runs_to_the_largest_strain(cache, tmp_path):
    s = _run(cache, tmp_path, strain=1.0, target_mu=1e-5)
    assert s["stopped_by"] == "strain" and s["strain"] == pytest.approx(1.0, abs=0.01)
    assert s["status"] in states.FINAL and s["status"] != states.FAILED
    # a 0.5-strain window: too short for an error bar at all, and the note says so
    assert any("mu_star without an error bar" in n for n in s["notes"])
