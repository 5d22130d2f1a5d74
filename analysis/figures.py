"""Figures (matplotlib, Agg): each function draws results the analysis functions computed,
saves one PNG at ``path`` and returns it. No computation of measurements here. The two
figures every run ends with (time series, cost) are the core's ``run_figures``."""
import numpy as np

from yade_scripts.core.run_figures import plt, save as _save


def blocking_curves(curves, path):
    """Standard-error estimate against blocking level, one line per name; ``curves`` maps a
    label to a ``BlockingResult``. The plateau is the error bar."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for label, r in curves.items():
        bars = ax.errorbar(np.arange(len(r.curve)), r.curve / abs(r.mean), yerr=r.curve_error / abs(r.mean), fmt="o-",
                           ms=3, mfc="none", label=label + ("" if r.converged else " (no plateau)"))
        ax.plot([r.level], [r.error / abs(r.mean)], "o", ms=6, color=bars[0].get_color())
    ax.set_yscale("log")
    ax.set_xlabel("blocking level (block of 2^k records)")
    ax.set_ylabel("relative standard error of the mean")
    ax.legend()
    return _save(fig, path)


def profiles(x_over_l2, velocity, solid_fraction, path, velocity_error=None, solid_fraction_error=None):
    """Velocity ``v^s/(gdot L2)`` and solid fraction against ``x2/L2``, with the linear profile
    (error bars: e.g. the standard error over snapshots)."""
    fig, (a, b) = plt.subplots(1, 2, sharey=True, figsize=(7, 4))
    a.errorbar(velocity, x_over_l2, xerr=velocity_error, fmt=".-", ms=3, elinewidth=0.6)
    a.plot(x_over_l2 - 0.5, x_over_l2, "k--", lw=0.8, label="homogeneous shear")
    a.set_xlabel(r"$v_1^s / (\dot\gamma L_2)$")
    a.set_ylabel(r"$x_2 / L_2$")
    a.legend()
    b.errorbar(solid_fraction, x_over_l2, xerr=solid_fraction_error, fmt=".-", ms=3, elinewidth=0.6)
    b.set_xlabel(r"$\Phi^s$")
    return _save(fig, path)


def distributions(dists, xlabel, path, log=True):
    """Probability densities with error bars; ``dists`` maps a label to a ``Distribution``."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for label, d in dists.items():
        keep = d.density > 0
        ax.errorbar(d.centres[keep], d.density[keep], yerr=d.error[keep], fmt="o", ms=3, label=f"{label} ({d.count})")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("probability density")
    ax.legend()
    return _save(fig, path)


def survival(curves, path):
    """Kaplan-Meier survival against ``tau gdot`` with the fitted exponential tails;
    ``curves`` maps a label to ``(Survival, ExponentialTail)``."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for label, (s, tail) in curves.items():
        line, = ax.step(s.times, s.survival, where="post", label=label)
        if np.isfinite(tail.tau0) and len(s.times):
            at = np.searchsorted(s.times, tail.threshold)
            s0 = s.survival[max(at - 1, 0)]
            t = np.linspace(tail.threshold, s.times.max(), 50)
            ax.plot(t, s0 * np.exp(-(t - tail.threshold) / tail.tau0), "--", color=line.get_color(),
                    label=rf"tail: $\tau_0\dot\gamma$ = {tail.tau0:.3g} $\pm$ {tail.error:.2g}")
    ax.set_yscale("log")
    ax.set_xlabel(r"lifetime $\tau\dot\gamma$")
    ax.set_ylabel("fraction still alive")
    ax.legend(fontsize=8)
    return _save(fig, path)


def curve(x, y, xlabel, ylabel, path, yerr=None, logx=False, logy=False, marks=()):
    """One measured curve (e.g. z(h), <S>_m(tau_cl gdot)), with vertical lines at ``marks``
    (label, x) pairs."""
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.errorbar(x, y, yerr=yerr, fmt="o-", ms=3)
    for label, at in marks:
        ax.axvline(at, color="0.5", ls=":", label=label)
    if marks:
        ax.legend()
    ax.set_xscale("log" if logx else "linear")
    ax.set_yscale("log" if logy else "linear")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return _save(fig, path)


def against_inertial_number(groups, ylabel, path, fitted=None):
    """Values with error bars against I, one series per group (e.g. per P*): ``groups`` maps
    a label to ``(I, values, errors)``; ``fitted`` maps the same labels to ``(I, curve)``."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for label, (x, y, e) in groups.items():
        pts = ax.errorbar(x, y, yerr=e, fmt="o", ms=4, capsize=2, label=label)
        if fitted and label in fitted:
            ax.plot(*fitted[label], "-", lw=0.8, color=pts[0].get_color())
    ax.set_xscale("log")
    ax.set_xlabel(r"inertial number $I$")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    return _save(fig, path)


