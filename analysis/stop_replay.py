"""The error-target stop of this checkout replayed on recorded runs, and the replicas it
leaves checked against one another: the stop's check against real data, beside its coverage
on synthetic series (``analysis.stop_coverage``).

Each run's time series goes through the stop as the run applies it
(``stop_coverage.sequential``: judged every ``CHECK_RECORDS`` records from the start, with
the run's own targets and earliest start), up to the strain it was recorded to. Where the
stop would have ended the run there, its window gives each quantity's mean and error bar
(``stopping.error_bar``: a quantity that was not a target gets the same two-half error); where
it would have gone on, the verdict at the last record does, and the run is marked as one
that would have run longer. The replicas of each state point are then combined
(``replicas.combine_table``): a chi-square well above its degrees of freedom says the error
bars are too small for the scatter between independent chains.
"""
import os

import numpy as np
import pandas as pd
from scipy import stats

from yade_scripts.core import collect, runfolder, stopping
from yade_scripts.core.params import ShearParams
from yade_scripts.core.steady import derived_series
from yade_scripts.core.study import family

from . import replicas
from .stop_coverage import sequential

NAMES = ("mu_star", "Phi")


def replay_run(ts, params, names=NAMES):
    """The stop on one run's time series ``ts`` with its ``params`` (a ``ShearParams``
    record): a dict with ``stopped`` (the targets would have ended it within the records),
    ``end`` (the strain it would have ended at, or the last record's), ``recorded`` (the last
    record's strain), ``start`` (the window's), and ``<name>``, ``<name>_error`` per name."""
    p = ShearParams.from_record(params)
    if not p.targets:
        raise ValueError("a run without error targets has no stop to replay")
    strain = ts["strain"].to_numpy(dtype=float)
    series = {k: v.to_numpy(dtype=float) for k, v in derived_series(ts).items()}
    verdict, stopped = sequential(strain, series, p.targets, minimum=p.averaging_start)
    end = verdict.start + verdict.span
    inside = (strain >= verdict.start) & (strain <= end)
    row = dict(stopped=bool(stopped), end=float(end), recorded=float(strain[-1]), start=float(verdict.start))
    for n in names:
        e = stopping.error_bar(series[n][inside])
        row.update({n: e.mean, f"{n}_error": e.error})
    return row


def replay(path, names=NAMES):
    """``replay_run`` of every run folder under ``path`` with a time series and error
    targets, one row each, with the run's name, its state-point parameters, and what its
    own summary recorded (``<name>_recorded``, ``<name>_recorded_error``)."""
    rows = []
    for folder in map(runfolder.RunFolder, collect.run_folders(path)):
        summary = folder.summary()
        if summary is None or folder.timeseries_file() is None:
            continue
        params = summary["params"]  # the run's ShearParams record (params.json adds what the run derived)
        if not ShearParams.from_record(params).targets:
            continue
        row = dict(run=os.path.basename(folder.path), family=family(params),
                   **{k: params.get(k) for k in replicas.STATE_POINT if k in params})
        row.update(replay_run(folder.timeseries(), params, names))
        for n in names:
            v = summary.get("values", {}).get(n, {})
            row.update({f"{n}_recorded": v.get("mean", np.nan), f"{n}_recorded_error": v.get("error", np.nan)})
        rows.append(row)
    return pd.DataFrame(rows)


def consistency(runs, name, suffix=""):
    """(chi-square, degrees of freedom, p) of the replicas of every state point of ``runs``
    together, for the column ``<name><suffix>`` and its ``_error`` (``replicas.pooled_chi2``:
    the state points of two or more replicas that all have error bars)."""
    column = f"{name}{suffix}"
    chi2, dof = replicas.pooled_chi2(replicas.combine_table(runs, (column,)), column)
    return chi2, dof, float(stats.chi2.sf(chi2, dof)) if dof else np.nan


def replay_report(path, out=None, names=NAMES):
    """``report.md`` and ``replay.csv``: each run as the stop replays it, beside what its
    summary recorded, and the replicas' chi-square both ways; returns report.md's path."""
    from .markdown import pm, table, write
    runs = replay(path, names)
    if runs.empty:
        raise FileNotFoundError(f"no run folders with a time series and error targets under {path}")
    out = out or os.path.join(path, runfolder.REPORT_DIR, "stop-replay")
    os.makedirs(out, exist_ok=True)
    runfolder.write_csv(os.path.join(out, "replay.csv"), runs)
    longer = int((~runs["stopped"]).sum())
    md = [f"# The stop of this checkout replayed on {len(runs)} runs of `{os.path.basename(os.path.abspath(path))}`", "",
          f"Judged every {stopping.CHECK_RECORDS} records as a run is, up to the strain each was recorded to "
          f"(`analysis.stop_replay`); {len(runs) - longer} would have stopped there, {longer} would have run longer "
          "(their values: the verdict at the last record).", ""]
    md += table(["quantity", "replayed: chi2 / dof (p)", "recorded: chi2 / dof (p)", "runs with an error bar, replayed / recorded"],
                [(n, *(f"{c:.1f} / {d} ({p:.2g})" for c, d, p in (consistency(runs, n), consistency(runs, n, "_recorded"))),
                  f"{int(np.isfinite(runs[f'{n}_error']).sum())} / {int(np.isfinite(runs[f'{n}_recorded_error']).sum())}")
                 for n in names])
    md += table(["run", "window", "stops there", *(f"{n} replayed" for n in names), *(f"{n} recorded" for n in names)],
                [(r["run"], f"{r['start']:.2f}-{r['end']:.2f} of {r['recorded']:.2f}", "yes" if r["stopped"] else "no",
                  *(pm(r[n], r[f"{n}_error"]) for n in names),
                  *(pm(r[f"{n}_recorded"], r[f"{n}_recorded_error"]) for n in names)) for _, r in runs.iterrows()])
    return write(out, md)
