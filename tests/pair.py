"""Two spheres (diameter 1) driven kinematically, for tests of the contact law.

Both spheres have all degrees of freedom blocked, so NewtonIntegrator moves them
with the velocities the test sets; body 1 stays at rest unless told otherwise.
"""
import math

from yade import Matrix3, Vector3, utils, wrapper
from yade.wrapper import Omega

from yade_scripts.pendular import contact_engines

O = Omega()
RADIUS = 0.5
YOUNG, POISSON = 1e5, 0.3


def pair_scene(ip2, gap, periodic=False, friction=0.3, dt=1e-4, centre=(5.0, 5.0, 5.0), direction=(1, 0, 0),
               offset=(0, 0, 0), hsize=None, vel_grad=None, free=False, density=1.0, radii=(RADIUS, RADIUS), loop="fast"):
    """Two spheres of ``radii`` at surface gap ``gap`` along ``direction``; sphere 2 is shifted
    by ``offset`` (e.g. a cell period). Returns the two bodies and the Law2 functor."""
    O.reset()
    if periodic:
        O.periodic = True
        O.cell.hSize = hsize if hsize is not None else Matrix3(10, 0, 0, 0, 10, 0, 0, 0, 10)
        if vel_grad is not None:
            O.cell.velGrad = vel_grad
    mat = wrapper.FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=math.atan(friction), density=density)
    O.materials.append(mat)
    c = Vector3(*centre)
    n = Vector3(*direction).normalized()
    b1 = utils.sphere(c, radii[0], material=mat)
    b2 = utils.sphere(c + n * (sum(radii) + gap) + Vector3(*offset), radii[1], material=mat)
    for b in (b1, b2):
        if not free:
            b.state.blockedDOFs = "xyzXYZ"
    O.bodies.append([b1, b2])
    engines, law = contact_engines(ip2, min(radii), O.materials, loop=loop)
    O.engines = [wrapper.ForceResetter()] + engines + [wrapper.NewtonIntegrator(damping=0)]
    O.dt = dt
    return b1, b2, law


def phys():
    """The pair's interaction physics, or None when the pair has no real interaction."""
    if not O.interactions.has(0, 1):
        return None
    i = O.interactions[0, 1]
    return i.phys if i.isReal else None


def gap():
    """Surface gap h of the pair's current geometry (valid when the interaction is real)."""
    return -O.interactions[0, 1].geom.penetrationDepth
