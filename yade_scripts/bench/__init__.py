"""Benchmarks and checks: entry points that time the package or check its numerics
(``python3 -m yade_scripts.bench.NAME``; the make targets say which), apart from the
library they measure. ``common`` and ``rounds`` are their shared pieces: settings, output,
the cached sheared state; the round-robin of child processes that alternates cases."""
