"""Entry points (``python3 -m yade_scripts.cli.NAME``): demos, benchmarks, the batch job and
its collector, the table checker and the servo checks. They call the library
(``yade_scripts``, ``yade_scripts.common``, ``analysis``) and hold no library code."""
