"""Two tiers and two routes.

Markers: ``slow`` (a test of more than a few seconds: real runs to a steady state, sweeps,
kill-and-resume) and ``yade`` (needs YADE and the plugin: a whole module declares it with
the line ``pytestmark = pytest.mark.yade`` at its top, a single test with the decorator).
``make test`` runs everything, ``make test-fast`` what is not ``slow``. Under a Python
without YADE (plain ``python3`` with numpy, pandas, scipy, matplotlib and h5py) the
``yade`` modules are not collected and the ``yade`` tests are skipped, so the YADE-free
tests run there too.
"""
import importlib.util
import os
import re
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)

HAVE_YADE = importlib.util.find_spec("yade") is not None
TEST_UID = 4242  # no one's: the tests' unprivileged user exists only as this id (setpriv needs no account)

_NEEDS_YADE = re.compile(r"^pytestmark = .*pytest\.mark\.yade", re.M)


def as_test_user(cmd):
    """``cmd`` run as TEST_UID with no supplementary groups (setpriv; the caller must be root)."""
    return ["setpriv", f"--reuid={TEST_UID}", f"--regid={TEST_UID}", "--clear-groups"] + list(cmd)


def user_folder(prefix):
    """A new folder under /tmp that every user can reach (pytest's tmp_path is root's alone),
    owned by TEST_UID; the caller removes it."""
    import pathlib
    import tempfile
    where = pathlib.Path(tempfile.mkdtemp(prefix=prefix))
    os.chmod(where, 0o755)
    os.chown(where, TEST_UID, TEST_UID)
    return where


def copy_parts(dest, parts=()):
    """Copy these parts of the checkout (paths relative to it; by default what the package
    is) into ``dest`` as they are, by ``capillary_law/copy-parts``."""
    subprocess.run([os.path.join(REPO, "capillary_law", "copy-parts"), str(dest), *parts], check=True)


@pytest.fixture(scope="session")
def cache(tmp_path_factory):
    """One packing cache for the session: each packing the tests need is prepared once."""
    return str(tmp_path_factory.mktemp("packings"))


@pytest.fixture(scope="session")
def image():
    """The container image (``capillary_law/make-image --dir``) in a folder every user can
    read, made once for the session and removed after it (3.5 GB): tests/test_image.py runs
    it with Charliecloud as a user, tests/test_slurm.py starts a sweep's workers in it. Where
    it cannot be made or run the test skips with the reason; under ``CI=true`` it fails."""
    import shutil
    import subprocess
    import tempfile
    why = None
    if not os.path.exists("/.wetgran-complete"):
        why = "not inside the YADE root (the image is the root)"
    elif shutil.which("ch-run") is None:
        why = "no ch-run here (make test installs charliecloud-runtime into the root)"
    if why:
        if os.environ.get("CI") == "true":
            pytest.fail(f"the image must be tested under CI: {why}")
        pytest.skip(why)
    where = tempfile.mkdtemp(prefix="wetgran-image-")
    os.chmod(where, 0o755)
    try:
        img = os.path.join(where, "wetgran")
        done = subprocess.run([os.path.join(REPO, "capillary_law", "make-image"), "--dir", img],
                              capture_output=True, text=True, timeout=1800)
        assert done.returncode == 0, done.stderr[-3000:]
        yield img
    finally:
        shutil.rmtree(where, ignore_errors=True)


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: takes more than a few seconds (left out of make test-fast)")
    config.addinivalue_line("markers", "yade: needs YADE and the plugin (its module is skipped without them)")


def pytest_ignore_collect(collection_path, config):
    if HAVE_YADE or collection_path.suffix != ".py" or not collection_path.name.startswith("test_"):
        return None
    return bool(_NEEDS_YADE.search(collection_path.read_text()))


def pytest_collection_modifyitems(config, items):
    if HAVE_YADE:
        return
    skip = pytest.mark.skip(reason="needs YADE (run it through capillary_law/yade-env)")
    for item in items:
        if "yade" in item.keywords:
            item.add_marker(skip)
