"""Preloaded into each local Dask worker (``cluster.client``): the worker ignores SIGINT.

Ctrl-C in a terminal sends SIGINT to the whole foreground process group: the sweep, its
local workers and their runs. The sweep turns it into its STOP file and each run
checkpoints on its own SIGINT; a worker that died of it instead (asyncio's KeyboardInterrupt)
left its tasks unfinished and the sweep waiting for workers that were gone.
"""
import signal


def dask_setup(worker):
    signal.signal(signal.SIGINT, signal.SIG_IGN)
