"""The run-folder format (no YADE): logs, truncation on resume, snapshots in HDF5, the
previous format version read and converted."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from yade_scripts.core import runfolder, states
from yade_scripts.core.params import ShearParams

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_compression_positive_sign():
    class M:  # YADE Matrix3 stand-in: m[i, j]
        def __getitem__(self, ij):
            return {(0, 1): 0.3, (1, 0): 0.3, (1, 1): -2.0}.get(ij, 0.0)

    s = runfolder.compression(M())
    assert s[1, 1] == 2.0 and s[0, 1] == -0.3


def test_truncate_from_keeps_rows_before_the_checkpoint(tmp_path):
    path = str(tmp_path / "ts.csv")
    log = runfolder.CsvLog(path, ["iter", "x"])
    log.write_many({"iter": i, "x": i * 0.5} for i in range(0, 100, 10))
    log.close()
    runfolder.truncate_from(path, "iter", 50)
    log = runfolder.CsvLog(path, ["iter", "x"])  # resumed: appends, no second header
    log.write({"iter": 50, "x": 25.0})
    log.close()
    assert list(pd.read_csv(path)["iter"]) == [0, 10, 20, 30, 40, 50]


def _frame(k, n_grains=50, n_pairs=None, seed=None):
    """A synthetic frame k: (frame row, grains, pairs) with every column of the format."""
    rng = np.random.default_rng(k if seed is None else seed)
    n_pairs = 3 * n_grains + k if n_pairs is None else n_pairs
    grains = {c: (np.arange(n_grains) if c == "id" else rng.normal(size=n_grains)) for c in runfolder.GRAIN_COLUMNS}
    pairs = {c: (rng.integers(0, n_grains, n_pairs) if t == "i8" else rng.integers(0, 2, n_pairs) if t == "i1"
                 else rng.normal(size=n_pairs)) for c, t in runfolder.PAIR_COLUMNS.items()}
    h = np.diag([10.0, 11.0, 12.0]) + np.triu(rng.normal(size=(3, 3)), 1)
    frame = dict(iter=100 * (k + 1), time=0.5 * k, strain=0.1 * k, shear_rate=1e-3,
                 **{f"h{i}{j}": h[i, j] for i in range(3) for j in range(3)})
    return frame, grains, pairs


def _same(df, data):
    for c, v in data.items():
        np.testing.assert_array_equal(df[c].to_numpy(), np.asarray(v).astype(df[c].dtype))


def test_snapshots_round_trip(tmp_path):
    store = runfolder.SnapshotStore(str(tmp_path / "s.h5"))
    frames = [_frame(k) for k in range(3)]
    for f in frames:
        store.append(*f)
    store.close()
    index = store.index()
    assert list(index["iter"]) == [100, 200, 300] and list(index["pair_count"]) == [150, 151, 152]
    for (frame, grains, pairs), (_, row) in zip(frames, index.iterrows()):
        g, p = store.frame(row)
        _same(g, grains)
        _same(p, pairs)
        np.testing.assert_array_equal(runfolder.hsize_of(row), runfolder.hsize_of(frame))
    assert dict(runfolder.GRAIN_COLUMNS) == {c: g[c].dtype.str[1:] for c in g} | {"id": "i8"}


def test_snapshots_truncate_from_a_frame_and_go_on(tmp_path):
    store = runfolder.SnapshotStore(str(tmp_path / "s.h5"))
    for k in range(4):
        store.append(*_frame(k))
    store.truncate_from(250)  # drops the frames at 300 and 400
    assert list(store.index()["iter"]) == [100, 200]
    again = _frame(2, seed=99)
    store.append(*again)
    store.close()
    index = store.index()
    assert list(index["iter"]) == [100, 200, 300]
    assert index["pair_start"].iloc[2] == index["pair_start"].iloc[1] + index["pair_count"].iloc[1]
    _same(store.frame(index.iloc[2])[1], again[2])
    _same(store.frame(index.iloc[0])[1], _frame(0)[2])


def test_a_killed_writer_leaves_a_readable_file(tmp_path):
    path = str(tmp_path / "s.h5")
    code = ("import sys\nsys.path.insert(0, %r)\nfrom tests.test_runfolder import _frame\n"
            "from yade_scripts.core import runfolder\ns = runfolder.SnapshotStore(%r)\n"
            "for k in range(2000):\n    s.append(*_frame(k, n_grains=2000))\n" % (REPO, path))  # bounded: ~30 s
    proc = subprocess.Popen([sys.executable, "-c", code])
    deadline = time.time() + 120
    def frames():
        try:
            return len(runfolder.SnapshotStore(path).index())
        except (OSError, TypeError):  # not created yet
            return 0

    try:
        while frames() < 5:
            assert proc.poll() is None and time.time() < deadline
            time.sleep(0.05)
    finally:
        proc.send_signal(signal.SIGKILL)  # mid-frame, most likely: a frame takes ~10 ms, the wait 50 ms
        proc.wait()
    store = runfolder.SnapshotStore(path)
    index = store.index()
    assert len(index) >= 5
    for _, row in index.iterrows():  # every frame in the table is whole
        g, p = store.frame(row)
        assert len(g) == 2000 and len(p) == row["pair_count"]
        _same(g, _frame(int(row["iter"]) // 100 - 1, n_grains=2000)[1])


def _v1_folder(path, frames):
    """A run folder as format version 1 wrote it: CSV snapshots, no format_version."""
    os.makedirs(path / "snapshots")
    (path / "params.json").write_text(json.dumps(dict(ShearParams(N=50).as_dict(), averaging_start=0.1)))
    for frame, grains, pairs in frames:
        pd.DataFrame(grains).to_csv(path / "snapshots" / f"grains-{frame['iter']}.csv", index=False)
        pd.DataFrame(pairs).to_csv(path / "snapshots" / f"pairs-{frame['iter']}.csv", index=False)
    pd.DataFrame([f for f, _, _ in frames]).to_csv(path / "snapshots" / "index.csv", index=False)
    pd.DataFrame(dict(iter=[100, 200, 300], strain=[0.0, 0.1, 0.2])).to_csv(path / "timeseries.csv", index=False)


def test_the_previous_format_is_read_and_converted_on_resume(tmp_path):
    frames = [_frame(k) for k in range(3)]
    _v1_folder(tmp_path, frames)
    folder = runfolder.RunFolder(tmp_path)
    assert folder.format_version() == 1
    index = folder.snapshot_index()
    for (frame, grains, pairs), (_, row) in zip(frames, index.iterrows()):
        g, p, h = folder.snapshot(row)
        np.testing.assert_allclose(g[list(grains)].to_numpy(), np.column_stack(list(grains.values())), rtol=1e-12)  # version 1 wrote CSV: 16 significant digits
        np.testing.assert_allclose(h, runfolder.hsize_of(frame), rtol=1e-12)  # version 1 wrote CSV: 16 significant digits
    folder.truncate_from(250)  # a resume at iteration 250
    assert folder.format_version() == runfolder.FORMAT_VERSION and not (tmp_path / "snapshots").exists()
    index = folder.snapshot_index()
    assert list(index["iter"]) == [100, 200] and list(folder.timeseries()["iter"]) == [100, 200]
    g, p, _ = folder.snapshot(index.iloc[1])
    np.testing.assert_allclose(p["f_cap"], frames[1][2]["f_cap"], rtol=1e-12)  # version 1 wrote CSV: 16 significant digits


def test_a_fresh_run_clears_the_folder_and_records_its_format(tmp_path):
    _v1_folder(tmp_path, [_frame(0)])
    (tmp_path / "summary.json").write_text("{}")
    folder = runfolder.RunFolder(tmp_path)
    folder.start(ShearParams(N=64).to_record())
    assert sorted(os.listdir(tmp_path)) == ["params.json"]
    assert folder.format_version() == runfolder.FORMAT_VERSION and folder.params()["N"] == 64
    assert folder.snapshot_index() is None and folder.endings() is None and folder.summary() is None
    (tmp_path / "params.json").write_text(json.dumps(dict(N=64, format_version=99)))
    with pytest.raises(ValueError, match="format 99"):
        folder.params()


def test_a_row_must_hold_the_columns_of_its_file(tmp_path):
    log = runfolder.CsvLog(str(tmp_path / "t.csv"), ["iter", "x"])
    log.write(dict(iter=1, x=2.0))
    for bad in (dict(iter=2), dict(iter=2, x=1.0, y=3.0)):
        with pytest.raises(ValueError, match="lacks columns"):
            log.write(bad)
    log.close()
    assert len(pd.read_csv(tmp_path / "t.csv")) == 1  # nothing of the bad rows written
    store = runfolder.SnapshotStore(str(tmp_path / "s.h5"))
    frame, grains, pairs = _frame(0)
    with pytest.raises(ValueError, match="missing"):
        store.append(frame, {k: v for k, v in grains.items() if k != "vx"}, pairs)
    with pytest.raises(ValueError, match="not in the format"):
        store.append(frame, grains, dict(pairs, extra=pairs["id1"]))
    assert not (tmp_path / "s.h5").exists()


def test_a_folder_states_its_state():
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        folder = runfolder.RunFolder(os.path.join(d, "run"))
        assert folder.state() == states.PENDING
        folder.start(ShearParams(N=40).to_record())
        assert folder.state() == states.STARTED
        folder.write_summary(dict(status=states.FAILED))
        assert folder.state() == states.FAILED and states.FAILED in states.FINAL
        folder.write_summary(dict(stopped="SIGTERM"))  # written before runs recorded a status
        assert folder.state() == states.STOPPED and states.STOPPED not in states.FINAL
        folder.write_summary(dict(status="done"))
        with pytest.raises(ValueError, match="unknown run state 'done'"):
            folder.state()
