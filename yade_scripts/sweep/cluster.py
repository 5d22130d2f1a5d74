"""The Dask cluster a sweep runs on: a local one on loopback, a running scheduler, or
dask-jobqueue's SLURM or PBS cluster; and waiting on its futures while watching its workers."""
import os
import time

from . import worker_setup

CONNECTION_LOST = "scheduler-connection-lost"  # distributed's reason for futures cancelled by a lost connection
TLS_FOLDER = ".tls"  # --tls: the sweep's temporary credentials, for the jobs to read (shared file system)


def _web(args):
    """The scheduler's HTTP settings. Dask serves HTTP (health, metrics) whatever it is told,
    at 8787 by default: without ``--dashboard``, on a free loopback port and with no
    dashboard pages, so that a second sweep beside the first neither warns of a taken port
    nor takes the dashboard's; with it, on 127.0.0.1:8787."""
    return dict(dashboard_address="127.0.0.1:8787") if args.dashboard else dict(dashboard_address="127.0.0.1:0", dashboard=False)


def client(args):
    from dask.distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), None
    if args.cluster:
        import dask_jobqueue
        import dask
        kind = {"slurm": dask_jobqueue.SLURMCluster, "pbs": dask_jobqueue.PBSCluster}[args.cluster]
        # The dashboard only when asked for, and on loopback (reach it through ssh -L); without
        # it, the HTTP server Dask starts anyway on loopback too: the nodes need only the
        # scheduler's own port on the network.
        options = dict(dask.config.get(f"jobqueue.{args.cluster}.scheduler-options", {}) or {}, **_web(args))
        tls = {}
        if args.tls:  # temporary credentials, handed to the jobs through a folder of the sweep's (shared FS)
            tls = dict(security=True, shared_temp_directory=os.path.join(os.path.abspath(args.out), TLS_FOLDER))
            os.makedirs(tls["shared_temp_directory"], mode=0o700, exist_ok=True)
        cluster = kind(scheduler_options=options, **tls)
        cluster.adapt(minimum_jobs=args.jobs, maximum_jobs=args.jobs)  # a job that ends is replaced
        print(f"sweep: scheduler at {cluster.scheduler_address}, keeping {args.jobs} {args.cluster} job(s)", flush=True)
        return Client(cluster), cluster
    web = _web(args)
    cluster = LocalCluster(n_workers=args.workers or os.cpu_count(), threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=web.pop("dashboard_address"), scheduler_kwargs=web,
                           preload=[worker_setup.__name__])  # Ctrl-C stops the sweep, not its workers
    if args.dashboard:
        print(f"sweep: dashboard at {cluster.dashboard_link}", flush=True)
    return Client(cluster), cluster


class NoWorkers(RuntimeError):
    """The cluster has no worker and will not get one (``job_watch.Watch``)."""


def completed(queue, check, poll=1.0):
    """The futures of ``queue`` (``as_completed``) as they finish; between them, every
    ``poll`` seconds, ``check()`` (None: no check) may name a reason to stop (``NoWorkers``)."""
    while not queue.is_empty():
        batch = queue.next_batch(block=False) if check is not None else [next(queue)]
        if not batch:
            problem = check()
            if problem:
                raise NoWorkers(problem)
            time.sleep(poll)
        yield from batch


def workers(client):
    """Worker threads the cluster has now (0 while a job queue has started none)."""
    return sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
