"""``make bench-sweep``: the same 8 small runs through the Dask sweep and through yade-batch,
alternated over rounds, each on all cores: wall-clock time, core use (the children's CPU time
over wall time times cores) and the sweep's overhead per run against yade-batch.
Goals: the sweep within 5% of yade-batch, under 1 s overhead per run, cores busy."""
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time

from yade_scripts.bench.common import env_int, publish

OUT = os.path.join("results", "bench-sweep")
RUNS = env_int("BENCH_RUNS", 8)
HEADER = "description N I P_star strain record_every checkpoint_every\n"
ROW = "{name} 256 0.1 1 2 0.01 1"


def _timed(cmd, env):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.time() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu / (wall * os.cpu_count())


def main():
    cores = os.cpu_count()
    shutil.rmtree(OUT, ignore_errors=True)
    os.makedirs(OUT)
    table = os.path.join(OUT, "bench.table")
    with open(table, "w") as fh:
        fh.write(HEADER)
        fh.writelines(ROW.format(name=f"r{k}") + "\n" for k in range(RUNS))
    env = dict(os.environ, WETGRAN_PACKINGS=os.path.join(OUT, "packings"))
    warm = os.path.join(OUT, "warm.table")  # one run prepares the shared packing, outside the timing
    with open(warm, "w") as fh:
        fh.write(HEADER + ROW.format(name="warm") + "\n")
    subprocess.run([sys.executable, "-m", "yade_scripts.sweep", warm, "--out", os.path.join(OUT, "warm"),
                    "--workers", "1"], env=env, check=True, stdout=subprocess.DEVNULL)
    results = {"yade-batch": [], "sweep": []}
    for k in range(env_int("BENCH_ROUNDS", 2)):
        for method in results:
            out = os.path.join(OUT, f"{method}-{k}")
            os.makedirs(out)
            if method == "yade-batch":
                cmd = ["yade-batch", "-j", str(cores), "--log", os.path.join(out, "@.log"), table,
                       os.path.join("yade_scripts", "cli", "batch_job.py")]
                results[method].append(_timed(cmd, dict(env, WETGRAN_BATCH_OUT=out)))
            else:
                cmd = [sys.executable, "-m", "yade_scripts.sweep", table, "--out", out]
                results[method].append(_timed(cmd, env))
            print(f"round {k} {method:10s} {results[method][-1][0]:6.1f} s wall, core use "
                  f"{results[method][-1][1]:.2f}", flush=True)
    batch = statistics.median(w for w, _ in results["yade-batch"])
    sweep = statistics.median(w for w, _ in results["sweep"])
    lines = [f"{RUNS} runs (N = 256, P* = 1, I = 0.1, strain 2), {cores} cores, medians of "
             f"{len(results['sweep'])} alternated rounds:",
             "| method | wall (s) | core use |", "|---|---|---|"]
    lines += [f"| {m} | {statistics.median(w for w, _ in r):.1f} | {statistics.median(u for _, u in r):.2f} |"
              for m, r in results.items()]
    lines += ["", f"sweep / yade-batch = {sweep / batch:.3f} (goal <= 1.05); overhead per run "
                  f"{(sweep - batch) * cores / RUNS:+.2f} s (goal < 1 s)"]
    publish(lines, os.path.join(OUT, "bench-sweep.md"))


if __name__ == "__main__":
    main()
