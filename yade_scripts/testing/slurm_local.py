"""A single-node SLURM cluster on loopback, inside the package's Debian 13 root: what the
sweep's ``--cluster slurm`` is tested on (``tests/test_slurm.py``) and demonstrated with
(``make slurm-up`` / ``make slurm-down``, ``yade_scripts.testing.slurm``).

It needs root inside the root (``capillary_law/yade-env``'s chroot route) and Debian's SLURM
(the Makefile's ``SLURM_PACKAGES``, installed with ``yade-env --with``). ``LocalSlurm.start`` then:

* gives the machine's host name the loopback address in a private ``/etc/hosts`` (bound over
  the root's in the command's own mount namespace): SLURM resolves its host name, and the
  lookup would otherwise go to DNS;
* starts ``munged`` as user munge with a fresh key, ``slurmctld -D -i`` and ``slurmd -D``, all
  three in the foreground as child processes that die with their owner, on two loopback ports chosen free, bound to 127.0.0.1 only
  (``CommunicationParameters=NoInAddrAny,NoCtldInAddrAny``);
* waits for the node to be idle.

Everything (configuration, state, spool, logs, the munge key and socket) lives in one folder;
``stop`` cancels every job, ends the daemons, unbinds ``/etc/hosts`` and removes the folder.
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time

from ..core import processes

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the checkout (yade_scripts/testing/..)
DAEMONS = {"slurmctld": "/usr/sbin/slurmctld", "slurmd": "/usr/sbin/slurmd", "munged": "/usr/sbin/munged"}
DRAIN = 20.0  # seconds stop waits for cancelled jobs to leave the queue (KillWait is 5)
STATE = "daemons.json"  # the daemons' pids, for ``stop`` from another process (``make slurm-down``)
DEMO_FOLDER = "/tmp/wetgran-slurm"  # make slurm-up's cluster, inside the root
# dask-jobqueue's configuration for this cluster: one single-threaded worker per job, the
# scheduler and the workers on loopback, each job's python the checkout's yade-env (which,
# inside the root, runs it straight away) unless write_jobqueue is given another. A worker's
# HTTP server (its dashboard, or with --no-dashboard its /health and /metrics) binds every
# interface unless --dashboard-address names one: its log says 127.0.0.1, ss said 0.0.0.0.
JOBQUEUE = """  {kind}:
    name: wetgran-local
    cores: 1
    processes: 1
    memory: {memory}
    walltime: "{walltime}"
    interface: lo
    python: {python}
    worker-extra-args: ["--nthreads", "1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0"]
    local-directory: {folder}/dask-local
    log-directory: {folder}/job-logs
