"""What the benchmarks share: their settings from the environment, their output folder, how
they publish a table, and the sheared dry state (cached) most of them start from."""
import os

import numpy as np

OUT = os.environ.get("BENCH_OUT", os.path.join("results", "bench-law"))  # every benchmark's folder
I = 0.1  # the inertial number the cached state is sheared at


def env_int(name, default):
    return int(os.environ.get(name, default))


def publish(lines, path):
    """Print a benchmark's table and write it to ``path`` (Markdown)."""
    text = "\n".join(lines)
    print(text)
    with open(path, "w") as fh:
        fh.write(text + "\n")


def sheared_state(N, strain):
    """Positions, velocities and cell of a dry packing sheared to ``strain`` (cached)."""
    path = os.path.join(OUT, f"state-N{N}-strain{strain:g}.npz")
    if os.path.exists(path):
        with np.load(path) as f:
            return {k: f[k] for k in f.files}
    from yade_scripts import shear
    from yade_scripts.core import runfolder
    from yade_scripts.core.params import ShearParams
    p = ShearParams(N=N, I=I, strain=strain, record_every=0.05, checkpoint_every=0)
    run = shear.ShearRun.create(p, os.path.join(OUT, f"prep-N{N}"))
    if run.run()["stopped"]:
        raise SystemExit("bench-law: the preparatory shear was interrupted; nothing cached")
    O = shear.O
    bodies = list(O.bodies)
    state = dict(pos=np.array([tuple(b.state.pos) for b in bodies]), vel=np.array([tuple(b.state.vel) for b in bodies]),
                 angvel=np.array([tuple(b.state.angVel) for b in bodies]),
                 hsize=runfolder.as_array(O.cell.hSize), velgrad=runfolder.as_array(O.cell.velGrad), dt=np.float64(O.dt))
    np.savez(path, **state)
    return state


def shear_run(state, out, **params):
    """A ShearRun (``ShearParams(**params)``, no checkpoints, endless) started from a cached
    ``sheared_state``, its folder ``out``, its log discarded."""
    from yade_scripts import shear
    from yade_scripts.core.params import ShearParams
    p = ShearParams(N=len(state["pos"]), strain=1e3, checkpoint_every=0, **params)
    start = dict(positions=state["pos"], hsize=state["hsize"], velocities=state["vel"], angular_velocities=state["angvel"],
                 velgrad=state["velgrad"])
    return shear.ShearRun.create(p, out, log=open(os.devnull, "w"), start=start)
