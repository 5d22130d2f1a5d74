"""Demo of the contact law on two wet grains (a = 1, V = 1e-3 a^3, Gamma = 1).

The pair is pressed into contact and pulled apart beyond the rupture distance;
the script prints the capillary force against Eq. 4 and writes a plot of the
force-gap curve, approach and retraction (hysteresis), to results/demo/.
The sheared-assembly demo comes with the shear driver (next issue).
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from yade import Vector3, utils, wrapper  # noqa: E402
from yade.wrapper import Omega  # noqa: E402

from yade_scripts.core import model  # noqa: E402
from yade_scripts.pendular import capillary_physics, contact_engines  # noqa: E402

O = Omega()
GAMMA, V = 1.0, 1e-3
D0 = V ** (1 / 3)


def run(speed=1.0, dt=1e-4):
    O.reset()
    mat = wrapper.FrictMat(young=1e5, poisson=0.3, frictionAngle=0.3, density=1.0)
    O.materials.append(mat)
    b1 = utils.sphere((0, 0, 0), 0.5, material=mat)
    b2 = utils.sphere((1.05, 0, 0), 0.5, material=mat)
    for b in (b1, b2):
        b.state.blockedDOFs = "xyzXYZ"
    O.bodies.append([b1, b2])
    engines, _ = contact_engines(capillary_physics(surface_tension=GAMMA, volume_ratio=V), 0.5, O.materials)
    O.engines = [wrapper.ForceResetter()] + engines + [wrapper.NewtonIntegrator(damping=0)]
    O.dt = dt
    rows = []
    for phase, v, n in (("approach", -speed, 510), ("retract", speed, 1200)):
        b2.state.vel = Vector3(v, 0, 0)
        for _ in range(n):
            O.step()
            h = (b2.state.pos - b1.state.pos).norm() - 1 - v * dt  # gap at which forces were computed
            rows.append((phase, h, O.forces.f(1)[0]))
    return rows


def main(out="results/demo"):
    rows = run()
    os.makedirs(out, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for phase, style in (("approach", "o"), ("retract", "-")):
        h = np.array([r[1] for r in rows if r[0] == phase])
        f = np.array([r[2] for r in rows if r[0] == phase])
        ax.plot(h, f / (np.pi * GAMMA), style, ms=2, label=phase)
    hh = np.linspace(0, 1.2 * D0, 300)
    ax.plot(hh, model.maugis_force(hh, 1.0, V, GAMMA, D0) / (np.pi * GAMMA), "k--", lw=1, label="Eq. 4")
    ax.set_xlim(-0.01, 0.13)
    ax.set_ylim(-1.2, 0.5)
    ax.set_xlabel("gap h / a")
    ax.set_ylabel("normal force / F0 (repulsive > 0)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pair_force.png"), dpi=120)
    print(f"{'h/a':>8} {'F/F0 law':>12} {'F/F0 Eq.4':>12}")
    for phase, h, f in rows[::100]:
        if phase == "retract" and 0 < h:
            print(f"{h:8.4f} {f / np.pi:12.6f} {float(model.maugis_force(h, 1.0, V, GAMMA, D0)) / np.pi:12.6f}")
    print(f"plot: {os.path.join(out, 'pair_force.png')}")


if __name__ == "__main__":
    main()
