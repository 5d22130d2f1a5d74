"""What a shear run records: time-series rows, snapshots and ending logs as CSV files.

Every stress is written compression positive (the study's convention): the one sign
change from YADE's tension-positive tensors happens here, in ``compression``.
Files are appended row by row and flushed, so an interrupted run leaves readable
files; ``truncate_from`` drops the rows a resumed run will write again.
"""
import csv
import os

import numpy as np

COMPONENTS = (("11", 0, 0), ("22", 1, 1), ("33", 2, 2), ("12", 0, 1), ("13", 0, 2), ("23", 1, 2))
STRESS_PARTS = ("contact", "distant", "kinetic", "capillary", "elastic", "viscous", "tangential")
PROFILE_SLICES = 100


def as_array(m):
    """3x3 numpy array from a YADE Matrix3 (same sign)."""
    return np.array([[m[i, j] for j in range(3)] for i in range(3)])


def compression(m):
    """3x3 numpy array, compression positive, from a YADE Matrix3 (tension positive)."""
    return -as_array(m)


def stress_columns(prefix, s):
    """``{prefix}11 ... {prefix}23``; off-diagonal parts symmetrised (the kinetic and
    contact tensors of a pair sum are symmetric only on average)."""
    return {f"{prefix}{name}": 0.5 * (s[i, j] + s[j, i]) for name, i, j in COMPONENTS}


class CsvLog:
    """Append-only CSV with a fixed header; rows are flushed as they come. Writing after
    ``close`` reopens the file (a run continued after its summary goes on appending)."""

    def __init__(self, path, columns):
        self.path, self.columns = path, list(columns)
        self._fh = None
        self._open()

    def _open(self):
        fresh = not os.path.exists(self.path) or os.path.getsize(self.path) == 0
        self._fh = open(self.path, "a", newline="")
        self._w = csv.DictWriter(self._fh, fieldnames=self.columns, extrasaction="raise")
        if fresh:
            self._w.writeheader()
            self._fh.flush()

    def write(self, row):
        self.write_many((row,))

    def write_many(self, rows):
        if self._fh is None:
            self._open()
        self._w.writerows(rows)
        self._fh.flush()

    def close(self):
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def truncate_from(path, column, first):
    """Keep the header and the rows whose ``column`` is < ``first``: a run resumed at
    iteration ``first`` writes that step's rows again."""
    if not os.path.exists(path):
        return
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return
    k = rows[0].index(column)
    kept = [rows[0]] + [r for r in rows[1:] if len(r) == len(rows[0]) and float(r[k]) < first]
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as fh:
        csv.writer(fh).writerows(kept)
    os.replace(tmp, path)
