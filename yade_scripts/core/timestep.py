"""The time-step rule (pure arithmetic, no YADE).

``dt = min(factor sqrt(m / K_max), impact_fraction t_H(v_c))``, the smaller of two limits:

* **static stiffness**: ``m`` the grain mass and ``K_max`` the largest stiffness a grain meets,
  the Hertz tangent stiffness ``K_N = 3/2 k^(2/3) F^(1/3)`` (``k = Et sqrt(a)/3``) at the
  reference force ``F = force_ratio * P a^2`` (the mean contact force is about ``P a^2``;
  ``force_ratio = 10`` covers the exponential tail of the force distribution), or the
  capillary slope ``|dF_cap/dh|`` at contact (Maugis, default form: ``F0 / sqrt(4V/(pi a))``),
  steepest for small volumes. With ``factor = 0.1`` and ``kappa = 8400`` this gives
  ``dt ~ 9e-4 sqrt(m/(aP))``; rotations (moment of inertia ``m a^2/10``, arm ``a/2``) are
  resolved too, since ``K_T < K_N``.
* **fastest collisions**: the duration of a head-on Hertz impact, which shortens as
  ``v^(-1/5)`` with the impact speed ``v`` (``hertz_impact_time``; LIGGGHTS'
  ``fix check/timestep/gran`` checks the same time), at the speed ``impact_speed`` that the
  flow gives its fastest approaches, ``IMPACT_SPEED gdot a I^(-1/4)``.

Both constants are measured (MODEL.md section 6): ``IMPACT_SPEED`` bounds the largest
approach speed at contact, and ``IMPACT_FRACTION`` keeps the energy balance of the stiff cases
at I = 0.562 (``make stability``) within 2 % of the turnover.
"""
import math

from . import units
from .model import hertz_stiffness_at_force

# v_c / (gdot a I^(-1/4)): the largest normal approach speed of just-formed contacts, over
# 20 instants of N = 1000 in steady shear, was 1.35 (dry) and 1.64 (P* = 1) gdot a at
# I = 0.562, 3.47 and 4.42 at I = 0.01: 1.17-1.42 and 1.10-1.40 in these units.
IMPACT_SPEED = 2.0
# Fraction of the impact time per step (MODEL.md section 6).
IMPACT_FRACTION = 0.015
# t_H = HERTZ_IMPACT (m*^2 / (r* Y*^2 v))^(1/5) for m* x'' = -(4/3) Y* sqrt(r*) x^(3/2) from x' = v:
# twice the time to the deepest overlap, 2 int_0^1 (1 - s^(5/2))^(-1/2) ds x_max / v with
# x_max = (15 m* v^2 / (16 Y* sqrt(r*)))^(2/5), and the integral (2/5) B(2/5, 1/2).
HERTZ_IMPACT = (2 * 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)) * (15.0 / 16.0) ** 0.4
# The reference force of the static limit, in units of P a^2: the mean contact force is about
# P a^2, and 10 times it covers the exponential tail of the force distribution.
FORCE_RATIO = 10.0


def _positive(**values):
    for name, v in values.items():
        if not (v > 0 and math.isfinite(v)):
            raise ValueError(f"{name} must be finite and > 0, got {v}")


def hertz_impact_time(m_eff, r_eff, y_eff, speed):
    """Duration of an undamped head-on Hertz impact at approach speed ``speed``, for the
    effective mass ``m_eff``, radius ``r_eff`` and modulus ``y_eff`` (``1/Y* = sum (1 - nu^2)/E``):
    ``t_H = 2.868 (m*^2 / (r* Y*^2 v))^(1/5)`` (Johnson, Contact Mechanics, 1985, section 11.4)."""
    _positive(m_eff=m_eff, r_eff=r_eff, y_eff=y_eff, speed=speed)
    return HERTZ_IMPACT * (m_eff**2 / (r_eff * y_eff**2 * speed)) ** 0.2


