"""A run folder read for analysis (through ``runfolder``): parameters, time series, endings,
snapshots, and the pieces of a run that several reports take (the averaging window's
snapshots, the lifetimes of its contacts and bridges)."""
import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from yade_scripts.core import runfolder

from . import ages


class Run(NamedTuple):
    path: str
    params: dict
    ts: pd.DataFrame
    endings: object    # DataFrame or None
    snapshots: object  # DataFrame (the snapshot index) or None
    summary: object    # dict (summary.json, written when the run ended) or None
    folder: runfolder.RunFolder


def load_run(path):
    """Read a run folder (any format version ``runfolder`` reads); ``params.json`` and a time
    series (``timeseries.csv``, or the reference data's ``timeseries.csv.gz``) are required."""
    folder = runfolder.RunFolder(path)
    if not folder.exists(runfolder.PARAMS) or folder.timeseries_file() is None:
        raise FileNotFoundError(f"{path} is not a run folder: {runfolder.PARAMS} or {runfolder.TIMESERIES} is missing")
    return Run(path, folder.params(), folder.timeseries(), folder.endings(), folder.snapshot_index(), folder.summary(),
               folder)


def read_snapshot(run, row):
    """(grains, pairs, hsize) of one row of the snapshot index."""
    return run.folder.snapshot(row)


def averaging_start(run):
    """The strain the run's averages start from: its summary's window (an error-target run
    chooses its start as it goes, ``core.stopping``), else the one it was given
    (``params.json``, from ShearParams)."""
    s = run.summary
    return float(s["window"][0]) if s and s.get("window") else run.params["averaging_start"]


def is_wet(run):
    return math.isfinite(float(run.params["P_star"]))


def window_snapshots(run):
    """The rows of the snapshot index in the averaging window, or None."""
    if run.snapshots is None:
        return None
    idx = run.snapshots[run.snapshots["strain"] >= averaging_start(run)]
    return idx if len(idx) else None


def run_lifetimes(run):
    """Lifetimes of the contacts and (wet runs) bridges born in the averaging window, from
    the endings log, the pairs alive at the last snapshot kept as censored:
    ``{kind: (ages.Lifetimes, ages of the pairs alive then)}`` and whether a snapshot was
    there (without one, pairs alive at the end are missing and lifetimes come out short)."""
    ts, start = run.ts, averaging_start(run)
    gdot = (ts["strain"].iloc[-1] - ts["strain"].iloc[0]) / (ts["time"].iloc[-1] - ts["time"].iloc[0])
    since = float(np.interp(start, ts["strain"], ts["time"]))
    last = run.snapshots.iloc[-1] if run.snapshots is not None else None
    pairs = read_snapshot(run, last)[1] if last is not None else None
    out = {}
    for kind in ["contact"] + (["bridge"] if is_wet(run) else []):
        if pairs is not None:
            alive = ages.alive_starts(pairs, kind)
            out[kind] = (ages.lifetimes(run.endings, kind, gdot, alive, float(last["time"]), since=since),
                         ages.ages(alive, float(last["time"]), gdot))
        else:
            out[kind] = (ages.lifetimes(run.endings, kind, gdot, since=since), np.zeros(0))
    return out, pairs is not None
