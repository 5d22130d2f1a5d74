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
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)

HAVE_YADE = importlib.util.find_spec("yade") is not None

_NEEDS_YADE = re.compile(r"^pytestmark = .*pytest\.mark\.yade", re.M)


@pytest.fixture(scope="session")
def cache(tmp_path_factory):
    """One packing cache for the session: each packing the tests need is prepared once."""
    return str(tmp_path_factory.mktemp("packings"))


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