def yield_locus(s22, s12, err, fit, path):
    """Critical states ``|sigma_12|`` against ``sigma_22`` (units of F0/a^2) with the
    Mohr-Coulomb line of a ``MohrCoulomb`` fit."""
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.errorbar(s22, s12, yerr=err, fmt="o", capsize=2, label="critical states")
    x = np.linspace(0, max(s22) * 1.05, 50)
    ax.plot(x, fit.cohesion + fit.friction * x, "-",
            label=rf"$c$ = {fit.cohesion:.3g}, $\mu_1$ = {fit.friction:.3g} (p = {fit.p_value:.2g})")
    ax.set_xlabel(r"$\sigma_{22}\, a^2/F_0$")
    ax.set_ylabel(r"$|\sigma_{12}|\, a^2/F_0$")
    ax.legend(fontsize=8)
    return _save(fig, path)


def strength_locus(sim, sim_line, path, data=None, data_line=None, xlabel="", ylabel=""):
    """Strength against normal stress in kPa: the simulated points ``sim`` (x, y, err) in Pa
    with their line ``sim_line`` (intercept, slope), and a user's ``data`` (x, y, err or
    None) with theirs."""
    fig, ax = plt.subplots(figsize=(5.5, 4))
    x, y, e = sim
    ax.errorbar(np.asarray(x) / 1e3, np.asarray(y) / 1e3, yerr=np.asarray(e) / 1e3, fmt="o", capsize=2, label="simulated")
    xmax = max(np.max(x), np.max(data[0]) if data is not None else 0) * 1.1
    grid = np.linspace(0, xmax, 50)
    ax.plot(grid / 1e3, (sim_line[0] + sim_line[1] * grid) / 1e3, "-", color="C0", label="simulated line")
    if data is not None:
        dx, dy, de = data
        ax.errorbar(np.asarray(dx) / 1e3, np.asarray(dy) / 1e3, yerr=None if de is None else np.asarray(de) / 1e3,
                    fmt="s", capsize=2, color="C3", label="data")
        ax.plot(grid / 1e3, (data_line[0] + data_line[1] * grid) / 1e3, "--", color="C3", label="data line")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    return _save(fig, path)


def against_setting(series, setting, path, logx=False):
    """Values with error bars against a numerical setting, one panel per quantity:
    ``series`` maps a quantity's name to ``(setting values, values, errors)``."""
    fig, axes = plt.subplots(1, len(series), figsize=(4 * len(series), 3.5))
    for ax, (name, (x, y, e)) in zip(np.atleast_1d(axes), series.items()):
        ax.errorbar(x, y, yerr=e, fmt="o-", ms=4, capsize=2)
        ax.set_xscale("log" if logx else "linear")
        ax.set_xlabel(setting)
        ax.set_ylabel(name)
    return _save(fig, path)


def pq_plane(points, path):
    """States in the (p, q) plane: ``points`` a list of (p, q, label), in Pa (plotted in kPa)."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for p, q, label in points:
        ax.plot(p / 1e3, q / 1e3, "o", label=label)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set_xlabel(r"$p = \mathrm{tr}\,\sigma/3$ (kPa)")
    ax.set_ylabel(r"$q = \sqrt{3 s{:}s/2}$ (kPa)")
    ax.legend(fontsize=8)
    return _save(fig, path)


def bars(values, errors, ylabel, path):
    """Bar chart of named values with error bars (e.g. stress parts as fractions)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    names = list(values)
    ax.bar(names, [values[n] for n in names], yerr=[errors.get(n, 0) for n in names], capsize=3)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylabel(ylabel)
    ax.tick_params(axis="x", rotation=30)
    return _save(fig, path)


def intervals(series, setting, path):
    """Relative differences with their intervals against a setting, one panel per quantity,
    and the band of +- its target: ``series`` maps a name to ``(x, centre, half width, target)``."""
    fig, axes = plt.subplots(1, len(series), figsize=(4 * len(series), 3.5))
    for ax, (name, (x, c, h, target)) in zip(np.atleast_1d(axes), series.items()):
        ax.axhspan(-target, target, color="0.9")
        ax.errorbar(x, c, yerr=h, fmt="o", ms=4, capsize=3)
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_xlabel(setting)
        ax.set_ylabel(f"relative difference of {name}")
    return _save(fig, path)


def against_inverse_size(panels, path):
    """Values with error bars against 1/N, one panel per quantity, one series per state point,
    with its fitted line to 1/N = 0: ``panels`` maps a quantity's name to ``{label: (N,
    values, errors, (y_inf, slope) or None)}``."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.5 * len(panels), 3.8))
    for ax, (name, series) in zip(np.atleast_1d(axes), panels.items()):
        for label, (n, y, e, line) in series.items():
            x = 1 / np.asarray(n, dtype=float)
            pts = ax.errorbar(x, y, yerr=e, fmt="o", ms=4, capsize=2, label=label)
            if line is not None:
                grid = np.linspace(0, x.max(), 20)
                ax.plot(grid, line[0] + line[1] * grid, "-", lw=0.8, color=pts[0].get_color())
        ax.set_xlim(left=0)
        ax.set_xlabel(r"$1/N$")
        ax.set_ylabel(name)
        ax.legend(fontsize=7)
    return _save(fig, path)
