"""Every write of the package: append-only CSV logs cut back on resume, and atomic
replacements (a reader, or a run killed meanwhile, sees the old file or the new one)."""
import csv
import json
import os

class CsvLog:
    """Append-only CSV with a fixed header; rows are flushed as they come, so an interrupted
    run leaves a readable file. Writing after ``close`` reopens the file (a run continued
    after its summary goes on appending). A file written with fewer columns (an older
    package, resumed) gets the header of today, its old rows empty in the new columns."""

    def __init__(self, path, columns):
        self.path, self.columns = path, list(columns)
        self._fh = None
        self._open()

    def _open(self):
        fresh = not os.path.exists(self.path) or os.path.getsize(self.path) == 0
        if not fresh:
            self._widen()
        self._fh = open(self.path, "a", newline="")
        self._w = csv.DictWriter(self._fh, fieldnames=self.columns)
        if fresh:
            self._w.writeheader()
            self._fh.flush()

    def _widen(self):
        with open(self.path, newline="") as fh:
            reader = csv.DictReader(fh)
            header = reader.fieldnames
            if header == self.columns:
                return  # the usual reopening: only the header is read
            rows = list(reader)
        extra = [c for c in header if c not in self.columns]
        if extra:
            raise ValueError(f"{self.path} has columns {extra} this package does not write")

        def write(fh):
            w = csv.DictWriter(fh, fieldnames=self.columns)
            w.writeheader()
            w.writerows(rows)
        write_atomic(self.path, write, newline="")

    def write(self, row):
        self.write_many((row,))

    def write_many(self, rows):
        """Rows (dicts by column name); a row missing a column, or holding one the header
        lacks, raises ValueError before anything is written."""
        rows = list(rows)
        names = set(self.columns)
        for r in rows:
            if set(r) != names:
                raise ValueError(f"{self.path}: a row lacks columns {sorted(names - set(r))} and has "
                                 f"{sorted(set(r) - names)} the file does not")
        if self._fh is None:
            self._open()
        self._w.writerows(rows)
        self._fh.flush()

    def close(self):
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def truncate_from(path, column, first):
    """Keep the header and the rows whose ``column`` is < ``first`` (and whole): a run
    resumed at iteration ``first`` writes that step's rows again."""
    if not os.path.exists(path):
        return
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return
    k = rows[0].index(column)
    kept = [rows[0]] + [r for r in rows[1:] if len(r) == len(rows[0]) and float(r[k]) < first]
    write_atomic(path, lambda fh: csv.writer(fh).writerows(kept), newline="")


def write_atomic(path, write, mode="w", **open_args):
    """``write(fh)`` into a temporary file beside ``path``, which then replaces ``path``: a
    reader, or a run killed meanwhile, sees the old file or the new one, never a part."""
    tmp = path + ".tmp"
    with open(tmp, mode, **open_args) as fh:
        write(fh)
    os.replace(tmp, path)


def write_json(path, data):
    """``data`` as JSON, replacing ``path`` atomically."""
    write_atomic(path, lambda fh: json.dump(data, fh, indent=1, default=str))


def write_text(path, text):
    """``text`` (a report, a VTK file), replacing ``path`` atomically."""
    write_atomic(path, lambda fh: fh.write(text))


def write_csv(path, frame):
    """A DataFrame as CSV without its index, replacing ``path`` atomically."""
    write_atomic(path, lambda fh: frame.to_csv(fh, index=False), newline="")


def save_figure(fig, path, **savefig_args):
    """A matplotlib figure saved to ``path`` (format from its extension), atomically."""
    write_atomic(path, lambda fh: fig.savefig(fh, format=os.path.splitext(path)[1][1:], **savefig_args), mode="wb")
