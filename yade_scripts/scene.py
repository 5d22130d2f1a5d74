"""Scene pieces shared by preparation, shear and benchmarks: cell, grains, servo, engines, time step."""
import math

import numpy as np

from yade import utils, wrapper
from yade.wrapper import Omega

from .core import timestep, units
from .pendular import VERLET_DIST, capillary_physics, contact_engines

O = Omega()


def grain_material(kappa, poisson, mu):
    return wrapper.FrictMat(young=units.young_modulus(kappa, poisson), poisson=poisson,
                            frictionAngle=math.atan(mu), density=units.DENSITY, label="grains")


def new_periodic_scene(hsize, positions, material):
    """Reset Omega to a periodic cell ``hsize`` holding equal grains at ``positions``."""
    O.reset()
    O.periodic = True
    O.cell.hSize = hsize
    O.materials.append(material)
    O.bodies.append([utils.sphere(tuple(c), units.RADIUS, material=material) for c in positions])


def set_flowing_state(velocities, angular_velocities, velgrad):
    """Give the bodies of a new periodic scene the velocities and spins of a sheared state,
    which include the mean flow ``velgrad . x`` and its spin (YADE's are absolute). YADE's
    Newton (``Cell.homoDeform``) adds the change of ``velGrad . x`` since its previous step,
    and of the spin, every step, and a new scene's previous velGrad is 0: the first step
    adds the whole mean flow of the new cell. So the bodies get the fluctuations, and the
    mean flow comes back once, at the new cell's rate."""
    from yade import Vector3
    L = np.asarray(velgrad, dtype=float).reshape(3, 3)
    R = 0.5 * (L - L.T)
    spin = np.array([-R[1, 2], R[0, 2], -R[0, 1]])  # as Cell.getSpin
    for b, v, w in zip(O.bodies, velocities, angular_velocities):
        b.state.vel = Vector3(*(np.asarray(v, dtype=float) - L @ np.asarray(b.state.pos)))
        b.state.angVel = Vector3(*(np.asarray(w, dtype=float) - spin))


def liquid_physics(p):
    """The Ip2 functor for ShearParams ``p``: dry (force model 'none') unless P* is finite."""
    if not p.wet:
        return capillary_physics(force_model="none", damping_ratio=p.damping)
    return capillary_physics(surface_tension=units.surface_tension(p.P_star), volume_ratio=p.V,
                             rupture_factor=p.rupture_factor, hysteresis=p.hysteresis,
                             force_model=p.force_model, damping_ratio=p.damping)


SERVO_INTERVAL = 6  # steps between stress evaluations of the servo (its cost / 6)


def max_strain_rate(shear_rate):
    """Bound on |D_22|: the shear rate, but never below the rate of I = 1e-3. At small I,
    switching friction and liquid on (P* = 0.1: capillary tension ~ -6 P at first) asks
    for a compaction of ~1e-3 that a bound of gdot would stretch over 10^4 steps."""
    return max(shear_rate, units.shear_rate(1e-3))


def shear_servo(shear_rate, servo_factor):
    """SimpleShearServo for simple shear at ``shear_rate`` holding sigma_22 = P: gain
    ``servo_factor * gdot`` (the slow response; the engine caps it from the measured
    stiffness and dashpots), |D_22| bounded by ``max_strain_rate``."""
    return wrapper.SimpleShearServo(shearRate=shear_rate, pressure=units.PRESSURE, gain=servo_factor * shear_rate,
                                    maxStrainRate=max_strain_rate(shear_rate), interval=SERVO_INTERVAL, label="servo")


def step_size(ip2, kappa, poisson, dt_factor):
    """Time step of the static limit of the documented rule (``timestep.time_step``) for this
    scene's law: a scene without flow (packing preparation)."""
    return timestep.time_step(units.MASS, units.young_modulus(kappa, poisson), poisson, units.DIAMETER, units.PRESSURE,
                              capillary_slope=ip2.contactSlope(units.RADIUS, units.RADIUS), factor=dt_factor)


def run_step(ip2, params):
    """Time step of a shear run (``timestep.run_step``: the static and the collision limit at
    ``params.I``) for this scene's law, its pairs' liquid as it is now."""
    return timestep.run_step(params, ip2.contactSlope(units.RADIUS, units.RADIUS))


def engines(ip2, servo, record_endings=False, verlet_dist=VERLET_DIST, extra=(), loop="fast"):
    """[ForceResetter, collider, interaction loop, servo, integrator, FiniteStateGuard, (PendularSync),
    *extra] and the Law2. ``loop``: ``fast``, the plugin's PendularLoop with its
    SphereNewtonIntegrator and the PendularSync that writes the loop's pair table back into
    YADE's objects before the Python engines (``extra``) and wherever a run stops; or
    ``generic``, YADE's InteractionLoop and NewtonIntegrator (the reference). The guard stops
    the run in the step its state stops being finite (before the collider would abort YADE on
    it)."""
    contact, law = contact_engines(ip2, units.RADIUS, O.materials, record_endings=record_endings,
                                   verlet_dist=verlet_dist, loop=loop)
    fast = isinstance(contact[1], wrapper.PendularLoop)
    newton = (wrapper.SphereNewtonIntegrator if fast else wrapper.NewtonIntegrator)(damping=0, label="newton")
    sync = [wrapper.PendularSync(label="sync")] if fast else []
    return [wrapper.ForceResetter()] + contact + [servo, newton, wrapper.FiniteStateGuard(label="guard")] + sync + list(extra), law
