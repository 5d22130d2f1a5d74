"""bench-lammps's hand-over to LAMMPS: wrapping the packing into the cell, reading LAMMPS's log."""
import numpy as np
import pytest

from yade_scripts.bench import lammps as bench_lammps

LOG = """run 50
Step c_virial[2] c_virial[4]
         0   1.0      -0.40
        50   0.9      -0.38
Loop time of 0.05 on 1 procs for 50 steps with 4 atoms
run 100
Step c_virial[2] c_virial[4]
        50   1.2      -0.50
       100   0.8      -0.30
Loop time of 0.25 on 1 procs for 100 steps with 4 atoms
Section |  min time  |  avg time  |  max time  |%varavg| %total
Pair    | 0.2        | 0.2        | 0.2        |   0.0 | 80.00
Neigh   | 0.03       | 0.03       | 0.03       |   0.0 | 12.00
Modify  | 0.02       | 0.02       | 0.02       |   0.0 |  8.00
"""


def test_wrapping_keeps_the_grains_images_and_the_streaming_profile():
    h = np.array([[10.0, 3.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 6.0]])
    L = np.zeros((3, 3))
    L[0, 1] = 0.01
    pos = np.array([[1.0, 1.0, 1.0], [12.0, -2.0, 7.0], [-4.0, 17.0, -1.0]])
    vel = pos @ L.T + 0.001  # the mean flow plus a small fluctuation
    state = dict(hsize=h, velgrad=L, pos=pos, vel=vel)
    new_pos, new_vel = bench_lammps.wrapped(state)
    frac = np.linalg.solve(h, new_pos.T).T
    assert ((frac >= 0) & (frac < 1)).all()
    assert np.allclose(np.linalg.solve(h, (pos - new_pos).T).T % 1, 0, atol=1e-12)  # whole cell vectors
    assert np.allclose(new_vel - new_pos @ L.T, 0.001)  # the same fluctuation about the flow


def test_the_timed_run_is_read_from_the_log():
    out = bench_lammps.parse_log(LOG, 100)
    assert out["steps_per_s"] == pytest.approx(400.0)
    assert out["shares"] == {"Pair": 80.0, "Neigh": 12.0, "Modify": 8.0}
    assert out["p22"] == pytest.approx(1.0)
    assert out["mu"] == pytest.approx(0.4)
    with pytest.raises(ValueError, match="no timed second run"):
        bench_lammps.parse_log(LOG, 200)


def test_same_mechanics_within_five_percent():
    ours = [dict(sigma22=1.00, mu=0.400, z=3.2, overlap=3e-4), dict(sigma22=0.98, mu=0.404, z=3.2, overlap=3e-4)]
    lmp = [dict(p22=1.02, mu=0.41, z=3.1, overlap=3.1e-4), dict(p22=1.00, mu=0.40, z=3.1, overlap=3.1e-4)]
    same = bench_lammps.same_mechanics(ours, lmp)
    assert "yes" in same and "sigma_22 0.980" in same  # 0.99 / 1.01
    # the LAMMPS p22 of about 0.6 against ours at 1: a different mechanics
    assert "NO" in bench_lammps.same_mechanics(ours, [dict(m, p22=0.6) for m in lmp])
    assert "NO" in bench_lammps.same_mechanics(ours, [dict(m, z=2.9) for m in lmp])  # 3.2/2.9: 10 % apart


def test_contacts_and_overlaps_are_read_from_the_pair_dump():
    dump = ("ITEM: TIMESTEP\n200\nITEM: NUMBER OF ENTRIES\n3\nITEM: BOX BOUNDS\n0 1\n0 1\n0 1\nITEM: ENTRIES c_pl\n"
            "0.999\n0.998\n1.05\nITEM: TIMESTEP\n250\nITEM: NUMBER OF ENTRIES\n1\nITEM: BOX BOUNDS\n0 1\n0 1\n0 1\n"
            "ITEM: ENTRIES c_pl\n0.996\n")
    out = bench_lammps.parse_pairs(dump, 4)
    assert out["z"] == pytest.approx((2 * 2 / 4 + 2 * 1 / 4) / 2)      # 2 then 1 contacts among 4 grains
    assert out["overlap"] == pytest.approx((0.0015 + 0.004) / 2)


def test_the_damping_that_matches_lammps_tsuji():
    # alpha(0) = 1.2728: zeta = 1.2728 sqrt(2/3) / 2; at e = 1 Tsuji's alpha is ~0 (no damping)
    assert bench_lammps.tsuji_damping_ratio(0.0) == pytest.approx(1.2728 * np.sqrt(2 / 3) / 2, rel=1e-12)
    assert abs(bench_lammps.tsuji_damping_ratio(1.0)) < 0.01
