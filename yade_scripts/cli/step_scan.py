"""``make step-scan``: the largest time step that keeps mu*, Phi and z_c within their
targets of the reference step at one state point (MODEL.md section 6, ``analysis.step_scan``).

    capillary_law/yade-env python3 -m yade_scripts.cli.step_scan FROM OUT [--I I]
        [--factors 0.05,0.1,0.2,0.3] [--impact 0] [--strain 3] [--start 1] [--lead-in 1.5]

A setting is a ``dt_factor`` with an ``impact_fraction`` (``--impact``: one for all, or one
per factor; 0, the default, leaves the factor alone to set the step), listed from the
smallest step, the reference, up. ``FROM`` is a run folder with a checkpoint in steady
shear (a chain of ``make quasistatic-local``). At its own I every setting's run continues
from that checkpoint: the runs share their start, so their differences are paired. At
another ``--I`` a lead-in run, continued from ``FROM`` with the reference setting, shears
``--lead-in`` strain first (a continuation's transient, MODEL.md section 3) and the
settings continue from its end. Each run shears a fixed ``--strain``, averaged from
``--start``. Resumable: a run that reached ``--strain`` is kept, one with a checkpoint
resumes, and a larger ``--strain`` extends the runs (a scan grows until its intervals are
narrow enough). Writes
``OUT/scan.csv`` and ``OUT/report.md`` (``--report-only``: of the runs as they are, e.g. some
stopped short of ``--strain``). One thread per run (``OMP_NUM_THREADS``, the
Makefile's 1).
"""
import argparse
import dataclasses
import os

import pandas as pd

from analysis import step_scan
from yade_scripts.core import runfolder, states
from yade_scripts.core.params import ShearParams


def _run(name, above, params, out):
    """The run ``out/name`` to ``params.strain``: kept when it ended there, resumed (and
    extended) from its checkpoint, or continued from ``above``. Returns its folder."""
    from yade_scripts.shear import ShearRun
    folder = os.path.join(out, name)
    f = runfolder.RunFolder(folder)
    done = f.summary()
    if done is not None and f.state() in states.FINAL and done["strain"] >= params.strain - params.record_every:
        return folder
    with open(os.path.join(out, name + ".log"), "a") as log:
        if f.exists(runfolder.CHECKPOINT_META):
            ShearRun.resume(folder, strain=params.strain, log=log).run()
        else:
            ShearRun.continue_from(above, params, folder, log=log).run()
    state = runfolder.RunFolder(folder).state()
    print(f"step-scan: {name}: {state}", flush=True)
    if state == states.STOPPED:  # Ctrl-C or SIGTERM: the scan stops with it
        raise SystemExit(f"step-scan: stopped in {name}; the same command resumes the scan")
    return folder


def settings(factors, impact):
    """[(label, dt_factor, impact_fraction)] from the option strings, in their order."""
    f = [float(x) for x in factors.split(",")]
    i = [float(x) for x in impact.split(",")]
    if len(i) not in (1, len(f)):
        raise SystemExit(f"--impact gives {len(i)} values for {len(f)} factors: give one, or one per factor")
    i = i * len(f) if len(i) == 1 else i
    return [(f"dt{a:g}" + (f"-impact{b:g}" if b else ""), a, b) for a, b in zip(f, i)]


def scan(source, out, steps, I=None, strain=3.0, start=1.0, lead_in=1.5, run=True):
    """Run the scan (``_run`` per setting of ``steps``, see ``settings``); {label: run folder}.
    ``run`` False: the folders as they are (``--report-only``)."""
    if not run:
        return {label: os.path.join(out, label) for label, _, _ in steps}
    base = ShearParams.from_record(runfolder.RunFolder(source).checkpoint_meta()["params"])
    I = base.I if I is None else I
    fixed = dict(I=I, target_mu=0.0, target_phi=0.0, checkpoint_every=1.0)
    os.makedirs(out, exist_ok=True)
    if I != base.I:
        _, f, i = steps[0]
        lead = dataclasses.replace(base, dt_factor=f, impact_fraction=i, strain=lead_in, steady_from=lead_in / 2, **fixed)
        source = _run(f"lead-in-I{I:g}", source, lead, out)
    return {label: _run(label, source, dataclasses.replace(base, dt_factor=f, impact_fraction=i, strain=strain,
                                                           steady_from=start, **fixed), out)
            for label, f, i in steps}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("source", metavar="FROM")
    ap.add_argument("out", metavar="OUT")
    ap.add_argument("--I", type=float, default=None)
    ap.add_argument("--factors", default="0.05,0.1,0.2,0.3")
    ap.add_argument("--impact", default="0")
    ap.add_argument("--strain", type=float, default=3.0)
    ap.add_argument("--start", type=float, default=1.0)
    ap.add_argument("--lead-in", type=float, default=1.5)
    ap.add_argument("--report-only", action="store_true", help="the report of the runs as they are, running nothing")
    a = ap.parse_args(argv)
    steps = settings(a.factors, a.impact)
    folders = scan(a.source, a.out, steps, a.I, a.strain, a.start, a.lead_in, run=not a.report_only)
    runs = {label: runfolder.RunFolder(d) for label, d in folders.items()}
    table = step_scan.scan_table({label: r.timeseries() for label, r in runs.items()}, steps[0][0], a.start)
    costs = pd.DataFrame([step_scan.run_cost(label, r.summary()) for label, r in runs.items()])
    runfolder.write_csv(os.path.join(a.out, "scan.csv"), table)
    print(open(step_scan.write_report(a.out, table, costs)).read())


if __name__ == "__main__":
    main()
