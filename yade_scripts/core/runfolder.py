"""The run folder: every file in it, its columns, units and sign convention, and how each
is written, appended, truncated on resume and read. Nothing else opens a path inside a run
folder for writing: the driver, the sweep and the reports write through this module
(``RunFolder`` and the atomic writers ``write_json``, ``write_text``, ``write_csv``,
``save_figure``), and the analysis package reads through it (no YADE needed).

Files (format version 3, ``FORMAT_VERSION``, recorded as ``format_version`` in
``params.json``):

* ``params.json``: the parameters (``ShearParams.to_record``) and what the run derived
  from them (dt, servo gain, averaging start, rupture distance, units);
* ``timeseries.csv``: one row per ``record_every`` of strain, ``TS_COLUMNS``;
* ``endings.csv``: one row per contact or bridge that ended, ``ENDING_COLUMNS`` (asked for);
* ``snapshots.h5``: grains and pairs at each snapshot (asked for), see ``SnapshotStore``;
* ``checkpoint.yade.gz`` and ``checkpoint.json``: the last checkpoint (scene and metadata,
  ``write_checkpoint``);
* ``summary.json``, ``cost.csv`` and the figures ``timeseries.png``, ``cost.png``: written
  when the run ends; ``summary.json``'s ``status`` is the run's state (``states``);
* ``run.log`` and ``attempts.json`` (a sweep's tries: when, where, how each ended) and the
  lock ``.sweep-lock``, when a sweep runs it;
* ``report/`` and ``vtk/``: the default places of ``python -m analysis report`` and
  ``export-vtk`` (``report_dir``, ``vtk_dir``).

Version 2 (folders written before version 3) is read as it is: its checkpoints hold
recorders that call a module global, which ``shear.ShearRun.resume`` replaces, and a sweep
kept its state in ``state/<name>.json`` beside the runs, which a sweep started on such a
folder moves into the run folders (``yade_scripts.sweep``). Version 1 (folders without
``format_version``) kept snapshots as CSV files in ``snapshots/`` (``index.csv``,
``grains-<iter>.csv``, ``pairs-<iter>.csv``); they are read as they are, and converted to
``snapshots.h5`` when such a run is resumed.

Units are the internal ones (``units``: a = 1, P = 1, m = 1e4); times are YADE times,
strains dimensionless. Sign convention: YADE's tensors are tension-positive; every stress
in these files is compression-positive, as in the study (sigma_22 = P > 0, sigma_12 < 0):
``compression`` is the one place the sign changes. Pair forces are scalars along the
normal, positive when repulsive (``f_cap`` < 0 attracts); ``ft`` is the tangential force.
"""
import contextlib
import csv
import fcntl
import json
import os
import shutil

import numpy as np
import pandas as pd

from . import states
from .card import CARD_FILE
from .params import upgrade_record
from .registry import STRESS_PARTS

FORMAT_VERSION = 3
PARAMS, TIMESERIES, ENDINGS, SUMMARY, COST = "params.json", "timeseries.csv", "endings.csv", "summary.json", "cost.csv"
TIMESERIES_GZ = TIMESERIES + ".gz"  # the compressed form reference data keep (core.reference)
CHECKPOINT_SCENE, CHECKPOINT_META = "checkpoint.yade.gz", "checkpoint.json"
SNAPSHOTS = "snapshots.h5"
RUN_LOG, ATTEMPTS, LOCK = "run.log", "attempts.json", ".sweep-lock"
REPORT_DIR, VTK_DIR = "report", "vtk"
FIGURES = ("timeseries.png", "cost.png")  # drawn by run_figures when the run ends
V1_SNAPSHOTS = "snapshots"  # folder of format version 1
V2_STATE = "state"  # a sweep folder of format 2: its runs' states, state/<name>.json (migrate_sweep_v2)

