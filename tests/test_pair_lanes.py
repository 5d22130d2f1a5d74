"""Four contacts per lane, bit for bit the one-pair route.

PendularLoop computes persisting contacts four at a time in AVX2 lanes (``PairLanes.hpp``)
where the CPU has AVX2; the sums stay in table order, so one thread gives the same numbers as
with ``lanes`` off, and so as the generic route (``test_pendular_loop``). The first build
summed a dot product as (x + y) + z where Eigen's unrolled sum halves, x + (y + z): 1 ulp in a
normal, 1e-10 in the forces after 1000 steps, which test_pendular_loop caught. Here: N = 64,
dry and wet, lanes on against off over 2000 steps in a one-thread child
(``tests/lanes_agreement.py``), and the kernel of ``make bench-lanes``, whose speed-up is only
worth reporting while its four-lane arithmetic is its one-pair arithmetic (the tool exits 1
and says "NO" when any force, torque or pair state differs).
"""
import json
import math
import os
import subprocess
import sys

import pytest

from yade_scripts.bench import lanes

pytestmark = pytest.mark.yade  # the root's g++


def test_lanes_agree_bit_for_bit_with_one_pair_at_a_time(tmp_path):
    built = lanes.build(str(tmp_path))
    assert "base" in built and ("avx2" in built) == lanes.has_avx2()
    for name, path in built.items():
        done = subprocess.run([path, "300", "1200", "1"], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, (name, done.stdout, done.stderr)
        assert "agree bit for bit: yes" in done.stdout, (name, done.stdout)
        # the synthetic pairs keep a mix: some slide this step (the Coulomb selection is exercised)
        sliding = float(done.stdout.split("touching pairs (")[1].split("%")[0])
        assert 5 < sliding < 60, done.stdout


def test_the_tool_refuses_a_pair_count_it_cannot_split_in_fours(tmp_path):
    path = lanes.build(str(tmp_path))["base"]
    done = subprocess.run([path, "300", "1202", "1"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "multiple of 4" in done.stderr


@pytest.mark.slow
@pytest.mark.parametrize("p_star", [math.inf, 1.0], ids=["dry", "wet"])
def test_the_lanes_give_the_one_pair_route_bit_for_bit(cache, tmp_path, p_star):
    done = subprocess.run([sys.executable, "-m", "tests.lanes_agreement", cache, str(tmp_path), repr(p_star), "2000"], check=True,
                          capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["available"] == lanes.has_avx2()
    if r["available"]:
        assert r["in_lanes"][0] > 40 and r["in_lanes"][1] == 0, r  # most of N = 64's ~110-130 contacts, none with lanes off
    else:
        assert r["in_lanes"] == [0, 0], r
    assert r["pos"] == 0 and r["force"] == 0, r
