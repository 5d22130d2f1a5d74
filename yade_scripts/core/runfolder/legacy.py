"""Version-1 snapshots (CSV files in ``snapshots/``), read as they are and moved into the
HDF5 store when such a run goes on."""
import os
import shutil

import pandas as pd

from .schema import V1_SNAPSHOTS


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
