"""Parameter sweeps on Dask: one run per table line, each in its own OS process.

    capillary_law/yade-env python3 -m yade_scripts.sweep TABLE --out DIR
        [--workers N] [--scheduler ADDRESS | --cluster slurm|pbs --jobs N [--worker-wait S]] [--tries 3]
        [--tls] [--dashboard] [--continuation]

The table is a ``yade-batch`` table (``yade_scripts.core.table``), checked whole first:
on any problem nothing starts. Each line runs in ``DIR/<description>/`` (the folder
``yade-batch`` through ``cli/batch_job.py`` uses too) as a child process
(``python3 -m yade_scripts.sweep --child``) of a Dask worker, with one thread.

Its modules: ``task`` (one run on a worker: its tries, its process, its state), ``cluster``
(the Dask cluster: local, a running scheduler, or dask-jobqueue's), ``loop`` (the sweep:
the table, the chains, what is left to run, the progress) and ``__main__`` (the command line).

Engine: Dask distributed. With nothing configured, a ``LocalCluster`` of one
single-threaded worker process per core, listening on 127.0.0.1 only (the dashboard only
with ``--dashboard``, on 127.0.0.1:8787). ``--scheduler ADDRESS`` sends the runs to a
running Dask scheduler; ``--cluster slurm|pbs`` starts dask-jobqueue's ``SLURMCluster`` or
``PBSCluster`` from the Dask configuration (``jobqueue.slurm`` / ``jobqueue.pbs``, e.g.
``yade_scripts/tables/dask-jobqueue.yaml``) and keeps ``--jobs`` jobs (``adapt`` with that
minimum: a job cancelled, pre-empted or over its walltime is replaced, and its run is tried
again from its checkpoint). A refused submission stops the sweep at once with the batch
system's message, and so does ``--worker-wait`` seconds without any worker
(``job_watch``); the runs keep their state and the same command resumes them. Workers
elsewhere must run inside the package's environment (the configuration's ``python`` setting).

Restartable, with the state of each run in its own folder (``core.runfolder``; nothing
else keeps it): a run in a final state (``core.states``: complete, failed, ...) is skipped;
a run with a checkpoint is resumed; the rest start. One retry policy: a run is tried at
most ``--tries`` times in all, counted in its folder's ``attempts.json`` across restarts of
the sweep (a try a STOP ended does not count); a try whose process or worker died is tried
again, resuming its checkpoint, and after the last one the sweep writes the run a
``failed`` summary naming its log (``DIR/<name>/run.log``). A run that diverged is failed
at once. Failed runs are left alone by later starts unless ``--retry-failed``. Ctrl-C or
SIGTERM writes ``DIR/STOP``: each running run checkpoints and stops, the queued ones do not
start, and a second start finishes only what is missing. Send SIGTERM to the sweep alone:
sent to its process group it also kills the local workers, whose tries then count (Ctrl-C
reaches the group too, but the workers ignore SIGINT: ``worker_setup``). ``DIR`` holds the table
(``table.txt``) and ``summary.csv`` (``core.collect``), rewritten as runs end; a material
card there (``DIR/card.toml``, from ``cli/card.py``) is copied into each run folder.

``--continuation`` (the study's tables use it): lines that differ only in I and the run's
own settings (``core.params.RUN_SETTINGS``) form a chain, run from high I to low; each
starts from the last checkpoint of the run above it (``ShearRun.continue_from``: the whole
scene, pairs, tangential forces and bridges), once that run has ended. Chains run in
parallel, a chain's next run before the chains not yet begun (the fewest chains left
half-way when a campaign is interrupted: ``make campaign-save`` carries their states). A run whose run above ended without a state to continue from (failed) starts
from a fresh packing, and its log says so.
"""
