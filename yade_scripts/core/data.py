"""Where the package's own files are: found through ``importlib.resources``, so that a
checkout, an editable install and a regular one (``pip install .``, whose wheel carries them
as package data: ``pyproject.toml``) read the same files the same way.

* ``plugin_list(name)``: a list the plugin and Python share (``plugin_lists/*.def``, links
  to their one home in ``capillary_law/src``, which the C++ code includes);
* ``tables()``: the parameter tables, the example material card and its data, the
  planner's shipped costs, the jobqueue configuration (``yade_scripts/tables``);
* ``reference()``: the reference data (``analysis/reference``).
"""
import os
from importlib import resources


def _path(package, *parts):
    # Every install this package supports unpacks to files (no zip imports: YADE loads the
    # plugin from a folder), so a Traversable here is a plain path.
    return os.fspath(resources.files(package).joinpath(*parts))


def plugin_list(name):
    """Path of the plugin's list ``name`` (e.g. ``StressParts.def``)."""
    return _path("yade_scripts.core", "plugin_lists", name)


def tables(*name):
    """Path of the tables folder, or of the file ``name`` in it."""
    return _path("yade_scripts", "tables", *name)


def reference(*name):
    """Path of the reference data folder, or of ``name`` in it."""
    return _path("analysis", "reference", *name)
