"""Is a larger time step as accurate as the reference step? Runs at several time-step
settings (``dt_factor``, ``impact_fraction``), each continued from one steady state
(``yade_scripts.cli.step_scan``), compared with the reference quantity by quantity.

The criterion (MODEL.md section 6): a setting passes for a quantity when the 95 % interval
of its difference from the reference, ``d +- 1.96 e``, lies inside ``+- target x`` the
reference's mean, with the targets of the study's runs (1 % on mu*, 0.1 % on Phi; 1 % on
z_c). "Within the error bars" is not enough: a short run passes that test by being noisy.

The difference is paired: the runs continue from the same state and are compared record by
record (the test run interpolated onto the reference's strains), and its error bar is that of
the mean of the difference series (``stopping.error_bar``, the stop's own). Where that gives
none (a series too short for its correlation time: Phi at N = 2000 over 20 strains), the
spread of ``ROUGH_BLOCKS`` batch means stands in, with Student's quantile for their few
degrees of freedom in the interval, and the table says "rough": a wide interval rather than
none. Pairing removes what the runs share (their start and its slow relaxation); once the
grains' trajectories part the records are independent and the paired error is the two
error bars combined (measured at I = 0.01, N = 1000: mu* decorrelates
within a fraction of a strain, so pairing gains nothing on it after the first strain).
"""
import os
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy import stats

from yade_scripts.core.params import ShearParams
from yade_scripts.core.steady import derived_series
from yade_scripts.core.stopping import error_bar
from yade_scripts.core.timestep import flow_impact_time

TARGETS = {"mu_star": 0.01, "Phi": 0.001, "z_c": 0.01}
Z95 = 1.959964  # two-sided 95 % quantile of the normal distribution
# Batch means where the stop's error bar gives none: 4 blocks of a 20-strain scan are 5
# strains each, many correlation times even of Phi at N = 2000 (a good fraction of a strain).
ROUGH_BLOCKS = 4
ROUGH = f"rough: {ROUGH_BLOCKS} batch means"


class Difference(NamedTuple):
    quantity: str
    reference: float     # mean over the window of the reference run
    value: float         # mean over the window of the tested run
    difference: float    # value - reference (paired: mean of the record-by-record difference)
    error: float         # standard error of ``difference``
    method: str          # how ``error`` was found (``stopping.ErrorBar.method``, or ``ROUGH``)
    dof: float = np.inf  # its degrees of freedom (``ROUGH``: the blocks' less one)

    @property
    def interval(self):
        """The 95 % interval of the difference, relative to the reference mean (Student's
        quantile for a rough error's few degrees of freedom)."""
        q = Z95 if np.isinf(self.dof) else float(stats.t.ppf(0.975, self.dof))
        return ((self.difference - q * self.error) / self.reference, (self.difference + q * self.error) / self.reference)

    def passes(self, target):
        """The 95 % interval lies inside +- ``target`` (relative); never with no error bar."""
        low, high = self.interval
        return bool(np.isfinite(self.error) and -target <= low and high <= target)


def window(ts, start):
    """The derived series (``steady.derived_series``) of time series ``ts`` from strain ``start``, with its strains."""
    w = ts[ts["strain"] >= start]
    return derived_series(w).assign(strain=w["strain"].to_numpy())


def difference(reference, test, quantity, start):
    """``Difference`` of ``quantity`` between two time series (DataFrames of records), over
    the strains from ``start`` that both cover: paired, the test run interpolated onto the
    reference's record strains."""
    ref, whole = window(reference, start), window(test, -np.inf)
    end = min(ref["strain"].max(), whole["strain"].max())
    ref, tst = ref[ref["strain"] <= end], whole[(whole["strain"] >= start) & (whole["strain"] <= end)]
    on_ref = np.interp(ref["strain"], whole["strain"], whole[quantity])
    series = on_ref - ref[quantity].to_numpy()
    d = error_bar(series)
    means = float(np.nanmean(ref[quantity])), float(np.nanmean(tst[quantity]))
    if np.isfinite(d.error):
        return Difference(quantity, *means, d.mean, d.error, d.method)
    return Difference(quantity, *means, d.mean, batch_means_error(series), ROUGH, ROUGH_BLOCKS - 1)


