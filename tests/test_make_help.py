"""``make help`` lists every target the Makefile defines, each with its line."""
import re
import subprocess

from tests.conftest import REPO


def test_every_target_has_its_line_in_make_help():
    with open(f"{REPO}/Makefile") as fh:
        rules = re.findall(r"^([a-zA-Z0-9_-]+):", fh.read(), re.M)
    targets = sorted(set(rules) - {"help"})
    listed = subprocess.run(["make", "-s", "help"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    lines = {ln.split()[0]: ln.split(None, 1)[1] for ln in listed.splitlines() if ln.strip()}
    assert sorted(lines) == targets
    assert all(len(text) > 10 for text in lines.values())
