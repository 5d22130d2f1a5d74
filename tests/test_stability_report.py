"""The stability verdicts and report (``analysis.stability``) on hand-made case rows: each
rule breaks alone, and the report names each case's collision-limit fraction and step."""
import pandas as pd
import pytest

from analysis import stability

OK = dict(kappa=8400.0, P_star=1.0, V=1e-3, I=0.1, dt=0.0309, strain=2.3, diverged=False, max_overlap=0.002,
          steps_per_period=109.0, err22_mean=0.006, err22_max=0.09, work=51.3, dissipated=51.5, imbalance=0.0027)


@pytest.mark.parametrize("change, why", [
    (dict(imbalance=0.0216), "energy imbalance +0.0216 beyond 0.02"),
    (dict(max_overlap=0.02), "overlap 0.02 a >= 0.01 a"),
    (dict(steps_per_period=8.0), "8 steps per contact period < 10"),
    (dict(err22_mean=-0.2), "sigma_22 error -0.2 beyond 0.1"),
    (dict(diverged=True), "diverged or non-finite"),
])
def test_each_rule_breaks_alone(change, why):
    assert stability.verdict(OK).stable
    v = stability.verdict(dict(OK, **change))
    assert v.failures == (why,) and v.summary == "UNSTABLE: " + why


def test_the_report_names_the_fraction_and_the_step():
    # a row of make stability (no impact_fraction column: the rule's) beside one of --impact
    rows = pd.DataFrame([OK, dict(OK, impact_fraction=0.03, dt=0.0617, imbalance=0.0122)])
    lines = stability.report_lines(rows)
    assert "| 0.1 | the rule | 0.0309 |" in lines[-2]
    assert "| 0.1 | 0.03 | 0.0617 |" in lines[-1] and lines[-1].endswith("+0.0122 | stable |")
