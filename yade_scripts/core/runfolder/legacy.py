"""Older formats, read as they are and made current: version-1 snapshots (CSV files in
``snapshots/``) and version-2 sweep folders (the runs' states in ``state/<name>.json``)."""
import json
import os
import shutil

import pandas as pd

from .. import states
from .schema import PARAMS, V1_SNAPSHOTS, V2_STATE


def v1_index(folder):
    """The snapshot index of a version-1 folder (a ``RunFolder``), or None."""
    path = os.path.join(folder.file(V1_SNAPSHOTS), "index.csv")
    return pd.read_csv(path) if os.path.exists(path) else None


def v1_frame(folder, row):
    """(grains, pairs) of one row of ``v1_index``."""
    d, it = folder.file(V1_SNAPSHOTS), int(row["iter"])
    return pd.read_csv(os.path.join(d, f"grains-{it}.csv")), pd.read_csv(os.path.join(d, f"pairs-{it}.csv"))


def convert_v1_snapshots(folder):
    """A version-1 folder's CSV snapshots moved into its ``snapshots.h5``."""
    index = v1_index(folder)
    if index is not None:
        for _, row in index.iterrows():
            grains, pairs = v1_frame(folder, row)
            folder.snapshots.append(row, grains, pairs)
        folder.snapshots.close()
        shutil.rmtree(folder.file(V1_SNAPSHOTS))


def migrate_sweep_v2(out, names):
    """A sweep folder ``out`` of format 2 kept each run's state in ``state/<name>.json``: its
    tries become the run's ``attempts.json``, a run it had given up gets its failed
    summary, and the state files go. Returns the state folder moved, or None."""
    old = os.path.join(out, V2_STATE)
    if not os.path.isdir(old):
        return None
    for name in names:
        path = os.path.join(old, f"{name}.json")
        if not os.path.exists(path):
            continue
        with open(path) as fh:
            s = json.load(fh)
        from .folder import RunFolder  # the folder module imports this one
        folder = RunFolder(os.path.join(out, name))
        if folder.exists(PARAMS) and not folder.attempts():
            for _ in range(int(s.get("tries", 0))):
                folder.record_attempt(started=s.get("started"), host=s.get("host"), worker_pid=s.get("worker_pid"))
        if s.get("status") == "failed" and folder.state() not in states.FINAL:
            params = folder.params() if folder.exists(PARAMS) else {}
            folder.write_summary(dict(params=params, status=states.FAILED, failure=s.get("failure"),
                                      tries=int(s.get("tries", 0))))
    shutil.rmtree(old)
    return old
