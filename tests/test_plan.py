"""The cost planner's arithmetic (yade_scripts.core.plan) on hand-computed cases."""
import math
import os
import subprocess
import sys

import pytest

from tests.conftest import REPO
from yade_scripts.core import plan, units
from yade_scripts.core.params import ShearParams


def test_steps_per_strain_from_the_time_step_rule():
    """Hand: Et = 8400^1.5, k = Et sqrt(a)/3, K = 1.5 k^(2/3) (10 P a^2)^(1/3),
    dt = 0.1 sqrt(m / K); a strain takes 1 / (gdot dt) steps with gdot = I / 100."""
    et = 8400**1.5
    k = et / 3
    K = 1.5 * k ** (2 / 3) * 10 ** (1 / 3)
    dt = 0.1 * math.sqrt(units.MASS / K)
    p = ShearParams(I=0.562, impact_fraction=0.0)  # the static limit alone, the rule of the study's run
    assert plan.time_step(p) == pytest.approx(dt, rel=1e-12)
    assert plan.steps_per_strain(p) == pytest.approx(100 / (0.562 * dt), rel=1e-12)
    # the study's run at I = 0.562 took 16262 steps for 8 strains (N = 4000, dry)
    assert 8 * plan.steps_per_strain(p) == pytest.approx(16262, rel=0.01)
    # today's rule: the collision limit (tests/test_timestep.py), 0.0238 at I = 0.562
    assert plan.time_step(ShearParams(I=0.562)) == pytest.approx(0.02382, rel=1e-3)


def test_a_wet_step_follows_the_capillary_slope_only_when_it_is_stiffer():
    dry, wet = ShearParams(), ShearParams(P_star=1.0)
    assert plan.time_step(wet) == plan.time_step(dry)  # slope F0 sqrt(pi a / 4V) = 28 << K_hertz ~ 1.3e4
    tiny = ShearParams(P_star=0.01, V=1e-6, impact_fraction=0.0)  # the static limits alone; F0 = 100, slope 100 sqrt(pi / 4e-6) = 8.9e4 > K_hertz
    assert plan.time_step(tiny) == pytest.approx(0.1 * math.sqrt(units.MASS / (100 * math.sqrt(math.pi / 4e-6))))


def test_the_window_rule_and_measured_windows():
    # The rule: the error a 6-strain window gave at N = 4000, scaled as 1/e^2 and 1/N, and at
    # least the shortest window that gives the rule's tau_int an error bar: 100 tau.
    p = ShearParams(N=4000, target_mu=0.01, target_phi=0.001, strain=10)
    w, source = plan.window(p)
    assert source == "rule" and w == pytest.approx(100 * plan.RULE_TAU["Phi"])  # Phi's correlation governs
    w, _ = plan.window(ShearParams(N=250, target_mu=0.01, strain=10))
    assert w == pytest.approx(6 * 0.3**2 * 16)  # variance of a cell average ~ 1/N: 8.64 strains, over 4
    w, _ = plan.window(ShearParams(N=1000, target_mu=0.0223607, strain=8))
    assert w == pytest.approx(100 * plan.RULE_TAU["mu_star"])  # the replicas: 4 strains (the stop took 4-6.5)
    # measured: 2 tau (sigma / (e mean))^2 = 2 * 0.05 * (0.02 / (0.01 * 0.5))^2 = 1.6, but an
    # error bar at all needs halves of MIN_DOF (2 * 5 tau) each: 2 * 5 * 10 * 0.05 = 5 strains
    w, source = plan.window(ShearParams(target_mu=0.01, strain=10), {"mu_star": (0.5, 0.02, 0.05)})
    assert source == "measured" and w == pytest.approx(5.0)
    # tau 0.01, sigma 0.05: the target's 2 * 0.01 * (0.05 / 0.005)^2 = 2 strains governs (the floor is 1)
    assert plan.window(ShearParams(target_mu=0.01, strain=10), {"mu_star": (0.5, 0.05, 0.01)})[0] == pytest.approx(2.0)
    assert plan.window(ShearParams(strain=10))[0] == pytest.approx(5.0)  # no targets: half the run averaged


