"""Build the capillary-law plugin against an installed YADE and lay out a shadow YADE
prefix that loads it (run by capillary_law/yade-env, inside the YADE environment).

``python3 capillary_law/build_plugin.py [--yade-prefix PREFIX] [--yade-source DIR]``: the
YADE under PREFIX (default ``/usr``, Debian's ``yade``; or ``WETGRAN_YADE_PREFIX``), whose
library folder (``lib/x86_64-linux-gnu/yade-double``, or a source build's ``lib/yade*``)
holds ``py/yade/config.py``, built against the source tree DIR of the *same* version
(``WETGRAN_YADE_SOURCE``; its ``RELEASE`` file is checked against ``yade.config.version``).

The compile-time defines are derived from ``yade.config.features`` because class
layouts (Scene, Body, ForceContainer, ...) depend on them. The prefix
``capillary_law/build/prefix`` mirrors YADE's libDir with symlinks plus the plugin,
so that ``YADE_PREFIX`` pointing there loads it without touching the system.
"""
import argparse
import fcntl
import glob
import hashlib
import importlib.util
import os
import shlex
import subprocess
import sys
import sysconfig
from typing import NamedTuple

import safe_launchers

HERE = os.path.dirname(os.path.abspath(__file__))
# Every source and header in src/: a header missing from the fingerprint would not rebuild
# the plugin when it changes (the hand-kept list had missed PendularLoop.hpp).
SOURCES = sorted(f for f in os.listdir(os.path.join(HERE, "src")) if f.endswith(".cpp"))
HEADERS = sorted(f for f in os.listdir(os.path.join(HERE, "src")) if f.endswith((".hpp", ".def")))
LIBNAME = "libPendularCapillary.so"
SYSTEM_PREFIX = "/usr"
# where a YADE's library folder lies under its prefix: Debian's, then a source build's (CMake's
# LIBRARY_OUTPUT_PATH lib/yade${SUFFIX}, the launcher bin/yade${SUFFIX})
LIBDIR_PATTERNS = ("lib/x86_64-linux-gnu/yade-double", "lib/yade*", "lib64/yade*", "lib/x86_64-linux-gnu/yade*")


class Yade(NamedTuple):
    """An installed YADE: its prefix, library folder and launchers (main and batch)."""
    prefix: str
    libdir: str
    launchers: dict  # safe_launchers role ("main", "batch") -> path of that launcher

    @property
    def python(self):
        """The folder of its Python package (``yade/``)."""
        return os.path.join(self.libdir, "py")


def find_yade(prefix=SYSTEM_PREFIX):
    """The ``Yade`` under ``prefix``: the first library folder of ``LIBDIR_PATTERNS`` that
    holds ``py/yade/config.py``, and the launchers named by its suffix; SystemExit naming
    what is missing."""
    for pattern in LIBDIR_PATTERNS:
        for libdir in sorted(glob.glob(os.path.join(prefix, pattern))):
            if os.path.isfile(os.path.join(libdir, "py", "yade", "config.py")):
                suffix = os.path.basename(libdir)[len("yade"):]
                launchers = {role: os.path.join(prefix, "bin", name.format(suffix))
                             for role, name in (("main", "yade{}"), ("batch", "yade{}-batch"))}
                missing = [p for p in launchers.values() if not os.path.isfile(p)]
                if missing:
                    raise SystemExit(f"build_plugin: YADE's library folder {libdir} has no launcher {missing[0]}")
                return Yade(prefix, libdir, launchers)
    raise SystemExit(f"build_plugin: no YADE under {prefix!r}: none of {', '.join(LIBDIR_PATTERNS)} holds "
                     "py/yade/config.py (give the prefix YADE was installed to, e.g. CMake's CMAKE_INSTALL_PREFIX)")


def source_version(source_root):
    """The version of a YADE source tree (its ``RELEASE`` file), or None."""
    path = os.path.join(source_root, "RELEASE")
    return open(path).read().strip() if os.path.isfile(path) else None


def check_source(source_root, cfg):
    """SystemExit unless ``source_root`` is a YADE source tree of ``cfg.version``: headers of
    another version give another class layout, which compiles and then crashes."""
    if not source_root or not os.path.isfile(os.path.join(source_root, "core", "Scene.hpp")):
        raise SystemExit(f"build_plugin: YADE sources not found at {source_root!r} (no core/Scene.hpp): give "
                         f"--yade-source, a source tree of YADE {cfg.version}, or run through capillary_law/yade-env")
    found = source_version(source_root)
    if found != cfg.version:
        raise SystemExit(f"build_plugin: the source tree {source_root} is YADE {found or '(no RELEASE file)'}, "
                         f"the installed YADE is {cfg.version}: give the sources of {cfg.version}")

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


def load_config(libdir):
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


def eigen_include(yade):
    """Eigen's headers: the prefix's own, else the system's."""
    own = os.path.join(yade.prefix, "include", "eigen3")
    return own if os.path.isdir(own) else "/usr/include/eigen3"


