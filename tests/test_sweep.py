"""Sweeps on a local Dask cluster: rows, restarts that skip, a killed worker, a bad table,
and the SLURM job script of the documented configuration."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from tests.sockets import is_loopback, listening, process_tree

pytestmark = [pytest.mark.yade, pytest.mark.slow]

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TABLE = "description N I P_star strain record_every checkpoint_every\n{rows}"


def _sweep(table, out, cache, *extra, wait=True, start_new_session=False):
    cmd = [sys.executable, "-m", "yade_scripts.sweep", str(table), "--out", str(out), "--workers", "2", *extra]
    env = dict(os.environ, WETGRAN_PACKINGS=cache)
    if not wait:
        return subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=start_new_session)
    return subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=600)


def _until_checkpointed(proc, folder, strain):
    """Wait (at most 300 s) until the run in ``folder`` has checkpointed past ``strain``."""
    deadline = time.time() + 300
    while True:
        assert proc.poll() is None and time.time() < deadline, proc.stdout.read()[-3000:]
        try:
            if json.loads((folder / "checkpoint.json").read_text())["strain"] >= strain:
                return
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.2)


def test_three_runs_then_a_second_start_skips_them(cache, tmp_path):
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="a 200 0.1 inf 1 0.01 0.5\nb 200 0.1 1 1 0.01 0.5\nc 200 0.2 inf 1 0.01 0.5\n"))
    t0 = time.time()
    first = _sweep(table, tmp_path / "out", cache)
    first_time = time.time() - t0
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    rows = pd.read_csv(tmp_path / "out" / "summary.csv")
    assert sorted(rows["run"]) == ["a", "b", "c"] and rows["mu_star"].notna().all()
    assert (rows["status"] == "complete").all()
    tries = {n: json.loads((tmp_path / "out" / n / "attempts.json").read_text()) for n in "abc"}
    assert all(len(t) == 1 and t[0]["outcome"] == "complete" for t in tries.values())
    assert not (tmp_path / "out" / "state").exists()  # a run's state lives in its folder only
    t0 = time.time()
    second = _sweep(table, tmp_path / "out", cache)
    assert second.returncode == 0 and "3 done already, 0 to run" in second.stdout
    assert time.time() - t0 < first_time / 2  # nothing ran: no cluster, no run
    assert {n: json.loads((tmp_path / "out" / n / "attempts.json").read_text()) for n in "abc"} == tries


def test_a_killed_worker_is_retried_and_its_run_resumed(cache, tmp_path):
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="long 200 0.1 1 3 0.01 0.3\n"))
    out = tmp_path / "out"
    proc = _sweep(table, out, cache, wait=False)
    try:
        _until_checkpointed(proc, out / "long", 0.6)  # the run has checkpointed and gone on
        tries = json.loads((out / "long" / "attempts.json").read_text())
        assert len(tries) == 1 and "ended" not in tries[0]  # running
        sockets = listening(process_tree(proc.pid))
        assert sockets and all(is_loopback(a) for _, _, a, _ in sockets), sockets  # scheduler and workers: loopback
        assert 8787 not in {port for _, _, _, port in sockets}, sockets  # the dashboard's port: only with --dashboard
        os.kill(tries[0]["worker_pid"], signal.SIGKILL)
        output = proc.communicate(timeout=600)[0]
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, output[-3000:]
    tries = json.loads((out / "long" / "attempts.json").read_text())
    assert len(tries) == 2 and "ended" not in tries[0] and tries[1]["outcome"] == "complete"  # one counter, in the run
    assert "resuming" in (out / "long" / "run.log").read_text()
    ts = pd.read_csv(out / "long" / "timeseries.csv")
    steps = np.diff(ts["iter"])
    assert (steps == steps[0]).all() and ts["strain"].iloc[-1] == pytest.approx(3.0, abs=0.011)


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_a_stopped_sweep_spends_no_try_and_resumes(cache, tmp_path, how):
    # Ctrl-C in a terminal sends SIGINT to the whole process group (the sweep, the Dask
    # workers, the runs); SIGTERM to the sweep alone is what a batch system sends. Either way
    # the run checkpoints and its try does not count, or three stops would fail it (--tries 3).
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="long 200 0.1 1 2 0.01 0.3\n"))
    out = tmp_path / "out"
    stopped_at = 0.0
    for stop in range(3):
        proc = _sweep(table, out, cache, wait=False, start_new_session=True)
        try:
            # A checkpoint of this start's own (past the one the last stop wrote): the sweep's
            # handler is in place; a signal before it would kill the sweep at its imports.
            _until_checkpointed(proc, out / "long", max(0.3 * (stop + 1), stopped_at + 1e-9))
            if how == "ctrl-c":
                os.killpg(proc.pid, signal.SIGINT)
            else:
                proc.send_signal(signal.SIGTERM)
            output = proc.communicate(timeout=120)[0]
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
        assert proc.returncode == 1 and "start it again to finish the rest" in output, output[-3000:]
        tries = json.loads((out / "long" / "attempts.json").read_text())
        assert [t.get("outcome") for t in tries] == ["stopped"] * (stop + 1), (tries, output[-3000:])
        stopped_at = json.loads((out / "long" / "checkpoint.json").read_text())["strain"]
    last = _sweep(table, out, cache)
    assert last.returncode == 0, last.stdout[-3000:] + last.stderr[-3000:]
    tries = json.loads((out / "long" / "attempts.json").read_text())
    assert [t.get("outcome") for t in tries] == ["stopped"] * 3 + ["complete"]
    ts = pd.read_csv(out / "long" / "timeseries.csv")
    assert ts["strain"].iloc[-1] == pytest.approx(2.0, abs=0.011)


def test_a_bad_table_starts_nothing(cache, tmp_path):
    table = tmp_path / "t.table"
    table.write_text(TABLE.format(rows="a 200 0.1 inf 1 0.01 0.5\na 200 2 inf 1 0.01 0.5\n"))
    done = _sweep(table, tmp_path / "out", cache)
    assert done.returncode != 0 and "nothing starts" in done.stderr
    assert "I = 2.0" in done.stderr and "same description" in done.stderr
    assert not (tmp_path / "out").exists()


def test_the_documented_slurm_configuration_renders_its_job_script():
    import dask
    import yaml
    from dask_jobqueue import SLURMCluster
    with open(os.path.join(REPO, "yade_scripts", "tables", "dask-jobqueue.yaml")) as fh:
        config = yaml.safe_load(fh)
    # A test listens on loopback only: the scheduler a real cluster reaches on its network is
    # moved to 127.0.0.1 here, its HTTP server to a free port (another sweep may hold 8787).
    config["jobqueue"]["slurm"]["scheduler-options"] = {"host": "127.0.0.1", "dashboard_address": "127.0.0.1:0"}
    # As dask merges a file in ~/.config/dask into its defaults: key by key.
    flat = {f"jobqueue.{system}.{k}": v for system, keys in config["jobqueue"].items() for k, v in keys.items()}
    with dask.config.set(flat):
        with SLURMCluster() as cluster:
            script = cluster.job_script()
    for line in ("#SBATCH -J wetgran", "#SBATCH -n 1", "#SBATCH --cpus-per-task=1", "#SBATCH --mem=", "#SBATCH -t 24:00:00"):
        assert line in script, script
    assert "yade-env python3 -m distributed.cli.dask_worker" in script and "--nthreads 1" in script