def test_strain_needed_has_the_transient_and_the_cap():
    p = ShearParams(N=4000, target_mu=0.01, strain=10)
    assert plan.strain_needed(p)[0] == pytest.approx(3.0 + 4.0)
    assert plan.strain_needed(p, continued=True)[0] == pytest.approx(1.5 + 4.0)
    assert plan.strain_needed(ShearParams(N=100, target_phi=0.001, strain=10))[0] == 10  # capped
    assert plan.strain_needed(ShearParams(strain=7))[0] == 7


def test_cpu_and_wall_of_a_line():
    costs = plan.Costs({"wet": {1: 0.5, 2: 0.3}, "dry": {1: 0.4}}, "test")
    p = ShearParams(N=1000, I=0.1, P_star=1.0, strain=2)
    q = plan.plan_line("a", p, costs, threads=2)
    wall = plan.steps_per_strain(p) * 2 * 1000 * 0.3e-6 / 3600
    assert q.wall_hours == pytest.approx(wall) and q.cpu_hours == pytest.approx(2 * wall)
    assert costs.per_grain_step(4) == 0.3  # more threads than measured: no speed-up assumed
    assert costs.per_grain_step(1, wet=False) == 0.4 and costs.per_grain_step(2, wet=False) == 0.4
    assert plan.Costs({"wet": {1: 0.5}}, "test").per_grain_step(1, wet=False) == 0.5  # a kind missing: the other's


def test_table_wall_schedules_chains_longest_first():
    lp = lambda name, hours: plan.LinePlan(name, 0.1, 1, 1, 1, "rule", hours, hours)  # noqa: E731
    plans = [lp("a1", 2), lp("a2", 1), lp("b", 2), lp("c", 2), lp("d", 1)]
    above = {"a1": None, "a2": "a1", "b": None, "c": None, "d": None}
    assert plan.chain_lengths(plans, above) == {"a1": 3, "b": 2, "c": 2, "d": 1}
    # LPT on 2 slots: 3 | 2, then 2 -> the slot at 2, then 1 -> the slot at 3
    assert plan.table_wall(plans, above, cores=2) == (4, 3)
    assert plan.table_wall(plans, above, cores=64) == (3, 3)  # the critical path


def test_the_shipped_costs_serve_where_nothing_was_measured(tmp_path, monkeypatch):
    # A fresh clone has no results/bench-law/costs.json: the planner takes the shipped costs
    # and says so; once make bench-shear has written the file, that one.
    monkeypatch.chdir(tmp_path)
    shipped = plan.read_costs()
    assert shipped.source.startswith("the shipped costs") and shipped.per_grain_step(1, wet=True) == pytest.approx(0.66)
    assert shipped.per_grain_step(2, wet=False) == pytest.approx(0.30)
    # a grain-step of N = 1000 (the replicas' whole runs) is cheaper than one of 4000; sizes in between take the nearest
    assert shipped.per_grain_step(1, wet=True, N=1000) == pytest.approx(0.43)
    assert shipped.per_grain_step(1, wet=False, N=800) == pytest.approx(0.33)
    assert shipped.per_grain_step(1, wet=False, N=3000) == pytest.approx(0.66)
    assert shipped.per_grain_step(2, wet=True, N=1000) == pytest.approx(0.43)  # 2 threads not measured there: no speed-up
    (tmp_path / "results" / "bench-law").mkdir(parents=True)
    (tmp_path / plan.COSTS_FILE).write_text('{"what": "here", "us_per_grain_step": {"wet": {"1": 2.0}}}')
    here = plan.read_costs()
    assert here.source == f"{plan.COSTS_FILE} (here)" and here.per_grain_step(4, wet=False) == 2.0


@pytest.mark.yade
def test_a_card_is_planned_on_a_fresh_clone(tmp_path):
    # Issue 30: cli.card --plan said "The planner failed" without make bench-shear's file.
    card = os.path.join(REPO, "yade_scripts", "tables", "glass_beads_water.card.toml")
    done = subprocess.run([sys.executable, "-m", "yade_scripts.cli.card", card, "--out", "out", "--plan", "--cores", "2"],
                          cwd=tmp_path, capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get("PYTHONPATH", "")))
    assert done.returncode == 0, done.stderr[-2000:]
    text = (tmp_path / "out" / "plan.md").read_text()
    assert "The planner failed" not in text and "the shipped costs" in text, text[:2000]
