"""The run folder: every file in it, its columns, units and sign convention, and how each
is written, appended, truncated on resume and read. Nothing else opens a path inside a run
folder for writing: the driver, the sweep and the reports write through this package
(``RunFolder`` and the atomic writers ``write_json``, ``write_text``, ``write_csv``,
``save_figure``), and the analysis package reads through it (no YADE needed).

Its modules: ``schema`` (file names, columns, the sign convention), ``writers`` (CSV logs
and atomic writes), ``snapshots`` (the HDF5 store), ``folder`` (``RunFolder``), ``legacy``
(version-1 snapshots) and ``migration`` (version-2 sweep folders); everything is asked
for as ``runfolder.NAME``.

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
folder moves into the run folders (``migrate_sweep_v2``). Version 1 (folders without
``format_version``) kept snapshots as CSV files in ``snapshots/`` (``index.csv``,
``grains-<iter>.csv``, ``pairs-<iter>.csv``); they are read as they are, and converted to
``snapshots.h5`` when such a run is resumed.

Units are the internal ones (``units``: a = 1, P = 1, m = 1e4); times are YADE times,
strains dimensionless. Sign convention: YADE's tensors are tension-positive; every stress
in these files is compression-positive, as in the study (sigma_22 = P > 0, sigma_12 < 0):
``compression`` is the one place the sign changes. Pair forces are scalars along the
normal, positive when repulsive (``f_cap`` < 0 attracts); ``ft`` is the tangential force.
"""
from .folder import RunFolder
from .migration import migrate_sweep_v2
from .schema import (ATTEMPTS, CHECKPOINT_META, CHECKPOINT_SCENE, COMPONENTS, COST, ENDINGS, ENDING_COLUMNS, FIGURES,
                     FORMAT_VERSION, FRAME_COLUMNS, GRAIN_COLUMNS, LOCK, PAIR_COLUMNS, PARAMS, PROFILE_SLICES, REPORT_DIR,
                     RUN_LOG, SNAPSHOTS, STRESS_PARTS, SUMMARY, TIMESERIES, TIMESERIES_GZ, TS_COLUMNS, V1_SNAPSHOTS,
                     V2_STATE, VTK_DIR, as_array, compression, stress_columns)
from .snapshots import SnapshotStore, hsize_of
from .writers import CsvLog, save_figure, truncate_from, write_atomic, write_csv, write_json, write_text

__all__ = ["RunFolder", "migrate_sweep_v2", "ATTEMPTS", "CHECKPOINT_META", "CHECKPOINT_SCENE", "COMPONENTS", "COST",
           "ENDINGS", "ENDING_COLUMNS", "FIGURES", "FORMAT_VERSION", "FRAME_COLUMNS", "GRAIN_COLUMNS", "LOCK",
           "PAIR_COLUMNS", "PARAMS", "PROFILE_SLICES", "REPORT_DIR", "RUN_LOG", "SNAPSHOTS", "STRESS_PARTS", "SUMMARY",
           "TIMESERIES", "TIMESERIES_GZ", "TS_COLUMNS", "V1_SNAPSHOTS", "V2_STATE", "VTK_DIR", "as_array", "compression",
           "stress_columns", "SnapshotStore", "hsize_of", "CsvLog", "save_figure", "truncate_from", "write_atomic",
           "write_csv", "write_json", "write_text"]
