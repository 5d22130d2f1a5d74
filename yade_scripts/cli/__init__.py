"""Entry points (``python3 -m yade_scripts.cli.NAME``): demos, benchmarks, the batch job and
its collector, the table checker, the study's tables and the servo and stability checks.
They call the library (the driver ``yade_scripts``, the core ``yade_scripts.core``, and
``analysis``) and hold no library code."""
