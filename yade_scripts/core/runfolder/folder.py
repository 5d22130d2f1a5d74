"""``RunFolder``: one run's folder, where each file is, and reading and writing it."""
import contextlib
import fcntl
import json
import os
import shutil

import pandas as pd

from .. import states
from ..card import CARD_FILE
from ..params import upgrade_record
from . import legacy
from .schema import (ATTEMPTS, CHECKPOINT_META, CHECKPOINT_SCENE, COST, ENDINGS, ENDING_COLUMNS, FIGURES,
                     FORMAT_VERSION, LOCK, PARAMS, REPORT_DIR, RUN_LOG, SNAPSHOTS, SUMMARY, TIMESERIES, TIMESERIES_GZ,
                     TS_COLUMNS, V1_SNAPSHOTS, VTK_DIR)
from .snapshots import SnapshotStore, hsize_of
from .writers import CsvLog, truncate_from, write_csv, write_json, write_text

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

    def upgrade(self):
        """A folder of an older format version made current before a run goes on in it
        (version-1 snapshots converted; the version recorded)."""
        version = self.format_version()
        if version < 2:
            legacy.convert_v1_snapshots(self)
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
        return self.snapshots.index() if self.format_version() >= 2 else legacy.v1_index(self)

    def snapshot(self, row):
        """(grains, pairs, hsize) of one row of ``snapshot_index``."""
        grains, pairs = self.snapshots.frame(row) if self.format_version() >= 2 else legacy.v1_frame(self, row)
        return grains, pairs, hsize_of(row)
