"""Scene scripts and helpers for wet granular shear flows in YADE's periodic cell."""