COMPONENTS = (("11", 0, 0), ("22", 1, 1), ("33", 2, 2), ("12", 0, 1), ("13", 0, 2), ("23", 1, 2))
# The recorded Delta is Eq. 8 on the mass-weighted velocity of grains binned by their centres
# in PROFILE_SLICES slices (ShearMeasurement.velocityProfile); the report's Delta_vol is
# Eq. 8 on the volume-weighted profile of the snapshots.
PROFILE_SLICES = 100
TS_COLUMNS = (["iter", "time", "strain", "wall", "cpu", "L1", "L2", "L3", "Phi"]
              + [f"s{c}" for c, _, _ in COMPONENTS]
              + [f"{p}_{c}" for p in STRESS_PARTS for c, _, _ in COMPONENTS]
              + ["z_c", "z_d", "n_real", "Delta", "err22", "D22", "z_b", "V"])
ENDING_COLUMNS = ["id1", "id2", "kind", "start", "end", "start_iter", "end_iter", "lifetime_strain"]
# Snapshot columns and their types; a frame's row: iteration, time, strain, shear rate, cell.
GRAIN_COLUMNS = {"id": "i8", "x": "f8", "y": "f8", "z": "f8", "vx": "f8", "vy": "f8", "vz": "f8"}
PAIR_COLUMNS = {"id1": "i8", "id2": "i8", "bx": "f8", "by": "f8", "bz": "f8", "nx": "f8", "ny": "f8", "nz": "f8",
                "gap": "f8", "f_elastic": "f8", "f_viscous": "f8", "f_cap": "f8", "ft_x": "f8", "ft_y": "f8",
                "ft_z": "f8", "is_contact": "i1", "bridge": "i1", "contact_start": "f8", "bridge_start": "f8"}
FRAME_COLUMNS = ["iter", "time", "strain", "shear_rate"] + [f"h{i}{j}" for i in range(3) for j in range(3)]


# ---- sign convention and tensors ---------------------------------------------------------
def as_array(m):
    """3x3 numpy array from a 3x3 matrix indexable as ``m[i, j]`` (a YADE Matrix3), same sign."""
    return np.array([[m[i, j] for j in range(3)] for i in range(3)])


def compression(m):
    """3x3 numpy array, compression positive, from a tension-positive matrix (YADE's)."""
    return -as_array(m)


def stress_columns(prefix, s):
    """``{prefix}11 ... {prefix}23``; off-diagonal parts symmetrised (the kinetic and
    contact tensors of a pair sum are symmetric only on average)."""
    return {f"{prefix}{name}": 0.5 * (s[i, j] + s[j, i]) for name, i, j in COMPONENTS}


# ---- CSV logs ----------------------------------------------------------------------------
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


# ---- atomic writers: every file the package writes ------------------------------------------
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


# ---- snapshots ---------------------------------------------------------------------------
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


