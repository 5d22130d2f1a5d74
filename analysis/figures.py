"""Figures of one run (matplotlib; the data come from the analysis functions)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .steady import derived_series  # noqa: E402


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
    fig.tight_layout()
    fig.savefig(os.path.join(out, "timeseries.png"), dpi=120)
    plt.close(fig)
    if len(cost):
        fig, ax = plt.subplots(figsize=(5, 4))
        for name, label in (("mu_star", r"$\mu^*$"), ("Phi", r"$\Phi$")):
            ax.loglog(cost["wall"], cost[f"{name}_error"], "o-", label=label)
        ax.set_xlabel("wall-clock time (s)")
        ax.set_ylabel("relative error bar (blocking)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, "cost.png"), dpi=120)
        plt.close(fig)
