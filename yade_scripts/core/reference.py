"""Reference data: a sweep's finished runs in the small form the repository keeps
(``analysis/reference/<sweep>/``), from which ``python -m analysis study`` rebuilds the
report and its figures as it does from the sweep itself.

Per run folder: ``params.json`` and ``summary.json`` as the run wrote them (but for the
run above a chain's, named by a path relative to the run: ``portable_params``), and its time
series cut to ``COLUMNS`` and gzip-compressed (``timeseries.csv.gz``, which
``runfolder.RunFolder`` reads where ``timeseries.csv`` is absent). Snapshots, endings,
checkpoints and logs stay behind (they are the bulk). Only runs in a final state are
taken (``states.FINAL``): a run still going, or stopped, is not a result yet.

A campaign outlives the machine it ran on only through the repository (the next session
may be on a new machine). ``export(..., states_too=True)`` therefore also keeps the checkpoint of
each *chain head*: a finished run that a run of the sweep's table, not finished yet,
continues from (``--continuation``); a chain's checkpoint leaves the reference folder when
the run below it is exported. ``restore`` puts the kept runs back into a sweep folder, where
the sweep counts them as done and continues the chains from their checkpoints.
"""
import gzip
import json
import os
import shutil
import time

from . import chains, collect, runfolder, states

# the time series kept: enough for mu* = -s12/s22, Phi, z_c, z_d, Delta, the stress error and the cost
COLUMNS = ("iter", "time", "strain", "wall", "cpu", "Phi", "s11", "s22", "s33", "s12",
           "z_c", "z_d", "n_real", "Delta", "err22", "z_b")
TABLE = "table.txt"  # the sweep's copy of its table, kept beside the runs
SOURCE = "source.json"  # where the runs came from: the sweep, the commit it ran at, when they were copied
FLOAT_FORMAT = "%.8g"  # the series' precision: 8 digits, well inside any quantity's scatter
LIMIT_BYTES = 10e6  # what the repository takes for reference data in all (analysis/reference)


STATE_FILES = (runfolder.CHECKPOINT_META, runfolder.CHECKPOINT_SCENE)


def portable_params(params, siblings):
    """``params`` (a run's ``params.json``) with ``continued_from.folder``, the run above it
    in its chain by the absolute path of the machine it ran on, as ``../<name>`` where that
    run is one of ``siblings`` (the runs kept beside it, exported with it or before), so that
    the kept data points into itself wherever it is cloned. Other params are returned as
    they are."""
    above = params.get("continued_from")
    name = os.path.basename(os.path.normpath(above["folder"])) if above else None
    if name not in siblings:
        return params
    return dict(params, continued_from=dict(above, folder=os.path.join(os.pardir, name)))


def chain_heads(sweep, table=None):
    """The finished runs of ``sweep`` that a run of its table (``table``; by default the
    sweep's copy, ``TABLE``, of what it ran last), not finished yet, continues from."""
    above = chains.chains(chains.table_runs(table or os.path.join(sweep, TABLE)))
    final = lambda name: runfolder.RunFolder(os.path.join(sweep, name)).state() in states.FINAL  # noqa: E731
    return {up for name, up in above.items() if up is not None and not final(name) and final(up)}


def export(sweep, dest, commit=None, states_too=False, table=None):
    """Copy the finished runs of the sweep folder ``sweep`` into ``dest`` in the reference
    form (runs already there are replaced; others are kept), with ``source.json`` naming the
    sweep and ``commit``, the package's commit it ran at, and the table (``table``, or the
    sweep's copy) as ``TABLE``. ``states_too``: with the checkpoints of the chain heads
    (``chain_heads`` of that table), and without those of runs no longer heads. Give the
    campaign's whole ``table`` where the sweep last ran part of it (e.g. the lines down to
    one I, to finish a level of the replicas first): the part's last runs head chains the
    whole table goes on with. Returns the names copied."""
    table = table or os.path.join(sweep, TABLE)
    names, heads = [], chain_heads(sweep, table) if states_too else set()
    paths = collect.run_folders(sweep)
    # the run above may be exported now or kept from before (a chain's lower part run later)
    siblings = {os.path.basename(p) for p in paths + collect.run_folders(dest)}
    for path in paths:
        folder = runfolder.RunFolder(path)
        if folder.state() not in states.FINAL or folder.timeseries_file() is None:
            continue
        name = os.path.basename(path)
        out = runfolder.RunFolder(os.path.join(dest, name))
        os.makedirs(out.path, exist_ok=True)
        with open(folder.file(runfolder.PARAMS)) as fh:
            runfolder.write_json(out.file(runfolder.PARAMS), portable_params(json.load(fh), siblings))
        with open(folder.file(runfolder.SUMMARY)) as fh:
            runfolder.write_text(out.file(runfolder.SUMMARY), fh.read())
        ts = folder.timeseries()
        kept = ts[[c for c in COLUMNS if c in ts.columns]]
        text = kept.to_csv(index=False, float_format=FLOAT_FORMAT)
        # mtime=0: the same series gives the same bytes (no diff in the repository when re-exported)
        runfolder.write_atomic(out.file(runfolder.TIMESERIES_GZ),
                               lambda fh: fh.write(gzip.compress(text.encode(), mtime=0)), mode="wb")
        if states_too:
            for f in STATE_FILES:
                if name in heads and folder.exists(f):
                    shutil.copyfile(folder.file(f), out.file(f))
                elif out.exists(f):
                    os.remove(out.file(f))
        names.append(name)
    if names and os.path.exists(table):
        with open(table) as fh:
            runfolder.write_text(os.path.join(dest, TABLE), fh.read())
    if names:
        runfolder.write_json(os.path.join(dest, SOURCE), dict(sweep=os.path.basename(os.path.abspath(sweep)),
                                                              commit=commit, exported=time.strftime("%Y-%m-%d"),
                                                              runs=len(collect.run_folders(dest))))
    return names


def restore(dest, sweep):
    """The runs kept in ``dest`` put back into the sweep folder ``sweep`` (with their
    checkpoints where kept), where that run is not finished there; ``TABLE`` too when the
    sweep has none. Returns the names restored."""
    names = []
    for path in collect.run_folders(dest):
        name = os.path.basename(path)
        target = runfolder.RunFolder(os.path.join(sweep, name))
        if target.state() in states.FINAL:
            continue
        os.makedirs(target.path, exist_ok=True)
        for f in (runfolder.PARAMS, runfolder.SUMMARY, runfolder.TIMESERIES_GZ) + STATE_FILES:
            if os.path.exists(os.path.join(path, f)):
                shutil.copyfile(os.path.join(path, f), target.file(f))
        names.append(name)
    if not os.path.exists(os.path.join(sweep, TABLE)) and os.path.exists(os.path.join(dest, TABLE)):
        shutil.copyfile(os.path.join(dest, TABLE), os.path.join(sweep, TABLE))
    return names


def size(dest):
    """Bytes under ``dest``."""
    return sum(os.path.getsize(os.path.join(d, f)) for d, _, files in os.walk(dest) for f in files)
