"""``make bench-law``: cost of the contact law against YADE's stock laws on one sheared packing.

A dense periodic assembly (N = 4000 by default, ``BENCH_N``) is sheared dry at
I = 0.1 to steady state (strain ``BENCH_STRAIN`` = 2, flipped cell) once; its state
(positions, velocities, cell) is cached. Each case rebuilds that same state with its
own law, runs ``BENCH_WARMUP`` steps and times ``BENCH_STEPS`` more, for 1 and 2
OpenMP threads: ``BENCH_ROUNDS`` rounds of one child process per thread count, alternated
(``bench.rounds``), every case timed once in each child; medians with their spreads, and
ratios per round checked against their goals (``--quick``: N = 1000, short, for development):

(a) Law2_ScGeom_MindlinPhys_Mindlin, dry (betan = 1.5, betas = 0: our damping);
(b) this law dry (force model 'none');
(c) this law, V = 1e-3 a^3, P* = 1, hysteresis (no enlarged detection range);
(d) Law2_ScGeom_ViscElCapPhys_Basic, CapillarType 'Lambert', same V and P*, linear
    springs with the Hertz contact time at the mean force and restitution 0.1;
(e), (f) as (b), (c) through YADE's generic InteractionLoop ((b) and (c) use the plugin's
    PendularLoop, the package's default).

Printed: steps/s, real interactions, real-interaction updates/s, collider runs per
step, and the goals: (b) >= 0.95 (a) in steps/s, (c) >= 0.9 (a) in updates/s, (c) >= 1.0
(d) in steps/s (issue 2); the fast path (c) >= 2 (f) and (b) >= 2 (a) in steps/s, and a
2-thread speed-up >= 1.7 (issue 14).
"""
import json
import math
import os
import sys
import time

from yade_scripts.bench import rounds
from yade_scripts.bench.common import I, OUT, env_int, publish, sheared_state

CASES = ("a_mindlin_dry", "b_pendular_dry", "c_pendular_wet", "d_viscelcap_wet", "e_pendular_dry_generic",
         "f_pendular_wet_generic")
V, P_STAR = 1e-3, 1.0


def build_case(case, state):
    from yade import Matrix3, utils, wrapper
    from yade_scripts import pendular, scene
    from yade_scripts.core import scene_spec, units
    from yade_scripts.core.params import ShearParams
    from yade_scripts.core.model import hertz_prefactor
    O = scene.O
    kappa, nu, mu = 8400.0, 0.3, 0.3
    young, gamma = units.young_modulus(kappa, nu), units.surface_tension(P_STAR)
    O.reset()
    O.periodic = True
    O.cell.hSize = Matrix3(*state["hsize"].flatten())
    O.cell.flipFlippable = True
    if case.startswith("d"):
        m_red = units.MASS / 2
        k = hertz_prefactor(young, nu, units.DIAMETER)
        k_n = 1.5 * k ** (2 / 3) * (units.PRESSURE * units.DIAMETER**2) ** (1 / 3)  # K_N at the mean force P a^2
        mat = wrapper.ViscElCapMat(tc=math.pi * math.sqrt(m_red / k_n), en=0.1, et=1.0, frictionAngle=math.atan(mu),
                                   density=units.DENSITY, Capillar=True, Vb=V, gamma=gamma, theta=0.0,
                                   CapillarType="Lambert")
    else:
        mat = scene.grain_material(scene_spec.material(kappa, nu, mu))
    O.materials.append(mat)
    O.bodies.append([utils.sphere(tuple(c), units.RADIUS, material=mat) for c in state["pos"]])
    scene.set_flowing_state(state["vel"], state["angvel"], state["velgrad"])
    gdot = state["velgrad"][0, 1]
    servo = scene.shear_servo(scene_spec.servo(gdot, ShearParams.servo_factor))
    newton = wrapper.NewtonIntegrator(damping=0)
    bo1, ig2 = wrapper.Bo1_Sphere_Aabb(), wrapper.Ig2_Sphere_Sphere_ScGeom()
    if case.startswith("a"):
        # The same normal damping as ours (c = 2 zeta sqrt(m* k_n), zeta = 1.5), none tangential.
        ip2 = wrapper.Ip2_FrictMat_FrictMat_MindlinPhys(betan=wrapper.MatchMaker(algo="val", val=1.5),
                                                        betas=wrapper.MatchMaker(algo="val", val=0.0))
        law = wrapper.Law2_ScGeom_MindlinPhys_Mindlin()
    elif case.startswith("d"):
        ip2 = wrapper.Ip2_ViscElCapMat_ViscElCapMat_ViscElCapPhys()
        law = wrapper.Law2_ScGeom_ViscElCapPhys_Basic()
    if case[0] in "ad":  # YADE's stock laws, through its generic loop
        engines = [wrapper.InsertionSortCollider([bo1], verletDist=pendular.VERLET_DIST), wrapper.InteractionLoop([ig2], [ip2], [law])]
    else:
        wet = case[0] in "cf"
        p = ShearParams(N=len(state["pos"]), P_star=P_STAR if wet else math.inf, V=V)
        engines, _ = scene.engines(scene_spec.liquid(p), servo, loop="generic" if case.endswith("generic") else "fast")
        engines = engines[1:3]
    O.engines = [wrapper.ForceResetter()] + engines + [servo, newton]
    O.cell.velGrad = Matrix3(*state["velgrad"].flatten())
    O.dt = float(state["dt"])
    return O


