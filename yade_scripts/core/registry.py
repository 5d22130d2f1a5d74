"""The plugin's lists, read from the files the C++ code includes, so that each has one home.

* ``capillary_law/src/BridgeModelRegistry.def``: the bridge force models (``FORCE_MODELS``,
  in index order), their old names (``RENAMED_MODELS``: old -> current) and the model a wet
  scene gets by default (``DEFAULT_MODEL``);
* ``capillary_law/src/StressParts.def``: the parts a shear run's stress is split into
  (``STRESS_PARTS``, the keys of ``ShearMeasurement.stressParts()``, in the order of the
  recorded columns).
"""
import os
import re

SOURCES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "capillary_law", "src")


def entries(name, macro):
    """The argument lists of the lines ``MACRO(...)`` of the .def file ``name``, as tuples of
    stripped strings (quoted descriptions keep their quotes off)."""
    with open(os.path.join(SOURCES, name)) as fh:
        text = fh.read()
    return [tuple(a.strip().strip('"') for a in args.split(",", 2))
            for args in re.findall(rf"^{macro}\((.*)\)\s*$", text, re.M)]


FORCE_MODELS = tuple(e[0] for e in entries("BridgeModelRegistry.def", "BRIDGE_MODEL"))
RENAMED_MODELS = dict(entries("BridgeModelRegistry.def", "RENAMED_MODEL"))
(DEFAULT_MODEL,), = entries("BridgeModelRegistry.def", "DEFAULT_MODEL")
STRESS_PARTS = tuple(e[0] for e in entries("StressParts.def", "STRESS_PART"))
