"""Building a shear run's scene from its parameters (needs YADE): the packing it starts from,
the cell, the grains' material, the liquid, the time step, the servo and the engine list.

The engine list holds what the parameters ask for and nothing else: a dry scene gets the
plain functors and no capillary detection range (``pendular.contact_engines``), a run
without snapshots no snapshot runner, without endings no endings log.
"""
import os
import sys

import numpy as np
from yade import Matrix3, wrapper

from . import packing, scene
from .core import units

O = scene.O
# PyRunners of a run: label -> the ShearRun method it calls. Their commands find the run
# of the scene they belong to (``shear.bound_run``), so a saved scene depends on no module
# state. The liquid runner goes first: a record of that step sees the rescaled V.
RUNNERS = {"liquid": "conserve_liquid", "recorder": "record", "snapshotter": "snapshot"}


def runner_command(label):
    """The command of the runner ``label``."""
    return f"import yade_scripts.shear as s; s.bound_run().{RUNNERS[label]}()"


def runner_periods(params, shear_rate, dt):
    """{label: iterPeriod} of the runners ``params`` asks for, at this shear rate and step
    (their periods are set in strain, rounded down: the k-th call comes at or before k
    periods of strain, so a run of a whole number of periods gets its last one)."""
    every = {"recorder": params.record_every, "snapshotter": params.snapshot_every, "liquid": params.liquid_every}
    return {label: max(1, int(every[label] / (shear_rate * dt) + 1e-6)) for label in RUNNERS if every[label] > 0}


def runners(params, shear_rate, dt):
    """The PyRunners ``params`` asks for, in the order of ``RUNNERS``."""
    return [wrapper.PyRunner(command=runner_command(label), iterPeriod=period, label=label)
            for label, period in runner_periods(params, shear_rate, dt).items()]


def build(params, cache=None, log=sys.stderr, start=None):
    """Omega gets a new scene sheared as ``params`` say, from the cached dense packing of
    (N, seed, kappa, nu, aspect), or from ``start`` (a dict with ``positions``, ``hsize`` and
    optionally ``velocities``, ``angular_velocities`` and ``velgrad``, the velocity gradient
    whose mean flow the velocities include: e.g. a state sheared before, as the benchmarks
    use). Returns the servo."""
    if start is None:
        cache = cache or os.environ.get("WETGRAN_PACKINGS", os.path.join("results", "packings"))
        start = packing.load_or_prepare(cache, params.N, params.seed, params.kappa, params.poisson, params.aspect,
                                        params.dt_factor, log=log)
    scene.new_periodic_scene(Matrix3(*np.asarray(start["hsize"]).flatten()), start["positions"],
                             scene.grain_material(params.kappa, params.poisson, params.mu))
    if "velocities" in start:
        if "velgrad" not in start or "angular_velocities" not in start:
            raise ValueError("a start with velocities needs angular_velocities and velgrad (the mean flow they include)")
        scene.set_flowing_state(start["velocities"], start["angular_velocities"], start["velgrad"])
    O.cell.flipFlippable = True
    ip2 = scene.liquid_physics(params)
    gdot = units.shear_rate(params.I)
    O.dt = scene.run_step(ip2, params)
    servo = scene.shear_servo(gdot, params.servo_factor)
    O.engines, _ = scene.engines(ip2, servo, record_endings=params.endings, extra=runners(params, gdot, O.dt),
                                 loop=params.loop)
    return servo
