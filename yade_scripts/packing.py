"""Dense isotropic packings: frictionless compression to P in the periodic cell, cached.

A packing depends on N, seed, kappa, nu and the cell aspect L2/L1 only; it is saved as
``<cache>/packing-N..-seed..-kappa..-nu..-aspect...npz`` (positions, cell) and reused by
every run with the same values. Friction and liquid are switched on afterwards, when a
shear scene is built from it (new interactions start from the compressed overlaps).
"""
import fcntl
import math
import os
import sys
import time

import numpy as np
from yade import Matrix3, pack, wrapper

from . import scene
from .core import runfolder, units
from .core.scene_spec import SERVO_INTERVAL

INITIAL_FRACTION = 0.2
# Compression at inertial number 0.02 (strain rate over sqrt(a P/m)): fast enough to
# stay amorphous (no crystallisation of equal spheres), slow enough to end near RCP.
COMPRESSION_INERTIAL_NUMBER = 0.02
SETTLE_TOLERANCE = 0.01


def cache_dir(cache=None):
    """Where packings are kept: ``cache``, else ``$WETGRAN_PACKINGS``, else ``results/packings``."""
    return cache or os.environ.get("WETGRAN_PACKINGS", os.path.join("results", "packings"))


def packing_path(cache, N, seed, kappa, poisson, aspect):
    return os.path.join(cache, f"packing-N{N}-seed{seed}-kappa{kappa:g}-nu{poisson:g}-aspect{aspect:g}.npz")


def load_or_prepare(cache, request, log=sys.stderr):
    """The packing of ``request`` (a ``core.scene_spec.PackingSpec``) as a dict (positions,
    hsize, fraction, pressure), computed once per key into the folder ``cache``."""
    r = request
    path = packing_path(cache, r.N, r.seed, r.kappa, r.poisson, r.aspect)
    if not os.path.exists(path):
        os.makedirs(cache, exist_ok=True)
        with open(path + ".lock", "w") as lock:  # concurrent jobs: one prepares, the others wait for it
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                print(f"packing: waiting for another process preparing {path}", file=log, flush=True)
                fcntl.flock(lock, fcntl.LOCK_EX)
            if not os.path.exists(path):
                t0 = time.time()
                out = compress(r)
                tmp = path + f".{os.getpid()}.tmp.npz"
                np.savez(tmp, **out)
                os.replace(tmp, path)  # atomic: never a torn file
                print(f"packing: N={r.N} seed={r.seed} Phi={float(out['fraction']):.4f} in {time.time() - t0:.0f} s -> {path}",
                      file=log)
    with np.load(path) as f:
        return {k: f[k] for k in f.files}


def compress(request, max_steps=2_000_000):
    """Random gas at Phi = 0.2 compressed isotropically, frictionless, to mean pressure P
    (``request``: a ``core.scene_spec.PackingSpec``)."""
    N = request.N
    side = (N * math.pi / 6 / (INITIAL_FRACTION * request.aspect)) ** (1 / 3)
    size = (side, request.aspect * side, side)
    sp = pack.SpherePack()
    n = sp.makeCloud((0, 0, 0), size, rMean=units.RADIUS, rRelFuzz=0, num=N, periodic=True, seed=request.seed)
    if n != N:
        raise RuntimeError(f"packing: placed {n} of {N} grains at Phi = {INITIAL_FRACTION}")
    hsize = np.diag(size)
    scene.new_periodic_scene(Matrix3(*hsize.flatten()), [c for c, _ in sp], scene.grain_material(request.material))
    dt = request.dt
    rate = units.shear_rate(COMPRESSION_INERTIAL_NUMBER)
    # The gain saturates at 1% error; the servo's own caps (measured stiffness) take over at jamming.
    servo = wrapper.SimpleShearServo(isotropic=True, pressure=units.PRESSURE, gain=100 * rate,
                                     interval=SERVO_INTERVAL,
                                     compressionRate=rate, maxStrainRate=rate, label="servo")
    scene.O.engines, _ = scene.engines(dict(force_model="none"), servo)
    scene.O.dt = dt
    settled, chunk = 0, 500
    while settled < 3:
        if scene.O.iter > max_steps:
            raise RuntimeError(f"packing: no equilibrium at P after {max_steps} steps (error {servo.stressError:.3g})")
        scene.O.run(chunk, True)
        kinetic = -servo.kineticStress().trace() / 3
        ok = abs(servo.stressError) < SETTLE_TOLERANCE and kinetic < 1e-4 * units.PRESSURE
        settled = settled + 1 if ok else 0
    bodies = [b for b in scene.O.bodies]
    pos = np.array([scene.O.cell.wrap(b.state.pos) for b in bodies])
    hs = runfolder.as_array(scene.O.cell.hSize)
    volume = abs(np.linalg.det(hs))
    return dict(positions=pos, hsize=hs, fraction=np.float64(N * math.pi / 6 / volume),
                pressure=np.float64(-servo.stress.trace() / 3), seed=np.int64(request.seed))
