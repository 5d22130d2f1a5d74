"""A run's steady-state summary, the one route to its numbers: the run driver asks for it
when a run ends (``run_summary``), the report builds its steady-state section on the same
``steady_summary``.
"""
from yade_scripts.common import runfolder

from . import figures, steady


def steady_summary(ts, start, figure_dir):
    """Averages over ``strain >= start`` of the time series ``ts`` with their error bars, and
    the error bars against run time; ``timeseries.png`` and ``cost.png`` drawn in
    ``figure_dir``. Returns (steady-state summary as ``steady.steady_state_summary``, cost
    table as ``steady.error_against_cost``)."""
    s = steady.steady_state_summary(ts, start)
    cost = steady.error_against_cost(ts, start)
    figures.save_run_figures(ts, start, cost, figure_dir)
    return s, cost


def run_summary(path, start):
    """The summary fields of the run folder at ``path`` averaged from strain ``start``:
    ``window``, ``homogeneous``, ``values`` (name -> mean, error, converged, tau_int in strain),
    ``run_time_for`` (the window and CPU seconds 1% on mu* and 0.1% on Phi would take) and ``cost``;
    writes ``cost.csv`` and the two figures into the folder."""
    folder = runfolder.RunFolder(path)
    s, cost = steady_summary(folder.timeseries(), start, folder.path)
    cost.to_csv(folder.file(runfolder.COST), index=False)
    return dict(window=s["window"], homogeneous=s["homogeneous"], values={k: v._asdict() for k, v in s["values"].items()},
                run_time_for=s["targets"], cost=cost.to_dict(orient="records"))
