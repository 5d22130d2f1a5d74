"""A shear run's scene as plain values, without YADE: what ``ShearParams`` (and, for a
continuation or a change mid-run, the liquid the scene holds now) ask of the driver,
derived by one set of rules.

``spec(params)`` gives a ``SceneSpec``: the packing to start from, the grains' material,
the liquid's arguments, the shear rate, the time step (with the force model's own
capillary slope at contact, ``model.contact_slope``), the servo's settings and the runners'
periods. The driver (``yade_scripts.shear_scene``, ``yade_scripts.packing``) builds YADE's
objects from it and nothing else; ``ShearRun.continue_from`` and its ``set_*`` methods
apply a new spec of the changed parameters. The planner (``core.plan``) takes its time
step from here too.
"""
import math
from typing import NamedTuple

from . import model, timestep, units

SERVO_INTERVAL = 6  # steps between stress evaluations of the servo (its cost / 6)
# The runners a run can ask for, in the order they run in a step (a record of the step of a
# liquid update sees the rescaled V), and the ShearParams setting (strain between calls) of each.
RUNNER_SETTINGS = {"liquid": "liquid_every", "recorder": "record_every", "snapshotter": "snapshot_every"}


class PackingSpec(NamedTuple):
    """A dense packing (``yade_scripts.packing``): its key, and how it is compressed."""
    N: int
    seed: int
    kappa: float
    poisson: float
    aspect: float
    material: dict    # FrictMat values of the frictionless compression
    dt: float         # the static limit of the step (no flow, dry)


class SceneSpec(NamedTuple):
    """The values a shear scene is built from (``spec``)."""
    packing: PackingSpec
    material: dict    # FrictMat: young, poisson, frictionAngle, density
    liquid: dict      # pendular.capillary_physics's arguments
    shear_rate: float
    dt: float
    servo: dict       # SimpleShearServo: shearRate, pressure, gain, maxStrainRate, interval
    runners: dict     # {label: iterPeriod} of the runners asked for, in RUNNER_SETTINGS order
    endings: bool     # the law records the endings of contacts and bridges
    loop: str         # "fast" or "generic"


def material(kappa, poisson, mu):
    """The grains' FrictMat values in internal units."""
    return dict(young=units.young_modulus(kappa, poisson), poisson=poisson, frictionAngle=math.atan(mu),
                density=units.DENSITY)


def liquid(params, volume_ratio=None):
    """The liquid functor's arguments (``pendular.capillary_physics``): dry (force model
    ``none``) unless P* is finite. ``volume_ratio``: the bridges' V/a^3 now, where it has left
    ``params.V`` (the liquid-conserving variant); a given D0 stays put, the default follows V^(1/3)."""
    if not params.wet:
        return dict(force_model="none", damping_ratio=params.damping)
    v = params.V if volume_ratio is None else volume_ratio
    rupture = params.rupture_factor if params.D0 is None or volume_ratio is None else params.D0 / v ** (1.0 / 3.0)
    return dict(surface_tension=units.surface_tension(params.P_star), volume_ratio=v, rupture_factor=rupture,
                hysteresis=params.hysteresis, force_model=params.force_model, damping_ratio=params.damping)


def max_strain_rate(shear_rate):
    """Bound on |D_22|: the shear rate, but never below the rate of I = 1e-3. At small I,
    switching friction and liquid on (P* = 0.1: capillary tension ~ -6 P at first) asks
    for a compaction of ~1e-3 that a bound of gdot would stretch over 10^4 steps."""
    return max(shear_rate, units.shear_rate(1e-3))


def servo(shear_rate, servo_factor):
    """SimpleShearServo settings for simple shear at ``shear_rate`` holding sigma_22 = P: gain
    ``servo_factor * gdot`` (the slow response; the engine caps it from the measured
    stiffness and dashpots), |D_22| bounded by ``max_strain_rate``."""
    return dict(shearRate=shear_rate, pressure=units.PRESSURE, gain=servo_factor * shear_rate,
                maxStrainRate=max_strain_rate(shear_rate), interval=SERVO_INTERVAL)


def runner_every(params):
    """{label: strain between calls} of the runners ``params`` asks for (and 0 for the others)."""
    return {label: getattr(params, setting) for label, setting in RUNNER_SETTINGS.items()}


def stiffnesses(params, volume_ratio=None):
    """(Hertz, capillary): the Hertz stiffness at ``timestep.FORCE_RATIO`` P a^2 and the
    force model's capillary slope at contact of two grains (0 when dry), in internal units."""
    a = units.DIAMETER
    v = (params.V if volume_ratio is None else volume_ratio) * a**3  # V/a^3 of equal grains
    young, gamma = units.young_modulus(params.kappa, params.poisson), units.surface_tension(params.P_star)
    hertz = model.hertz_stiffness_at_force(timestep.FORCE_RATIO * units.PRESSURE * a * a, young, params.poisson, a)
    slope = model.contact_slope(params.force_model, units.RADIUS, units.RADIUS, v, gamma) if params.wet else 0.0
    return hertz, slope


def time_step(params, volume_ratio=None):
    """The step of a shear run (``timestep.run_step``) at the larger of its stiffnesses."""
    return timestep.run_step(params, max(stiffnesses(params, volume_ratio)))


def spec(params, volume_ratio=None):
    """The ``SceneSpec`` of ``params`` (``volume_ratio``: as in ``liquid``). Its parts are
    derived in one pass: this module's own values, then the stiffnesses, then the steps."""
    gdot = units.shear_rate(params.I)
    grains, packed = material(params.kappa, params.poisson, params.mu), material(params.kappa, params.poisson, 0.0)
    wet, feedback, every = liquid(params, volume_ratio), servo(gdot, params.servo_factor), runner_every(params)
    hertz, slope = stiffnesses(params, volume_ratio)
    dt = timestep.run_step(params, max(hertz, slope))
    packing = PackingSpec(params.N, params.seed, params.kappa, params.poisson, params.aspect, packed,
                          timestep.static_limit(units.MASS, hertz, params.dt_factor))  # frictionless and dry
    return SceneSpec(packing, grains, wet, gdot, dt, feedback, timestep.steps_per(every, gdot, dt), params.endings,
                     params.loop)
