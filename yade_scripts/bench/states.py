"""The steady states the speed benchmarks start from, each a run folder with its checkpoint:
the whole scene, pairs with their tangential forces and bridges included.

- I = 0.1, dry and wet (P* = 1, V = 1e-3 a^3): sheared from the dense packing to strain 2;
- I = 1e-3: continued down from the I = 0.1 state, 0.2 strain at I = 0.01, then 0.05 at 1e-3.

Prepared once per N in ``results/bench-states/`` (``BENCH_STATES``), each in its own process
on ``BENCH_PREP_THREADS`` OpenMP threads (default 1: a benchmark's preparation takes no core
that is not idle), which it says. ``start`` gives a case its own copy of a state, on the fast
route or the generic one (InteractionLoop and NewtonIntegrator, the same functors).
"""
import dataclasses
import math
import os
import shutil
import subprocess
import sys

OUT = os.environ.get("BENCH_STATES", os.path.join("results", "bench-states"))
PREP_THREADS = int(os.environ.get("BENCH_PREP_THREADS", "1"))
STEADY_STRAIN, DOWN = 2.0, ((0.01, 0.2), (1e-3, 0.05))  # (I, strain) of the continuation down to 1e-3


def folder(N, wet, I):
    return os.path.join(OUT, f"N{N}-{'wet' if wet else 'dry'}-I{I:g}")


def ensure(N, wet, I):
    """The state's folder, prepared first (in a child process) if missing."""
    path = folder(N, wet, I)
    if not os.path.exists(os.path.join(path, "checkpoint.json")):
        print(f"bench-states: preparing {os.path.basename(path)} on {PREP_THREADS} thread(s)", file=sys.stderr, flush=True)
        subprocess.run([sys.executable, "-m", "yade_scripts.bench.states", str(N), str(int(wet)), repr(I)], check=True,
                       env=dict(os.environ, OMP_NUM_THREADS=str(PREP_THREADS)))
    return path


def prepare(N, wet, I):
    from yade_scripts.core.params import ShearParams
    from yade_scripts.shear import ShearRun
    path = folder(N, wet, I)
    log = open(os.devnull, "w")
    if I == 0.1:
        p = ShearParams(N=N, I=0.1, P_star=1.0 if wet else math.inf, strain=STEADY_STRAIN, record_every=0.05,
                        checkpoint_every=STEADY_STRAIN)
        ShearRun.create(p, path, log=log).run()
        return
    shutil.rmtree(path, ignore_errors=True)
    shutil.copytree(ensure(N, wet, 0.1), path)
    run = ShearRun.resume(path, log=log)
    for i, strain in DOWN:
        run.set_inertial_number(i)
        run.params = dataclasses.replace(run.params, strain=run.servo.strain + strain)
        run.run()
    run.checkpoint()


def start(N, wet, I, loop, scratch):
    """A ShearRun resumed from a copy (in ``scratch``) of the state, on ``loop`` (fast or generic)."""
    from yade_scripts.shear import ShearRun
    source = ensure(N, wet, I)
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    for name in ("params.json", "timeseries.csv", "checkpoint.json", "checkpoint.yade.gz"):
        shutil.copyfile(os.path.join(source, name), os.path.join(scratch, name))
    run = ShearRun.resume(scratch, log=open(os.devnull, "w"))
    if loop == "generic":
        generic_route()
    return run


def generic_route():
    """The scene's engines with YADE's InteractionLoop and NewtonIntegrator in place of
    PendularLoop, SphereNewtonIntegrator and PendularSync (the objects are current: loaded)."""
    from yade import wrapper
    from yade_scripts import pendular, shear
    O = shear.O
    ig2, ip2, law = pendular.functors(pendular.interaction_loop(O.engines))
    engines = []
    for e in O.engines:
        if isinstance(e, wrapper.PendularLoop):
            engines.append(wrapper.InteractionLoop([ig2], [ip2], [law]))
        elif isinstance(e, wrapper.SphereNewtonIntegrator):
            newton = wrapper.NewtonIntegrator(damping=e.damping, label=e.label)
            newton.prevVelGrad = e.prevVelGrad
            engines.append(newton)
        elif not isinstance(e, wrapper.PendularSync):
            engines.append(e)
    O.engines = engines


if __name__ == "__main__":
    prepare(int(sys.argv[1]), bool(int(sys.argv[2])), float(sys.argv[3]))