def time_cases(state, warmup, steps):
    """One timing of every case (a, b, c, d), in this process's thread count."""
    rows = []
    for case in CASES:
        O = build_case(case, state)
        O.run(warmup, True)
        collider = O.engines[1]
        n0 = collider.numAction
        t = time.time()
        O.run(steps, True)
        rate = steps / (time.time() - t)
        real = sum(1 for i in O.interactions if i.isReal)
        rows.append(dict(case=case, steps_per_s=rate, real=real, updates_per_s=rate * real,
                         collider_fraction=(collider.numAction - n0) / steps))
    return rows


def main():
    N, warmup, steps = rounds.sizes(sys.argv, 800)
    strain, n_rounds = float(os.environ.get("BENCH_STRAIN", 2.0)), env_int("BENCH_ROUNDS", 3)
    os.makedirs(OUT, exist_ok=True)
    if "--child" in sys.argv:
        json.dump(time_cases(sheared_state(N, strain), warmup, steps), sys.stdout)
        return
    t0 = time.time()
    sheared_state(N, strain)
    print(f"bench-law: sheared state of N = {N} ready ({time.time() - t0:.0f} s)", file=sys.stderr)
    report(rounds.alternate("yade_scripts.bench.law", n_rounds), N)


def report(rows, N):
    lines = [f"# bench-law: N = {N}, I = {I}, V = {V} a^3, P* = {P_STAR} (wet cases); "
             f"{len({r['round'] for r in rows})} alternated rounds", "",
             "| case | threads | steps/s (median) | spread | real interactions | updates/s | collider runs/step |",
             "|---|---|---|---|---|---|---|"]
    rates = rounds.summarise(rows, "case")
    for r in rows:
        if r["round"] == 0:
            rate, spread = rates[(r["case"], r["threads"])]
            lines.append(f"| {r['case']} | {r['threads']} | {rate:.1f} | {100 * spread:.0f}% | {r['real']} | "
                         f"{rate * r['real']:.3g} | {r['collider_fraction']:.3f} |")
    lines.append("")
    for threads in (1, 2):
        case = lambda c: dict(case=next(x for x in CASES if x.startswith(c)), threads=threads)  # noqa: E731
        goals = [("(b)/(a) steps/s", "b", "a", "steps_per_s", 0.95), ("(c)/(a) updates/s", "c", "a", "updates_per_s", 0.9),
                 ("(c)/(d) steps/s", "c", "d", "steps_per_s", 1.0),
                 ("fast path wet (c)/(f) steps/s", "c", "f", "steps_per_s", 2.0),
                 ("fast path dry (b)/(e) steps/s", "b", "e", "steps_per_s", 2.0),
                 ("fast path dry (b)/(a) stock Mindlin", "b", "a", "steps_per_s", 2.0)]
        for name, num, den, value, goal in goals:
            lines.append(f"- {threads} thread(s): {name} = "
                         + rounds.verdict(rounds.ratios(rows, "case", case(num), case(den), value), goal))
    lines += rounds.speedup_lines(rows, "case")
    publish(lines, os.path.join(OUT, "bench-law.md"))


if __name__ == "__main__":
    main()
