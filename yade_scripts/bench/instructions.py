"""``make bench-instructions``: the instructions a step costs, per engine, counted by
callgrind (valgrind), one thread, N = 4000 (``BENCH_N``), dry and wet, I = 0.1 and 1e-3,
each from its own steady state (``bench.states``).

Where the host's speed drifts by more than a change gains (issue 32: 2x between rounds), a
count of instructions is exact and the same on every x86-64 machine for the same build:
two builds compared this way differ by what the change did, not by the minutes they ran
in. It is not a time (a cache miss costs no instruction; see `make bench-shear` for the
speed), so a claim of speed still needs one; the count says which part of the step a
change touched, and by how much.

Each case runs twice under callgrind, collecting inside ``Scene::moveToNextTimeStep``
only: ``BENCH_WARMUP`` steps (200; the collider's first, full run after loading is among
them) and ``BENCH_WARMUP + BENCH_STEPS`` (100); the difference is the steps after the
warm-up. Under callgrind a step is about 50x slower: a case took 4-5 minutes here (both runs).
"""
import os
import re
import shutil
import subprocess
import sys

from yade_scripts.bench import common, rounds, states

CASES = [(False, 0.1), (False, 1e-3), (True, 0.1), (True, 1e-3)]
STEP = "yade::Scene::moveToNextTimeStep()"
# The step's parts as the table shows them: a row's name and its function (inclusive counts).
PARTS = [("PendularLoop", "yade::PendularLoop::action()"),
         ("  its lanes", "yade::pendular::lanes::four<"),
         ("SphereNewtonIntegrator", "yade::SphereNewtonIntegrator::action()"),
         ("  sincos (orientation)", "__sincos_fma"),
         ("InsertionSortCollider", "yade::InsertionSortCollider::action()"),
         ("ForceResetter", "yade::ForceResetter::action()"),
         ("SimpleShearServo", "yade::SimpleShearServo::action()")]
_ROW = re.compile(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+(\S.*)$")


def inclusive_counts(annotated):
    """{function: inclusive instructions} from ``callgrind_annotate --inclusive=yes`` text,
    the function as it names it (``file:function [object]``; ``PROGRAM TOTALS`` too). A
    function listed under several files (libm's sincos) is summed."""
    counts = {}
    for line in annotated.splitlines():
        m = _ROW.match(line)
        if m:
            name = re.sub(r" \[[^\]]*\]$", "", m.group(2))  # its object file
            if name != "PROGRAM TOTALS":
                name = name.split(":", 1)[1]  # its source file, or ???
            counts[name] = counts.get(name, 0) + int(m.group(1).replace(",", ""))
    return counts


def part(counts, function):
    """The instructions of ``function`` in ``counts``: a name, or a template's up to its
    ``<``, which matches each instance (their names start with the return type)."""
    return sum(v for k, v in counts.items() if k == function or (function.endswith("<") and function in k))


def per_step(short, long, steps):
    """Each part's instructions per step, and the whole step's, from the counts of two runs
    that differ by ``steps`` steps."""
    rows = {name: (part(long, f) - part(short, f)) / steps for name, f in PARTS}
    rows["the step"] = (part(long, STEP) - part(short, STEP)) / steps
    return rows


def count(wet, I, steps):
    """Inclusive instruction counts of a case run ``steps`` steps under callgrind."""
    out = os.path.join(common.OUT, f"callgrind-{'wet' if wet else 'dry'}-I{I:g}-{steps}.out")
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--collect-atstart=no", f"--toggle-collect={STEP}",
           sys.executable, "-m", "yade_scripts.bench.instructions", "--child", str(int(wet)), repr(I), str(steps)]
    subprocess.run(cmd, check=True, capture_output=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", out], check=True, capture_output=True,
                          text=True).stdout
    os.remove(out)
    return inclusive_counts(text)


def main():
    N, warmup, steps = rounds.sizes(sys.argv, 100)
    if "--child" in sys.argv:
        from yade_scripts import shear
        wet, I, n = sys.argv[-3:]
        states.start(N, bool(int(wet)), float(I), "fast", os.path.join(common.OUT, "bench-instructions-run"))
        shear.O.run(int(n), True)
        return
    missing = [tool for tool in ("valgrind", "callgrind_annotate") if not shutil.which(tool)]
    if missing:
        raise SystemExit(f"bench-instructions: {' and '.join(missing)} not found: install valgrind (make bench-instructions "
                         "installs it into the YADE root)")
    os.makedirs(common.OUT, exist_ok=True)
    table = {}
    for wet, I in CASES:
        states.ensure(N, wet, I)
        print(f"bench-instructions: {'wet' if wet else 'dry'}, I = {I:g} under callgrind", file=sys.stderr, flush=True)
        table[(wet, I)] = per_step(count(wet, I, warmup), count(wet, I, warmup + steps), steps)
    names = [n for n, _ in PARTS] + ["the step"]
    lines = [f"# bench-instructions: N = {N}, one thread, instructions a step (callgrind), {steps} steps after {warmup}", "",
             "| part | " + " | ".join(f"{'wet' if w else 'dry'}, I = {i:g}" for w, i in CASES) + " |",
             "|---|" + "---|" * len(CASES)]
    for name in names:
        lines.append(f"| {name} | " + " | ".join(f"{table[c][name] / 1e6:.3f} M" for c in CASES) + " |")
    lines += ["", f"Per body (N = {N}), the whole step: "
              + ", ".join(f"{'wet' if w else 'dry'} I = {i:g}: {table[(w, i)]['the step'] / N:.0f}" for w, i in CASES)]
    common.publish(lines, os.path.join(common.OUT, "bench-instructions.md"))


if __name__ == "__main__":
    main()
