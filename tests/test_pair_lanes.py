"""Four contacts per lane, bit for bit the one-pair route.

PendularLoop computes persisting contacts four at a time in AVX2 lanes (``PairLanes.hpp``)
where the CPU has AVX2; the sums stay in table order, so one thread gives the same numbers as
with ``lanes`` off, and so as the generic route (``test_pendular_loop``). The first build
summed a dot product as (x + y) + z where Eigen's unrolled sum halves, x + (y + z): 1 ulp in a
normal, 1e-10 in the forces after 1000 steps, which test_pendular_loop caught (and this
test's scenario, run by hand then, showed from the second step on). Here: N = 64, dry and
wet, lanes on against off over 2000 steps in a one-thread child (``tests/lanes_agreement.py``).
"""
import json
import math
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.yade


def cpu_has_avx2():
    with open("/proc/cpuinfo") as f:
        return any(line.startswith("flags") and " avx2" in line for line in f)


@pytest.mark.slow
@pytest.mark.parametrize("p_star", [math.inf, 1.0], ids=["dry", "wet"])
def test_the_lanes_give_the_one_pair_route_bit_for_bit(cache, tmp_path, p_star):
    done = subprocess.run([sys.executable, "-m", "tests.lanes_agreement", cache, str(tmp_path), repr(p_star), "2000"], check=True,
                          capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["available"] == cpu_has_avx2()
    if r["available"]:
        assert r["in_lanes"][0] > 40 and r["in_lanes"][1] == 0, r  # most of N = 64's ~110-130 contacts, none with lanes off
    else:
        assert r["in_lanes"] == [0, 0], r
    assert r["pos"] == 0 and r["force"] == 0, r
