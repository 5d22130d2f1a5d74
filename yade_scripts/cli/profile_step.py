"""``make profile``: where a wet N = 4000 step goes (one thread). (Not named profile.py: that
name would shadow the standard library's profile module for scripts run from this folder.)

From the wet steady state at I = 0.1 (``bench_states``: P* = 1, the fast route), the run
goes on ``PROFILE_WARMUP`` = 300 steps, then
``PROFILE_STEPS`` = 2000 more under ``perf record`` (sampling this process only, so no
timer sits in the loop), with YADE's per-engine timing (``O.timingEnabled``) beside it.
The samples are sorted into the parts of a step by ``PARTS``. Writes
``results/profile/profile.md`` and keeps ``perf.data`` for ``perf report``. Needs
``perf`` (``make profile`` installs Debian's linux-perf into the YADE root).
"""
import os
import re
import signal
import subprocess
import time

from yade_scripts.cli import bench_law, bench_states

OUT = os.path.join("results", "profile")

# Part of a step -> pattern on "library symbol" of a sample; the first match wins.
PARTS = [
    ("geometry (Ig2_Sphere_Sphere_ScGeom, ScGeom.precompute)", r"Ig2_Sphere_Sphere_ScGeom|ScGeom::"),
    ("law (Law2 forces, bridge models)", r"Law2_ScGeom_CapillaryHertzPhys|pendular::"),
    ("physics (Ip2, an existing pair's check)", r"Ip2_FrictMat_FrictMat_CapillaryHertzPhys"),
    ("force accumulation (ForceContainer)", r"ForceContainer::|omp_get_thread_num"),
    ("loop: iteration, pair check, body look-up, per-body force sums, shared_ptr counts",
     r"PendularLoop::|InteractionLoop::|Body::byId|BodyContainer::|sp_counted_base|getClassIndex"),
    ("Newton (NewtonIntegrator)", r"NewtonIntegrator"),
    ("collider (InsertionSortCollider, bounds)", r"InsertionSortCollider|Bo1_|Aabb"),
    ("servo and its pair sums (SimpleShearServo)", r"SimpleShearServo|ServoSums|pairsums::"),
    ("finite-state guard", r"FiniteStateGuard"),
    ("recorder, measurements (ShearMeasurement)", r"ShearMeasurement|PartSums"),
    ("kernel", r"^\[kernel"),
    ("Python", r"^libpython|^python"),
    ("libm, libc, OpenMP runtime", r"^(libm|libc|libgomp|ld-linux)"),
]
SAMPLE = re.compile(r"^\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.*)$")


def loaded_libraries():
    """{file name: path} of the shared libraries this process has mapped."""
    with open("/proc/self/maps") as fh:
        paths = {line.split()[-1] for line in fh if ".so" in line and "/" in line}
    return {os.path.basename(path): path for path in paths}


def exported_symbols(path):
    """Sorted [(address, name)] of the dynamic symbols a library defines."""
    out = subprocess.run(["nm", "-D", "--defined-only", "-C", path], capture_output=True, text=True).stdout
    rows = [line.split(" ", 2) for line in out.splitlines()]
    return sorted((int(r[0], 16), r[2]) for r in rows if len(r) == 3)


def symbol_name(library, symbol, libraries, cache):
    """``symbol``, or for an address perf could not name (a local function, e.g. an OpenMP
    region) the exported symbol just before it."""
    if not re.fullmatch(r"0x[0-9a-f]+", symbol) or library not in libraries:
        return symbol
    if library not in cache:
        cache[library] = exported_symbols(libraries[library])
    before = [name for address, name in cache[library] if address <= int(symbol, 16)]
    return f"code after {before[-1]}" if before else symbol


def parts(report, libraries=None):
    """{part: percent} of ``perf report --sort dso,sym`` lines; unmatched ones go to 'other'.
    ``libraries`` ({file name: path}) lets unnamed addresses be placed by the symbol before them."""
    shares = {name: 0.0 for name, _ in PARTS}
    shares["other"] = 0.0
    cache = {}
    for line in report.splitlines():
        m = SAMPLE.match(line)
        if not m:
            continue
        key = f"{m.group(2)} {symbol_name(m.group(2), m.group(3), libraries or {}, cache)}"
        name = next((n for n, pattern in PARTS if re.search(pattern, key)), "other")
        shares[name] += float(m.group(1))
    return shares


def main():
    N = bench_law.env_int("PROFILE_N", 4000)
    warmup, steps = bench_law.env_int("PROFILE_WARMUP", 300), bench_law.env_int("PROFILE_STEPS", 2000)
    os.makedirs(OUT, exist_ok=True)
    from yade_scripts import shear
    bench_states.start(N, True, 0.1, "fast", os.path.join(OUT, "run"))
    O = shear.O
    O.run(warmup, True)
    data = os.path.join(OUT, "perf.data")
    perf = subprocess.Popen(["perf", "record", "-q", "-F", "1999", "-o", data, "-p", str(os.getpid())])
    time.sleep(1)  # perf attaches
    if perf.poll() is not None:
        raise SystemExit(f"perf record failed (exit {perf.returncode}); see its message above")
    O.timingEnabled = True
    for e in O.engines:
        e.execTime = 0
    t = time.time()
    O.run(steps, True)
    wall = time.time() - t
    perf.send_signal(signal.SIGINT)
    perf.wait()
    O.timingEnabled = False
    engines = {(e.label or e.__class__.__name__): e.execTime * 1e-9 for e in O.engines}
    report = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "dso,sym", "--stdio", "-q"],
                            check=True, capture_output=True, text=True).stdout
    real = sum(1 for i in O.interactions if i.isReal)
    total = sum(engines.values())
    lines = [f"# Profile of a wet step: N = {N}, P* = 1, I = 0.1, {steps} steps, one thread", "",
             f"{wall / steps * 1e3:.2f} ms per step, {wall / steps / N * 1e6:.2f} us per grain-step; "
             f"{len(O.interactions)} pairs, {real} of them real.", "",
             "Samples of `perf record` (the whole process during the timed steps):", "",
             "| part | share of the samples |", "|---|---|"]
    lines += [f"| {name} | {share:.1f}% |" for name, share in sorted(parts(report, loaded_libraries()).items(), key=lambda kv: -kv[1])]
    lines += ["", "YADE's engine timing (`O.timingEnabled`) over the same steps:", "", "| engine | share | ms per step |",
              "|---|---|---|"]
    lines += [f"| {name} | {100 * t / total:.1f}% | {t / steps * 1e3:.3f} |"
              for name, t in sorted(engines.items(), key=lambda kv: -kv[1])]
    lines += ["", f"`perf report -i {data}` shows the symbols."]
    bench_law.publish(lines, os.path.join(OUT, "profile.md"))


if __name__ == "__main__":
    main()
