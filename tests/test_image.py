"""The container image (``capillary_law/make-image``, make image; the ``image`` fixture of
conftest) run by a rootless runtime: Charliecloud's ``ch-run`` (Debian's
charliecloud-runtime, one of make test's optional packages), as a user id made for the test,
runs a short shear run (N = 64) with the image's own package, in a work folder bound into it.
A sweep's workers started in the image by SLURM jobs: tests/test_slurm.py."""
import json
import os
import shutil
import subprocess

import pytest

from tests.conftest import REPO, TEST_UID, as_test_user, user_folder

pytestmark = [pytest.mark.yade, pytest.mark.slow]


@pytest.fixture
def work():
    """A folder the user owns and can reach (pytest's are root's alone)."""
    if os.geteuid() != 0 or shutil.which("setpriv") is None:
        pytest.skip("making a user for the test needs root and setpriv")
    where = user_folder("wetgran-image-work-")
    yield where
    shutil.rmtree(where, ignore_errors=True)


def test_charliecloud_runs_a_shear_run_in_the_image_as_a_user(image, work):
    env = {"PATH": "/usr/bin:/bin", "USER": "wetgran-test", "HOME": "/mnt", "LANG": "C.UTF-8", "OMP_NUM_THREADS": "1"}
    done = subprocess.run(as_test_user(["ch-run", "--write-fake", "-b", f"{work}:/mnt", "--cd", "/mnt", image, "--",
                                        "wetgran", "run", "r64", "N=64", "I=0.1", "P_star=1", "strain=0.3",
                                        "record_every=0.05"]),
                          env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, (done.stdout[-3000:], done.stderr[-3000:])
    # ch-run leaves HOME on the image's /root, which the user cannot write: the caches go elsewhere
    for complaint in ("Permission denied", "Fontconfig error", "Matplotlib created a temporary"):
        assert complaint not in done.stderr, done.stderr[-3000:]
    summary = json.loads((work / "r64" / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["params"]["N"] == 64
    assert os.stat(work / "r64" / "summary.json").st_uid == TEST_UID
    # the image's own package ran: the image holds no copy of this checkout
    assert os.path.isdir(os.path.join(image, "opt", "wetgran", "yade_scripts"))
    assert not os.path.exists(os.path.join(image, REPO.lstrip("/"), "yade_scripts"))
