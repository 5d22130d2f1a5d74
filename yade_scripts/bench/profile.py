"""``make profile``: where a wet N = 4000 step goes (one thread). (Not named profile.py: that
name would shadow the standard library's profile module for scripts run from this folder.)

From the wet steady state at I = 0.1 (``bench.states``: P* = 1, the fast route), the run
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

from yade_scripts.bench import common, states

OUT = os.path.join("results", "profile")

# Part of a step -> pattern on "library symbol" of a sample; the first match wins.
PARTS = [
    ("lanes (persisting contacts' geometry and law, four at a time)", r"pendular::lanes::"),
    ("geometry (the table's, or Ig2_Sphere_Sphere_ScGeom and ScGeom.precompute)",
     r"pendular::(currentGeometry|pairGeometry)|Ig2_Sphere_Sphere_ScGeom|ScGeom::"),
    ("law (Law2 forces, bridge models)", r"Law2_ScGeom_CapillaryHertzPhys|pendular::"),
    ("physics (Ip2, an existing pair's check)", r"Ip2_FrictMat_FrictMat_CapillaryHertzPhys"),
    ("force accumulation (ForceContainer)", r"ForceContainer::|omp_get_thread_num"),
    ("table: rebuild after the collider, write-back at sync points",
     r"PendularLoop::(rebuild|writeBack|sync)|PendularSync"),
    ("loop: the pass over the pairs, distance checks, force sums, body gathering",
     r"PendularLoop::|InteractionLoop::|Body::byId|BodyContainer::|sp_counted_base|getClassIndex"),
    ("Newton (SphereNewtonIntegrator, NewtonIntegrator)", r"NewtonIntegrator"),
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


def function_name(symbol):
    """``symbol`` without its template arguments and parameter lists, what ``PARTS`` reads: an
    argument such as ``pendular::WetPairState`` in ``PendularLoop::step<...>`` must not make
    the pass a part of the law (it did until 2026-12-24: the pass's 30-50 % went to 'law')."""
    out, depth = [], 0
    for ch in symbol:
        if ch in "<(":
            depth += 1
        elif ch in ">)" and depth:
            depth -= 1
        elif not depth:
            out.append(ch)
    return "".join(out)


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
        key = f"{m.group(2)} {function_name(symbol_name(m.group(2), m.group(3), libraries or {}, cache))}"
        name = next((n for n, pattern in PARTS if re.search(pattern, key)), "other")
        shares[name] += float(m.group(1))
    return shares


def bandwidth(megabytes=256, repeat=3):
    """This machine's memory bandwidth for a copy (bytes read and written per second), best of ``repeat``."""
    import numpy as np
    a = np.ones(megabytes * 2**20 // 8)
    b = np.empty_like(a)
    best = min(_timed(lambda: np.copyto(b, a)) for _ in range(repeat))
    return 2 * a.nbytes / best


def _timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def clock_hz():
    """The clock /proc/cpuinfo gives (the first core's), Hz."""
    with open("/proc/cpuinfo") as fh:
        return 1e6 * next(float(line.split(":")[1]) for line in fh if line.startswith("cpu MHz"))


# Cycles per item of a step, from the operations of the code: a contact's geometry and law
# take about 200 floating-point operations (2 per cycle), 7 square roots and 8 divisions
# (about 5 cycles each); a bridge across a gap about 120 cycles; a potential pair's distance
# check about 10; a body's leap-frog (a sine, a cosine, 2 roots, 7 divisions, quaternions)
# about 150.
CYCLES = dict(contact=175, distant=120, potential=10, body=150)


def floor_lines(loop, N, pairs, contacts, distant, threads, ms):
    """The step's cost against an estimate of its compute and memory floors (one thread)."""
    real = contacts + distant
    bytes_ = pairs * loop.bytesPerPair + real * loop.stateBytes + N * (160 + 400 + 96 * threads)
    bw, hz = bandwidth(), clock_hz()
    memory = bytes_ / bw * 1e3
    compute = (contacts * CYCLES["contact"] + distant * CYCLES["distant"] + (pairs - real) * CYCLES["potential"]
               + N * CYCLES["body"]) / hz * 1e3
    return ["", "The step against its floors (estimates, one thread):", "", "| | per step |", "|---|---|",
            f"| measured | {ms:.3f} ms |",
            f"| memory: {bytes_ / 1e6:.2f} MB moved ({loop.bytesPerPair} B per pair of the table, {loop.stateBytes} B per "
            f"real pair's state written, about {560 + 96 * threads} B per body) at {bw / 1e9:.1f} GB/s (a numpy copy) | "
            f"{memory:.3f} ms |",
            f"| compute: {contacts} contacts x {CYCLES['contact']}, {distant} distant bridges x {CYCLES['distant']}, "
            f"{pairs - real} potential pairs x {CYCLES['potential']}, {N} bodies x {CYCLES['body']} cycles at "
            f"{hz / 1e9:.2f} GHz | {compute:.3f} ms |", "",
            f"The step costs {ms / max(memory, compute):.1f} times the larger floor."]


def main():
    N = common.env_int("PROFILE_N", 4000)
    warmup, steps = common.env_int("PROFILE_WARMUP", 300), common.env_int("PROFILE_STEPS", 2000)
    os.makedirs(OUT, exist_ok=True)
    from yade_scripts import shear
    states.start(N, True, 0.1, "fast", os.path.join(OUT, "run"))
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
    from yade import wrapper
    loop = next(e for e in O.engines if isinstance(e, wrapper.PendularLoop))
    contacts = sum(1 for i in O.interactions if i.isReal and i.phys.isContact)
    lines += floor_lines(loop, N, len(O.interactions), contacts, real - contacts, 1, wall / steps * 1e3)
    lines += ["", f"`perf report -i {data}` shows the symbols."]
    common.publish(lines, os.path.join(OUT, "profile.md"))


if __name__ == "__main__":
    main()