def compile_commands(cfg, source_root, build, out, eigen="/usr/include/eigen3"):
    """One compile command per source (run in parallel: YADE's headers are slow) and the link."""
    incs = [source_root, eigen, sysconfig.get_paths()["include"], HERE + "/src"]
    if "MPI" in cfg.features:
        incs += mpi_includes()
    flags = ["-std=c++17", "-O3", "-fno-semantic-interposition", "-fno-math-errno", "-fPIC", "-fopenmp", "-Wall", "-Wextra", "-Wno-unused-parameter"]
    flags += ["-D" + d for d in defines(cfg)] + ["-I" + i for i in incs]
    objects = [os.path.join(build, os.path.splitext(s)[0] + ".o") for s in SOURCES]
    compiles = [["g++", *flags, "-c", os.path.join(HERE, "src", s), "-o", o] for s, o in zip(SOURCES, objects)]
    link = ["g++", "-shared", "-fopenmp", *objects, "-o", out]
    return compiles, link


def fingerprint(cmds, sources=None):
    """Hash of the commands, the ``sources`` (default all) and every header. The commands
    are hashed with this folder's path left out, so that a copy of the checkout with its
    build (a container image, the rootless test) finds its plugin up to date."""
    h = hashlib.sha256(repr(cmds).replace(HERE, "<capillary_law>").encode())
    for f in (SOURCES if sources is None else sources) + HEADERS:
        with open(os.path.join(HERE, "src", f), "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()


def stale(command, source, obj):
    """Whether ``obj`` must be compiled again: its stamp (command, source, headers) differs."""
    stamp = obj + ".stamp"
    return not (os.path.exists(obj) and os.path.exists(stamp) and open(stamp).read() == fingerprint([command], [source]))


def shadow_prefix(build, yade):
    """build/prefix/<libdir under the prefix>: YADE's libDir entries + the plugin;
    build/prefix/bin: YADE's launchers patched to open no network server
    (``safe_launchers``; yade-batch starts ``$YADE_PREFIX/bin/<its launcher>``). Links
    left by another YADE are replaced."""
    try:
        safe_launchers.write_launchers(os.path.join(build, "prefix", "bin"), yade.launchers)
    except safe_launchers.LauncherMismatch as e:
        raise SystemExit(f"build_plugin: {e}")
    target = os.path.join(build, "prefix", os.path.relpath(yade.libdir, yade.prefix))
    os.makedirs(target, exist_ok=True)
    for name in os.listdir(yade.libdir):
        link, want = os.path.join(target, name), os.path.join(yade.libdir, name)
        if os.path.islink(link) and os.readlink(link) != want:
            os.remove(link)
        if not os.path.lexists(link):
            os.symlink(want, link)
    plugin, want = os.path.join(target, LIBNAME), os.path.relpath(os.path.join(build, LIBNAME), target)
    if os.path.islink(plugin) and os.readlink(plugin) != want:
        os.remove(plugin)  # an absolute link of before, or one a copy brought from elsewhere
    if not os.path.lexists(plugin):
        os.symlink(want, plugin)  # relative: the build folder may be copied with its checkout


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


def plan(prefix, source_root, build):
    """(Yade, its config, compile commands, link command) for the YADE under ``prefix`` and
    the source tree ``source_root``, checked to be of one version; nothing is written."""
    yade = find_yade(prefix)
    cfg = load_config(yade.libdir)
    check_source(source_root, cfg)
    compiles, link = compile_commands(cfg, source_root, build, os.path.join(build, LIBNAME) + ".tmp", eigen_include(yade))
    return yade, cfg, compiles, link


def main(argv=None):
    ap = argparse.ArgumentParser(prog="build_plugin.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--yade-prefix", default=os.environ.get("WETGRAN_YADE_PREFIX", SYSTEM_PREFIX),
                    help="where YADE is installed (default: WETGRAN_YADE_PREFIX, else /usr)")
    ap.add_argument("--yade-source", default=os.environ.get("WETGRAN_YADE_SOURCE"),
                    help="a source tree of the same YADE version (default: WETGRAN_YADE_SOURCE)")
    ap.add_argument("--print-plan", action="store_true", help="print what would be built against what, and stop")
    ap.add_argument("--print-python", action="store_true", help="print the folder of that YADE's Python package, and stop")
    args = ap.parse_args(argv)
    build = os.path.join(HERE, "build")
    yade, cfg, compiles, link = plan(args.yade_prefix, args.yade_source, build)
    if args.print_python:
        print(yade.python)
        return
    if args.print_plan:
        print(f"YADE {cfg.version} at {yade.libdir}, launchers {yade.launchers}, sources {args.yade_source}")
        print("\n".join(shlex.join(c) for c in compiles + [link]))
        return
    os.makedirs(build, exist_ok=True)
    out = os.path.join(build, LIBNAME)
    # Concurrent jobs (batch runs, parallel tests) share the build folder: one compiles.
    lock = open(os.path.join(build, "lock"), "w")
    fcntl.flock(lock, fcntl.LOCK_EX)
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
    shadow_prefix(build, yade)


if __name__ == "__main__":
    main()
