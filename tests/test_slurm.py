"""The sweep on a real SLURM: a single-node cluster on loopback inside the root
(``yade_scripts.testing.slurm_local``), jobs submitted by dask-jobqueue's SLURMCluster. Where SLURM
cannot start the module skips with the reason; under ``CI=true`` that fails instead."""
import contextlib
import json
import os
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from tests.sockets import is_loopback, listening, process_tree
from yade_scripts.testing import slurm_local

pytestmark = [pytest.mark.yade, pytest.mark.slow]

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TABLE = "description N I P_star strain record_every checkpoint_every\n{rows}"


@pytest.fixture(scope="module")
def slurm():
    reason = slurm_local.unavailable_reason()
    if reason:
        if os.environ.get("CI") == "true":
            pytest.fail(f"SLURM cannot start here ({reason}); under CI a skip would hide it")
        pytest.skip(reason)
    cluster = slurm_local.LocalSlurm(cpus=2, memory_mb=4000).start()
    pids = list(cluster._pids().values())
    yield cluster
    cluster.stop()
    # nothing left behind: no daemon, no job step, no mount
    assert not [p for p in pids if slurm_local._alive(p)] and not slurm_local.step_daemons()
    assert " /etc/hosts " not in open("/proc/self/mountinfo").read()


def _sweep(slurm, table, out, cache, tmp, *extra, memory="1GB", timeout=600, wait=True, kind="slurm", python=None):
    cfg = slurm.write_jobqueue(str(tmp / "dask-config"), memory=memory, python=python)
    # started in tmp: the Torque wrappers' qsub writes each job's output files where it is called
    env = dict(slurm.env(), DASK_CONFIG=cfg, WETGRAN_PACKINGS=cache,
               PYTHONPATH=os.pathsep.join(filter(None, (REPO, os.environ.get("PYTHONPATH")))))
    cmd = [sys.executable, "-m", "yade_scripts.sweep", str(table), "--out", str(out), "--cluster", kind, *extra]
    if not wait:
        return subprocess.Popen(cmd, cwd=tmp, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=timeout)


def test_two_jobs_run_three_runs_over_tls_and_leave_the_queue_empty(slurm, cache, tmp_path):
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="a 64 0.1 inf 0.2 0.02 0.1\nb 64 0.1 1 0.2 0.02 0.1\nc 64 0.2 inf 0.2 0.02 0.1\n"))
    done = _sweep(slurm, table, tmp_path / "out", cache, tmp_path, "--jobs", "2", "--tls")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    rows = pd.read_csv(tmp_path / "out" / "summary.csv")
    assert sorted(rows["run"]) == ["a", "b", "c"] and (rows["status"] == "complete").all()
    assert slurm.jobs() == []  # the sweep's close cancelled its jobs
    assert "scheduler at tls://127.0.0.1:" in done.stdout  # TLS, with the sweep's temporary credentials
    listeners = listening(slurm._pids().values())
    assert listeners and all(is_loopback(address) for _, _, address, _ in listeners), listeners


def _wait_for(predicate, proc, seconds, what):
    end = time.time() + seconds
    while not predicate():
        assert proc.poll() is None, f"the sweep ended before {what}: " + proc.stdout.read()[-3000:]
        assert time.time() < end, f"no {what} within {seconds} s"
        time.sleep(0.5)


def _strain_of_checkpoint(folder):
    try:
        return json.loads((folder / "checkpoint.json").read_text())["strain"]
    except (OSError, ValueError):
        return 0.0


def _assert_records_whole(folder):
    """A run's records after a retry: strain increasing at its recording period, none doubled
    (a gap of 0 or less) and none lost (a gap of 1.5 periods or more)."""
    gaps = np.diff(pd.read_csv(folder / "timeseries.csv")["strain"].to_numpy())
    assert (gaps > 0).all() and gaps.max() < 1.5 * np.median(gaps), gaps


