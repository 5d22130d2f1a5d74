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
    worker its runs early, so a worker that ends a run starts the one it already holds
    before the chain's next, submitted a moment later: on fewer workers than chains the
    chains go down level by level (measured, one worker: every chain's I = 0.1 first, then
    0.0316, ...), which gives each state point its K replicas together, at the price of a
    state to carry per chain half-way (``core.reference``)."""
    def depth(name):
        return 0 if above.get(name) is None else 1 + depth(above[name])
    return {name: depth(name) for name in above}
