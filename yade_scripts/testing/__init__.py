"""Test infrastructure that the tests and some make targets use: a single-node SLURM on
loopback inside the root (``slurm_local``, ``make test-slurm``, ``slurm-up``/``slurm-down``)
and the check of Dask's TLS connections against a dying worker (``tls_check``,
``make tls-check``). Nothing of the package's runs depends on it."""
