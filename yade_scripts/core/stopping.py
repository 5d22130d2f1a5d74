"""The error-target stop of a shear run: is the averaging window steady, and are its error
bars within the targets? YADE-free; the run asks ``judge`` every ``CHECK_RECORDS`` records.

The rule, in order:

1. **Averaging start.** The latest of the MSER-5 starts (``steady.steady_start``) of mu*,
   Phi and Delta, and never before ``minimum`` (``ShearParams.steady_from``, or
   ``MIN_START``): a transient of any of the three ends the window's beginning.
2. **Error bar of each target.** The blocking error (``blocking.blocking``) when it reached
   its plateau; otherwise the prediction ``sigma sqrt(2 tau_int / n)`` from the integrated
   autocorrelation time, which counts only over ``MIN_INDEPENDENT`` independent records
   (``n >= 2 tau_int MIN_INDEPENDENT``); the verdict says which one was used.
3. **Steady first.** Each of mu*, Phi and Delta is split into the window's two halves; the
   series drifts when their means differ by more than ``DRIFT_SIGMAS`` standard errors of
   the difference (predicted from the whole window's sigma and tau_int), or when the window
   is too short for ``MIN_INDEPENDENT`` independent records. A target counts only in a
   window where none drifts.
4. **Homogeneous.** Mean Delta <= 0.1 (``model.is_homogeneous``). A window that meets its
   targets but is not homogeneous ends the run ``localised``.
5. **Long enough.** A stop needs a window of ``MIN_WINDOW`` strain, a localised one of
   ``LOCALISED_WINDOW``: short windows have little power against slow drifts.

At the largest strain a run still drifting ends ``unsteady`` (``verdict_state``).
"""
from typing import NamedTuple

import numpy as np

from . import autocorrelation, states
from .blocking import MIN_RECORDS, blocking
from .model import is_homogeneous
from .params import MIN_START
from .steady import derived_series, steady_start

STEADY_SERIES = ("mu_star", "Phi", "Delta")  # the series that must be stationary
DRIFT_SIGMAS = 3.0  # two halves further apart than this many standard errors: a drift
MIN_INDEPENDENT = 10  # independent records (n / 2 tau_int) a tau_int error bar or a drift test needs
RULE = "MSER-5 of mu*, Phi and Delta (core.stopping)"  # the averaging start's rule, as summaries name it
MIN_WINDOW = 1.0  # strain: the shortest window a target may stop the run on
# strain: the shortest window that may end a run localised. Bands form, drift and dissolve
# over strains at low I (P* = 0.436, I = 0.01, N = 4000: Delta 0.45 up to strain 1.5, 0.29 at
# 3, 0.15-0.19 from 6.3), and a short window cannot tell a band from one passing by.
LOCALISED_WINDOW = 3.0
CHECK_RECORDS = 10  # a target run judges its window every this many records


class ErrorBar(NamedTuple):
    mean: float
    error: float     # absolute standard error of the mean (NaN: none to trust)
    method: str      # "blocking" (its plateau), "tau_int" (the prediction), or "none"


class Verdict(NamedTuple):
    start: float        # averaging start, strain
    span: float         # strain the window spans
    records: int        # records in the window
    errors: dict        # target name -> ErrorBar
    targets: dict       # target name -> relative error wanted
    drifts: dict        # STEADY_SERIES name -> |difference of the halves| / combined error
    homogeneous: bool

    @property
    def drifting(self):
        """The series whose halves disagree, or that the window is too short to tell steady
        (``drifts`` inf: fewer than ``MIN_INDEPENDENT`` independent records)."""
        return tuple(n for n, z in self.drifts.items() if not z <= DRIFT_SIGMAS)

    @property
    def long_enough(self):
        """The window spans ``MIN_WINDOW``, and ``LOCALISED_WINDOW`` when the flow is not homogeneous."""
        return self.span >= (MIN_WINDOW if self.homogeneous else LOCALISED_WINDOW)

    @property
    def met(self):
        """Every target met, in a window long enough where nothing drifts."""
        return (self.long_enough and not self.drifting
                and all(_relative(self.errors[n]) <= t for n, t in self.targets.items()))

    def as_record(self):
        """The verdict as the summary stores it."""
        return dict(start=self.start, span=self.span, records=self.records, homogeneous=self.homogeneous, met=self.met,
                    drifting=list(self.drifting), drifts={n: _finite(z) for n, z in self.drifts.items()},
                    errors={n: dict(mean=e.mean, error=_finite(e.error), relative=_finite(_relative(e)), method=e.method,
                                    target=self.targets[n]) for n, e in self.errors.items()})

    def describe(self):
        """One line: the errors against their targets, what drifts, the flow's homogeneity."""
        parts = [f"{n} {100 * _relative(e):.3g}% ({e.method}) for {100 * self.targets[n]:g}%" for n, e in self.errors.items()]
        drifts = [n for n in self.drifting if np.isfinite(self.drifts[n])]
        untold = [n for n in self.drifting if not np.isfinite(self.drifts[n])]
        if drifts:
            parts.append("drifting: " + ", ".join(f"{n} (halves {self.drifts[n]:.1f} sigma apart)" for n in drifts))
        if untold:
            parts.append("too few independent records to tell if steady: " + ", ".join(untold))
        if not self.drifting:
            parts.append("stationary")
        if not self.homogeneous:
            parts.append("localised (Delta > 0.1)")
        if not self.long_enough:
            parts.append(f"too short (a stop needs {MIN_WINDOW if self.homogeneous else LOCALISED_WINDOW:g} strain)")
        return f"window from strain {self.start:.3g}, {self.span:.3g} long ({self.records} records): " + "; ".join(parts)


