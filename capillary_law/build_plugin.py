"""Build the capillary-law plugin against the installed yade-double and lay out a
shadow YADE prefix that loads it (run by capillary_law/yade-env, inside the YADE
environment).

The compile-time defines are derived from ``yade.config.features`` because class
layouts (Scene, Body, ForceContainer, ...) depend on them. The prefix
``capillary_law/build/prefix`` mirrors YADE's libDir with symlinks plus the plugin,
so that ``YADE_PREFIX`` pointing there loads it without touching the system.
"""
import fcntl
import hashlib
import importlib.util
import os
import shlex
import subprocess
import sys
import sysconfig

import safe_launchers

HERE = os.path.dirname(os.path.abspath(__file__))
# Every source and header in src/: a header missing from the fingerprint would not rebuild
# the plugin when it changes (the hand-kept list had missed PendularLoop.hpp).
SOURCES = sorted(f for f in os.listdir(os.path.join(HERE, "src")) if f.endswith(".cpp"))
HEADERS = sorted(f for f in os.listdir(os.path.join(HERE, "src")) if f.endswith((".hpp", ".def")))
LIBNAME = "libPendularCapillary.so"
SYSTEM_LIBDIR = "/usr/lib/x86_64-linux-gnu/yade-double"

# YADE's CMakeLists.txt: feature name -> preprocessor defines it adds. MASK_ARBITRARY is
# left out on purpose: its mask size (a Body layout) is a build option that
# yade.config does not record, so such a YADE is refused rather than guessed at.
FEATURE_DEFINES = {
    "LOGGER": ["YADE_BOOST_LOG", "BOOST_LOG_DYN_LINK"],
    "USEFUL_ERRORS": [],
    "COMPLEX_MP": ["YADE_COMPLEX_MP"],
    "MPFR": ["YADE_MPFR"],
    "MPC": [],
    "VTK": ["YADE_VTK"],
    "OPENMP": ["YADE_OPENMP"],
    "GTS": ["YADE_GTS"],
    "QT5": ["YADE_OPENGL", "YADE_QT5", "QT_NO_KEYWORDS"],
    "MPI": ["YADE_MPI"],
    "LS_DEM": ["YADE_LS_DEM"],
    "FEMLIKE": ["YADE_FEM"],
    "GL2PS": ["YADE_GL2PS"],
    "LBMFLOW": ["LBM_ENGINE"],
    "POTENTIAL_PARTICLES": ["YADE_POTENTIAL_PARTICLES"],
    "POTENTIAL_BLOCKS": ["YADE_POTENTIAL_BLOCKS"],
    "CGAL": ["YADE_CGAL", "CGAL_DISABLE_ROUNDING_MATH_CHECK"],
    "SPH": ["YADE_SPH"],
    "DEFORM": ["YADE_DEFORM"],
    "LIQMIGRATION": ["YADE_LIQMIGRATION"],
    "PROFILING": ["USE_TIMING_DELTAS", "ISC_TIMING"],
    "THERMAL": ["THERMAL"],
    "PARTIALSAT": ["PARTIALSAT"],
    "FAST_NATIVE": [],
    "VECTORIZE": [],
    "ASAN": [],
    "PFVFLOW": ["FLOW_ENGINE"],
    "LINSOLV": ["LINSOLV"],
    "TWOPHASEFLOW": ["TWOPHASEFLOW"],
}


def load_config(libdir=SYSTEM_LIBDIR):
    """YADE's config module, read without importing (and booting) the yade package."""
    spec = importlib.util.spec_from_file_location("yade_config", os.path.join(libdir, "py", "yade", "config.py"))
    cfg = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cfg)
    return cfg


def defines(cfg):
    unknown = [f for f in cfg.features if f not in FEATURE_DEFINES]
    if unknown:
        raise SystemExit(f"build_plugin: YADE feature(s) {unknown} have no known defines; extend FEATURE_DEFINES")
    out = [d for f in cfg.features for d in FEATURE_DEFINES[f]]
    out += [f"YADE_REAL_BIT={cfg.highPrecisionBits}", f"YADE_REAL_DEC={cfg.highPrecisionDecimalPlaces}", "MAX_LOG_LEVEL=5"]
    if "VECTORIZE" not in cfg.features:  # Eigen alignment changes State/Se3r layouts
        out += ["EIGEN_DONT_VECTORIZE", "EIGEN_DONT_ALIGN", "EIGEN_DISABLE_UNALIGNED_ARRAY_ASSERT"]
    if not cfg.highPrecisionMpmath:
        out.append("YADE_DISABLE_REAL_MULTI_HP")
    return out


