"""``make profile``: where a wet N = 4000 step goes (one thread). (Not named profile.py: that
name would shadow the standard library's profile module for scripts run from this folder.)

From bench-law's sheared state (``bench_law.sheared_state``), a wet ShearRun (P* = 1,
I = 0.1) runs ``PROFILE_STEPS`` = 1000 steps with YADE's per-engine timing
(``O.timingEnabled``) and the fast loop's per-functor timing (``PendularLoop.timeFunctors``:
geometry = Ig2_Sphere_Sphere_ScGeom with ScGeom.precompute, physics = the Ip2's check of an
existing pair, law = forces, energy terms and their accumulation into the force
container); the same steps through the generic InteractionLoop give the dispatch's cost.
Writes ``results/profile/profile.md``.
"""
import os
import time

from yade_scripts.cli import bench_law

OUT = os.path.join("results", "profile")


def timed_run(state, loop, warmup, steps):
    from yade_scripts import pendular, shear
    from yade_scripts.common.params import ShearParams
    p = ShearParams(N=len(state["pos"]), I=0.1, P_star=1.0, strain=1e3, checkpoint_every=0, loop=loop)
    start = dict(positions=state["pos"], hsize=state["hsize"], velocities=state["vel"], angular_velocities=state["angvel"])
    shear.ShearRun.create(p, os.path.join(OUT, f"run-{loop}"), log=open(os.devnull, "w"), start=start)
    O = shear.O
    O.run(warmup, True)
    engine = pendular.interaction_loop(O.engines)
    O.timingEnabled = True
    if loop == "fast":
        engine.timeFunctors = True
    for e in O.engines:
        e.execTime = 0
    t = time.time()
    O.run(steps, True)
    wall = time.time() - t
    O.timingEnabled = False
    engines = {(e.label or e.__class__.__name__): e.execTime * 1e-9 for e in O.engines}
    functors = dict(zip(("geometry", "physics", "law"), engine.functorTime)) if loop == "fast" else {}
    return wall, engines, functors, (engine.loopTime if loop == "fast" else None)


def main():
    N, steps = bench_law.env_int("PROFILE_N", 4000), bench_law.env_int("PROFILE_STEPS", 1000)
    state = bench_law.sheared_state(N, 2.0)
    os.makedirs(OUT, exist_ok=True)
    fast_wall, engines, functors, loop_time = timed_run(state, "fast", 100, steps)
    generic_wall, generic_engines, _, _ = timed_run(state, "generic", 100, steps)
    total = sum(engines.values())
    lines = [f"# Profile of a wet step: N = {N}, P* = 1, I = 0.1, {steps} steps, "
             f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'default')}", "",
             f"{fast_wall / steps * 1e3:.2f} ms per step, {fast_wall / steps / N * 1e6:.2f} us per grain-step "
             f"(generic loop: {generic_wall / steps * 1e3:.2f} ms).", "", "| part | share of the step | ms per step |",
             "|---|---|---|"]
    for name, t in sorted(engines.items(), key=lambda kv: -kv[1]):
        lines.append(f"| engine {name} | {100 * t / total:.1f}% | {t / steps * 1e3:.3f} |")
    for name, t in functors.items():
        lines.append(f"| - in the loop: {name} | {100 * t / total:.1f}% | {t / steps * 1e3:.3f} |")
    if loop_time:
        rest = loop_time - sum(functors.values())
        lines.append(f"| - in the loop: iteration, body look-up, timing itself | {100 * rest / total:.1f}% | "
                     f"{rest / steps * 1e3:.3f} |")
    loop_name = "PendularLoop"
    dispatch = generic_engines.get("InteractionLoop", 0) - engines.get(loop_name, 0)
    lines += ["", f"Dispatch (InteractionLoop minus PendularLoop over the same steps): {dispatch / steps * 1e3:+.3f} ms per "
              f"step ({100 * dispatch / total:+.1f}% of a step); the functor timing adds two clock reads per call to "
              f"the PendularLoop figures."]
    bench_law.publish(lines, os.path.join(OUT, "profile.md"))


if __name__ == "__main__":
    main()
