"""The plugin's lists, read from the files the C++ code includes, so that each has one home.

* ``capillary_law/src/BridgeModelRegistry.def``: the bridge force models (``FORCE_MODELS``,
  in index order), their old names (``RENAMED_MODELS``: old -> current) and the model a wet
  scene gets by default (``DEFAULT_MODEL``);
* ``capillary_law/src/StressParts.def``: the parts a shear run's stress is split into
  (``STRESS_PARTS``, the keys of ``ShearMeasurement.stressParts()``, in the order of the
  recorded columns).

Both are read through ``core.data`` (package data, so an installed package has them too).
"""
import re

from .data import plugin_list


def entries(name, macro):
    """The argument lists of the lines ``MACRO(...)`` of the .def file ``name``, as tuples of
    stripped strings (quoted descriptions keep their quotes off)."""
    with open(plugin_list(name)) as fh:
        text = fh.read()
    return [tuple(a.strip().strip('"') for a in args.split(",", 2))
            for args in re.findall(rf"^{macro}\((.*)\)\s*$", text, re.M)]


FORCE_MODELS = tuple(e[0] for e in entries("BridgeModelRegistry.def", "BRIDGE_MODEL"))
RENAMED_MODELS = dict(entries("BridgeModelRegistry.def", "RENAMED_MODEL"))
(DEFAULT_MODEL,), = entries("BridgeModelRegistry.def", "DEFAULT_MODEL")
STRESS_PARTS = tuple(e[0] for e in entries("StressParts.def", "STRESS_PART"))
