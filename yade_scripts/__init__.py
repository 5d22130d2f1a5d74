"""Scene scripts and helpers for wet granular shear flows in YADE's periodic cell.

``common/``: YADE-free (parameters, units, formulas, time step, table and run-folder
formats). Here: the YADE library (``pendular`` contact engines, ``scene``, ``packing``,
the ``shear`` run driver). ``cli/``: entry points. ``tables/``: parameter tables."""
