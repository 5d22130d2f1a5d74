"""Your own YADE (``capillary_law/yade-env --yade PREFIX --yade-source DIR``, and
``build_plugin.py --yade-prefix --yade-source``): the plugin is built against the YADE
under a prefix, found by its library folder (Debian's or a source build's layout), with a
source tree checked to be of the installed version, and launchers patched by role whatever
their names. Here the root's own YADE is given explicitly, as a user would give theirs."""
import os
import shutil
import subprocess
import sys

import pytest

from tests.conftest import REPO, copy_parts

sys.path.insert(0, os.path.join(REPO, "capillary_law"))
import build_plugin  # noqa: E402
import safe_launchers  # noqa: E402

pytestmark = pytest.mark.yade
SOURCE = os.environ.get("WETGRAN_YADE_SOURCE", "/opt/yade-src")
BUILD = os.path.join(REPO, "capillary_law", "build")


def test_the_explicit_route_builds_the_library_in_use():
    # the same YADE given by its prefix and sources: the same commands, so the same plugin
    yade, cfg, compiles, link = build_plugin.plan("/usr", SOURCE, BUILD)
    assert yade.libdir == "/usr/lib/x86_64-linux-gnu/yade-double" and yade.launchers == safe_launchers.DEBIAN
    assert build_plugin.fingerprint(compiles + [link]) == open(os.path.join(BUILD, "stamp")).read()


def test_sources_of_another_version_are_refused_naming_both(tmp_path):
    os.makedirs(tmp_path / "core")
    (tmp_path / "core" / "Scene.hpp").write_text("")
    (tmp_path / "RELEASE").write_text("2024.1.0\n")
    with pytest.raises(SystemExit, match=r"is YADE 2024\.1\.0, the installed YADE is 2025\.2\.0"):
        build_plugin.plan("/usr", str(tmp_path), BUILD)
    with pytest.raises(SystemExit, match="no core/Scene.hpp"):
        build_plugin.plan("/usr", str(tmp_path / "nothing"), BUILD)


def _source_build(prefix, suffix="-2025"):
    """A prefix laid out as YADE's CMake installs it (lib/yade${SUFFIX}, bin/yade${SUFFIX}),
    with the root's config and launchers."""
    lib = os.path.join(prefix, "lib", f"yade{suffix}")
    os.makedirs(os.path.join(lib, "py", "yade"))
    shutil.copy("/usr/lib/x86_64-linux-gnu/yade-double/py/yade/config.py", os.path.join(lib, "py", "yade"))
    open(os.path.join(lib, "libcore.so"), "w").close()
    os.makedirs(os.path.join(prefix, "bin"))
    for role, path in safe_launchers.DEBIAN.items():
        shutil.copy(path, os.path.join(prefix, "bin", f"yade{suffix}" + ("-batch" if role == "batch" else "")))
    return lib


def test_a_source_builds_layout_is_found_and_its_launchers_patched(tmp_path):
    prefix, build = str(tmp_path / "opt"), str(tmp_path / "build")
    lib = _source_build(prefix)
    yade = build_plugin.find_yade(prefix)
    assert yade.libdir == lib and yade.launchers == {"main": f"{prefix}/bin/yade-2025", "batch": f"{prefix}/bin/yade-2025-batch"}
    build_plugin.shadow_prefix(build, yade)
    bindir = os.path.join(build, "prefix", "bin")
    assert sorted(os.listdir(bindir)) == ["yade", "yade-2025", "yade-2025-batch", "yade-batch"]
    main = open(os.path.join(bindir, "yade")).read()
    assert "wetgran" in main and "yade.remote.runServers()" not in main
    assert os.readlink(os.path.join(build, "prefix", "lib", "yade-2025", "libcore.so")) == os.path.join(lib, "libcore.so")
    # a launcher whose text the patch does not know is refused, with what to do
    with open(yade.launchers["main"], "a") as fh:
        fh.write("\tyade.remote.runServers()\n")
    with pytest.raises(SystemExit, match="refusing to run it unpatched.*python3 -m yade_scripts"):
        build_plugin.shadow_prefix(build, yade)
    with pytest.raises(SystemExit, match="no YADE under"):
        build_plugin.find_yade(str(tmp_path / "empty"))


def test_yade_env_runs_a_command_with_the_yade_it_is_given():
    code = "import os; from yade import wrapper; print('OK', hasattr(wrapper, 'PendularLoop'), os.environ['YADE_PREFIX'])"
    done = subprocess.run([os.path.join(REPO, "capillary_law", "yade-env"), "--yade", "/usr", "--yade-source", SOURCE,
                           "python3", "-c", code], capture_output=True, text=True, cwd=REPO)
    assert f"OK True {BUILD}/prefix" in done.stdout, done.stdout[-1000:] + done.stderr[-2000:]


def test_a_copy_of_the_checkout_finds_its_plugin_built(tmp_path):
    # What a container image and the rootless test carry: the checkout's build, elsewhere.
    # Its stamps leave the checkout's path out, and the plugin's link in the shadow prefix
    # is relative, so nothing is compiled again and the copy loads its own library.
    copy_parts(tmp_path, [os.path.join("capillary_law", part) for part in ("build_plugin.py", "safe_launchers.py", "src", "build")])
    copy = tmp_path / "capillary_law"
    done = subprocess.run([sys.executable, str(copy / "build_plugin.py"), "--yade-source", SOURCE],
                          capture_output=True, text=True)
    assert done.returncode == 0 and "compiling" not in done.stderr, done.stderr[-2000:]
    linked = copy / "build" / "prefix" / "lib" / "x86_64-linux-gnu" / "yade-double" / build_plugin.LIBNAME
    assert os.path.realpath(linked) == str(copy / "build" / build_plugin.LIBNAME)