"""


class Unavailable(RuntimeError):
    """SLURM cannot start here; the message says why and what would make it possible."""


def unavailable_reason():
    """Why a LocalSlurm cannot start in this process, or None."""
    if not os.path.exists("/.wetgran-complete"):
        return "not inside the package's Debian 13 root (run through capillary_law/yade-env)"
    if os.geteuid() != 0:
        return "the daemons need root inside the root"
    missing = [n for n, p in DAEMONS.items() if not os.access(p, os.X_OK)] + \
        [n for n in ("sbatch", "squeue", "scancel", "sinfo", "ss", "qsub", "qdel") if shutil.which(n) is None]
    if missing:
        return (f"missing {', '.join(missing)}: make test-slurm (or slurm-up) installs SLURM into the root "
                "(the Makefile's SLURM_PACKAGES, through capillary_law/yade-env --with)")
    return None


def free_ports(n):
    """``n`` TCP ports free on 127.0.0.1 now."""
    socks = [socket.socket() for _ in range(n)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def slurm_conf(folder, ctld_port, slurmd_port, cpus, memory_mb):
    """The text of ``slurm.conf`` for one node ``localhost`` at 127.0.0.1 with ``cpus`` CPUs
    and ``memory_mb`` MB, everything of its state in ``folder``."""
    f = folder
    return "\n".join([
        "ClusterName=wetgran",
        "SlurmctldHost=localhost(127.0.0.1)",
        f"SlurmctldPort={ctld_port}",
        f"SlurmdPort={slurmd_port}",
        "SlurmUser=root",
        "SlurmdUser=root",
        "AuthType=auth/munge",
        "CredType=cred/munge",
        f"AuthInfo=socket={f}/munge/munge.socket",
        "CommunicationParameters=NoInAddrAny,NoCtldInAddrAny",
        f"StateSaveLocation={f}/state",
        f"SlurmdSpoolDir={f}/spool",
        f"SlurmctldPidFile={f}/slurmctld.pid",
        f"SlurmdPidFile={f}/slurmd.pid",
        f"SlurmctldLogFile={f}/log/slurmctld.log",
        f"SlurmdLogFile={f}/log/slurmd.log",
        "ProctrackType=proctrack/linuxproc",
        "TaskPlugin=task/none",
        "SelectType=select/cons_tres",
        "SelectTypeParameters=CR_CPU_Memory",
        "DefMemPerCPU=500",
        "SlurmdParameters=config_overrides",
        "ReturnToService=2",
        "MpiDefault=none",
        "JobAcctGatherType=jobacct_gather/none",
        "AccountingStorageType=accounting_storage/none",
        "KillWait=5",
        "MinJobAge=2",
        f"NodeName=localhost NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN",
        "PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP",
        ""])


class LocalSlurm:
    """One node of ``cpus`` CPUs and ``memory_mb`` MB; a context manager (start, stop)."""

    def __init__(self, cpus=2, memory_mb=4000, folder=None, die_with_owner=True):
        """``die_with_owner``: the daemons get SIGTERM when this process dies, however it
        dies (``PR_SET_PDEATHSIG``); False for a cluster left up (``make slurm-up``)."""
        self.cpus, self.memory_mb = cpus, memory_mb
        self.folder = folder
        self.die_with_owner = die_with_owner
        self.children = {}
        self.attached = {}  # daemons another process started (``attach``): name -> pid
        self._hosts_bound = False

    @property
    def conf(self):
        return os.path.join(self.folder, "slurm.conf")

    def env(self):
        """What a client (sbatch, squeue, dask-jobqueue) needs in its environment."""
        return dict(os.environ, SLURM_CONF=self.conf)

    def write_jobqueue(self, folder, memory="1GB", walltime="00:20:00", python=None):
        """``folder/jobqueue.yaml`` for the sweep's ``--cluster slurm`` on this cluster, and for
        ``--cluster pbs`` through SLURM's Torque wrappers (``qsub``, ``qdel``; sbatch reads the
        ``#PBS`` lines); point ``DASK_CONFIG`` at ``folder``. ``python``: each job's Python
        (default the checkout's yade-env; a container runtime's command for the image).
        Returns ``folder``."""
        os.makedirs(folder, exist_ok=True)
        python = python or f"{REPO}/capillary_law/yade-env python3"
        with open(os.path.join(folder, "jobqueue.yaml"), "w") as fh:
            fh.write("jobqueue:\n" + "".join(JOBQUEUE.format(kind=k, memory=memory, walltime=walltime, python=python,
                                                              folder=folder) for k in ("slurm", "pbs")))
        return folder

    def command(self, *args, timeout=20, check=True):
        """A SLURM client command against this cluster; its completed process."""
        return subprocess.run(list(args), env=self.env(), capture_output=True, text=True, timeout=timeout, check=check)

    def start(self, timeout=60):
        reason = unavailable_reason()
        if reason:
            raise Unavailable(reason)
        self.folder = self.folder or tempfile.mkdtemp(prefix="wetgran-slurm-")
        os.makedirs(self.folder, exist_ok=True)
        os.chmod(self.folder, 0o755)
        try:
            os.makedirs(os.path.join(self.folder, "log"), exist_ok=True)
            self._bind_hosts()
            self._start_munge()
            ctld, slurmd = free_ports(2)
            with open(self.conf, "w") as fh:
                fh.write(slurm_conf(self.folder, ctld, slurmd, self.cpus, self.memory_mb))
            with open(os.path.join(self.folder, "cgroup.conf"), "w") as fh:
                fh.write("CgroupPlugin=disabled\n")
            for d in ("state", "spool", "log"):
                os.makedirs(os.path.join(self.folder, d), exist_ok=True)
            for name, args in (("slurmctld", ["-D", "-i"]), ("slurmd", ["-D", "-N", "localhost"])):
                self._spawn(name, [DAEMONS[name], *args, "-f", self.conf])
            self._write_state()
            self._wait_idle(timeout)
        except BaseException:
            self.stop()
            raise
        return self

    def _bind_hosts(self):
        """The host name at 127.0.0.1, in this mount namespace only."""
        hosts = os.path.join(self.folder, "hosts")
        with open("/etc/hosts") as fh:
            text = fh.read()
        with open(hosts, "w") as fh:
            fh.write(text + f"127.0.0.1\t{socket.gethostname()}\n")
        subprocess.run(["mount", "--bind", hosts, "/etc/hosts"], check=True)
        self._hosts_bound = True

    def _start_munge(self):
        sock_dir, key_dir = os.path.join(self.folder, "munge"), os.path.join(self.folder, "munge-key")
        for d, mode in ((sock_dir, 0o755), (key_dir, 0o700)):
            os.makedirs(d, exist_ok=True)
            shutil.chown(d, "munge", "munge")
            os.chmod(d, mode)
        key = os.path.join(key_dir, "munge.key")
        with open(key, "wb") as fh:
            fh.write(os.urandom(1024))
        shutil.chown(key, "munge", "munge")
        os.chmod(key, 0o400)
        socket_path = f"{sock_dir}/munge.socket"
        # setpriv sets the parent-death signal again after its change of user, which clears it
        death = ["--pdeathsig=TERM"] if self.die_with_owner else []
        self._spawn("munged", ["setpriv", "--reuid=munge", "--regid=munge", "--clear-groups", *death, DAEMONS["munged"],
                               "--foreground", f"--socket={socket_path}", f"--key-file={key}",
                               f"--pid-file={sock_dir}/munged.pid", f"--log-file={sock_dir}/munged.log",
                               f"--seed-file={sock_dir}/munged.seed", "--origin=127.0.0.1"])
        end = time.time() + 10
        while not os.path.exists(socket_path):
            if self.children["munged"].poll() is not None or time.time() > end:
                raise RuntimeError(f"munged did not start: {self.log_tail('munged')}")
            time.sleep(0.1)

    def _spawn(self, name, argv):
        """A daemon as a child process in its own session, its output in ``log/<name>.out``."""
        out = open(os.path.join(self.folder, "log", name + ".out"), "w")
        self.children[name] = subprocess.Popen(argv, env=self.env(), stdout=out, stderr=subprocess.STDOUT,
                                               start_new_session=True,
                                               preexec_fn=processes.die_with_parent if self.die_with_owner else None)

    @classmethod
    def attach(cls, folder):
        """The cluster another process left up in ``folder`` (``make slurm-up``), to ``stop``;
        None when there is none."""
        path = os.path.join(folder, STATE)
        if not os.path.exists(path):
            return None
        cluster = cls(folder=folder)
        with open(path) as fh:
            cluster.attached = json.load(fh)["pids"]
        return cluster

    def _pids(self):
        return dict(self.attached, **{n: p.pid for n, p in self.children.items()})

    def _write_state(self):
        with open(os.path.join(self.folder, STATE), "w") as fh:
            json.dump(dict(pids=self._pids(), conf=self.conf), fh)

    def _wait_idle(self, timeout):
        end = time.time() + timeout
        while time.time() < end:
            for name, p in self.children.items():
                if p.poll() is not None:
                    raise RuntimeError(f"{name} exited with status {p.returncode}: {self.log_tail(name)}")
            try:
                if "idle" in self.command("sinfo", "-h", "-o", "%t", timeout=5, check=False).stdout:
                    return
            except subprocess.TimeoutExpired:
                pass
            time.sleep(0.5)
        raise RuntimeError(f"the node was not idle within {timeout} s: {self.log_tail('slurmd')}")

    def log_tail(self, name, lines=5):
        path = os.path.join(self.folder, "log", name + ".out")
        return " | ".join(open(path).read().splitlines()[-lines:]) if os.path.exists(path) else "(no log)"

    def jobs(self):
        """Job ids in the queue now."""
        out = self.command("squeue", "-h", "-o", "%i", check=False).stdout
        return [j for j in out.split() if j]

    def stop(self):
        """Cancel every job, end the daemons (TERM, then KILL after 10 s), unbind ``/etc/hosts``
        and remove the folder."""
        if self.folder and os.path.exists(self.conf) and "slurmctld" in self._pids():
            try:
                self.command("scancel", "--user=root", timeout=10, check=False)
                end = time.time() + DRAIN
                while self.jobs() and time.time() < end:
                    time.sleep(0.5)
            except subprocess.TimeoutExpired:
                pass
        pids = self._pids() if self.folder else {}
        end_processes(pids.values(), self.children.values())
        end_processes(step_daemons())  # a step still ending when slurmd went
        if self._hosts_bound:
            subprocess.run(["umount", "/etc/hosts"], check=False)
            self._hosts_bound = False
        if self.folder:
            shutil.rmtree(self.folder, ignore_errors=True)
        self.children, self.attached = {}, {}

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


def end_processes(pids, children=(), grace=10.0):
    """SIGTERM to each pid, SIGKILL to those alive after ``grace`` seconds; children reaped."""
    pids = [p for p in pids if p]
    for p in pids:
        try:
            os.kill(p, signal.SIGTERM)
        except ProcessLookupError:
            pass
    end = time.time() + grace
    for c in children:
        try:
            c.wait(max(0.1, end - time.time()))
        except subprocess.TimeoutExpired:
            pass
    while time.time() < end and any(_alive(p) for p in pids):
        time.sleep(0.1)
    for p in pids:
        if _alive(p):
            os.kill(p, signal.SIGKILL)
    for c in children:
        c.wait()


def step_daemons():
    """Pids of the ``slurmstepd`` processes in this root (they outlive slurmd by design)."""
    me, out = os.readlink("/proc/self/root"), []
    for d in os.listdir("/proc"):
        try:
            if d.isdigit() and open(f"/proc/{d}/comm").read().strip() == "slurmstepd" and os.readlink(f"/proc/{d}/root") == me:
                out.append(int(d))
        except OSError:
            pass
    return out


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is dead; /proc says so
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False
