"""A run's steady-state summary, the one route to its numbers: the run asks for it when it
ends (``run_summary``), the report builds its steady-state section on the same
``steady_summary``. YADE-free: what a run needs to judge its own window lives here.
"""
from . import steady
from .blocking import MIN_RECORDS


def steady_summary(ts, start, figure_dir):
    """Averages over ``strain >= start`` of the time series ``ts`` with their error bars, and
    the error bars against run time; ``timeseries.png`` and ``cost.png`` drawn in
    ``figure_dir``. Returns (steady-state summary as ``steady.steady_state_summary``, cost
    table as ``steady.error_against_cost``)."""
    from .run_figures import save_run_figures  # matplotlib: only once a run ends
    s = steady.steady_state_summary(ts, start)
    cost = steady.error_against_cost(ts, start)
    save_run_figures(ts, start, cost, figure_dir)
    return s, cost


def run_summary(folder, start, verdict=None):
    """The summary fields of the run folder ``folder`` (a ``runfolder.RunFolder``) averaged
    from strain ``start``: ``window``, ``homogeneous``, ``values`` (name -> mean, error,
    converged, tau_int in strain), ``run_time_for`` (the window and CPU seconds 1% on mu*
    and 0.1% on Phi would take) and ``cost``; writes ``cost.csv`` and the two figures into
    the folder. A target run's last ``stopping.Verdict`` (on the same window) gives its
    targets' errors: the error that stopped the run, or held it, is the one reported, with
    its ``method`` ("none": no error bar to trust)."""
    s, cost = steady_summary(folder.timeseries(), start, folder.path)
    folder.write_cost(cost)
    values = {k: v._asdict() for k, v in s["values"].items()}
    for name, e in (verdict.errors.items() if verdict is not None else ()):
        values[name].update(error=e.error, method=e.method)
    return dict(window=s["window"], homogeneous=s["homogeneous"], values=values,
                run_time_for=s["targets"], cost=cost.to_dict(orient="records"))


def window_problems(ts, start, rule, failure=None, changes=()):
    """(why a summary has no values, or None; notes on what limits them) for the time series
    ``ts`` averaged from strain ``start`` (``rule`` says where that start comes from), a run
    that failed with ``failure`` and changed parameters ``changes`` (dicts with ``name``
    and ``strain``)."""
    n = int((ts["strain"] >= start).sum())
    problem = None
    if failure:
        problem = f"no steady-state values: the run failed, {failure}"
    elif n < 2:
        reached = float(ts["strain"].iloc[-1]) if len(ts) else 0.0
        problem = (f"no steady-state values: {n} record(s) after the averaging start at strain {start:g} ({rule}); "
                   f"the run reached strain {reached:.4g}: run on, or set steady_from")
    notes = [] if problem or n >= MIN_RECORDS else [f"only {n} records in the averaging window: no error bars "
                                                   f"(blocking needs >= {MIN_RECORDS})"]
    inside = [c for c in changes if c["strain"] > start]
    if inside:
        notes.append("parameters changed inside the averaging window ("
                     + ", ".join(f"{c['name']} at strain {c['strain']:.4g}" for c in inside)
                     + "): its averages mix the states before and after")
    return problem, notes


def averaging_rule(params):
    """Where a run's averaging window starts, in words."""
    return "steady_from" if params.steady_from is not None else f"half the target strain {params.strain:g}"
