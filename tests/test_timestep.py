"""The time-step rule (yade_scripts.core.timestep) against hand-computed Hertz impact times."""
import math

import pytest

from yade_scripts.core import scene_spec, timestep, units
from yade_scripts.core.params import ShearParams


def _impact_by_integration(m_eff, r_eff, y_eff, speed, steps=200_000):
    """Contact time of m x'' = -(4/3) Y sqrt(r) x^(3/2) from x = 0, x' = speed, by velocity
    Verlet with a step 1/steps of the scale 3 x_max / v (independent of the closed form)."""
    k = 4.0 / 3.0 * y_eff * math.sqrt(r_eff)
    x_max = (5.0 * m_eff * speed**2 / (4.0 * k)) ** 0.4  # energy: m v^2 / 2 = (2/5) k x^(5/2)
    h = 3.0 * x_max / speed / steps
    x, v, t, a = 0.0, speed, 0.0, 0.0
    while True:
        v_half = v + 0.5 * h * a
        x_new = x + h * v_half
        if x_new < 0:  # the grains part: interpolate the crossing of x = 0
            return t + h * x / (x - x_new)
        x, t = x_new, t + h
        a = -k * x**1.5 / m_eff
        v = v_half + 0.5 * h * a


def test_the_impact_constant_is_the_one_liggghts_and_johnson_give():
    assert timestep.HERTZ_IMPACT == pytest.approx(2.87, abs=0.005)  # LIGGGHTS' dt_h = 2.87 (...)^0.2


@pytest.mark.parametrize("m_eff, r_eff, y_eff, speed", [(0.5, 0.25, 1e3, 1.0), (5e3, 0.25, 3.85e5, 1.3e-2)])
def test_impact_time_against_an_integrated_collision(m_eff, r_eff, y_eff, speed):
    exact = _impact_by_integration(m_eff, r_eff, y_eff, speed)
    assert timestep.hertz_impact_time(m_eff, r_eff, y_eff, speed) == pytest.approx(exact, rel=1e-4)


def test_impact_time_falls_as_the_fifth_root_of_the_speed():
    t1, t2 = (timestep.hertz_impact_time(1.0, 1.0, 1.0, v) for v in (1.0, 32.0))
    assert t2 / t1 == pytest.approx(0.5, rel=1e-12)  # 32^(-1/5)


def test_the_flow_speed_grows_as_i_falls():
    """v_c = 2 gdot a I^(-1/4): at I = 1e-2, gdot = 1e-4 and a = 1, 2e-4 * sqrt(10) ..."""
    assert timestep.impact_speed(1e-4, 1.0, 1e-2) == pytest.approx(2e-4 * 10**0.5, rel=1e-12)


def _hand(I, kappa=8400.0, nu=0.3, factor=0.1, fraction=timestep.IMPACT_FRACTION):
    """Both limits by hand in internal units (m = 1e4, a = P = 1)."""
    et = kappa**1.5
    static = factor * math.sqrt(1e4 / (1.5 * (et / 3) ** (2 / 3) * 10 ** (1 / 3)))
    v = 2.0 * (I / 100) * I**-0.25
    t_h = 2.868 * ((1e4 / 2) ** 2 / (0.25 * (et / 2) ** 2 * v)) ** 0.2
    return static, fraction * t_h


def test_the_collision_limit_binds_at_high_i_and_the_static_one_at_low_i():
    static, impact = _hand(0.562)
    assert impact < static
    assert scene_spec.time_step(ShearParams(I=0.562)) == pytest.approx(impact, rel=2e-4)  # 2.868 vs 2.8682
    static, impact = _hand(1e-4)
    assert scene_spec.time_step(ShearParams(I=1e-4)) == pytest.approx(min(static, impact), rel=2e-4)
    assert scene_spec.time_step(ShearParams(I=0.562, impact_fraction=0.0)) == pytest.approx(static, rel=1e-12)


def test_the_step_is_proportional_to_the_fraction_where_the_collisions_set_it():
    one, half = (scene_spec.time_step(ShearParams(I=0.562, impact_fraction=f)) for f in (0.015, 0.0075))
    assert half == pytest.approx(one / 2, rel=1e-12)


def test_no_flow_gives_the_static_step():
    args = (units.MASS, units.young_modulus(8400, 0.3), 0.3, 1.0, 1.0)
    assert timestep.time_step(*args, impact_fraction=0.015) == timestep.time_step(*args)


def test_records_from_before_the_collision_limit_read_without_it():
    old = ShearParams(I=0.562).to_record()
    del old["impact_fraction"]
    assert ShearParams.from_record(old).impact_fraction == 0.0
    assert ShearParams.from_record(ShearParams(impact_fraction=0.01).to_record()).impact_fraction == 0.01


@pytest.mark.parametrize("bad", [-0.01, 0.2, math.nan])
def test_bad_impact_fractions_are_refused(bad):
    with pytest.raises(ValueError, match="impact_fraction"):
        ShearParams(impact_fraction=bad)
