"""Analysis of wet granular shear runs: plain numpy/pandas, importable without YADE."""
