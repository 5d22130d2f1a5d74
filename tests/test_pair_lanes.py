"""The lane kernel of ``make bench-lanes`` agrees bit for bit with the one-pair kernels.

Its speed-up is only worth reporting while the four-lane arithmetic is the one-pair
arithmetic: the tool exits 1 and says "NO" when any force, torque or pair state differs.
"""
import subprocess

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
