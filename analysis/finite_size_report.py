"""``python -m analysis finite-size DIR [DIR ...]``: mu* and Phi against the cell's N at each
state point that several sizes share, pooled from the given folders of runs (``make
finite-size``'s, and the N = 1000 replicas kept in ``analysis/reference``), with the 1/N
trend and whether the chains' N is within the study's targets of large N
(``analysis.finite_size``). Writes ``report.md``, ``finite_size.csv`` and a figure."""
import os

import pandas as pd

from yade_scripts.core import collect, runfolder
from yade_scripts.core import study as grid

from . import figures, finite_size, study
from .markdown import figure as _figure, hours as _hours, pm as _pm, table as _table, write

NAMES = ("mu_star", "Phi")


def pooled_points(paths):
    """The state points (``study.state_points``) of the counted main runs under ``paths``."""
    tables = [collect.batch_table(p) for p in paths]
    tables = [t for t in tables if not t.empty]
    if not tables:
        raise FileNotFoundError(f"no run folders (*/params.json) under {', '.join(paths)}")
    runs = study.main_runs(pd.concat(tables, ignore_index=True))
    return study.state_points(runs)


def _decide(t):
    f = finite_size.replicas_to_decide(t.departure, t.departure_error, finite_size.TOLERANCE[t.name])
    return "" if f == 1 else "never (at the tolerance)" if not f < float("inf") else f"x{f:.2g}"


def finite_size_report(paths, out):
    """The report of ``pooled_points(paths)`` into ``out``; returns report.md's path."""
    points = pooled_points(paths)
    trends = finite_size.size_trends(points, NAMES)
    os.makedirs(out, exist_ok=True)
    runfolder.write_csv(os.path.join(out, "finite_size.csv"), finite_size.as_frame(trends))
    ref = grid.QUASISTATIC["N"]
    md = [f"# Finite size: {int(points['replicas'].sum())} runs at {len(points)} state points, "
          f"{_hours(points['cpu'].sum())} CPU hours", "",
          f"From {', '.join(f'`{p}`' for p in paths)}. Each point combines its replicas (error: the larger of "
          "their own errors and their scatter). Fitted: `y(N) = y_inf + b/N` per state point "
          f"(`analysis.finite_size`); departure: `b / ({ref} y_inf)`, the chains' N against large N; verdict "
          f"against {', '.join(f'{100 * finite_size.TOLERANCE[n]:g} % on {n}' for n in NAMES)} with "
          f"{finite_size.Z} errors to spare.", ""]
    rows = [(f"{r.P_star:g}", f"{r.I:g}", int(r.N), int(r.replicas), *(_pm(r[n], r[f"{n}_error"], 4) for n in NAMES))
            for _, r in points.sort_values(["P_star", "I", "N"]).iterrows()]
    md += _table(["P*", "I", "N", "replicas", *NAMES], rows)
    if trends:
        md += _table(["P*", "I", "quantity", "sizes", "large N", "departure at N = %d (%%)" % ref, "fit p", "verdict",
                      "replicas to decide"],
                     [(f"{t.P_star:g}", f"{t.I:g}", t.name, ", ".join(map(str, t.sizes)), _pm(t.large_n, t.large_n_error, 4),
                       _pm(100 * t.departure, 100 * t.departure_error, 2), f"{t.p_value:.2g}", t.verdict,
                       _decide(t)) for t in trends])
        md += ["Replicas to decide: how many times today's replicas, at every size, an undecided verdict would "
               "need if the departure stayed as measured (`finite_size.replicas_to_decide`).", ""]
    else:
        md += [f"*No trend: no state point has {finite_size.MIN_SIZES} sizes yet.*", ""]
    fitted = {(t.P_star, t.I, t.name): t for t in trends}
    panels = {n: {} for n in NAMES}
    for (ps, i), g in points.groupby(["P_star", "I"]):
        if g["N"].nunique() < 2:
            continue
        for n in NAMES:
            t = fitted.get((ps, i, n))
            line = (t.large_n, t.departure * ref * t.large_n) if t else None
            panels[n][f"P* = {ps:g}, I = {i:g}"] = (g["N"], g[n], g[f"{n}_error"], line)
    if any(panels.values()):
        md += _figure(figures.against_inverse_size(panels, os.path.join(out, "finite_size.png")),
                      "mu* and Phi against 1/N per state point, lines: the 1/N trend")
    return write(out, md)
