"""Reference data (``core.reference``): a sweep's finished runs cut to params, summary and a
compressed time series, read back by the analysis as the sweep itself is."""
import gzip
import json
import os
import shutil

import numpy as np
import pandas as pd

from analysis.runs import load_run
from analysis.study_report import study_report
from yade_scripts.core import collect, reference, runfolder, states
from yade_scripts.core.params import ShearParams


VALUES = dict(mu_star=(0.4, 0.004), Phi=(0.58, 0.001), z_c=(4.0, 0.01), z_d=(0.5, 0.01), capillary_22=(-0.3, 0.002),
              N1=(0.05, 0.01), N2=(0.02, 0.01))


def _sweep(root, rng, going=True):
    """Three runs of a chain in I, the last one still going (no summary) or not there."""
    for k, i in enumerate((0.1, 0.0316, 0.01)[:3 if going else 2]):
        p = ShearParams(N=1000, I=i, P_star=1.0, strain=4, steady_from=1, seed=k + 1)
        f = runfolder.RunFolder(os.path.join(root, f"qs-I{i:g}"))
        f.start(dict(p.to_record(), averaging_start=1.0, rupture_distance=p.rupture_distance))
        rows = 400
        ts = {c: rng.normal(0.0, 1.0, rows) for c in runfolder.TS_COLUMNS}
        ts.update(iter=np.arange(rows) * 100, strain=np.linspace(0, 4, rows), Phi=0.58 + 1e-3 * ts["Phi"],
                  s22=-1.0 + 0.01 * ts["s22"], s12=0.4 + 0.01 * ts["s12"])
        runfolder.write_csv(f.file(runfolder.TIMESERIES), pd.DataFrame(ts)[list(runfolder.TS_COLUMNS)])
        if k < 2:
            f.write_summary(dict(params=p.to_record(), status=states.COMPLETE, cpu=10.0, wall=10.0, steps=1,
                                 values={n: dict(mean=m, error=e, converged=True) for n, (m, e) in VALUES.items()}))
    runfolder.write_text(os.path.join(root, reference.TABLE), "the table\n")


def test_finished_runs_are_kept_small_and_read_back_as_the_sweep_is(tmp_path):
    sweep, dest = str(tmp_path / "sweep"), str(tmp_path / "ref")
    _sweep(sweep, np.random.default_rng(3))
    names = reference.export(sweep, dest, commit="abc123")
    assert names == ["qs-I0.0316", "qs-I0.1"]  # the run still going is not a result yet
    assert sorted(os.listdir(dest)) == ["qs-I0.0316", "qs-I0.1", reference.SOURCE, reference.TABLE]
    source = json.load(open(os.path.join(dest, reference.SOURCE)))
    assert (source["sweep"], source["commit"], source["runs"]) == ("sweep", "abc123", 2)
    for name in names:
        assert sorted(os.listdir(os.path.join(dest, name))) == sorted(
            [runfolder.PARAMS, runfolder.SUMMARY, runfolder.TIMESERIES_GZ])
        got, want = load_run(os.path.join(dest, name)).ts, load_run(os.path.join(sweep, name)).ts
        assert list(got.columns) == list(reference.COLUMNS)
        # 8 significant digits: relative 5e-8 of each value
        np.testing.assert_allclose(got.to_numpy(), want[list(reference.COLUMNS)].to_numpy(), rtol=6e-8, atol=0)
    got, want = collect.batch_table(dest), collect.batch_table(sweep)
    want = want[want["run"].isin(names)].reset_index(drop=True)
    cols = ["run", "I", "seed", "status", "mu_star", "mu_star_error", "Phi", "Phi_error", "cpu"]
    pd.testing.assert_frame_equal(got[cols], want[cols])
    gz = os.path.join(dest, names[0], runfolder.TIMESERIES_GZ)
    before = open(gz, "rb").read()
    reference.export(sweep, dest)  # again: the same bytes, so the repository sees no change
    assert open(gz, "rb").read() == before and gzip.decompress(before).startswith(b"iter,time,strain")
    assert reference.size(dest) < 0.5 * sum(os.path.getsize(os.path.join(sweep, n, runfolder.TIMESERIES)) for n in names)


