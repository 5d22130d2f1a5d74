"""The figures every run ends with, ``timeseries.png`` and ``cost.png`` (matplotlib, Agg),
and how any figure of the package is saved (``save``: through ``runfolder``)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import runfolder  # noqa: E402
from .steady import TARGETS, derived_series  # noqa: E402

DPI = 120
TIMESERIES, COST = "timeseries.png", "cost.png"


def save(fig, path):
    """Lay out ``fig``, write it to ``path`` (PNG, atomically) and close it; returns ``path``."""
    fig.tight_layout()
    runfolder.save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return path


def save_run_figures(ts, start, cost, out):
    """``timeseries.png`` (mu*, Phi, sigma22 error against strain, averaging window shaded)
    and ``cost.png`` (relative error bars of mu* and Phi against wall-clock time)."""
    d = derived_series(ts)
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(6, 7))
    for ax, y, label in zip(axes, (d["mu_star"], ts["Phi"], 100 * ts["err22"]),
                            (r"$\mu^* = |\sigma_{12}|/\sigma_{22}$", r"$\Phi$", r"$\sigma_{22}/P - 1$ (%)")):
        ax.plot(ts["strain"], y, lw=0.8)
        ax.axvspan(start, ts["strain"].max(), color="0.9")
        ax.set_ylabel(label)
    axes[-1].set_xlabel(r"shear strain $\gamma$")
    save(fig, os.path.join(out, TIMESERIES))
    if len(cost):
        cost_figure(cost, os.path.join(out, COST))


def cost_figure(cost, path, targets=TARGETS):
    """Relative error bars of mu* and Phi over growing stretches of the averaging window
    against the CPU time those stretches cost: measured by blocking (filled: plateau
    reached; open: no plateau, a lower bound), the prediction sigma sqrt(2 tau_int / n) of
    the whole window (line) and the target error bars (dotted)."""
    fig, ax = plt.subplots(figsize=(5, 4))
    x = cost["window_cpu"].to_numpy(dtype=float)
    for name, label in (("mu_star", r"$\mu^*$"), ("Phi", r"$\Phi$")):
        ok = cost[f"{name}_converged"].astype(bool).to_numpy()
        pts, = ax.loglog(x[ok], cost[f"{name}_error"][ok], "o", label=f"{label}, blocking")
        ax.loglog(x[~ok], cost[f"{name}_error"][~ok], "o", mfc="none", color=pts.get_color())
        ax.loglog(x, cost[f"{name}_predicted"], "-", color=pts.get_color(),
                  label=rf"{label}, $\sigma\sqrt{{2\tau_{{int}}/n}}$")
        if name in targets:
            ax.axhline(targets[name], ls=":", lw=0.8, color=pts.get_color())
    ax.set_title("open: blocking without plateau; dotted: 1% on mu*, 0.1% on Phi", fontsize=8)
    ax.set_xlabel("CPU time of the averaging window (s)")
    ax.set_ylabel("relative error bar")
    ax.legend(fontsize=7)
    return save(fig, path)