@contextlib.contextmanager
def _two_runs_checkpointed(slurm, cache, tmp_path, strain, kind="slurm"):
    """A sweep of runs p (dry) and q (P* = 1) on 2 jobs, started and waited for until both have a
    checkpoint at strain 0.2: yields (the sweep's process, its folder); killed on the way out."""
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows=f"p 64 0.01 inf {strain} 0.01 0.2\nq 64 0.01 1 {strain} 0.01 0.2\n"))
    out = tmp_path / "out"
    proc = _sweep(slurm, table, out, cache, tmp_path, "--jobs", "2", wait=False, kind=kind)
    try:
        _wait_for(lambda: all(_strain_of_checkpoint(out / n) >= 0.2 for n in "pq"), proc, 300, "checkpoints")
        yield proc, out
    finally:
        proc.kill()


def _finished(proc, out):
    """The sweep's output once it ended with both runs complete."""
    stdout, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, stdout[-3000:]
    rows = pd.read_csv(out / "summary.csv")
    assert sorted(rows["run"]) == ["p", "q"] and (rows["status"] == "complete").all()
    return stdout


def _tried_again(folder):
    """Whether the run in ``folder`` has a second try (its attempts.json)."""
    try:
        return len(json.loads((folder / "attempts.json").read_text())) >= 2
    except (OSError, ValueError):
        return False


def _job_running(out, run):
    """The job of the worker that runs ``run`` (its last try's worker)."""
    return _job_of(json.loads((out / run / "attempts.json").read_text())[-1]["worker_pid"])


def test_cancelled_jobs_are_replaced_and_their_runs_resumed(slurm, cache, tmp_path):
    """scancel of every job mid-run: adapt submits new ones, each run is tried again from its
    checkpoint, and no record is lost or doubled."""
    with _two_runs_checkpointed(slurm, cache, tmp_path, 0.6) as (proc, out):
        # what the jobs (workers, nannies, runs) and the sweep (the scheduler) listen on: loopback only
        jobs = set().union(*(process_tree(p) for p in slurm_local.step_daemons()))
        listeners = listening(jobs | process_tree(proc.pid))
        outside = [(pid, open(f"/proc/{pid}/cmdline").read().replace("\0", " ")[:120], str(a), port)
                   for pid, _, a, port in listeners if not is_loopback(a)]
        assert len(listeners) >= 3 and not outside, outside
        before = slurm.jobs()
        slurm.command("scancel", "--user=root")
        _wait_for(lambda: set(slurm.jobs()) - set(before), proc, 120, "replacement jobs")
        _finished(proc, out)
    for n in "pq":
        tries = json.loads((out / n / "attempts.json").read_text())
        assert len(tries) == 2, tries  # the cancelled try and the one that finished
        _assert_records_whole(out / n)
    assert slurm.jobs() == []


def _job_of(pid):
    """The SLURM job id a process runs in (its environment's SLURM_JOB_ID)."""
    env = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
    return next(v.split(b"=", 1)[1].decode() for v in env if v.startswith(b"SLURM_JOB_ID="))


def test_one_cancelled_job_is_replaced_and_only_its_run_tried_again(slurm, cache, tmp_path):
    """scancel of the job running one run, the other job left alone: that run is tried again
    from its checkpoint on a replacement job, and its records have no gap and no double."""
    with _two_runs_checkpointed(slurm, cache, tmp_path, 1.2) as (proc, out):
        # The run with more left to go: when both have a checkpoint, the one that started first
        # may be near its end (with p fixed, a faster step let p finish before its scancel).
        victim = min("pq", key=lambda n: _strain_of_checkpoint(out / n))
        job = _job_running(out, victim)
        others = set(slurm.jobs()) - {job}
        slurm.command("scancel", job)
        # A new job, or the other one: when the local SLURM started only one of the two jobs
        # (the node's CPUs still held by the previous test's), the pending one takes the run over.
        _wait_for(lambda: set(slurm.jobs()) - others - {job} or _tried_again(out / victim), proc, 120, "a replacement job")
        assert others <= set(slurm.jobs()), "the other job was cancelled too"
        _finished(proc, out)
    tries = json.loads((out / victim / "attempts.json").read_text())
    assert len(tries) == 2 and tries[0]["worker_pid"] != tries[1]["worker_pid"], tries
    for n in "pq":
        _assert_records_whole(out / n)
    assert slurm.jobs() == []


