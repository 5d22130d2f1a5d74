"""``make bench-lanes``: would four pairs per lane pay? (issue 32)

Builds ``capillary_law/tools/pair_lanes.cpp`` twice, for x86-64's baseline (SSE2) and, where
the CPU has it, with AVX2 (no FMA: a contracted multiply-add rounds once where the plugin
rounds twice, and the numbers would change), and runs each on one thread: the geometry and
law of touching pairs one at a time with the plugin's branches, with selections instead,
and four at a time. The tool checks that the three agree bit for bit and prints ns per
pair and the ratios (median and range over interleaved rounds).
"""
import os
import subprocess
import sys

TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "capillary_law", "tools")
SOURCE = os.path.join(TOOLS, "pair_lanes.cpp")
FLAGS = ["-std=c++17", "-O3", "-fno-math-errno", "-ffp-contract=off", "-Wno-psabi"]  # the plugin's, contraction off; v4d crosses no library
VARIANTS = {"base": [], "avx2": ["-mavx2", "-mno-fma"]}


def has_avx2():
    """Whether this CPU runs AVX2 (``/proc/cpuinfo``'s flags)."""
    try:
        with open("/proc/cpuinfo") as f:
            return any(line.startswith("flags") and " avx2" in line for line in f)
    except OSError:
        return False


def build(folder=TOOLS):
    """The tool's variants this CPU runs, built into ``folder``: {name: path}."""
    built = {}
    for name, extra in VARIANTS.items():
        if name == "avx2" and not has_avx2():
            continue
        path = os.path.join(folder, f"pair_lanes_{name}")
        subprocess.run(["g++", *FLAGS, *extra, "-o", path, SOURCE], check=True)
        built[name] = path
    return built


def main(argv=None):
    args = [str(a) for a in (argv if argv is not None else sys.argv[1:])]  # bodies, pairs, rounds
    built = build()
    if "avx2" not in built:
        print("bench-lanes: this CPU has no AVX2; the baseline build only")
    rc = 0
    for path in built.values():
        rc |= subprocess.run([path, *args], env=dict(os.environ, OMP_NUM_THREADS="1")).returncode
    return rc


if __name__ == "__main__":
    sys.exit(main())
