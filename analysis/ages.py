"""Ages and lifetimes of contacts and bridges, in strain units (``tau * gdot``).

Completed lifetimes come from the endings log (``endings.csv``: ``kind``, ``start``,
``end``); pairs still alive when the run stopped are right-censored observations (their
lifetime is at least their age then) and are kept as such, not dropped: dropping them
biases long lifetimes away.
"""
from typing import NamedTuple

import numpy as np

TAIL_FROM = {"contact": 0.5, "bridge": 1.0}  # the study's: tails fitted beyond tau gdot = 0.5, 1
KINDS = {"contact": ("is_contact", "contact_start"), "bridge": ("bridge", "bridge_start")}  # state and start columns


def alive_starts(pairs, kind):
    """Start times of the contacts or bridges (``kind``) alive in a snapshot's pair table."""
    state, start = KINDS[kind]
    return pairs.loc[pairs[state] == 1, start]


class Lifetimes(NamedTuple):
    durations: np.ndarray  # tau * gdot
    observed: np.ndarray   # True: the pair ended; False: still alive (censored)


def lifetimes(endings, kind, shear_rate, alive_starts=(), now=None, since=-np.inf):
    """Lifetimes of one ``kind`` ("contact" or "bridge") that began at time >= ``since``:
    completed ones from ``endings``, censored ones from the start times of the pairs alive
    at time ``now`` (``alive_starts``, e.g. a last snapshot's ``bridge_start``). With ``now``
    given, endings after it are left out: those pairs are among the living then."""
    e = endings[(endings["kind"] == kind) & (endings["start"] >= since)]
    if now is not None:
        e = e[e["end"] <= now]
    done = ((e["end"] - e["start"]) * shear_rate).to_numpy(dtype=float)
    alive = np.asarray(alive_starts, dtype=float)
    alive = alive[np.isfinite(alive) & (alive >= since)]
    if len(alive) and now is None:
        raise ValueError("censored lifetimes need the time 'now' at which the pairs were alive")
    running = (now - alive) * shear_rate if len(alive) else np.zeros(0)
    return Lifetimes(np.concatenate([done, running]),
                     np.concatenate([np.ones(len(done), bool), np.zeros(len(running), bool)]))


class Survival(NamedTuple):
    times: np.ndarray     # distinct completed lifetimes
    survival: np.ndarray  # Kaplan-Meier P(lifetime > t), just after each time


def kaplan_meier(life):
    """Kaplan-Meier estimate of the survival function of right-censored lifetimes."""
    t, done = np.sort(np.asarray(life.durations)), np.asarray(life.durations)[np.asarray(life.observed)]
    times, deaths = np.unique(done, return_counts=True)
    at_risk = len(t) - np.searchsorted(t, times, side="left")
    return Survival(times, np.cumprod(1 - deaths / at_risk))


def mean_lifetime(life):
    """Restricted mean lifetime: the area under the Kaplan-Meier curve up to the longest
    observation (equal to the plain mean when nothing is censored)."""
    s = kaplan_meier(life)
    if len(s.times) == 0:
        return np.nan
    edges = np.concatenate([[0.0], s.times, [np.max(life.durations)]])
    heights = np.concatenate([[1.0], s.survival])
    return float(np.sum(np.diff(edges) * heights))


class ExponentialTail(NamedTuple):
    tau0: float        # decay strain of P(tau) ~ exp(-tau/tau0)
    error: float       # tau0 / sqrt(events)
    threshold: float
    events: int        # completed lifetimes beyond the threshold
    censored: int      # censored ones beyond it


def exponential_tail(life, threshold):
    """Maximum-likelihood decay of the tail ``P(tau > t) ~ exp(-t/tau0)`` beyond ``threshold``
    with censoring: ``tau0 = sum (tau_i - threshold) / (number of completed)`` over every
    lifetime beyond the threshold (the memoryless exponential needs no other correction)."""
    t, obs = np.asarray(life.durations), np.asarray(life.observed)
    beyond = t > threshold
    events = int(np.sum(obs & beyond))
    if events == 0:
        return ExponentialTail(np.nan, np.nan, threshold, 0, int(np.sum(beyond)))
    tau0 = float(np.sum(t[beyond] - threshold) / events)
    return ExponentialTail(tau0, tau0 / np.sqrt(events), threshold, events, int(np.sum(beyond & ~obs)))


def ages(starts, now, shear_rate):
    """Ages ``(now - start) * gdot`` of the pairs alive at ``now`` (NaN starts dropped): the
    instantaneous age distribution of contacts (tau_c) or bridges (tau_i)."""
    s = np.asarray(starts, dtype=float)
    return (now - s[np.isfinite(s)]) * shear_rate


class AgeTail(NamedTuple):
    tau0: float       # decay strain of the age pdf beyond the threshold
    error: float      # from the scatter of the fits of consecutive blocks of snapshots
    threshold: float
    ages: int         # pair ages beyond the threshold, all snapshots together
    mean: float       # mean age of every pair present (strain)


def age_pdf_decay(ages, threshold, bins=20, min_count=5):
    """The study's estimate of the tail of an age distribution: the pdf of the ages of the
    pairs present in snapshots, ``P(tau) ~ exp(-tau/tau0)`` beyond ``threshold``, by a
    weighted straight line through the log of a histogram (``bins`` equal bins from the
    threshold to the largest age, those with fewer than ``min_count`` ages dropped, Poisson
    weights). For a stationary population the age pdf decays as the survival of lifetimes,
    so tau0 is that of the lifetimes' exponential tail. NaN with fewer than 3 bins."""
    a = np.asarray(ages, dtype=float)
    a = a[a > threshold]
    if len(a) < 3 * min_count:
        return np.nan
    counts, edges = np.histogram(a, bins=bins, range=(threshold, a.max()))
    keep = counts >= min_count
    if keep.sum() < 3:
        return np.nan
    x, y, w = 0.5 * (edges[1:] + edges[:-1])[keep], np.log(counts[keep]), np.sqrt(counts[keep])
    slope = np.polyfit(x, y, 1, w=w)[0]
    return float(-1 / slope) if slope < 0 else np.nan


def age_tail(snapshot_ages, threshold, blocks=4):
    """``age_pdf_decay`` of the ages of every snapshot pooled (``snapshot_ages``: one array
    per snapshot, in time order), its error the standard error of the decays of ``blocks``
    consecutive groups of snapshots (ages of one pair in successive snapshots are correlated,
    so a histogram's Poisson error would be too small)."""
    pooled = np.concatenate(snapshot_ages) if len(snapshot_ages) else np.zeros(0)
    tau0 = age_pdf_decay(pooled, threshold)
    groups = [np.concatenate([snapshot_ages[k] for k in idx]) for idx in np.array_split(np.arange(len(snapshot_ages)), blocks)
              if len(idx)]
    parts = np.array([age_pdf_decay(g, threshold) for g in groups]) if len(snapshot_ages) >= blocks else np.zeros(0)
    parts = parts[np.isfinite(parts)]
    error = float(np.std(parts, ddof=1) / np.sqrt(len(parts))) if len(parts) >= 2 else np.nan
    return AgeTail(tau0, error, threshold, int(np.sum(pooled > threshold)), float(pooled.mean()) if len(pooled) else np.nan)
