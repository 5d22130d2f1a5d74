"""The rootless route (``capillary_law/yade-env`` run by a user who is not root): as a user id
made for the test, with an empty cache of its own, a copy of the checkout builds the Debian 13
root (debootstrap and apt in a user namespace, under fakeroot), builds the plugin, and
completes a short shear run (N = 64) whose files belong to that user.

It builds a whole root (about 3.5 GB, 6-7 minutes here); the copy carries the checkout's
build, which it finds up to date (a compile through this route took 12 more minutes by
hand, one job beside a busy core). It runs where the test suite runs, inside the root as
root (make test), which lends the route its host tools (debootstrap, fakeroot: make test's
optional packages); it drops to the user with setpriv."""
import json
import os
import shutil
import subprocess

import pytest

from tests.conftest import TEST_UID, as_test_user, copy_parts, user_folder


def _missing():
    """Why the route cannot be tried here, or None."""
    if os.geteuid() != 0:
        return "making a user for the test needs root (make test runs as root in the YADE root)"
    for tool in ("setpriv", "debootstrap", "fakeroot", "unshare"):
        if not shutil.which(tool, path=os.environ.get("PATH", "") + ":/usr/sbin:/sbin"):
            return f"no {tool} here (make test installs debootstrap and fakeroot into the root)"
    probe = subprocess.run(as_test_user(["unshare", "--user", "--map-root-user", "true"]), capture_output=True, text=True)
    if probe.returncode:
        return f"the kernel refuses a user namespace to an unprivileged user: {probe.stderr.strip()}"
    return None


@pytest.fixture(scope="module")
def rootless_run():
    why = _missing()
    if why:
        if os.environ.get("CI") == "true":
            pytest.fail(f"the rootless route must be tested under CI: {why}")
        pytest.skip(why)
    home = user_folder("wetgran-rootless-")  # removed after (3.5 GB)
    try:
        yield from _run_as_user(home)
    finally:
        shutil.rmtree(home, ignore_errors=True)


def _run_as_user(home):
    copy_parts(home / "wetgran")
    subprocess.run(["chown", "-R", f"{TEST_UID}:{TEST_UID}", str(home)], check=True)
    env = {"HOME": str(home), "PATH": "/usr/bin:/bin", "LANG": "C.UTF-8", "OMP_NUM_THREADS": "1",
           "WETGRAN_CACHE": str(home / "cache"), "WETGRAN_YADE": "chroot", "WETGRAN_BUILD_JOBS": "2"}
    run = ["python3", "-c", "import os, sys; from yade_scripts.cli import run; print('uid', os.getuid()); "
           "sys.exit(run.main(['results/r64', 'N=64', 'I=0.1', 'P_star=1', 'strain=0.3', 'record_every=0.05']))"]
    done = subprocess.run(as_test_user(["capillary_law/yade-env"] + run), cwd=home / "wetgran", env=env,
                          capture_output=True, text=True, timeout=3600)
    yield home, done


@pytest.mark.slow
def test_a_user_who_is_not_root_builds_the_root_and_shears(rootless_run):
    home, done = rootless_run
    assert done.returncode == 0, (done.stdout[-3000:], done.stderr[-3000:])
    assert "compiling" not in done.stderr  # the copy's build was found up to date
    assert "uid 0" in done.stdout  # root inside its own user namespace
    out = home / "wetgran" / "results" / "r64"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["params"]["N"] == 64 and summary["strain"] >= 0.3 - 1e-9, summary.get("strain")
    root = home / "cache" / "debian13-yade-2025.2.0"
    for path in (root / ".wetgran-complete", root / "usr" / "bin" / "yade-double", out / "summary.json",
                 home / "wetgran" / "capillary_law" / "build"):
        assert os.stat(path).st_uid == TEST_UID, path  # the user's files, outside as inside
