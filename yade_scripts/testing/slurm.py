"""``make slurm-up`` / ``make slurm-down``: the single-node SLURM on loopback
(``yade_scripts.testing.slurm_local``) left running for a demonstration sweep, and ended.

    capillary_law/yade-env --with <the Makefile's SLURM_PACKAGES> python3 -m yade_scripts.testing.slurm up|down

``up`` starts it in ``slurm_local.DEMO_FOLDER`` (inside the root) with a dask-jobqueue
configuration beside it, and prints the command line of a sweep on it; ``down`` cancels
every job, ends the daemons and removes the folder.
"""
import os
import sys

from yade_scripts.testing import slurm_local


def up(folder=slurm_local.DEMO_FOLDER):
    if os.path.exists(os.path.join(folder, slurm_local.STATE)):
        sys.exit(f"slurm: a cluster is up in {folder} already (make slurm-down ends it)")
    cluster = slurm_local.LocalSlurm(cpus=os.cpu_count(), memory_mb=4000, folder=folder, die_with_owner=False).start()
    dask = cluster.write_jobqueue(os.path.join(folder, "dask"))
    print(f"slurm: up, {os.cpu_count()} CPUs on localhost (127.0.0.1), configuration {cluster.conf}\n"
          f"  a sweep on it: make sweep TABLE=yade_scripts/tables/demo_batch.table OUT=results/demo-slurm "
          f"SWEEP_ARGS='--cluster slurm --jobs 2' SLURM_CONF={cluster.conf} DASK_CONFIG={dask}\n"
          f"  end it: make slurm-down")


def down(folder=slurm_local.DEMO_FOLDER):
    cluster = slurm_local.LocalSlurm.attach(folder)
    if cluster is None:
        print(f"slurm: no cluster up in {folder}")
        return
    cluster.stop()
    print("slurm: down")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv not in (["up"], ["down"]):
        sys.exit("usage: python3 -m yade_scripts.testing.slurm up|down")
    reason = slurm_local.unavailable_reason()
    if reason:
        sys.exit(f"slurm: cannot start here: {reason}")
    (up if argv[0] == "up" else down)()


if __name__ == "__main__":
    main()
