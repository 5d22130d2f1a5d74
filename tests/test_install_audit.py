"""Every third-party module the package and its tests need is installed by a package that
``capillary_law/yade-env`` names (issue 29: the root lacked ``python3-cryptography``, which
``Security.temporary()`` needs, and a machine whose cache had it from earlier work hid that).

The lists are read from their owners: ``PACKAGES`` and ``PIP_PACKAGES`` in ``yade-env``,
``SLURM_PACKAGES`` in the Makefile. A module is imported directly (read with ``ast``
everywhere, imports inside functions and scripts written for subprocesses included) or
needed through another library (``INDIRECT``); either way its provider must be on a list.
Inside the YADE environment the table is checked against the files themselves: each module
imports, from a file that its provider (or a package its provider depends on, as ``yade``
on ``libyade``) owns (``dpkg -S``), or from the pip folder."""
import importlib
import importlib.util
import os
import re
import subprocess
import sys

import pytest

from tests.conftest import REPO
from tests.imports import imports, python_files

# Modules whose provider is not ``python3-<name>`` (Debian's rule for a module ``name``,
# with ``_`` as ``-``). "pip:" marks a pin of PIP_PACKAGES.
PROVIDER = {
    "yade": "yade",
    "vtk": "python3-vtk9",
    "dask_jobqueue": "pip:dask-jobqueue",
}
# What the package needs only through another library, which imports it when a feature is
# used (an optional extra, not among its Debian package's dependencies): that library
# importing fine proves nothing, so a test that uses the feature is the first to fail.
INDIRECT = {
    "cryptography": "distributed's Security.temporary(): sweep --tls, make tls-check",
}


def _local_names():
    """Top-level names that are this repository's own modules and packages."""
    names = {os.path.basename(p)[:-3] for p in python_files(REPO)}
    return names | {d for d in os.listdir(REPO) if os.path.isfile(os.path.join(REPO, d, "__init__.py"))}


def third_party_imports():
    """{top-level module: [files importing it]} for every import that is neither the
    standard library's nor the repository's own."""
    local, found = _local_names(), {}
    for path in python_files(REPO):
        for name in imports(path, embedded=True):
            top = name.split(".")[0]
            if top and top not in sys.stdlib_module_names and top not in local:
                found.setdefault(top, []).append(os.path.relpath(path, REPO))
    return found


def _shell_list(text, name):
    match = re.search(rf'^{name}="([^"]*)"', text, re.M)
    assert match, f"no {name}=\"...\" in capillary_law/yade-env"
    return match.group(1).split()


def listed_packages():
    """{"debian": {...}, "pip": {...}}: what yade-env installs (and the Makefile's SLURM list)."""
    env = open(os.path.join(REPO, "capillary_law", "yade-env")).read()
    slurm = re.search(r"^SLURM_PACKAGES\s*=\s*(\S+)", open(os.path.join(REPO, "Makefile")).read(), re.M)
    assert slurm, "no SLURM_PACKAGES = ... in the Makefile"
    pip = {re.split(r"[=<>!~\[]", pin)[0].lower() for pin in _shell_list(env, "PIP_PACKAGES")}
    return {"debian": set(_shell_list(env, "PACKAGES")) | set(slurm.group(1).split(",")), "pip": pip}


def provider(module):
    return PROVIDER.get(module, "python3-" + module.lower().replace("_", "-"))


def missing(needed, listed):
    """The needs no listed package provides: [(module, provider, why)]."""
    out = []
    for module, why in sorted(needed.items()):
        name = provider(module)
        kind, _, pkg = name.rpartition(":")
        if pkg not in listed["pip" if kind == "pip" else "debian"]:
            out.append((module, name, why))
    return out


def _message(gaps):
    return "no package that capillary_law/yade-env names provides:\n" + "\n".join(
        f"  {module} (from {name}; {why})" for module, name, why in gaps)


def test_every_import_is_installed_by_a_listed_package():
    needed = {m: "imported in " + ", ".join(files[:3]) + (" ..." if len(files) > 3 else "")
              for m, files in third_party_imports().items()}
    assert "numpy" in needed and "dask_jobqueue" in needed  # the reader sees the package's imports
    gaps = missing(needed, listed_packages())
    assert not gaps, _message(gaps)


def test_every_indirect_need_is_installed_by_a_listed_package():
    gaps = missing({m: "needed by " + why for m, why in INDIRECT.items()}, listed_packages())
    assert not gaps, _message(gaps)


def test_the_tables_hold_no_stale_names():
    used = set(third_party_imports()) | set(INDIRECT)
    assert set(PROVIDER) <= used, sorted(set(PROVIDER) - used)


def test_a_removed_package_is_named():
    # The audit itself: the list without python3-cryptography fails on it, with its user.
    listed = listed_packages()
    listed["debian"].discard("python3-cryptography")
    gaps = missing({m: "needed by " + why for m, why in INDIRECT.items()}, listed)
    assert [g[:2] for g in gaps] == [("cryptography", "python3-cryptography")]
    assert "Security.temporary" in _message(gaps)


def _owner(path):
    done = subprocess.run(["dpkg", "-S", os.path.realpath(path)], capture_output=True, text=True)
    if done.returncode != 0:  # dpkg records /usr/lib paths, usrmerge may hand /lib ones
        done = subprocess.run(["dpkg", "-S", path], capture_output=True, text=True)
    return done.stdout.split(":")[0] if done.returncode == 0 else None


def _depends(pkg):
    """The packages ``pkg`` depends on directly (yade's module is in its libyade)."""
    done = subprocess.run(["dpkg-query", "-W", "-f=${Depends}", pkg], capture_output=True, text=True)
    return {re.split(r"[ (:]", d.strip())[0] for d in done.stdout.replace("|", ",").split(",") if d.strip()}


@pytest.mark.yade
def test_each_module_comes_from_its_provider():
    # Inside the environment: the table against the files. A module found elsewhere (the
    # user's site-packages, a folder filled by hand) would hide a missing install step.
    pip_dir = next((p for p in sys.path if p.rstrip("/").endswith("wetgran-python")), None)
    wrong = []
    for module in sorted(set(third_party_imports()) | set(INDIRECT)):
        importlib.import_module(module)
        spec = importlib.util.find_spec(module)
        origin = spec.origin if spec.origin not in (None, "namespace") else list(spec.submodule_search_locations)[0]
        kind, _, pkg = provider(module).rpartition(":")
        if kind == "pip":
            ok = pip_dir is not None and os.path.realpath(origin).startswith(os.path.realpath(pip_dir) + os.sep)
        else:
            ok = _owner(origin) in {pkg} | _depends(pkg)
        if not ok:
            wrong.append(f"{module}: {origin} (owner {_owner(origin)}), expected from {provider(module)}")
    assert not wrong, "\n".join(wrong)


def test_the_dashboard_without_bokeh_is_refused_with_what_to_do(tmp_path):
    # bokeh (Dask's dashboard) is an extra no list installs: --dashboard says so and stops,
    # where distributed alone would log it and serve nothing.
    if importlib.util.find_spec("bokeh") is not None:
        pytest.skip("bokeh is installed here: --dashboard serves the dashboard")
    done = subprocess.run([sys.executable, "-m", "yade_scripts.sweep", str(tmp_path / "none.table"), "--out",
                           str(tmp_path / "out"), "--dashboard"], capture_output=True, text=True, cwd=REPO)
    assert done.returncode == 2 and "--dashboard needs bokeh" in done.stderr, done.stderr[-2000:]
    assert not (tmp_path / "out").exists()
