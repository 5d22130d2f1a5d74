"""Scene scripts and helpers for wet granular shear flows in YADE's periodic cell.

Three layers, imports one way (``tests/test_layers.py``):

* ``core/``: the YADE-free core (parameters, units, formulas, time step, the plugin's
  lists, run states, the run folder and every write into it, the summary a run ends with
  and its statistics, the collector, the study's grid). It imports neither YADE nor
  ``analysis``.
* here: the driver, which needs YADE (``shear`` controls a run, ``shear_scene`` builds its
  scene, ``recorder`` records it, ``scene``, ``pendular`` contact engines, ``packing``,
  ``remote_console``). It imports the core, never ``analysis``.
* ``cli/`` and ``sweep``: entry points, the only modules that may put the driver and
  ``analysis`` together. ``tables/``: parameter tables.
"""
