"""A run's snapshots in one HDF5 file."""
import os

import numpy as np
import pandas as pd

from .schema import FORMAT_VERSION, FRAME_COLUMNS, GRAIN_COLUMNS, PAIR_COLUMNS

class SnapshotStore:
    """Snapshots of a run in one HDF5 file (h5py): per frame the grains and the real pairs.

    Layout: groups ``grains``, ``pairs`` and ``frames``, one 1-d dataset per column
    (``GRAIN_COLUMNS``, ``PAIR_COLUMNS``, ``FRAME_COLUMNS``). Grains and pairs of all
    frames are flat arrays; the frame table holds each frame's offsets and counts
    (``grain_start``, ``grain_count``, ``pair_start``, ``pair_count``) and is written last,
    so a frame is in the file only once all its data are. The file is written in HDF5's
    single-writer/multiple-reader mode and flushed after every frame: a killed run leaves
    a readable file with every frame it completed, and a report can read it while it runs.
    """

    OFFSETS = ["grain_start", "grain_count", "pair_start", "pair_count"]

    def __init__(self, path):
        self.path = path
        self._fh = None

    def _writer(self):
        import h5py
        if self._fh is None:
            fresh = not os.path.exists(self.path)
            self._fh = h5py.File(self.path, "a", libver="latest")
            if fresh:
                for group, cols in (("grains", GRAIN_COLUMNS), ("pairs", PAIR_COLUMNS),
                                    ("frames", dict.fromkeys(FRAME_COLUMNS, "f8") | dict.fromkeys(self.OFFSETS, "i8"))):
                    g = self._fh.create_group(group)
                    for name, dtype in cols.items():
                        g.create_dataset(name, shape=(0,), maxshape=(None,), dtype=dtype, chunks=(8192,))
                self._fh.attrs["format_version"] = FORMAT_VERSION
            self._fh.swmr_mode = True
        return self._fh

    def append(self, frame, grains, pairs):
        """One frame: ``frame`` a mapping of FRAME_COLUMNS (a dict, or a row of ``index``),
        ``grains`` and ``pairs`` mappings of equal-length arrays with GRAIN_COLUMNS and
        PAIR_COLUMNS (dicts, or the DataFrames ``frame`` returns); other columns, or missing
        ones, raise ValueError before anything is written."""
        for data, cols in ((grains, GRAIN_COLUMNS), (pairs, PAIR_COLUMNS)):
            if set(data.keys()) != set(cols):
                raise ValueError(f"{self.path}: snapshot columns {sorted(set(data.keys()) - set(cols))} are not in "
                                 f"the format, {sorted(set(cols) - set(data.keys()))} are missing")
        f = self._writer()
        starts = {}
        for group, data, cols in (("grains", grains, GRAIN_COLUMNS), ("pairs", pairs, PAIR_COLUMNS)):
            n = len(data[next(iter(cols))])
            start = f[group]["id" if group == "grains" else "id1"].shape[0]
            for name in cols:
                ds = f[group][name]
                ds.resize((start + n,))
                ds[start:] = np.asarray(data[name])
            starts[group] = (start, n)
        row = dict({c: frame[c] for c in FRAME_COLUMNS}, grain_start=starts["grains"][0], grain_count=starts["grains"][1],
                   pair_start=starts["pairs"][0], pair_count=starts["pairs"][1])
        k = f["frames"]["iter"].shape[0]
        for name in list(FRAME_COLUMNS) + self.OFFSETS:
            ds = f["frames"][name]
            ds.resize((k + 1,))
            ds[k] = row[name]
        f.flush()

    def close(self):
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def truncate_from(self, first):
        """Keep the frames of iteration < ``first``: copied into a new file that replaces
        this one (a killed writer leaves its file marked open for writing, which HDF5
        refuses to reopen for writing, while it reads it). A file with no readable frame
        is removed."""
        self.close()
        if not os.path.exists(self.path):
            return
        try:
            index = self.index()
        except OSError:  # killed before its first frame was flushed
            index = None
        tmp = SnapshotStore(self.path + ".tmp")
        if os.path.exists(tmp.path):
            os.remove(tmp.path)
        for _, row in (index[index["iter"] < first] if index is not None else pd.DataFrame()).iterrows():
            grains, pairs = self.frame(row)
            tmp.append(row, grains, pairs)
        tmp.close()
        if os.path.exists(tmp.path):
            os.replace(tmp.path, self.path)
        else:
            os.remove(self.path)

    # reading
    def index(self):
        """The frame table as a DataFrame (FRAME_COLUMNS and offsets), or None without a file."""
        if not os.path.exists(self.path):
            return None
        with self._reader() as f:
            # A reader of a file being written may see a frame's row in part, or before its
            # data: it counts only the frames whose row and data are all there.
            cols = list(FRAME_COLUMNS) + self.OFFSETS
            n = min(f["frames"][name].shape[0] for name in cols)
            table = pd.DataFrame({name: f["frames"][name][:n] for name in cols})
            whole = ((table["grain_start"] + table["grain_count"] <= min(ds.shape[0] for ds in f["grains"].values()))
                     & (table["pair_start"] + table["pair_count"] <= min(ds.shape[0] for ds in f["pairs"].values())))
            return table[whole.cummin()].reset_index(drop=True)

    def frame(self, row):
        """(grains, pairs) DataFrames of one row of ``index``."""
        with self._reader() as f:
            out = []
            for group, cols, start, count in (("grains", GRAIN_COLUMNS, "grain_start", "grain_count"),
                                              ("pairs", PAIR_COLUMNS, "pair_start", "pair_count")):
                a, n = int(row[start]), int(row[count])
                out.append(pd.DataFrame({name: f[group][name][a:a + n] for name in cols}))
        return tuple(out)

    def _reader(self):
        import h5py
        return h5py.File(self.path, "r", libver="latest", swmr=True)


def hsize_of(row):
    """The cell matrix (3x3 array) of a row of a snapshot index."""
    return np.array([[row[f"h{i}{j}"] for j in range(3)] for i in range(3)])