def test_the_study_report_reads_the_reference_form(tmp_path):
    sweep, dest = str(tmp_path / "sweep"), str(tmp_path / "ref")
    _sweep(sweep, np.random.default_rng(4), going=False)
    reference.export(sweep, dest)
    a = open(study_report(sweep, str(tmp_path / "a"))).read()
    b = open(study_report(dest, str(tmp_path / "b"))).read()
    assert ": 2 runs," in a and b == a.replace("`sweep`", "`ref`")


SHIPPED = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "analysis", "reference")


def test_the_shipped_reference_data_read_as_finished_runs():
    # What the repository keeps must stay readable by the package as it changes.
    for dest in sorted(os.listdir(SHIPPED)):
        folder = os.path.join(SHIPPED, dest)
        source = json.load(open(os.path.join(folder, reference.SOURCE)))
        table = collect.batch_table(folder)
        assert len(table) == source["runs"] > 0 and source["commit"]
        assert set(table["status"]) <= set(states.FINAL)
        assert table["mu_star"].notna().all()
        ts = load_run(os.path.join(folder, table["run"].iloc[0])).ts
        assert list(ts.columns) == list(reference.COLUMNS) and len(ts) > 100
        for run in table["run"]:  # a chain's run above is kept beside it, and named so from any clone
            above = json.load(open(os.path.join(folder, run, runfolder.PARAMS))).get("continued_from")
            assert above is None or (not os.path.isabs(above["folder"])
                                     and os.path.isdir(os.path.join(folder, run, above["folder"]))), (run, above)
    assert reference.size(SHIPPED) < reference.LIMIT_BYTES


TABLE = """description N    I      P_star strain steady_from seed
qs-I0.1     1000 0.1    1      4      1           1
qs-I0.0316  1000 0.0316 1      4      1           1
qs-I0.01    1000 0.01   1      4      1           1
"""


def test_the_run_above_is_named_relative_to_the_run_and_others_are_kept_as_written(tmp_path):
    sweep, dest = str(tmp_path / "sweep"), str(tmp_path / "ref")
    _sweep(sweep, np.random.default_rng(6), going=False)
    params = os.path.join(sweep, "qs-I0.0316", runfolder.PARAMS)
    record = json.load(open(params))
    above = dict(folder="/elsewhere/campaign/qs-I0.1", iter=7, I=0.1, strain=4.0)  # where it ran, not here
    runfolder.write_json(params, dict(record, continued_from=above))
    reference.export(sweep, dest)
    got = json.load(open(os.path.join(dest, "qs-I0.0316", runfolder.PARAMS)))
    assert got == dict(record, continued_from=dict(above, folder=os.path.join("..", "qs-I0.1")))
    assert open(os.path.join(dest, "qs-I0.1", runfolder.PARAMS)).read() == \
        open(os.path.join(sweep, "qs-I0.1", runfolder.PARAMS)).read()  # byte for byte
    lone = dict(record, continued_from=dict(above, folder="/elsewhere/other/qs-I1"))
    assert reference.portable_params(lone, {"qs-I0.1"}) == lone  # not kept here: no path to give


def test_a_run_exported_after_the_run_above_it_names_the_kept_one(tmp_path):
    # A chain's lower level run later, from another sweep folder (another machine): the run
    # above is already in the reference folder, not in this sweep, and is still named so.
    first, later, dest = str(tmp_path / "first"), str(tmp_path / "later"), str(tmp_path / "ref")
    _sweep(first, np.random.default_rng(6), going=False)
    reference.export(first, dest)
    _sweep(later, np.random.default_rng(7), going=False)
    shutil.rmtree(os.path.join(later, "qs-I0.1"))
    params = os.path.join(later, "qs-I0.0316", runfolder.PARAMS)
    above = dict(folder="/elsewhere/campaign/qs-I0.1", iter=7, I=0.1, strain=4.0)
    runfolder.write_json(params, dict(json.load(open(params)), continued_from=above))
    reference.export(later, dest)
    got = json.load(open(os.path.join(dest, "qs-I0.0316", runfolder.PARAMS)))["continued_from"]
    assert got == dict(above, folder=os.path.join("..", "qs-I0.1"))
    assert os.path.isdir(os.path.join(dest, "qs-I0.0316", got["folder"]))


