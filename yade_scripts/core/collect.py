"""One row per run folder: the table a batch or sweep folder's ``summary.csv`` holds, and
what every report of several runs starts from.

A row holds the run's parameters, its state (``states``), why it failed or has no values,
what ended it (``stopped_by``: ``targets`` or ``strain``, target runs) and what still
drifted (``drifting``), its cost, the part of the study it belongs to (``family``, from
``study.family``) and every steady-state value with its error bar (``<name>``, ``<name>_error``, ``<name>_converged``,
``<name>_tau_int``).
"""
import glob
import os

import pandas as pd

from . import runfolder, states, study


def summary_row(summary, run=None):
    """The row of one run summary (a dict as ``summary.json`` holds it)."""
    row = {"run": run}
    row.update(summary.get("params", {}))
    row.update(status=states.of_summary(summary), failure=summary.get("failure"), problem=summary.get("problem"),
               steps=summary.get("steps"), wall=summary.get("wall"), cpu=summary.get("cpu"),
               homogeneous=summary.get("homogeneous"), family=study.family(summary.get("params", {})),
               stopped_by=summary.get("stopped_by"),
               drifting=", ".join(summary.get("target_check", {}).get("drifting", [])) or None)
    for name, v in summary.get("values", {}).items():
        row[name], row[f"{name}_error"] = v["mean"], v["error"]
        row[f"{name}_converged"] = v.get("converged")
        row[f"{name}_tau_int"] = v.get("tau_int")
    return row


def run_folders(path):
    """The run folders directly under ``path`` (those holding a summary or parameters), sorted."""
    found = {os.path.dirname(f) for name in (runfolder.SUMMARY, runfolder.PARAMS)
             for f in glob.glob(os.path.join(path, "*", name))}
    return sorted(found)


def batch_table(path):
    """One row per run folder under ``path``: from its ``summary.json``, or, for a folder
    with ``params.json`` and no summary (a run still going, or whose process died), a row
    of its parameters in state ``started``."""
    rows = []
    for folder in map(runfolder.RunFolder, run_folders(path)):
        summary = folder.summary() or dict(params=folder.params(), status=states.STARTED)
        rows.append(summary_row(summary, os.path.basename(folder.path)))
    return pd.DataFrame(rows)


def write_summary_csv(path):
    """``path/summary.csv`` from ``batch_table`` (nothing when there are no runs); the table."""
    table = batch_table(path)
    if not table.empty:
        runfolder.write_csv(os.path.join(path, "summary.csv"), table)
    return table
