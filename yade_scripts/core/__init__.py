"""The YADE-free core the driver and the analysis package both stand on: parameters and
their record, units, the model's formulas, the time-step rule, the plugin's lists, the run
states, the run-folder format and its writers, the statistics and summary a run ends
with, the collector, the parameter-table format and the study's grid. Importing them
never imports YADE or ``analysis``."""
