"""``make bench-analysis``: the cost of the per-snapshot measurements at the study's largest
size (8000 grains, ~6 pairs per grain), on synthetic snapshots, so that a report over many
snapshots can be planned. Prints seconds per snapshot for each measurement, then the time
of the whole run report on a synthetic 100-snapshot run stored in the current format
(HDF5 snapshots) and in the previous one (CSV snapshots), measured in alternation."""
import os
import shutil
import sys
import time

import numpy as np
import pandas as pd

from yade_scripts.core import runfolder
from yade_scripts.core.params import ShearParams

from . import clusters, profiles, report, stress, structure

OUT = os.path.join("results", "bench-analysis")

N_GRAINS = 8000
PAIRS_PER_GRAIN = 3.0  # z = 6


def synthetic_snapshot(rng, n=N_GRAINS):
    """Grains at Phi ~ 0.57 in a cubic cell and random pairs with forces and bridge ages."""
    side = (n * np.pi / 6 / 0.57) ** (1 / 3)
    pos = rng.uniform(0, side, (n, 3))
    m = int(PAIRS_PER_GRAIN * n)
    i, j = rng.integers(0, n, m), rng.integers(0, n, m)
    b = rng.normal(size=(m, 3))
    b /= np.linalg.norm(b, axis=1)[:, None]
    pairs = pd.DataFrame(dict(id1=i, id2=j, bx=b[:, 0], by=b[:, 1], bz=b[:, 2], gap=rng.uniform(-1e-3, 0.05, m),
                              f_elastic=rng.exponential(1, m), f_viscous=0.0, f_cap=-1.0, ft_x=0.0, ft_y=0.0,
                              ft_z=0.0, is_contact=rng.integers(0, 2, m), bridge=1,
                              bridge_age=rng.exponential(1, m)))
    return pos, np.diag([side] * 3), pairs


def synthetic_run(path, version, frames=100, n=N_GRAINS, seed=1):
    """A run folder of ``frames`` snapshots of ``n`` grains (format ``version``: 2 HDF5, 1 CSV)
    with a steady time series, for timing the report."""
    rng = np.random.default_rng(seed)
    shutil.rmtree(path, ignore_errors=True)
    folder = runfolder.RunFolder(path)
    record = dict(ShearParams(N=n, P_star=1.0, strain=10.0).to_record(), averaging_start=5.0, rupture_distance=0.1)
    folder.start(record)
    if version == 1:
        runfolder.write_json(folder.file(runfolder.PARAMS), record)  # no format_version
    rows = 1000
    ts = {c: rng.normal(0.0, 0.01, rows) for c in runfolder.TS_COLUMNS}
    ts.update(iter=np.arange(rows) * 100, strain=np.linspace(0, 10, rows), time=np.arange(rows) * 1.0,
              wall=np.arange(rows) * 0.1, cpu=np.arange(rows) * 0.1, Phi=0.55 + ts["Phi"], s22=1 + ts["s22"],
              s12=-0.6 + ts["s12"], z_c=4.3 + ts["z_c"], z_d=1.8 + ts["z_d"], Delta=0.03 + ts["Delta"])
    runfolder.write_csv(folder.file(runfolder.TIMESERIES), pd.DataFrame(ts)[list(runfolder.TS_COLUMNS)])
    pos, h, pairs = synthetic_snapshot(rng, n)
    pairs = pairs.drop(columns="bridge_age").assign(nx=pairs.bx, ny=pairs.by, nz=pairs.bz, contact_start=0.0,
                                                    bridge_start=0.0)
    grains = pd.DataFrame(dict(id=np.arange(n), x=pos[:, 0], y=pos[:, 1], z=pos[:, 2], vx=0.0, vy=0.0, vz=0.0))
    if version == 1:
        os.makedirs(folder.file(runfolder.V1_SNAPSHOTS))
    index = []
    for k in range(frames):
        frame = dict(iter=100 * (500 + 5 * k), time=500.0 + 5 * k, strain=5.0 + 0.05 * k, shear_rate=0.01,
                     **{f"h{i}{j}": h[i, j] for i in range(3) for j in range(3)})
        if version == 1:
            d = folder.file(runfolder.V1_SNAPSHOTS)
            runfolder.write_csv(os.path.join(d, f"grains-{frame['iter']}.csv"), grains)
            runfolder.write_csv(os.path.join(d, f"pairs-{frame['iter']}.csv"), pairs[list(runfolder.PAIR_COLUMNS)])
            index.append(frame)
        else:
            folder.snapshots.append(frame, grains, pairs)
    folder.snapshots.close()
    if version == 1:
        runfolder.write_csv(os.path.join(folder.file(runfolder.V1_SNAPSHOTS), "index.csv"), pd.DataFrame(index))
    return path


def report_timing(rounds=2, frames=100):
    """Seconds of ``report.run_report`` on the synthetic run in each format, alternated."""
    paths = {v: synthetic_run(os.path.join(OUT, f"run-v{v}"), v, frames) for v in (2, 1)}
    times = {v: [] for v in paths}
    for _ in range(rounds):
        for v, path in paths.items():
            t0 = time.perf_counter()
            report.run_report(path)
            times[v].append(time.perf_counter() - t0)
    return times


def _time(fn, repeat):
    t0 = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - t0) / repeat


def main():
    rng = np.random.default_rng(0)
    pos, h, pairs = synthetic_snapshot(rng)
    vol = abs(np.linalg.det(h))
    cases = [
        ("cluster curve, 26 thresholds (union-find)",
         lambda: clusters.size_against_age(pairs.id1, pairs.id2, pairs.bridge_age, N_GRAINS, report.CLUSTER_THRESHOLDS), 5),
        ("cluster sizes at one threshold (scipy)", lambda: clusters.cluster_sizes(pairs.id1, pairs.id2, N_GRAINS), 20),
        ("stress partitions (Eq. 7, 13, 14)", lambda: stress.pair_stresses(pairs, vol), 20),
        ("pressure check (Eq. 12)", lambda: stress.pressure_check(pairs, N_GRAINS, vol, 1.0), 20),
        ("fabric of contacts and bridges", lambda: structure.pair_fabrics(pairs), 20),
        ("solid-fraction profile, 100 slices", lambda: profiles.solid_fraction_profile(pos[:, 1], 0.5, h[1, 1],
                                                                                        h[0, 0] * h[2, 2]), 5),
        ("neighbour gaps <= 0.2 a for z(h) (k-d tree)", lambda: structure.neighbour_gaps(pos, h, 1.0, 0.2), 1),
    ]
    print(f"{'measurement':45s} {'s / snapshot':>12s}   (N = {N_GRAINS}, {len(pairs)} pairs)")
    for name, fn, repeat in cases:
        print(f"{name:45s} {_time(fn, repeat):12.4f}")
    if "--no-report" not in sys.argv:
        times = report_timing()
        print(f"\nrun report of a {100}-snapshot N = {N_GRAINS} run (s, rounds alternated):")
        for v, label in ((2, "format 2, HDF5 snapshots"), (1, "format 1, CSV snapshots")):
            print(f"  {label:28s} " + "  ".join(f"{t:7.1f}" for t in times[v]))


if __name__ == "__main__":
    main()
