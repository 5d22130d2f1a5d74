"""What a table of runs costs before it runs: steps per strain, the strain its error targets
need, CPU hours and wall time, for one run and for the whole table on C cores (YADE-free;
``python3 -m yade_scripts.cli.plan`` prints it).

The model, term by term:

* **steps per strain** ``1 / (gdot dt)``, with ``gdot = I / t_i`` (``units``) and ``dt`` the
  time-step rule (``scene_spec.time_step``: each force model's own slope at contact);
* **strain** a run shears: the transient (``TRANSIENT``: from a fresh packing, or
  continued from the run above) plus the window its targets need, at least ``MIN_WINDOW``
  (the shortest window the stop takes, ``core.stopping``) and at most the run's
  ``strain``. The window for a relative error ``e`` is
  ``2 tau_int (sigma / (e mean))^2`` from a measured run at the same state point where one
  exists (``autocorrelation.records_for``), and at least the window that gives an error bar
  at all (``stopping.shortest_window``: about 100 tau_int); otherwise the rule ``RULE_WINDOWS``: the error
  a window of known strain gave at N = 4000, scaled as ``1/e^2`` and ``1/N`` (a cell
  average's variance falls as 1/N), and at least the shortest window of the rule's
  correlation time ``RULE_TAU``. A run without targets shears its ``strain``;
* **cost** of a step: microseconds per grain-step at T threads, wet or dry (``Costs``,
  measured on the machine by ``make bench-shear`` or given), so a run takes ``steps N us(T)`` of wall time
  and T times that of CPU time;
* **wall time of the table** on C cores: chains (``--continuation``: the runs of one
  chain one after another) on ``C // T`` slots, longest first to the least loaded slot
  (LPT, within 4/3 of the best order); never below the longest chain, the critical path.
"""
import json
import math
import os
from typing import NamedTuple

from . import autocorrelation, scene_spec, units
from .data import tables
from .stopping import MIN_WINDOW, shortest_window

# strain before a run's window (the end of its transient, MSER-5 starts measured at N = 1000,
# MODEL.md section 3): from a dense packing 0.9-2.2 at I >= 0.01 (but over 8 at P* = 0.436,
# I = 0.01, localised); continued from the run above 0.56-2.26, median 1.2
TRANSIENT = {"fresh": 3.0, "continued": 1.5}
# (relative error, window strain) measured at N = 4000 (study.py): 0.3 % on mu*, 0.05 % on Phi in 6 strains
RULE_WINDOWS = {"mu_star": (0.003, 6.0), "Phi": (0.0005, 6.0)}
RULE_N = 4000
# tau_int in strain: medians over the state points of the quasistatic replicas (N = 1000,
# P* = 1 and dry, I = 0.1 to 0.01; analysis/reference): mu* 0.03-0.05, Phi 0.08-0.38. Without
# it the rule priced a window by its error alone, 1.2 strain, where the stop took 4-6.5.
RULE_TAU = {"mu_star": 0.04, "Phi": 0.3}


# The costs file: written by make bench-shear (this machine's), read by the planner; without
# it the planner uses the costs shipped with the package (measured where it was developed).
COSTS_FILE = os.path.join("results", "bench-law", "costs.json")
SHIPPED_COSTS = tables("default_costs.json")


def _table(us):
    return {kind: {int(k): float(v) for k, v in by_threads.items()} for kind, by_threads in us.items()}


def read_costs(path=None):
    """``Costs`` from the JSON file ``path`` (``{"what": ..., "N": N, "us_per_grain_step":
    {"wet": {threads: us}, "dry": ...}, "by_N": {N: {"wet": ...}}}``; ``N`` and ``by_N``
    optional); without one, ``COSTS_FILE`` where make bench-shear has written it, else
    ``SHIPPED_COSTS`` (the source says which)."""
    path = path or (COSTS_FILE if os.path.exists(COSTS_FILE) else SHIPPED_COSTS)
    with open(path) as fh:
        data = json.load(fh)
    by_n = {int(n): _table(us) for n, us in data.get("by_N", {}).items()}
    return Costs(_table(data["us_per_grain_step"]),
                 f"{os.path.relpath(path) if path != SHIPPED_COSTS else 'the shipped costs'} ({data.get('what', '')})",
                 data.get("N"), by_n)


