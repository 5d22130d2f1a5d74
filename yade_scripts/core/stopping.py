"""The error-target stop of a shear run: is the averaging window steady, and are its error
bars within the targets? YADE-free; the run asks ``judge`` every ``CHECK_RECORDS`` records.

The rule, in order:

1. **Averaging start.** The latest of the MSER-5 starts (``steady.steady_start``) of mu*,
   Phi and Delta, and never before ``minimum`` (``ShearParams.steady_from``, or
   ``MIN_START``): a transient of any of the three ends the window's beginning. MSER reads
   the first half of the records after ``minimum`` only, so that the records whose error bar
   is reported (rule 2) do not choose the window either. A start at MSER's search limit
   (the first ``MSER_SEARCH`` of what it reads; in practice its last tenth, where the flat
   score's best may lie beyond) means the transient is not over: not steady yet.
2. **Error bar of each target, one half deciding, the other reporting.** The error of the
   window's mean is predicted from each half alone, ``sigma sqrt(2 tau_int / n)`` with the
   half's sigma and tau_int (``autocorrelation``: corrected for the subtracted mean) and
   the whole window's ``n``, widened by Student's factor for the half's degrees of freedom
   ``n_half / (2M + 1)``, which must be at least ``MIN_DOF``. Both halves sum their
   autocorrelation to the first half's window M, so that nothing of the second half's
   noise decides whether it gives an error bar. The *first* half's prediction
   decides whether the target is met; the *second* half's is the error bar the run
   reports. A stop judged every few records on the error it reports stops where that
   estimate happens to dip (optional stopping: issue 30 measured 38-81 % coverage of
   +-1.96 errors that way); the half that grades was never looked at by the decision, whose
   every check up to window ``n`` read only the first ``n/2`` records.
3. **Steady first.** Each of mu*, Phi and Delta is split into the window's two halves; the
   series drifts when their means differ by more than ``DRIFT_SIGMAS`` standard errors of
   the difference (predicted from the whole window's sigma and tau_int), or when the window
   is too short for ``DRIFT_MIN_DOF`` degrees of freedom. A target counts only in a window where
   none drifts.
4. **Homogeneous.** Mean Delta <= 0.1 (``model.is_homogeneous``). A window that meets its
   targets but is not homogeneous ends the run ``localised``.
5. **Long enough.** A stop needs a window of ``MIN_WINDOW`` strain, a localised one of
   ``LOCALISED_WINDOW``: short windows have little power against slow drifts.

At the largest strain a run still drifting ends ``unsteady`` (``verdict_state``). The
coverage of the reported errors, passed through this stop sequentially on synthetic series
with known means, is ``analysis.stop_coverage``'s (``make stop-coverage``, MODEL.md).
"""
from typing import NamedTuple

import numpy as np

from . import autocorrelation, states
from .autocorrelation import MIN_DOF
from .blocking import MIN_RECORDS
from .model import is_homogeneous
from .params import MIN_START
from .steady import derived_series, mser_candidates, steady_start

STEADY_SERIES = ("mu_star", "Phi", "Delta")  # the series that must be stationary
DRIFT_SIGMAS = 3.0  # two halves further apart than this many standard errors: a drift
# Degrees of freedom n / (2M + 1) a drift test needs (about 20 tau_int, 10 independent
# records): it asks whether the halves differ, not how well, so less than an error bar's.
DRIFT_MIN_DOF = 2.0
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
    method: str      # "tau_int" (the second half's widened prediction), or "none"
    decision: float = np.nan  # the first half's prediction of the same error, which the stop compares with the target


