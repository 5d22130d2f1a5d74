"""A table's runs and the chains down in I they form (``--continuation``): what the sweep
runs and the planner prices, from one rule."""
from . import states
from . import table as param_table
from .params import ShearParams, chain_key

CONTINUABLE = (states.COMPLETE, states.UNSTEADY, states.LOCALISED)  # a run below may start from these


def table_runs(table_path):
    """[(name, params record)] of a parameter table; ValueError listing every problem."""
    problems = param_table.problems(table_path)
    if problems:
        raise ValueError("the table has problems:\n  " + "\n  ".join(problems))
    _, rows, _ = param_table.read(table_path)
    return [(param_table.run_name(r.description), param_table.parameters(r).to_record()) for r in rows]


def chains(runs):
    """{name: the run above it, or None} for ``runs`` [(name, record)]. Runs whose parameters
    differ only in ``params.RUN_SETTINGS`` (I, strains, targets...) form a chain, in
    decreasing I; each run continues from the one above it."""
    groups = {}
    for name, record in runs:
        p = ShearParams.from_record(record)
        groups.setdefault(chain_key(p), []).append((-p.I, name))
    above = {}
    for members in groups.values():
        members.sort()
        for k, (_, name) in enumerate(members):
            above[name] = members[k - 1][1] if k else None
    return above


def depths(above):
    """{name: how many runs its chain has above it} for ``chains``' map: the sweep's Dask
    priority, the deeper first among the runs the scheduler still holds. Dask hands a
    worker one run more than it runs, and a chain's next run is submitted only as the run
    above ends, so it comes a run late: on one worker three chains go down side by side
    (measured, 5 chains: 1, 2, 3 at I = 0.1, then 1, 2, 3 at 0.0316, then 1 at 0.01, ...)
    and the others wait; more chains half-way than one, each with a state to carry
    (``core.reference``), but their state points get their replicas sooner."""
    def depth(name):
        return 0 if above.get(name) is None else 1 + depth(above[name])
    return {name: depth(name) for name in above}