def batch_means_error(x, blocks=ROUGH_BLOCKS):
    """Standard error of the mean of ``x`` from the spread of the means of ``blocks`` equal
    consecutive blocks (the last records left over): honest for blocks much longer than the
    correlation time, with ``blocks - 1`` degrees of freedom; NaN under two records a block."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    size = len(x) // blocks
    if size < 2:
        return np.nan
    m = x[:size * blocks].reshape(blocks, size).mean(axis=1)
    return float(np.std(m, ddof=1) / np.sqrt(blocks))


def scan_table(runs, reference, start, targets=TARGETS):
    """One row per (setting, quantity): ``runs`` maps a setting's label to its time series,
    in the order of growing step, ``reference`` the label of the reference. Columns: the
    means, the difference and its error, the relative 95 % interval and ``passes``."""
    if reference not in runs:
        raise ValueError(f"no run of the reference setting {reference!r} among {list(runs)}")
    rows = []
    for setting, ts in runs.items():
        if setting == reference:
            continue
        for q, target in targets.items():
            d = difference(runs[reference], ts, q, start)
            low, high = d.interval
            rows.append(dict(setting=setting, quantity=q, reference=d.reference, value=d.value, difference=d.difference,
                             error=d.error, method=d.method, low=low, high=high, target=target, passes=d.passes(target)))
    return pd.DataFrame(rows)


def largest_passing(table):
    """The setting with the largest step that passes every quantity, every smaller step
    passing too (a step that passes above one that fails is luck); None when none does.
    The table's settings come in the order of growing step (``scan_table``)."""
    ok = table.groupby("setting", sort=False)["passes"].all()
    best = None
    for setting, passed in ok.items():
        if not passed:
            break
        best = setting
    return best


def run_cost(setting, summary):
    """A run's step and cost from its summary: ``dt``, its fraction of the flow's Hertz
    impact time (``timestep.flow_impact_time``), CPU seconds per unit strain."""
    p = ShearParams.from_record(summary["params"])
    return dict(setting=setting, dt_factor=p.dt_factor, impact_fraction=p.impact_fraction, dt=summary["dt"],
                dt_over_impact=summary["dt"] / flow_impact_time(p), strain=summary["strain"], cpu_per_strain=summary["cpu"] / summary["strain"], status=summary["status"])


def report_lines(table, costs):
    """The scan as Markdown lines: per factor its step and cost, per quantity the
    difference from the reference with its 95 % interval against the target, the verdict."""
    from .markdown import table as md_table
    best = largest_passing(table)
    lines = ["# Time-step scan", "",
             "Each run continued from one steady state; difference = run - reference over the same strains, "
             "paired record by record; it passes when its 95 % interval lies inside +- the target.", ""]
    lines += md_table(["setting", "dt_factor", "impact_fraction", "dt", "dt / t_H(v_c)", "strain", "CPU-s per strain", "state"],
                      [(r.setting, f"{r.dt_factor:g}", f"{r.impact_fraction:g}", f"{r.dt:.4g}", f"{r.dt_over_impact:.3g}",
                        f"{r.strain:.3g}", f"{r.cpu_per_strain:.3g}", r.status) for r in costs.itertuples()])
    lines += md_table(["setting", "quantity", "reference", "difference", "95 % interval (relative)", "target", "passes"],
                      [(r.setting, r.quantity, f"{r.reference:.5g}", f"{r.difference:+.3g} ± {r.error:.2g} ({r.method})",
                        f"[{100 * r.low:+.3g} %, {100 * r.high:+.3g} %]", f"± {100 * r.target:g} %", "yes" if r.passes else "no")
                       for r in table.itertuples()])
    lines += [f"Largest step that passes every quantity (and every smaller one passes): {best or 'none'}.", ""]
    return lines


def write_report(out, table, costs):
    """``out/report.md`` of ``report_lines`` and a figure of the intervals; returns its path."""
    from . import figures
    from .markdown import figure, write
    lines = report_lines(table, costs)
    series = {q: (g["setting"].to_numpy(), 0.5 * (g["low"] + g["high"]).to_numpy(), 0.5 * (g["high"] - g["low"]).to_numpy(),
                  g["target"].iloc[0]) for q, g in table.groupby("quantity")}
    lines += figure(figures.intervals(series, "setting", os.path.join(out, "step-scan.png")),
                    "difference from the reference (relative) with its 95 % interval; the band is +- the target")
    return write(out, lines)