class Verdict(NamedTuple):
    start: float        # averaging start, strain
    span: float         # strain the window spans
    records: int        # records in the window
    errors: dict        # target name -> ErrorBar
    targets: dict       # target name -> relative error wanted
    drifts: dict        # STEADY_SERIES name -> |difference of the halves| / combined error
    homogeneous: bool
    unresolved: tuple = ()  # STEADY_SERIES names whose MSER start sits at its search limit

    @property
    def drifting(self):
        """The series whose halves disagree, that the window is too short to tell steady
        (``drifts`` inf: fewer than ``DRIFT_MIN_DOF`` degrees of freedom), or whose transient is
        not over (``unresolved``)."""
        return tuple(n for n, z in self.drifts.items() if not z <= DRIFT_SIGMAS or n in self.unresolved)

    @property
    def long_enough(self):
        """The window spans ``MIN_WINDOW``, and ``LOCALISED_WINDOW`` when the flow is not homogeneous."""
        return self.span >= (MIN_WINDOW if self.homogeneous else LOCALISED_WINDOW)

    @property
    def met(self):
        """Every target met, in a window long enough where nothing drifts."""
        return (self.long_enough and not self.drifting
                and all(_decided(self.errors[n]) <= t and np.isfinite(self.errors[n].error) for n, t in self.targets.items()))

    def as_record(self):
        """The verdict as the summary stores it."""
        return dict(start=self.start, span=self.span, records=self.records, homogeneous=self.homogeneous, met=self.met,
                    drifting=list(self.drifting), drifts={n: _finite(z) for n, z in self.drifts.items()},
                    unresolved=list(self.unresolved),
                    errors={n: dict(mean=e.mean, error=_finite(e.error), relative=_finite(_relative(e)), method=e.method,
                                    decision=_finite(e.decision), decision_relative=_finite(_decided(e)),
                                    target=self.targets[n]) for n, e in self.errors.items()})

    def describe(self):
        """One line: the errors against their targets, what drifts, the flow's homogeneity."""
        parts = [f"{n} {100 * _relative(e):.3g}% ({e.method}; first half predicts {100 * _decided(e):.3g}%) "
                 f"for {100 * self.targets[n]:g}%" for n, e in self.errors.items()]
        drifts = [n for n in self.drifting if np.isfinite(self.drifts[n]) and n not in self.unresolved]
        untold = [n for n in self.drifting if not np.isfinite(self.drifts[n]) and n not in self.unresolved]
        if self.unresolved:
            parts.append("transient not over (MSER start at its search limit): " + ", ".join(self.unresolved))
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


def _decided(e):
    return abs(e.decision / e.mean) if e.mean and np.isfinite(e.decision) else np.inf


def _finite(x):
    return float(x) if np.isfinite(x) else None


def shortest_window(tau):
    """The shortest window (in ``tau``'s unit) that gives a series of correlation time
    ``tau`` an error bar: each half holds ``MIN_DOF`` degrees of freedom, about
    ``MIN_DOF (2 WINDOW_FACTOR tau)`` (Sokal's window M is about WINDOW_FACTOR tau)."""
    return 2 * MIN_DOF * 2 * autocorrelation.WINDOW_FACTOR * tau


def error_bar(x):
    """``ErrorBar`` of the mean of ``x``: the second half's widened prediction of the whole
    mean's error (reported), and the first half's (the stop's decision), both summed to the
    first half's autocorrelation window; "none" (NaN) when the first half holds fewer than
    ``MIN_DOF`` degrees of freedom."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    mean = float(np.mean(x)) if len(x) else np.nan
    half = len(x) // 2
    if half < MIN_RECORDS:
        return ErrorBar(mean, np.nan, "none")
    first = autocorrelation.integrated_time(x[:half])
    decision = autocorrelation.widened(first, len(x))
    # The second half sums to the first half's window: its own self-consistent window (and
    # the degrees of freedom that gate an error bar) would select its low estimates.
    reported = autocorrelation.widened(autocorrelation.integrated_time(x[half:], window=first.window), len(x))
    return ErrorBar(mean, reported, "tau_int" if np.isfinite(reported) else "none", decision)


def drift(x):
    """|mean of the second half - mean of the first| over its standard error, predicted from
    the whole window's sigma and tau_int (each half's error ``sigma sqrt(2 tau / (n/2))``);
    inf when the window holds fewer than ``DRIFT_MIN_DOF`` degrees of freedom (a strong drift
    lengthens tau_int, so it shows here too), 0 for two equal constant halves."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    half = len(x) // 2
    if half < MIN_RECORDS:
        return np.inf
    gap = abs(x[half:].mean() - x[:half].mean())
    t = autocorrelation.integrated_time(x)
    if not t.dof >= DRIFT_MIN_DOF:
        return np.inf
    scale = np.sqrt(2) * float(autocorrelation.predicted_error(t.sigma, t.tau, half))
    return 0.0 if gap == 0 else gap / scale if scale > 0 else np.inf