class Costs(NamedTuple):
    """Microseconds per grain-step by kind and thread count ({"wet"/"dry": {threads: us}};
    a kind missing takes the other's), measured at ``n`` grains (None: any), and the same
    at other sizes (``by_n``: {N: table}), and where they come from. A run takes the table
    of the size nearest its own (in log N): a grain-step is dearer in a larger cell (1.6x
    from N = 1000 to 4000 here, the cache)."""
    us: dict
    source: str
    n: object = None
    by_n: object = None  # {N: table}, or None

    def table_for(self, N=None):
        """The table measured nearest ``N`` grains."""
        if N is None or not self.by_n:
            return self.us
        tables = dict(self.by_n)
        if self.n is not None:
            tables.setdefault(int(self.n), self.us)
        return tables[min(tables, key=lambda n: abs(math.log(n / N)))]

    def per_grain_step(self, threads, wet=True, N=None):
        table = self.table_for(N)
        us = table.get("wet" if wet else "dry") or table.get("dry" if wet else "wet")
        if threads in us:
            return us[threads]
        known = max(t for t in us if t <= threads) if any(t <= threads for t in us) else min(us)
        return us[known]  # more threads than measured: no speed-up assumed


class LinePlan(NamedTuple):
    name: str
    I: float
    steps_per_strain: float
    strain: float         # sheared in all (transient + window, within the cap)
    window: float         # strain of the averaging window the targets need
    source: str           # where the window comes from: "measured <run>", "rule", "fixed strain"
    wall_hours: float     # on ``threads`` threads
    cpu_hours: float


def time_step(params):
    """The run's step in internal units (``scene_spec.time_step``: its force model's slope)."""
    return scene_spec.time_step(params)


def steps_per_strain(params):
    return 1.0 / (units.shear_rate(params.I) * time_step(params))


def window(params, measured=None):
    """(strain of the window the targets of ``params`` need, its source). ``measured``:
    {name: (mean, sigma, tau_int in strain)} of a run at the same state point, or None."""
    if not params.targets:
        return params.strain - params.averaging_start, "fixed strain"
    need = []
    for name, target in params.targets.items():
        if measured and name in measured and all(math.isfinite(v) for v in measured[name]):
            mean, sigma, tau = measured[name]
            need += [float(autocorrelation.records_for(target, mean, sigma, tau)), shortest_window(tau)]
        else:
            error, strain = RULE_WINDOWS[name]
            need += [strain * (error / target) ** 2 * RULE_N / params.N, shortest_window(RULE_TAU[name])]
    return max(MIN_WINDOW, *need), "measured" if measured else "rule"


def strain_needed(params, continued=False, measured=None):
    """(strain sheared, window, source): transient + window, within the run's cap."""
    w, source = window(params, measured)
    if not params.targets:
        return params.strain, w, source
    transient = max(TRANSIENT["continued" if continued else "fresh"], params.averaging_start)
    return min(params.strain, transient + w), w, source


def work(params, continued=False):
    """The planner's measure of a run's cost: grain-steps (steps to its strain, times N);
    the sweep's time left weighs the runs still to go with it."""
    return steps_per_strain(params) * strain_needed(params, continued)[0] * params.N


def plan_line(name, params, costs, threads=1, continued=False, measured=None):
    """The ``LinePlan`` of one run."""
    sps = steps_per_strain(params)
    strain, w, source = strain_needed(params, continued, measured)
    wall = sps * strain * params.N * costs.per_grain_step(threads, params.wet, params.N) * 1e-6 / 3600
    return LinePlan(name, params.I, sps, strain, w, source, wall, wall * threads)


def chain_lengths(plans, above):
    """Wall hours of each chain (``above``: {name: the run above or None}), keyed by its top run."""
    by_name = {p.name: p for p in plans}
    top = {}
    for name in by_name:
        t = name
        while above.get(t):
            t = above[t]
        top.setdefault(t, 0.0)
        top[t] += by_name[name].wall_hours
    return top


def table_wall(plans, above, cores, threads=1):
    """(wall hours of the whole table on ``cores`` cores, the critical path in hours):
    chains in LPT order on ``cores // threads`` slots."""
    slots = [0.0] * max(1, cores // threads)
    lengths = sorted(chain_lengths(plans, above).values(), reverse=True)
    for length in lengths:
        k = min(range(len(slots)), key=slots.__getitem__)
        slots[k] += length
    return max(slots), (lengths[0] if lengths else 0.0)
