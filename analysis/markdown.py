"""The Markdown of every report: values with error bars, tables, figure references, and the
file written through ``runfolder`` (a report may live inside a run folder)."""
import os

import numpy as np

from yade_scripts.core import runfolder


def pm(v, e, digits=4, converged=True):
    """``v ± e``; ``(no plateau)`` marks an error bar whose blocking did not converge."""
    if e is None or not np.isfinite(e):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {e:.2g}" + ("" if converged else " (no plateau)")


def table(headers, rows):
    """A Markdown table (lines) of ``rows`` under ``headers``."""
    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out + [""]


def figure(path, caption):
    """The lines that show the figure at ``path`` (beside the report) with its caption."""
    return [f"![{caption}]({os.path.basename(path)})", "", f"Figure: {caption}.", ""]


def hours(seconds):
    return f"{seconds / 3600:.2f}"


def write(out, lines, name="report.md"):
    """``lines`` as ``out/name``; returns its path."""
    target = os.path.join(out, name)
    runfolder.write_text(target, "\n".join(lines))
    return target