def averaging_start(ts, minimum=MIN_START):
    """Rule 1: the latest MSER-5 start of ``STEADY_SERIES`` after ``minimum`` (strain);
    ``minimum`` itself when the records after it are too few for MSER-5."""
    return _start(ts["strain"].to_numpy(dtype=float), derived_series(ts), minimum)[0]


MSER_BATCH = 5
# MSER reads the first half of the records after the earliest start, and searches the first
# MSER_SEARCH of them for its start: the window's second half, whose error bar is reported,
# then decides neither the stop nor the start (MSER reading it would drop the early records
# that disagree with it, and choose windows whose second half looks quiet). 0.7 keeps the
# start's search range (0.35 of the records) near MSER's usual half of a whole series, for
# the transients of 1-2 strains that real runs have after a continuation.
MSER_SEARCH = 0.7
UNRESOLVED_FROM = 0.9  # of MSER's search range: a start from there on means the transient is not over


def _start(strain, series, minimum):
    """(start, the STEADY_SERIES whose MSER start sits at its search limit)."""
    after = np.nonzero(strain >= minimum)[0]
    read = after[: len(after) // 2]
    if len(read) < 4 * MSER_BATCH:
        return float(minimum), ()
    strain = strain[read]
    # steady_start's score is flat near its minimum, so a start in the last tenth of its
    # candidates may have its best beyond: the limit.
    limit = strain[int(UNRESOLVED_FROM * mser_candidates(len(read), MSER_BATCH, MSER_SEARCH)) * MSER_BATCH]
    starts = {n: steady_start(strain, np.asarray(series[n], dtype=float)[read], batch=MSER_BATCH, max_fraction=MSER_SEARCH)
              for n in STEADY_SERIES}
    return max(float(minimum), *starts.values()), tuple(n for n, s in starts.items() if s >= limit)


def judge(ts, targets, minimum=MIN_START):
    """The ``Verdict`` on the time series ``ts`` (``core.runfolder`` columns) for
    ``targets`` (name of a derived series, ``mu_star`` or ``Phi`` -> relative error)."""
    return judge_series(ts["strain"].to_numpy(dtype=float), derived_series(ts), targets, minimum)


def judge_series(strain, series, targets, minimum=MIN_START):
    """``judge`` on the records' strains and their derived series (name -> values per
    record, ``steady.derived_series``'s names: at least ``STEADY_SERIES`` and the targets')."""
    strain = np.asarray(strain, dtype=float)
    start, unresolved = _start(strain, series, minimum)
    inside = strain >= start
    d = {n: np.asarray(series[n], dtype=float)[inside] for n in set(STEADY_SERIES) | set(targets)}
    w = strain[inside]
    span = float(w[-1] - w[0]) if len(w) > 1 else 0.0
    return Verdict(start=start, span=span, records=len(w), errors={n: error_bar(d[n]) for n in targets}, targets=dict(targets),
                   drifts={n: drift(d[n]) for n in STEADY_SERIES},
                   homogeneous=bool(len(w)) and is_homogeneous(float(d["Delta"].mean())), unresolved=unresolved)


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
        none = [n for n in verdict.targets if not np.isfinite(verdict.errors[n].error)]
        short = [n for n, t in verdict.targets.items() if n not in none and not _decided(verdict.errors[n]) <= t]
        why = ([f"{', '.join(verdict.drifting)} drifting"] if verdict.drifting else []) + (
            [f"{', '.join(short)} above target"] if short else []) + (
            [f"{', '.join(none)} without an error bar (the window is too short for its correlation time: "
             "replicas give one)"] if none else [])
        how = "the largest strain stopped the run" + (f" ({'; '.join(why)})" if why else "")
    else:
        how = "the run ended before its targets or its largest strain"
    return f"{how}: {verdict.describe()}"