# ---- the folder --------------------------------------------------------------------------
class RunFolder:
    """One run's folder: where each file is, and reading and writing them in this format."""

    def __init__(self, path):
        self.path = str(path)
        self.snapshots = SnapshotStore(self.file(SNAPSHOTS))

    def file(self, name):
        return os.path.join(self.path, name)

    def exists(self, name):
        return os.path.exists(self.file(name))

    def report_dir(self):
        """Where the run's report goes by default."""
        return self.file(REPORT_DIR)

    def vtk_dir(self):
        """Where the run's VTK export goes by default."""
        return self.file(VTK_DIR)

    def state(self):
        """The run's state (``states``) from its files: the summary's, else ``started``
        (parameters written, no summary) or ``pending`` (nothing yet)."""
        s = self.summary()
        if s is not None:
            return states.of_summary(s)
        return states.STARTED if self.exists(PARAMS) else states.PENDING

    # -- writing (the driver) --
    def start(self, record):
        """A fresh run here: the outputs of an earlier run removed, ``params.json`` written
        (``record`` plus ``format_version``)."""
        os.makedirs(self.path, exist_ok=True)
        self.snapshots.close()
        for name in (TIMESERIES, ENDINGS, SNAPSHOTS, SUMMARY, COST, CHECKPOINT_SCENE, CHECKPOINT_META) + FIGURES:
            if self.exists(name):
                os.remove(self.file(name))
        shutil.rmtree(self.file(V1_SNAPSHOTS), ignore_errors=True)
        write_json(self.file(PARAMS), dict(record, format_version=FORMAT_VERSION))

    def series_log(self):
        return CsvLog(self.file(TIMESERIES), TS_COLUMNS)

    def endings_log(self):
        return CsvLog(self.file(ENDINGS), ENDING_COLUMNS)

    def truncate_from(self, first):
        """Drop what was recorded at iteration >= ``first`` (a resume from there writes it
        again): time-series rows, endings, snapshot frames. An older folder is made
        current first (``upgrade``)."""
        self.upgrade()
        truncate_from(self.file(TIMESERIES), "iter", first)
        truncate_from(self.file(ENDINGS), "end_iter", first)
        self.snapshots.truncate_from(first)

    def _convert_v1_snapshots(self):
        index = self._v1_index()
        if index is not None:
            for _, row in index.iterrows():
                grains, pairs = self._v1_frame(row)
                self.snapshots.append(row, grains, pairs)
            self.snapshots.close()
            shutil.rmtree(self.file(V1_SNAPSHOTS))

    def upgrade(self):
        """A folder of an older format version made current before a run goes on in it
        (version-1 snapshots converted; the version recorded)."""
        version = self.format_version()
        if version < 2:
            self._convert_v1_snapshots()
        if version < FORMAT_VERSION:
            write_json(self.file(PARAMS), dict(self._raw_params(), format_version=FORMAT_VERSION))

    def write_checkpoint(self, meta, save_scene):
        """A checkpoint: ``save_scene(path)`` writes the scene (which holds ``meta`` too) to a
        temporary file that then replaces ``checkpoint.yade.gz``, and ``checkpoint.json``
        gets ``meta``, in that order: a run killed between the two leaves a scene newer
        than ``checkpoint.json``, and ``read_checkpoint`` takes the scene's metadata."""
        path = self.file(CHECKPOINT_SCENE)
        tmp = path + ".tmp.yade.gz"
        save_scene(tmp)
        os.replace(tmp, path)
        write_json(self.file(CHECKPOINT_META), meta)

    def read_checkpoint(self, load_scene, log):
        """Load the checkpoint and return its metadata. ``load_scene(path)`` loads the scene
        and returns (its iteration, the metadata saved in it, or None). A missing, truncated
        or corrupted file raises ValueError naming it, before anything in the folder changes;
        a scene with newer metadata than ``checkpoint.json`` (a run killed between writing
        the two) gives its own, with a line on ``log``."""
        meta_path, scene_path = self.file(CHECKPOINT_META), self.file(CHECKPOINT_SCENE)
        try:
            meta = self.checkpoint_meta()
            missing = [k for k in ("iter", "params", "wall", "cpu") if k not in meta]
            if missing:
                raise KeyError(f"no {missing}")
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise ValueError(f"cannot resume from {meta_path}: {type(e).__name__}: {e}") from None
        try:
            scene_iter, saved = load_scene(scene_path)
        except Exception as e:  # YADE raises RuntimeError and boost archive errors
            raise ValueError(f"cannot resume from {scene_path}: {type(e).__name__}: {e}") from None
        if saved is not None and saved["iter"] != meta["iter"]:
            print(f"shear: {meta_path} is for iteration {meta['iter']}, the scene for {saved['iter']}: "
                  f"using the scene's metadata", file=log)
            meta = saved
        if scene_iter != meta["iter"]:
            raise ValueError(f"cannot resume: {scene_path} holds iteration {scene_iter}, {meta_path} iteration {meta['iter']}")
        return meta

    def write_summary(self, summary):
        write_json(self.file(SUMMARY), summary)

    def store_card(self, text):
        """The material card the run belongs to (``core.card``), so that a report on the run
        alone finds the card's units."""
        os.makedirs(self.path, exist_ok=True)
        write_text(self.file(CARD_FILE), text)

    def write_cost(self, cost):
        write_csv(self.file(COST), cost)

    # -- a sweep's files --
    def open_log(self):
        """``run.log`` opened for appending (a sweep's child writes its output there)."""
        os.makedirs(self.path, exist_ok=True)
        return open(self.file(RUN_LOG), "a")

    @contextlib.contextmanager
    def lock(self):
        """Hold the folder's lock: one process runs in a folder at a time (a retry waits for a
        dying try to checkpoint)."""
        os.makedirs(self.path, exist_ok=True)
        with open(self.file(LOCK), "w") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            yield

    def attempts(self):
        """The tries a sweep made of this run, oldest first: dicts with ``started``, ``host``,
        ``worker_pid`` and, once it ended, ``ended``, ``returncode``, ``outcome`` (a state,
        or why the try ended without one)."""
        if not self.exists(ATTEMPTS):
            return []
        with open(self.file(ATTEMPTS)) as fh:
            return json.load(fh)

    def record_attempt(self, **values):
        """Start a try (``values`` its fields), or, with ``ended`` among them, end the last."""
        tries = self.attempts()
        if "ended" in values and tries:
            tries[-1].update(values)
        else:
            tries.append(values)
        os.makedirs(self.path, exist_ok=True)
        write_json(self.file(ATTEMPTS), tries)

    def reopen(self):
        """A failed run made runnable again, with its tries anew (a sweep's
        ``--retry-failed``): its summary and ``attempts.json`` go, ``run.log`` keeps the
        history; it resumes its last checkpoint."""
        for name in (SUMMARY, ATTEMPTS):
            if self.exists(name):
                os.remove(self.file(name))

    # -- reading (the analysis, and resume) --
    def _raw_params(self):
        with open(self.file(PARAMS)) as fh:
            return json.load(fh)

    def format_version(self):
        return int(self._raw_params().get("format_version", 1))

    def params(self):
        """``params.json`` with today's force-model names (``upgrade_record``)."""
        version = self.format_version()
        if version > FORMAT_VERSION:
            raise ValueError(f"{self.path}: run folder format {version}; this package reads versions <= {FORMAT_VERSION}")
        return upgrade_record(self._raw_params())

    def timeseries_file(self):
        """The time series' file: ``timeseries.csv``, else ``timeseries.csv.gz``; None without either."""
        for name in (TIMESERIES, TIMESERIES_GZ):
            if self.exists(name):
                return self.file(name)
        return None

    def timeseries(self):
        path = self.timeseries_file()
        if path is None:
            raise FileNotFoundError(f"{self.path}: no {TIMESERIES} (or {TIMESERIES_GZ})")
        return pd.read_csv(path)

    def endings(self):
        return pd.read_csv(self.file(ENDINGS)) if self.exists(ENDINGS) else None

    def summary(self):
        if not self.exists(SUMMARY):
            return None
        with open(self.file(SUMMARY)) as fh:
            s = json.load(fh)
        s["params"] = upgrade_record(s.get("params", {}))
        return s

    def checkpoint_meta(self):
        with open(self.file(CHECKPOINT_META)) as fh:
            return json.load(fh)

    def snapshot_index(self):
        """One row per snapshot (FRAME_COLUMNS, ...), or None when the run took none."""
        return self.snapshots.index() if self.format_version() >= 2 else self._v1_index()

    def snapshot(self, row):
        """(grains, pairs, hsize) of one row of ``snapshot_index``."""
        grains, pairs = self.snapshots.frame(row) if self.format_version() >= 2 else self._v1_frame(row)
        return grains, pairs, hsize_of(row)

    def _v1_index(self):
        path = os.path.join(self.file(V1_SNAPSHOTS), "index.csv")
        return pd.read_csv(path) if os.path.exists(path) else None

    def _v1_frame(self, row):
        d, it = self.file(V1_SNAPSHOTS), int(row["iter"])
        return pd.read_csv(os.path.join(d, f"grains-{it}.csv")), pd.read_csv(os.path.join(d, f"pairs-{it}.csv"))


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
