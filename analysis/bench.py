"""``make bench-analysis``: the cost of the per-snapshot measurements at the study's largest
size (8000 grains, ~6 pairs per grain), on synthetic snapshots, so that a report over many
snapshots can be planned. Prints seconds per snapshot for each measurement."""
import time

import numpy as np
import pandas as pd

from . import clusters, profiles, report, stress, structure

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


if __name__ == "__main__":
    main()
