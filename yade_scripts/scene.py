"""Scene pieces shared by preparation, shear and benchmarks: cell, grains, servo, engines, time step."""
import numpy as np

from yade import utils, wrapper
from yade.wrapper import Omega

from .core import units
from .pendular import VERLET_DIST, capillary_physics, contact_engines

O = Omega()


def grain_material(values):
    """The grains' FrictMat from ``core.scene_spec.material``'s values."""
    return wrapper.FrictMat(label="grains", **values)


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


def shear_servo(settings):
    """The SimpleShearServo of ``core.scene_spec.servo``'s settings."""
    return wrapper.SimpleShearServo(label="servo", **settings)


def engines(liquid, servo, record_endings=False, verlet_dist=VERLET_DIST, extra=(), loop="fast"):
    """[ForceResetter, collider, interaction loop, servo, integrator, FiniteStateGuard, (PendularSync),
    *extra] and the Law2, for the liquid of ``liquid`` (``pendular.capillary_physics``'s
    arguments, ``core.scene_spec.liquid``). ``loop``: ``fast``, the plugin's PendularLoop with its
    SphereNewtonIntegrator and the PendularSync that writes the loop's pair table back into
    YADE's objects before the Python engines (``extra``) and wherever a run stops; or
    ``generic``, YADE's InteractionLoop and NewtonIntegrator (the reference). The guard stops
    the run in the step its state stops being finite (before the collider would abort YADE on
    it)."""
    contact, law = contact_engines(capillary_physics(**liquid), units.RADIUS, O.materials, record_endings=record_endings,
                                   verlet_dist=verlet_dist, loop=loop)
    fast = isinstance(contact[1], wrapper.PendularLoop)
    newton = (wrapper.SphereNewtonIntegrator if fast else wrapper.NewtonIntegrator)(damping=0, label="newton")
    sync = [wrapper.PendularSync(label="sync")] if fast else []
    return [wrapper.ForceResetter()] + contact + [servo, newton, wrapper.FiniteStateGuard(label="guard")] + sync + list(extra), law
