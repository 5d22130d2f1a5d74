"""Smallest real shear run: a few hundred wet grains in a fully periodic cell,
compressed to P, then sheared at inertial number I with sigma_22 held at P.

Run with ``make demo`` (``capillary_law/yade-env python3 -m yade_scripts.demo``).
Units: a = 1, m = 1, P = 1, so Et = kappa^1.5, Gamma = 1/(pi P*), gdot = I.
Stress sign: printed quantities are compression-positive (YADE's are tension-positive).

This is the preliminary driver of the contact-law issue; the full driver (kinetic
stress feedback rule, recording, checkpoints, batch mode) is the next issue's work.
"""
import argparse
import json
import math
import os
import random
import time

from yade import Matrix3, pack, utils, wrapper
from yade.wrapper import Omega

from analysis.blocking import blocking
from yade_scripts.pendular import capillary_physics, contact_engines
from yade_scripts.timestep import time_step

O = Omega()


def stress():
    """Compression-positive stress (contact + kinetic) of the periodic cell, as a 3x3 list."""
    s = -utils.getStress()
    vol, grad = O.cell.volume, O.cell.velGrad
    k = Matrix3.Zero
    for b in O.bodies:
        v = b.state.vel - grad * O.cell.wrap(b.state.pos)
        k += b.state.mass * v.outer(v)
    s += k / vol  # kinetic pressure adds to the compressive stress
    return s


def build(n, kappa, mu, pstar, volume_ratio, seed):
    O.reset()
    O.periodic = True
    young = kappa**1.5 * (1 - 0.3**2)
    mat = wrapper.FrictMat(young=young, poisson=0.3, frictionAngle=0.0, density=6 / math.pi)
    O.materials.append(mat)
    side = (n * math.pi / 6 / 0.35) ** (1 / 3)  # loose gas, solid fraction 0.35
    sp = pack.SpherePack()
    random.seed(seed)
    sp.makeCloud((0, 0, 0), (side, side, side), rMean=0.5, rRelFuzz=0, num=n, periodic=True, seed=seed)
    sp.toSimulation(material=mat)
    O.cell.flipFlippable = True  # Lees-Edwards remap keeps the tilt bounded
    dry = capillary_physics()
    engines, _ = contact_engines(dry, 0.5, O.materials)
    O.engines = [wrapper.ForceResetter()] + engines + [wrapper.NewtonIntegrator(damping=0.0)]
    wet = capillary_physics(surface_tension=1 / (math.pi * pstar), volume_ratio=volume_ratio) if math.isfinite(pstar) else dry
    O.dt = time_step(1.0, young, 0.3, 1.0, 1.0, capillary_slope=wet.contactSlope(0.5, 0.5))
    return mat, wet


def compress(rate=0.02, tol=0.02):
    """Frictionless isotropic compression to P = 1 by stress feedback on the cell."""
    for _ in range(200000 // 50):
        s = stress()
        p = (s[0, 0] + s[1, 1] + s[2, 2]) / 3
        e = min(rate, max(-rate, rate * (p - 1.0) / max(p, 1e-3)))  # expand when over-compressed
        O.cell.velGrad = Matrix3(e, 0, 0, 0, e, 0, 0, 0, e)
        O.run(50, True)
        if abs(p - 1) < tol and utils.unbalancedForce() < 0.05:
            break
    O.cell.velGrad = Matrix3.Zero


def shear(inertial, strain, mat, wet, mu, record_every=200):
    mat.frictionAngle = math.atan(mu)
    engines, _ = contact_engines(wet, 0.5, O.materials)
    O.engines = [wrapper.ForceResetter()] + engines + [wrapper.NewtonIntegrator(damping=0.0)]
    O.interactions.clear()  # contacts re-form with friction and, if wet, bridges
    gdot, gain = inertial, 2.0
    rows, t0 = [], time.time()
    steps = int(strain / (gdot * O.dt))
    for k in range(steps // record_every):
        s = stress()
        e22 = gain * gdot * (s[1, 1] - 1.0)  # expand when sigma_22 > P, contract when below
        O.cell.velGrad = Matrix3(0, gdot, 0, 0, e22, 0, 0, 0, 0)
        O.run(record_every, True)
        phi = len(O.bodies) * math.pi / 6 / O.cell.volume
        rows.append(dict(strain=O.time * gdot, s12=s[0, 1], s22=s[1, 1], phi=phi))
        if k % 50 == 0:
            print(f"strain {rows[-1]['strain']:6.2f}  sigma22 {s[1, 1]:.3f}  mu* {abs(s[0, 1]) / s[1, 1]:.3f}  "
                  f"Phi {phi:.4f}  {O.iter / (time.time() - t0):.0f} steps/s", flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--inertial", type=float, default=0.1)
    ap.add_argument("--pstar", type=float, default=1.0)
    ap.add_argument("--volume-ratio", type=float, default=1e-3)
    ap.add_argument("--kappa", type=float, default=8400.0)
    ap.add_argument("--mu", type=float, default=0.3)
    ap.add_argument("--strain", type=float, default=8.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="results/demo")
    a = ap.parse_args(argv)
    t0 = time.time()
    mat, wet = build(a.n, a.kappa, a.mu, a.pstar, a.volume_ratio, a.seed)
    compress()
    print(f"compressed: Phi = {a.n * math.pi / 6 / O.cell.volume:.4f} after {O.iter} steps")
    rows = shear(a.inertial, a.strain, mat, wet, a.mu)
    steady = [r for r in rows if r["strain"] >= a.strain / 2]
    mu_star = blocking([abs(r["s12"]) / r["s22"] for r in steady])
    phi = blocking([r["phi"] for r in steady])
    s22 = blocking([r["s22"] for r in steady])
    summary = dict(vars(a), mu_star=mu_star.mean, mu_star_err=mu_star.error, phi=phi.mean, phi_err=phi.error,
                   sigma22=s22.mean, sigma22_err=s22.error, wall_s=time.time() - t0, steps=O.iter)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    print(f"mu* = {mu_star.mean:.3f} +- {mu_star.error:.3f}   Phi = {phi.mean:.4f} +- {phi.error:.4f}   "
          f"sigma22/P = {s22.mean:.3f} +- {s22.error:.3f}   ({summary['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
