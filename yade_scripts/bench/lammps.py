"""``make bench-lammps``: the peer, side by side. One dry sheared N = 4000 packing, one
thread, in LAMMPS and in this package, interleaved over rounds; microseconds per grain-step.

Both start from bench-law's sheared dry state (strain 2 at I = 0.1: positions,
velocities, spins, cell, time step) and run ``BENCH_WARMUP`` steps, then time
``BENCH_STEPS`` more (``--quick``: N = 1000, short).

- This package: a ShearRun from that state (dry, I = 0.1, the fast route: PendularLoop,
  SphereNewtonIntegrator, PendularSync), the whole step: servo, integrator, guard and
  recorder included.
- LAMMPS (Debian 13's ``lmp``, GRANULAR package; ``make bench-lammps`` installs it into
  the YADE root): ``pair_style granular`` with ``hertz/material`` (the same E and nu),
  ``tangential mindlin_rescale`` (K_T from the material, 8 G* a, as ours; no tangential
  damping; mu = 0.3) and ``damping tsuji`` at restitution 0 (the closest LAMMPS has to our
  damping ratio 1.5: Tsuji's form is ours up to a constant, and its largest constant is a
  third of ours, so ours runs here at the damping ratio that matches it,
  ``tsuji_damping_ratio``: 0.52); ``fix nve/sphere``; ``fix deform xy erate`` with
  ``remap v`` (the cell sheared at constant volume: LAMMPS has no stress feedback here, so
  ours runs with its servo frozen, ``FROZEN``);
  neighbour skin 0.1 a, as our Verlet range (0.2 of the radius).

Printed per round: steps/s and microseconds per grain-step of both, the ratio, LAMMPS's
own time breakdown, and as a check that both integrate the same packing, the mean
contact normal stress and stress ratio of each over the timed steps; the verdict says
whether they agree within ``MECHANICS_TOLERANCE`` (``same_mechanics``). Both start without
contact history (the state holds positions and velocities only).
"""
import json
import os
import re
import subprocess
import sys
import time

import numpy as np

from yade_scripts.bench import common, rounds

OUT = os.path.join("results", "bench-lammps")
SKIN = 0.1  # grain diameters
THERMO = 50  # steps between the stresses both codes average over the timed steps


def num(value):
    """A float as LAMMPS reads it, to full precision."""
    return f"{float(value):.17g}"


def wrapped(state):
    """Positions wrapped into the cell (fractional coordinates in [0, 1)) and velocities
    shifted by the mean flow across each wrap, so that the streaming profile stays whole."""
    h, L = state["hsize"], state["velgrad"]
    frac = np.linalg.solve(h, state["pos"].T).T
    shift = np.floor(frac) @ h.T
    return state["pos"] - shift, state["vel"] - shift @ L.T


def write_data(state, path):
    """A LAMMPS data file (atom_style sphere, triclinic cell from the YADE hSize)."""
    from yade_scripts.core import units
    h = state["hsize"]
    if np.abs(h[1:, 0]).max() > 0 or abs(h[2, 1]) > 0:
        raise ValueError("LAMMPS takes cells with upper-triangular hSize only")
    pos, vel = wrapped(state)
    lines = ["wetgran bench-lammps: a sheared dry packing", "", f"{len(pos)} atoms", "1 atom types", "",
             f"0 {num(h[0, 0])} xlo xhi", f"0 {num(h[1, 1])} ylo yhi", f"0 {num(h[2, 2])} zlo zhi",
             f"{num(h[0, 1])} {num(h[0, 2])} {num(h[1, 2])} xy xz yz", "", "Atoms # sphere", ""]
    lines += [f"{i + 1} 1 {num(units.DIAMETER)} {num(units.DENSITY)} {num(x)} {num(y)} {num(z)}" for i, (x, y, z) in enumerate(pos)]
    lines += ["", "Velocities", ""]
    lines += [f"{i + 1} {num(v[0])} {num(v[1])} {num(v[2])} {num(w[0])} {num(w[1])} {num(w[2])}"
              for i, (v, w) in enumerate(zip(vel, state["angvel"]))]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def input_deck(state, data, warmup, steps, pairs=None):
    """The LAMMPS input: the same grains, law parameters, time step and shear rate; with
    ``pairs`` (a file), the distances of the pairs in contact range every ``THERMO`` steps of
    the second run, dumped there."""
    from yade_scripts.core import units
    from yade_scripts.core.params import ShearParams
    p = ShearParams()
    young = units.young_modulus(p.kappa, p.poisson)
    return f"""units lj
atom_style sphere
boundary p p p
newton off
comm_modify vel yes
read_data {data}
pair_style granular
pair_coeff * * hertz/material {num(young)} 0.0 {num(p.poisson)} tangential mindlin_rescale NULL 0.0 {num(p.mu)} damping tsuji
neighbor {num(SKIN)} bin
neigh_modify delay 0 every 1 check yes
timestep {num(state["dt"])}
fix integrate all nve/sphere
fix shear all deform 1 xy erate {num(state["velgrad"][0, 1])} remap v flip yes
compute virial all pressure NULL virial
thermo_style custom step c_virial[2] c_virial[4]
thermo {THERMO}
run {warmup}
""" + (f"""compute pl all pair/local dist
dump pairs all local {THERMO} {pairs} c_pl
dump_modify pairs first yes
""" if pairs else "") + f"""run {steps}
"""


