"""YADE-free pieces the driver and the analysis package both use: parameters and their
record, units, the model's formulas, the time-step rule, the parameter-table format and
the run-folder format. Importing them never imports YADE."""
