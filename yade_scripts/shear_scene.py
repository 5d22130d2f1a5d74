"""Building a shear run's scene (needs YADE) from its ``core.scene_spec.SceneSpec``: the
packing it starts from, the cell, the grains' material, the liquid, the time step, the servo
and the engine list. Everything here takes plain values; the rules that turn parameters into
them live in ``core.scene_spec``.

The engine list holds what the spec asks for and nothing else: a dry scene gets the plain
functors and no capillary detection range (``pendular.contact_engines``), a run without
snapshots no snapshot runner, without endings no endings log.
"""
import numpy as np
from yade import Matrix3, wrapper

from . import scene

O = scene.O
# PyRunners of a run: label (``core.scene_spec.RUNNER_SETTINGS``) -> the ShearRun method it
# calls. Their commands find the run of the scene they belong to (``shear.bound_run``), so a
# saved scene depends on no module state.
RUNNERS = {"liquid": "conserve_liquid", "recorder": "record", "snapshotter": "snapshot"}


def runner_command(label):
    """The command of the runner ``label``."""
    return f"import yade_scripts.shear as s; s.bound_run().{RUNNERS[label]}()"


def runners(periods):
    """The PyRunners of ``periods`` ({label: iterPeriod}, ``SceneSpec.runners``), in its order."""
    return [wrapper.PyRunner(command=runner_command(label), iterPeriod=period, label=label)
            for label, period in periods.items()]


def set_runners(periods):
    """The scene's runners replaced by those of ``periods`` (a continuation, a change of I)."""
    O.engines = [e for e in O.engines if not (isinstance(e, wrapper.PyRunner) and e.label in RUNNERS)] + runners(periods)


def set_servo(servo, settings):
    """The running servo given the shear rate, cap and gain of ``settings`` (``SceneSpec.servo``)."""
    servo.shearRate, servo.maxStrainRate, servo.gain = settings["shearRate"], settings["maxStrainRate"], settings["gain"]


def build(spec, start):
    """Omega gets a new scene as ``spec`` (a ``SceneSpec``) says, from ``start``: a dict with
    ``positions``, ``hsize`` and optionally ``velocities``, ``angular_velocities`` and
    ``velgrad``, the velocity gradient whose mean flow the velocities include (a packing,
    ``packing.load_or_prepare``, or a state sheared before, as the benchmarks use). Returns the servo."""
    if "velocities" in start and ("velgrad" not in start or "angular_velocities" not in start):
        raise ValueError("a start with velocities needs angular_velocities and velgrad (the mean flow they include)")
    extra = runners(spec.runners)
    scene.new_periodic_scene(Matrix3(*np.asarray(start["hsize"]).flatten()), start["positions"],
                             scene.grain_material(spec.material))
    if "velocities" in start:
        scene.set_flowing_state(start["velocities"], start["angular_velocities"], start["velgrad"])
    O.cell.flipFlippable = True
    O.dt = spec.dt
    servo = scene.shear_servo(spec.servo)
    O.engines, _ = scene.engines(spec.liquid, servo, record_endings=spec.endings, extra=extra, loop=spec.loop)
    return servo