def _relative(e):
    return abs(e.error / e.mean) if e.mean and np.isfinite(e.error) else np.inf


def _finite(x):
    return float(x) if np.isfinite(x) else None


def error_bar(x):
    """``ErrorBar`` of the mean of ``x``: blocking at its plateau, else the tau_int
    prediction where the series holds ``MIN_INDEPENDENT`` independent records, else none."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) < MIN_RECORDS:
        return ErrorBar(float(np.mean(x)) if len(x) else np.nan, np.nan, "none")
    b = blocking(x)
    if b.converged:
        return ErrorBar(b.mean, b.error, "blocking")
    t = autocorrelation.integrated_time(x)
    if len(x) >= 2 * t.tau * MIN_INDEPENDENT:
        return ErrorBar(b.mean, max(float(autocorrelation.predicted_error(t.sigma, t.tau, len(x))), b.error), "tau_int")
    return ErrorBar(b.mean, np.nan, "none")


def drift(x):
    """|mean of the second half - mean of the first| over its standard error, predicted from
    the whole window's sigma and tau_int (each half's error ``sigma sqrt(2 tau / (n/2))``);
    inf when the window holds fewer than ``MIN_INDEPENDENT`` independent records (a strong
    drift lengthens tau_int, so it shows here too), 0 for two equal constant halves."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    half = len(x) // 2
    if half < MIN_RECORDS:
        return np.inf
    gap = abs(x[half:].mean() - x[:half].mean())
    t = autocorrelation.integrated_time(x)
    if len(x) < 2 * t.tau * MIN_INDEPENDENT:
        return np.inf
    scale = np.sqrt(2) * float(autocorrelation.predicted_error(t.sigma, t.tau, half))
    return 0.0 if gap == 0 else gap / scale if scale > 0 else np.inf


def averaging_start(ts, minimum=MIN_START):
    """Rule 1: the latest MSER-5 start of ``STEADY_SERIES`` after ``minimum`` (strain);
    ``minimum`` itself when the records after it are too few for MSER-5."""
    w = ts[ts["strain"] >= minimum]
    if len(w) < 4 * 5:
        return float(minimum)
    d = derived_series(w)
    return max(float(minimum), *(steady_start(w["strain"].to_numpy(), d[n].to_numpy()) for n in STEADY_SERIES))


def judge(ts, targets, minimum=MIN_START):
    """The ``Verdict`` on the time series ``ts`` (``core.runfolder`` columns) for
    ``targets`` (name of a derived series, ``mu_star`` or ``Phi`` -> relative error)."""
    start = averaging_start(ts, minimum)
    w = ts[ts["strain"] >= start]
    d = derived_series(w)
    span = float(w["strain"].iloc[-1] - w["strain"].iloc[0]) if len(w) > 1 else 0.0
    return Verdict(start=start, span=span, records=len(w), errors={n: error_bar(d[n]) for n in targets}, targets=dict(targets),
                   drifts={n: drift(d[n]) for n in STEADY_SERIES},
                   homogeneous=bool(len(w)) and is_homogeneous(float(d["Delta"].mean())))


def verdict_state(verdict):
    """The final state of a target run that ended on ``verdict``: ``unsteady`` while a
    series drifts, ``localised`` when stationary but not homogeneous, else ``complete``."""
    if verdict.drifting:
        return states.UNSTEADY
    return states.COMPLETE if verdict.homogeneous else states.LOCALISED


def ending_note(verdict, stopped_by):
    """The summary's note on how a target run ended: which targets stopped it, or that its
    largest strain did, with what was missing."""
    if stopped_by == "targets":
        how = "the targets stopped the run"
    elif stopped_by == "strain":
        short = [n for n, t in verdict.targets.items() if not _relative(verdict.errors[n]) <= t]
        why = ([f"{', '.join(verdict.drifting)} drifting"] if verdict.drifting else []) + (
            [f"{', '.join(short)} above target"] if short else [])
        how = "the largest strain stopped the run" + (f" ({'; '.join(why)})" if why else "")
    else:
        how = "the run ended before its targets or its largest strain"
    return f"{how}: {verdict.describe()}"
