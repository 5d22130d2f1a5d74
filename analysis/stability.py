"""Verdicts on the stiff and extreme cases of ``make stability`` (one row per case, as
``yade_scripts/bench/stability.py`` records them), and their report table."""
import math
from typing import NamedTuple

from .energy import TOLERANCE

MAX_OVERLAP = 0.01        # largest overlap over a: Hertz is a small-deflection law (typical h/a ~ 1/kappa)
MIN_STEPS_PER_PERIOD = 10  # the stiffest contact's oscillation period, in time steps
MAX_STRESS_ERROR = 0.1    # |<sigma_22/P - 1>| over the measured stretch, a short one just after the start


class Verdict(NamedTuple):
    stable: bool
    failures: tuple  # the rules a case breaks

    @property
    def summary(self):
        return "stable" if self.stable else "UNSTABLE: " + "; ".join(self.failures)


def verdict(row):
    """The ``Verdict`` of one case (a mapping with the recorded columns)."""
    rules = [
        (not row["diverged"] and all(math.isfinite(float(row[k])) for k in ("max_overlap", "imbalance", "err22_mean")),
         "diverged or non-finite"),
        (row["max_overlap"] < MAX_OVERLAP, f"overlap {row['max_overlap']:.3g} a >= {MAX_OVERLAP:g} a"),
        (row["steps_per_period"] >= MIN_STEPS_PER_PERIOD,
         f"{row['steps_per_period']:.3g} steps per contact period < {MIN_STEPS_PER_PERIOD}"),
        (abs(row["imbalance"]) <= TOLERANCE, f"energy imbalance {row['imbalance']:+.3g} beyond {TOLERANCE:g}"),
        (abs(row["err22_mean"]) <= MAX_STRESS_ERROR, f"sigma_22 error {row['err22_mean']:+.3g} beyond {MAX_STRESS_ERROR:g}"),
    ]
    failures = tuple(why for ok, why in rules if not ok)
    return Verdict(not failures, failures)


def report_lines(cases):
    """Markdown: the rules, then one line per case (a DataFrame of recorded rows)."""
    lines = ["# Stability on stiff and extreme cases", "",
             f"Rules: largest overlap < {MAX_OVERLAP:g} a; >= {MIN_STEPS_PER_PERIOD} steps per oscillation period "
             f"2 pi sqrt(m*/K_N) of the stiffest contact; energy imbalance |stored + dissipated - work| / turnover <= "
             f"{TOLERANCE:g} (analysis.energy); |<sigma_22/P - 1>| <= {MAX_STRESS_ERROR:g} over the measured stretch.", "",
             "| kappa | P* | V/a^3 | I | impact fraction | dt | strain | max overlap / a | steps per period | "
             "<sigma22/P - 1> | max error | work in | dissipated | energy imbalance | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in cases.iterrows():
        v = verdict(r)
        impact = r.get("impact_fraction", float("nan"))
        lines.append(f"| {r['kappa']:g} | {r['P_star']:g} | {r['V']:g} | {r['I']:g} | "
                     f"{'the rule' if impact != impact else f'{impact:g}'} | {r['dt']:.3g} | {r['strain']:.3g} | "
                     f"{r['max_overlap']:.3g} | {r['steps_per_period']:.3g} | {r['err22_mean']:+.3f} | {r['err22_max']:.3f} | "
                     f"{r['work']:.3g} | {r['dissipated']:.3g} | {r['imbalance']:+.3g} | {v.summary} |")
    return lines