def impact_speed(shear_rate, a, inertial_number):
    """The fastest approach speed of the flow, ``IMPACT_SPEED gdot a I^(-1/4)``: the grains'
    velocity fluctuations grow relative to ``gdot a`` as I falls (measured, ``IMPACT_SPEED``)."""
    _positive(shear_rate=shear_rate, a=a, inertial_number=inertial_number)
    return IMPACT_SPEED * shear_rate * a * inertial_number ** -0.25


def time_step(mass, young, poisson, a, pressure, capillary_slope=0.0, factor=0.1, force_ratio=FORCE_RATIO,
              shear_rate=0.0, inertial_number=None, impact_fraction=0.0):
    """Time step for grains of mass ``mass``, diameter ``a`` at normal stress ``pressure``.

    ``capillary_slope`` is ``|dF/dh|`` of the bridge law at contact (0 when dry), e.g.
    ``Ip2_FrictMat_FrictMat_CapillaryHertzPhys.contactSlope(a/2, a/2)``. With
    ``impact_fraction > 0`` and a flow (``shear_rate > 0`` at ``inertial_number``), the step
    is also at most ``impact_fraction`` of the Hertz impact time at ``impact_speed``.
    """
    _positive(mass=mass, young=young, a=a, pressure=pressure, factor=factor, force_ratio=force_ratio)
    for name, v in dict(capillary_slope=capillary_slope, shear_rate=shear_rate, impact_fraction=impact_fraction).items():
        if not (v >= 0 and math.isfinite(v)):
            raise ValueError(f"{name} must be finite and >= 0, got {v}")
    dt = static_limit(mass, max(hertz_stiffness_at_force(force_ratio * pressure * a * a, young, poisson, a),
                                capillary_slope), factor)
    if impact_fraction > 0 and shear_rate > 0:
        dt = min(dt, impact_fraction * _grain_impact_time(mass, young, poisson, a, shear_rate, inertial_number))
    return dt


def _grain_impact_time(mass, young, poisson, a, shear_rate, inertial_number):
    """``hertz_impact_time`` of two equal grains (``m* = m/2``, ``r* = a/4``,
    ``Y* = E / (2 (1 - nu^2))``) at the flow's ``impact_speed``."""
    return hertz_impact_time(mass / 2, a / 4, young / (2 * (1 - poisson**2)), impact_speed(shear_rate, a, inertial_number))


def flow_impact_time(params):
    """The Hertz impact time at the flow's fastest approach speed (``impact_speed``) for
    ShearParams ``params``, in internal units: the collision limit is ``impact_fraction`` of it."""
    return _grain_impact_time(units.MASS, units.young_modulus(params.kappa, params.poisson), params.poisson,
                              units.DIAMETER, units.shear_rate(params.I), params.I)


def static_limit(mass, stiffness, factor):
    """``factor sqrt(m / K_max)``: the static limit for grains of mass ``mass`` whose stiffest
    spring is ``stiffness``."""
    _positive(mass=mass, stiffness=stiffness, factor=factor)
    return factor * math.sqrt(mass / stiffness)


def run_step(params, stiffness):
    """The step of a shear run with ShearParams ``params`` in internal units (``units``):
    the static limit at ``stiffness``, the largest a grain meets (the Hertz stiffness at
    ``FORCE_RATIO`` P a^2, or the capillary slope at contact if larger:
    ``core.scene_spec.stiffness``), with its ``dt_factor``, and the collision limit at its I
    (``impact_fraction`` of ``flow_impact_time``)."""
    dt = static_limit(units.MASS, stiffness, params.dt_factor)
    if params.impact_fraction > 0:
        dt = min(dt, params.impact_fraction * flow_impact_time(params))
    return dt


def steps_per(periods, shear_rate, dt):
    """{name: steps} of ``periods`` ({name: strain, > 0 only}) at this shear rate and step,
    rounded down: the k-th call comes at or before k periods of strain, so a run of a whole
    number of periods gets its last one."""
    return {name: max(1, int(e / (shear_rate * dt) + 1e-6)) for name, e in periods.items() if e > 0}