def lammps_case(state, warmup, steps):
    """One LAMMPS run timed (steps/s, its timing breakdown) and one from the same state
    untimed, for the mechanics over the same steps: the mean virial stresses, contacts per
    grain and overlap (``parse_pairs``)."""
    os.makedirs(OUT, exist_ok=True)
    data, deck, log, pairs = (os.path.join(OUT, name) for name in ("packing.data", "shear.in", "log.lammps", "pairs.dump"))
    write_data(state, data)
    out = {}
    for dump in (None, pairs):
        with open(deck, "w") as fh:
            fh.write(input_deck(state, data, warmup, steps, dump))
        subprocess.run(["lmp", "-in", deck, "-log", log, "-screen", "none"], check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        row = parse_log(open(log).read(), steps)
        out.update(row if dump is None else dict(p22=row["p22"], mu=row["mu"], **parse_pairs(open(pairs).read(), len(state["pos"]))))
    return out


def parse_pairs(text, n):
    """From a LAMMPS local dump of pair distances: the mean over its snapshots of the
    contacts per grain (``2 contacts / n``, a contact closer than a diameter) and of their
    overlap."""
    from yade_scripts.core import units
    z, overlap = [], []
    for block in text.split("ITEM: TIMESTEP")[1:]:
        lines = block.strip().splitlines()
        first = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ENTRIES")) + 1
        d = np.array([float(v) for v in lines[first:]])
        touching = d[d < units.DIAMETER]
        z.append(2 * len(touching) / n)
        overlap.append(float(np.mean(units.DIAMETER - touching)) if len(touching) else 0.0)
    return dict(z=float(np.mean(z)), overlap=float(np.mean(overlap)))


def parse_log(text, steps):
    """From a LAMMPS log of two runs: the second run's steps/s (its 'Loop time'), the shares
    of its timing breakdown and the mean of its thermo columns (virial p_yy and p_xy)."""
    loops = re.findall(r"Loop time of ([\d.eE+-]+) on \d+ procs for (\d+) steps", text)
    if len(loops) < 2 or int(loops[-1][1]) != steps:
        raise ValueError("the LAMMPS log has no timed second run")
    timed = text[text.rindex("run ", 0, text.rindex("Loop time")):]
    shares = {m.group(1): float(m.group(2)) for m in re.finditer(r"^(Pair|Neigh|Comm|Modify|Output|Other)\s*\|.*\|\s*([\d.]+)\s*$", timed, re.M)}
    rows = np.array([[float(v) for v in line.split()] for line in re.findall(r"^\s*\d+\s+[-\d.eE+]+\s+[-\d.eE+]+\s*$", timed, re.M)])
    return dict(steps_per_s=steps / float(loops[-1][0]), shares=shares, p22=float(rows[:, 1].mean()),
                mu=float(abs(rows[:, 2]).mean() / rows[:, 1].mean()))


def tsuji_damping_ratio(restitution=0.0):
    """Our damping ratio zeta that gives the damping of LAMMPS's ``damping tsuji`` at
    ``restitution``: Tsuji's ``eta = alpha(e) sqrt(m* k)`` with the secant Hertz stiffness
    ``k = 4/3 E* a`` against our ``2 zeta sqrt(m* K_N)`` with the tangent one ``K_N = 2 E* a``
    (a the contact radius), so ``zeta = alpha(e) sqrt(2/3) / 2``: 0.520 at e = 0, Tsuji's
    largest (our default 1.5 is beyond what it can give)."""
    e = restitution
    alpha = 1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4 - 18.022 * e**5 + 4.8218 * e**6
    return alpha * np.sqrt(2.0 / 3.0) / 2.0


# The servo's gain and strain-rate cap while timing: it must have positive ones, and these
# leave the cell's height where it is, so that ours runs at constant volume as LAMMPS's fix
# deform does (the same mechanics), while the servo's own work stays in the timed step.
FROZEN = 1e-30


def ours_case(state, warmup, steps):
    """Our shear run (the fast route) from the same state as LAMMPS's, at constant volume
    (the servo frozen: ``FROZEN``) and LAMMPS's damping (``tsuji_damping_ratio``): steps/s over ``steps`` timed steps after ``warmup``;
    then, from the same state again and untimed, the mean contact sigma_22 and
    |sigma_12|/sigma_22 at the steps LAMMPS reports them (every ``THERMO`` over the timed
    steps), so that both means cover the same stretch of the same trajectory."""
    from yade import wrapper
    from yade_scripts import shear

    def start():
        run = common.shear_run(state, os.path.join(OUT, "bench-lammps-run"), I=0.1, damping=tsuji_damping_ratio())
        run.servo.gain = run.servo.maxStrainRate = FROZEN
    start()
    shear.O.run(warmup, True)
    t = time.time()
    shear.O.run(steps, True)
    row = dict(steps_per_s=steps / (time.time() - t))
    start()
    shear.O.run(warmup, True)
    samples = []
    for _ in range(steps // THERMO + 1):
        s = -np.array(wrapper.ShearMeasurement().stressParts()["contact"])  # compression positive
        overlaps = [i.geom.penetrationDepth for i in shear.O.interactions if i.isReal and i.geom.penetrationDepth > 0]
        samples.append((s[1, 1], abs(s[0, 1]), 2 * len(overlaps) / len(state["pos"]), np.mean(overlaps)))
        shear.O.run(THERMO, True)
    s22, s12, z, overlap = np.mean(samples, axis=0)
    return dict(row, sigma22=float(s22), mu=float(s12 / s22), z=float(z), overlap=float(overlap))


MECHANICS_TOLERANCE = 0.05  # relative: the two codes' mean stresses over the timed steps


MECHANICS = (("sigma22", "p22", "sigma_22"), ("mu", "mu", "mu*"), ("z", "z", "contacts per grain"),
             ("overlap", "overlap", "mean overlap"))  # (ours, LAMMPS's, name)


def same_mechanics(ours, theirs, tolerance=MECHANICS_TOLERANCE):
    """Whether the two codes integrated the same mechanics: their means over the rounds of
    each of ``MECHANICS`` agree within ``tolerance``; one line. A speed ratio between
    different mechanics is not a result."""
    ratios = {name: np.mean([o[a] for o in ours]) / np.mean([m[b] for m in theirs]) for a, b, name in MECHANICS}
    same = all(abs(r - 1) <= tolerance for r in ratios.values())
    return (f"the same mechanics ({', '.join(ratios)} within {100 * tolerance:g} %): "
            f"{'yes' if same else 'NO: the speed ratio compares different mechanics'} "
            f"(ours/LAMMPS {', '.join(f'{n} {r:.3f}' for n, r in ratios.items())})")


def main():
    N, warmup, steps = rounds.sizes(sys.argv, 1000)
    state = common.sheared_state(N, 2.0)
    if "--child" in sys.argv:
        json.dump(ours_case(state, warmup, steps), sys.stdout)
        return
    results = []
    for k in range(common.env_int("BENCH_ROUNDS", 3)):
        out = subprocess.run([sys.executable, "-m", "yade_scripts.bench.lammps", "--child"], check=True,
                             capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1")).stdout
        results.append(dict(ours=json.loads(out.strip().splitlines()[-1]), lammps=lammps_case(state, warmup, steps)))
    us = lambda rate: 1e6 / (rate * N)  # noqa: E731
    lines = [f"# bench-lammps: dry N = {N}, I = 0.1, one thread, {len(results)} interleaved rounds of {steps} steps, "
             "both at constant volume", "",
             "| round | ours steps/s | ours us per grain-step | LAMMPS steps/s | LAMMPS us per grain-step | ours/LAMMPS steps/s "
             "| LAMMPS Pair / Neigh / Modify | ours sigma22, mu*, z, overlap | LAMMPS p22 (virial), mu*, z, overlap |",
             "|---|---|---|---|---|---|---|---|---|"]
    for k, r in enumerate(results):
        o, m = r["ours"], r["lammps"]
        lines.append(f"| {k} | {o['steps_per_s']:.1f} | {us(o['steps_per_s']):.3f} | {m['steps_per_s']:.1f} | "
                     f"{us(m['steps_per_s']):.3f} | {o['steps_per_s'] / m['steps_per_s']:.2f} | "
                     + " / ".join(f"{m['shares'].get(part, 0):.0f}%" for part in ("Pair", "Neigh", "Modify"))
                     + f" | {o['sigma22']:.3f}, {o['mu']:.3f}, {o['z']:.3f}, {o['overlap']:.3g} "
                     f"| {m['p22']:.3f}, {m['mu']:.3f}, {m['z']:.3f}, {m['overlap']:.3g} |")
    ratio = [r["ours"]["steps_per_s"] / r["lammps"]["steps_per_s"] for r in results]
    lines += ["", "- ours/LAMMPS steps/s (issue 32's goal >= 1.3): " + rounds.verdict(ratio, 1.3),
              "- " + same_mechanics([r["ours"] for r in results], [r["lammps"] for r in results])]
    common.publish(lines, os.path.join(OUT, "bench-lammps.md"))


if __name__ == "__main__":
    main()
