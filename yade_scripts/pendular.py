"""Building blocks of a scene with the capillary contact law (needs YADE and the plugin).

``contact_engines`` returns the collider and interaction loop a scene needs: a dry
scene gets the plain functors and no enlarged detection range, a wet one the same
functors with the liquid parameters, and the enlarged range only for bridges that
form at a distance (no hysteresis).
"""
import sys

from yade import wrapper

from .core.params import LOOPS

# The collider's Verlet distance (negative: a fraction of the smallest radius). Every step the
# interaction loop checks each potential pair the enlarged bounds admit; the collider reruns
# when a grain has moved that far. Measured on a sheared wet N = 4000 packing (I = 0.1, one
# thread): -0.5 gives 37k pairs (8k real) and the collider on 1% of steps, -0.2 gives 29k
# and 2.5%, for 1.13x the steps/s; -0.1 gains no more (the collider on 5%).
VERLET_DIST = -0.2


def check_materials(materials):
    """Raise ValueError naming the parameter of the first invalid FrictMat (the plugin's rule,
    ``Ip2_FrictMat_FrictMat_CapillaryHertzPhys.materialProblem``)."""
    ip2 = wrapper.Ip2_FrictMat_FrictMat_CapillaryHertzPhys()
    for m in materials:
        problem = ip2.materialProblem(m)
        if problem:
            raise ValueError(problem)


# Python names of the Ip2 attributes; defaults stay those of the C++ class.
_IP2_NAMES = dict(surface_tension="surfaceTension", volume="volume", volume_ratio="volumeRatio",
                  rupture_factor="ruptureFactor", hysteresis="hysteresis", force_model="forceModel",
                  damping_ratio="dampingRatio")


def capillary_physics(**liquid):
    """The Ip2 functor from snake_case liquid parameters (see ``_IP2_NAMES``); omitted ones
    keep the class defaults. Invalid values raise ValueError naming the parameter."""
    unknown = sorted(set(liquid) - set(_IP2_NAMES))
    if unknown:
        raise TypeError(f"unknown liquid parameter(s) {unknown}; expected some of {sorted(_IP2_NAMES)}")
    return wrapper.Ip2_FrictMat_FrictMat_CapillaryHertzPhys(**{_IP2_NAMES[k]: v for k, v in liquid.items()})


def contact_engines(ip2, r_min, materials=(), record_endings=False, verlet_dist=VERLET_DIST, loop="fast", log=sys.stderr):
    """[collider, interaction loop] for spheres of radius >= r_min with the law of ``ip2``.

    ``loop``: ``fast``, the plugin's PendularLoop (the same functors called directly, for
    scenes of spheres), or ``generic``, YADE's InteractionLoop. ``fast`` falls back to the
    generic loop when the scene already holds a body that is not a sphere (one added later
    stops the step with an error naming it); the fall-back is said on ``log``. ``verlet_dist``
    is passed to InsertionSortCollider (negative: fraction of the smallest radius). Returns
    the list and the Law2 functor.
    """
    if loop not in LOOPS:
        raise ValueError(f"loop must be one of {LOOPS}, got {loop!r}")
    other = next((b for b in wrapper.Omega().bodies if b.shape is not None and not isinstance(b.shape, wrapper.Sphere)), None)
    if loop == "fast" and other is not None:
        print(f"pendular: body {other.id} is a {type(other.shape).__name__}, not a sphere: the scene gets YADE's generic "
              f"InteractionLoop instead of PendularLoop", file=log, flush=True)
        loop = "generic"
    check_materials(materials)
    factor = ip2.detectionFactor(r_min)
    bo1 = wrapper.Bo1_Sphere_Aabb(aabbEnlargeFactor=factor) if factor > 1 else wrapper.Bo1_Sphere_Aabb()
    ig2 = wrapper.Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=factor) if factor > 1 else wrapper.Ig2_Sphere_Sphere_ScGeom()
    law = wrapper.Law2_ScGeom_CapillaryHertzPhys_Pendular(recordEndings=record_endings)
    collider = wrapper.InsertionSortCollider([bo1], verletDist=verlet_dist)
    if loop == "fast":
        return [collider, wrapper.PendularLoop(geomFunctor=ig2, physFunctor=ip2, lawFunctor=law)], law
    return [collider, wrapper.InteractionLoop([ig2], [ip2], [law])], law


def functors(loop):
    """(geometry, physics, law) functors of an interaction loop, PendularLoop or InteractionLoop."""
    if isinstance(loop, wrapper.PendularLoop):
        return loop.geomFunctor, loop.physFunctor, loop.lawFunctor
    return loop.geomDispatcher.functors[0], loop.physDispatcher.functors[0], loop.lawDispatcher.functors[0]


def interaction_loop(engines):
    """The scene's interaction loop (either kind) among ``engines``."""
    return next(e for e in engines if isinstance(e, (wrapper.PendularLoop, wrapper.InteractionLoop)))


def change_liquid(collider, loop, new, r_min):
    """Give a running scene the liquid of the Ip2 functor ``new``: its parameters are copied
    into the live functor, the detection range follows (enlarged only without hysteresis)
    and every existing pair is updated in place (contact state, forces and ages kept)."""
    ig2, ip2, _ = functors(loop)
    ip2.volume = ip2.volumeRatio = 0  # exclusive: clear both before setting either
    for name in _IP2_NAMES.values():
        setattr(ip2, name, getattr(new, name))
    factor = ip2.detectionFactor(r_min)
    collider.boundDispatcher.functors[0].aabbEnlargeFactor = factor if factor > 1 else -1
    ig2.interactionDetectionFactor = factor
    ip2.updateLiquidAll()
