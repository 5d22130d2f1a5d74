# Dask configuration for running sweeps on a SLURM or PBS cluster with dask-jobqueue:
#   cp yade_scripts/tables/dask-jobqueue.yaml ~/.config/dask/jobqueue.yaml   (then edit it)
#   capillary_law/yade-env python3 -m yade_scripts.sweep TABLE --out DIR --cluster slurm --jobs 20
# Each batch job is one Dask worker with one thread running one shear run at a time. The
# workers must run in the package's environment: `python` is the checkout's yade-env (use
# the checkout's absolute path on the cluster's shared file system). The scheduler runs
# where the sweep is started and must be reachable from the compute nodes: set `interface`
# (e.g. ib0) or scheduler-options: host to that network. Each worker also serves HTTP
# (/health, /metrics; its dashboard is off: --no-dashboard) on every interface of its node,
# unless worker-extra-args add "--dashboard-address", "<the node's cluster address>:0".
jobqueue:
  slurm:
    name: wetgran
    cores: 1
    processes: 1
    memory: 4GB
    walltime: "24:00:00"
    queue: null
    account: null
    python: capillary_law/yade-env python3
    worker-extra-args: ["--nthreads", "1", "--no-dashboard"]
    job-extra-directives: []
  pbs:
    name: wetgran
    cores: 1
    processes: 1
    memory: 4GB
    walltime: "24:00:00"
    queue: null
    python: capillary_law/yade-env python3
    worker-extra-args: ["--nthreads", "1", "--no-dashboard"]