def mpi_includes():
    try:
        return subprocess.run(["mpicxx", "--showme:incdirs"], capture_output=True, text=True, check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        return []


def compile_commands(cfg, source_root, build, out):
    """One compile command per source (run in parallel: YADE's headers are slow) and the link."""
    incs = [source_root, "/usr/include/eigen3", sysconfig.get_paths()["include"], HERE + "/src"]
    if "MPI" in cfg.features:
        incs += mpi_includes()
    flags = ["-std=c++17", "-O3", "-fno-semantic-interposition", "-fno-math-errno", "-fPIC", "-fopenmp", "-Wall", "-Wextra", "-Wno-unused-parameter"]
    flags += ["-D" + d for d in defines(cfg)] + ["-I" + i for i in incs]
    objects = [os.path.join(build, os.path.splitext(s)[0] + ".o") for s in SOURCES]
    compiles = [["g++", *flags, "-c", os.path.join(HERE, "src", s), "-o", o] for s, o in zip(SOURCES, objects)]
    link = ["g++", "-shared", "-fopenmp", *objects, "-o", out]
    return compiles, link


def fingerprint(cmds, sources=None):
    """Hash of the commands, the ``sources`` (default all) and every header."""
    h = hashlib.sha256(repr(cmds).encode())
    for f in (SOURCES if sources is None else sources) + HEADERS:
        with open(os.path.join(HERE, "src", f), "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()


def stale(command, source, obj):
    """Whether ``obj`` must be compiled again: its stamp (command, source, headers) differs."""
    stamp = obj + ".stamp"
    return not (os.path.exists(obj) and os.path.exists(stamp) and open(stamp).read() == fingerprint([command], [source]))


def shadow_prefix(build, libdir):
    """build/prefix/lib/x86_64-linux-gnu/yade-double: YADE's libDir entries + the plugin;
    build/prefix/bin: YADE's launchers patched to open no network server
    (``safe_launchers``; yade-batch starts ``$YADE_PREFIX/bin/yade-double``)."""
    try:
        safe_launchers.write_launchers(os.path.join(build, "prefix", "bin"))
    except safe_launchers.LauncherMismatch as e:
        raise SystemExit(f"build_plugin: {e}")
    rel = os.path.relpath(libdir, "/usr")
    target = os.path.join(build, "prefix", rel)
    os.makedirs(target, exist_ok=True)
    for name in os.listdir(libdir):
        link = os.path.join(target, name)
        if not os.path.lexists(link):
            os.symlink(os.path.join(libdir, name), link)
    plugin = os.path.join(target, LIBNAME)
    if not os.path.lexists(plugin):
        os.symlink(os.path.join(build, LIBNAME), plugin)


COMPILE_MEMORY = 3.5e9  # bytes one compile of a source against YADE's headers takes at its peak (3.3 GB measured)


def compile_jobs():
    """Compiles at once: one per core, as many as the available memory holds
    (``WETGRAN_BUILD_JOBS`` overrides). All seven at once took 21 of 24 GB on a 2-core
    machine, for no gain in time over two."""
    if os.environ.get("WETGRAN_BUILD_JOBS"):
        return max(1, int(os.environ["WETGRAN_BUILD_JOBS"]))
    available = None
    with open("/proc/meminfo") as fh:
        for line in fh:
            if line.startswith("MemAvailable:"):
                available = int(line.split()[1]) * 1024
    by_memory = int(available // COMPILE_MEMORY) if available else 1
    return max(1, min(len(os.sched_getaffinity(0)), by_memory))


def main():
    source_root = os.environ.get("WETGRAN_YADE_SOURCE")
    if not source_root or not os.path.isfile(os.path.join(source_root, "core", "Scene.hpp")):
        raise SystemExit(f"build_plugin: YADE sources not found at WETGRAN_YADE_SOURCE={source_root!r}; run through capillary_law/yade-env")
    cfg = load_config()
    build = os.path.join(HERE, "build")
    os.makedirs(build, exist_ok=True)
    out = os.path.join(build, LIBNAME)
    # Concurrent jobs (batch runs, parallel tests) share the build folder: one compiles.
    lock = open(os.path.join(build, "lock"), "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
    compiles, link = compile_commands(cfg, source_root, build, out + ".tmp")
    stamp = os.path.join(build, "stamp")
    fp = fingerprint(compiles + [link])
    if not (os.path.exists(out) and os.path.exists(stamp) and open(stamp).read() == fp):
        print("build_plugin: compiling", LIBNAME, file=sys.stderr)
        # Only the objects whose source or headers changed (a stamp per object).
        todo = [(c, s) for c, s in zip(compiles, SOURCES) if stale(c, s, c[-1])]
        width = compile_jobs()
        for start in range(0, len(todo), width):
            batch = todo[start:start + width]
            jobs = [subprocess.Popen(c) for c, _ in batch]
            for (c, s), j in zip(batch, jobs):
                if j.wait():
                    raise SystemExit(f"build_plugin: compilation failed:\n{shlex.join(c)}")
                with open(c[-1] + ".stamp", "w") as fh:
                    fh.write(fingerprint([c], [s]))
        if subprocess.run(link).returncode:
            raise SystemExit(f"build_plugin: link failed:\n{shlex.join(link)}")
        os.replace(out + ".tmp", out)  # atomic: a running YADE never sees a half-written library
        with open(stamp, "w") as fh:
            fh.write(fp)
    shadow_prefix(build, SYSTEM_LIBDIR)


if __name__ == "__main__":
    main()