def test_a_refused_submission_stops_the_sweep_with_the_batch_systems_message(slurm, cache, tmp_path):
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="a 64 0.1 inf 0.1 0.02 0.1\n"))
    t0 = time.time()
    done = _sweep(slurm, table, tmp_path / "out", cache, tmp_path, "--jobs", "1", memory="999GB", timeout=120)
    assert done.returncode == 1 and time.time() - t0 < 60
    assert "Memory specification can not be satisfied" in done.stdout, done.stdout[-3000:] + done.stderr[-3000:]
    assert "the same command resumes them" in done.stdout
    assert slurm.jobs() == []  # nothing left queued


def test_no_workers_for_the_stated_time_stops_the_sweep(slurm, cache, tmp_path):
    """Jobs that never start (the node drained): the sweep stops after --worker-wait."""
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="a 64 0.1 inf 0.1 0.02 0.1\n"))
    slurm.command("scontrol", "update", "nodename=localhost", "state=drain", "reason=test")
    try:
        t0 = time.time()
        done = _sweep(slurm, table, tmp_path / "out", cache, tmp_path, "--jobs", "1", "--worker-wait", "15", timeout=120)
        took = time.time() - t0
    finally:
        slurm.command("scontrol", "update", "nodename=localhost", "state=resume")
    assert done.returncode == 1 and 15 <= took < 60, (took, done.stdout[-2000:])
    assert "no worker for" in done.stdout and "the same command resumes them" in done.stdout
    assert slurm.jobs() == []


def test_pbs_through_the_torque_wrappers_submits_cancels_and_refuses(slurm, cache, tmp_path):
    """--cluster pbs with SLURM's qsub/qdel: the jobs run, qdel of one job has its run tried
    again, and memory above the node's is refused with the message (so the #PBS lines count)."""
    with _two_runs_checkpointed(slurm, cache, tmp_path, 1.2, kind="pbs") as (proc, out):
        slurm.command("qdel", _job_running(out, "p"))
        stdout = _finished(proc, out)
    assert "keeping 2 pbs job(s)" in stdout, stdout[-3000:]
    assert len(json.loads((out / "p" / "attempts.json").read_text())) == 2
    for n in "pq":
        _assert_records_whole(out / n)
    table = tmp_path / "t.table"  # the same runs, asking for more memory than the node has
    refused = _sweep(slurm, table, tmp_path / "big", cache, tmp_path, "--jobs", "1", memory="999GB", timeout=120,
                     kind="pbs")
    assert refused.returncode == 1 and "Memory specification can not be satisfied" in refused.stdout, refused.stdout[-2000:]
    assert list(tmp_path.glob("tmp*.sh.o*")), "qsub's job output files, in the folder it was called in"
    assert slurm.jobs() == []


def test_jobs_start_their_workers_in_the_container_image(slurm, image, cache, tmp_path):
    # dask-jobqueue's python setting runs each job's worker through Charliecloud in the image
    # (make image), with the image's own package; the sweep's folders are under /tmp, which
    # ch-run shares with the node.
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="a 64 0.1 inf 0.2 0.02 0.1\nb 64 0.1 1 0.2 0.02 0.1\n"))
    python = f"env USER=wetgran ch-run --write-fake {image} -- wetgran-env python3"  # ch-run wants a $USER
    done = _sweep(slurm, table, tmp_path / "out", cache, tmp_path, "--jobs", "2", python=python)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    rows = pd.read_csv(tmp_path / "out" / "summary.csv")
    assert sorted(rows["run"]) == ["a", "b"] and (rows["status"] == "complete").all()
    assert slurm.jobs() == []