def test_a_campaign_carries_the_state_its_chain_goes_on_from_and_is_put_back(tmp_path):
    # A chain of three with two finished: only qs-I0.0316 has a run below it still to go, so
    # only its checkpoint travels; restored into an empty folder the two count as done and
    # the third can continue from the state.
    sweep, dest, fresh = (str(tmp_path / n) for n in ("sweep", "ref", "fresh"))
    _sweep(sweep, np.random.default_rng(5))
    runfolder.write_text(os.path.join(sweep, reference.TABLE), TABLE)
    for name in ("qs-I0.1", "qs-I0.0316"):
        for f, content in zip(reference.STATE_FILES, ("{}", f"state of {name}")):
            runfolder.write_text(os.path.join(sweep, name, f), content)
    assert reference.chain_heads(sweep) == {"qs-I0.0316"}
    reference.export(sweep, dest, commit="abc", states_too=True)
    kept = {n: sorted(os.listdir(os.path.join(dest, n))) for n in ("qs-I0.1", "qs-I0.0316")}
    assert kept["qs-I0.1"] == sorted([runfolder.PARAMS, runfolder.SUMMARY, runfolder.TIMESERIES_GZ])
    assert kept["qs-I0.0316"] == sorted(kept["qs-I0.1"] + list(reference.STATE_FILES))
    assert reference.restore(dest, fresh) == ["qs-I0.0316", "qs-I0.1"]
    for name in ("qs-I0.1", "qs-I0.0316"):
        assert runfolder.RunFolder(os.path.join(fresh, name)).state() == states.COMPLETE
    assert open(os.path.join(fresh, "qs-I0.0316", runfolder.CHECKPOINT_SCENE)).read() == "state of qs-I0.0316"
    assert open(os.path.join(fresh, reference.TABLE)).read() == TABLE
    assert reference.restore(dest, fresh) == []  # what is finished there is left alone
    # the third run finishes: the chain has no head left, and its state leaves the reference
    f = runfolder.RunFolder(os.path.join(sweep, "qs-I0.01"))
    f.write_summary(dict(json.load(open(os.path.join(sweep, "qs-I0.0316", runfolder.SUMMARY))), status=states.COMPLETE))
    assert reference.chain_heads(sweep) == set()
    reference.export(sweep, dest, states_too=True)
    assert not any(os.path.exists(os.path.join(dest, n, f)) for n in os.listdir(dest) for f in reference.STATE_FILES)


def test_chain_depths_give_the_sweep_its_priorities():
    from yade_scripts.core import chains
    above = {"a1": None, "a2": "a1", "a3": "a2", "b1": None, "b2": "b1"}
    assert chains.depths(above) == {"a1": 0, "a2": 1, "a3": 2, "b1": 0, "b2": 1}


def test_a_campaign_run_in_part_keeps_the_states_its_whole_table_goes_on_from(tmp_path):
    # The sweep last ran the lines down to I = 0.0316 only (a level of the replicas finished
    # first), so its own copy of the table ends each chain there: given the whole table, the
    # export keeps the state the I = 0.01 line continues from, and the whole table beside it.
    sweep, dest, whole = str(tmp_path / "sweep"), str(tmp_path / "ref"), str(tmp_path / "whole.table")
    _sweep(sweep, np.random.default_rng(7), going=False)
    runfolder.write_text(os.path.join(sweep, reference.TABLE), "".join(TABLE.splitlines(True)[:3]))
    runfolder.write_text(whole, TABLE)
    for name in ("qs-I0.1", "qs-I0.0316"):
        for f in reference.STATE_FILES:
            runfolder.write_text(os.path.join(sweep, name, f), f"{f} of {name}")
    assert reference.chain_heads(sweep) == set()
    assert reference.chain_heads(sweep, whole) == {"qs-I0.0316"}
    reference.export(sweep, dest, states_too=True, table=whole)
    kept = {n for n in os.listdir(dest) if os.path.exists(os.path.join(dest, n, reference.STATE_FILES[1]))}
    assert kept == {"qs-I0.0316"}
    assert open(os.path.join(dest, reference.TABLE)).read() == TABLE
