"""Stress-controlled simple shear of (wet) grains in YADE's periodic cell: the run controller.

One call builds a run and another drives it::

    from yade_scripts import shear
    run = shear.ShearRun.create(shear.ShearParams(N=500, I=0.1, P_star=1, strain=6), "results/my-run")
    run.run()              # unattended: progress, checkpoints, summary
    # or, in the yade shell: O.run(); then run.finish() for the summary

``ShearRun.resume(out_dir)`` continues from the last checkpoint, as ``O.load`` loads a
``.yade.gz``; a checkpoint loaded with ``O.load`` alone finds its run too (its recorders
call ``bound_run``). Batch mode (one job per parameter-table line): ``yade-batch table.txt
yade_scripts/cli/batch_job.py``.

The jobs are split: ``shear_scene`` builds the scene, ``recorder`` records (by column name,
from the schema of ``core.runfolder``), ``core.runfolder`` owns every file of the run folder
(checkpoints included), and ``core.summary`` computes the summary the run ends with. This
module controls: stepping, signals, checkpoints, mid-run changes, the end.
"""
import dataclasses
import json
import math
import os
import resource
import signal
import sys
import time
import uuid
import warnings

from yade import wrapper

from . import packing, pendular, scene, shear_scene, threads
from .core import model, runfolder, scene_spec, states, stopping, summary, timestep, units
from .core.params import ShearParams, continuation_problems
from .recorder import Recorder, divergence

O = scene.O
CHECKPOINT_TAG = "wetgran_checkpoint"  # O.tags entry: the checkpoint's metadata, saved with its scene
RUN_TAG = "wetgran_run"  # O.tags entry: the run the scene belongs to (its folder and a token)
_bound = None  # the run of the current scene; bound_run rebuilds it from the scene when missing


def bound_run():
    """The ShearRun of the current scene: the one that built or resumed it, or, for a scene
    loaded with ``O.load`` from a checkpoint, its run, bound again from the scene's tags."""
    tag = json.loads(O.tags[RUN_TAG]) if RUN_TAG in O.tags.keys() else None
    if _bound is not None and tag is not None and _bound.token == tag["token"]:
        return _bound
    if tag is None or CHECKPOINT_TAG not in O.tags.keys():
        raise RuntimeError("this scene belongs to no shear run: ShearRun.resume(folder) loads a run's checkpoint")
    print(f"shear: the scene was loaded without its run: binding it to {tag['folder']}", file=sys.stderr, flush=True)
    return ShearRun._bind(tag["folder"], json.loads(O.tags[CHECKPOINT_TAG]), sys.stderr)


def __getattr__(name):
    """``ACTIVE``: what the recorders of checkpoints of format version 2 call."""
    if name == "ACTIVE":
        return bound_run()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _engine(cls):
    return next(e for e in O.engines if isinstance(e, cls))


def _named(label):
    return next(e for e in O.engines if getattr(e, "label", "") == label)


def _functors():
    """(geometry, physics, law) functors of the scene's interaction loop."""
    return pendular.functors(pendular.interaction_loop(O.engines))


def _apply_liquid(liquid):
    """The liquid of ``liquid`` (``SceneSpec.liquid``) given to the running scene's functor and pairs."""
    pendular.change_liquid(_engine(wrapper.InsertionSortCollider), pendular.interaction_loop(O.engines),
                           pendular.capillary_physics(**liquid), units.RADIUS)


def _spec(params):
    """``scene_spec.spec`` of ``params`` for the running scene: with its bridges' volume as it
    is now (the liquid-conserving variant moves it away from ``params.V``)."""
    return scene_spec.spec(params, _functors()[1].volumeRatio if params.wet else None)


def _guard():
    """The scene's FiniteStateGuard. Scenes saved before it existed get one after Newton, and
    scenes of a PendularLoop saved before its table get the PendularSync after the guard that
    brings the pair objects up to date before the Python engines."""
    engines = list(O.engines)
    if not any(isinstance(e, wrapper.FiniteStateGuard) for e in engines):
        at = next(k for k, e in enumerate(engines) if isinstance(e, wrapper.NewtonIntegrator)) + 1
        engines.insert(at, wrapper.FiniteStateGuard(label="guard"))
    if any(isinstance(e, wrapper.PendularLoop) for e in engines) and not any(isinstance(e, wrapper.PendularSync) for e in engines):
        engines.insert(next(k for k, e in enumerate(engines) if isinstance(e, wrapper.FiniteStateGuard)) + 1,
                       wrapper.PendularSync(label="sync"))
    if len(engines) != len(O.engines):
        O.engines = engines
    return next(e for e in O.engines if isinstance(e, wrapper.FiniteStateGuard))


def _start_record(params, servo):
    """What ``params.json`` of a new run holds: the parameters and the scene's start."""
    return dict(params.to_record(), packing_fraction=model.solid_fraction(params.N, O.cell.volume, units.DIAMETER),
                dt=O.dt, servo_gain=servo.gain, averaging_start=params.averaging_start,
                rupture_distance=params.rupture_distance, units=_units_note())


def _units_note():
    return (f"a = {units.DIAMETER}, P = {units.PRESSURE}, m = {units.MASS:g}: inertial time "
            f"{units.INERTIAL_TIME:g} time units, gdot = I/{units.INERTIAL_TIME:g}")


class ShearRun:
    """A shear run bound to the current scene and its output folder: ``params`` (its
    ``ShearParams``, changed by ``set_inertial_number`` and ``set_reduced_pressure``),
    ``folder`` (its ``runfolder.RunFolder``), ``recorder``, and the scene's ``servo``,
    ``guard`` and ``law``."""

    def __init__(self, params, out_dir, log=sys.stderr, live_plot=False):
        global _bound
        self.params, self.log = params, log
        self.folder = runfolder.RunFolder(out_dir)
        self.servo = _engine(wrapper.SimpleShearServo)
        self.guard = _guard()
        self.law = _functors()[2]
        self.recorder = Recorder(self.folder, self.servo, self.law, params.endings, live_plot)
        self.wall_before = self.cpu_before = 0.0  # time spent before this process (resumed runs)
        self._t0, self._c0 = time.time(), _cpu()
        self._stop = None     # why the run stopped cleanly (a signal), checkpointed
        self.failure = None   # what diverged: no checkpoint of that state, summary marked failed
        self.changes = []  # parameters changed mid-run: dicts of iter, strain, name, value
        self.first_iter = 0  # the scene's iteration when this run began (a continuation: the run above's last)
        self.liquid = None  # liquid_every > 0: the total liquid z V (a^3 per grain) kept constant
        self.verdict = None  # target runs: the last stopping.Verdict on the window
        self._saved_iter = None  # the iteration of the last checkpoint this process wrote
        self.token = uuid.uuid4().hex
        O.tags[RUN_TAG] = json.dumps(dict(folder=os.path.abspath(out_dir), token=self.token))
        _bound = self

    # ---- construction -------------------------------------------------------------
    @classmethod
    def create(cls, params, out_dir, cache=None, log=sys.stderr, live_plot=False, start=None):
        """A new scene sheared from the cached dense packing, or from ``start``
        (``shear_scene.build`` of ``scene_spec.spec``), recording into ``out_dir``."""
        spec = scene_spec.spec(params)
        if start is None:
            start = packing.load_or_prepare(packing.cache_dir(cache), spec.packing, log)
        servo = shear_scene.build(spec, start)
        runfolder.RunFolder(out_dir).start(_start_record(params, servo))
        return cls(params, out_dir, log, live_plot)

    @classmethod
    def continue_from(cls, above, params, out_dir, log=sys.stderr):
        """A new run in ``out_dir`` from the last checkpoint of the run in ``above``: the whole
        scene (pairs with their tangential forces, bridges and ages), sheared at ``params.I``.
        The velocity gradient takes the new shear rate from the first step (grains keep their
        velocities; the integrator carries the change of mean flow into them), the time step, the servo's
        gain and the recording periods are recomputed, and strain counts from 0 in the new
        folder, whose ``params.json`` names the run above (``continued_from``). Only I and the
        run's own settings (``params.RUN_SETTINGS``) may differ from the run above."""
        meta = runfolder.RunFolder(above).read_checkpoint(_load_scene, log)
        before = ShearParams.from_record(meta["params"])
        problems = continuation_problems(before, params)
        if problems:
            raise ValueError(f"cannot continue from {above}: its state has other physics ({'; '.join(problems)})")
        if params.loop != before.loop:
            raise ValueError(f"cannot continue from {above} on loop {params.loop!r}: its scene runs {before.loop!r}")
        spec, servo = _spec(params), _engine(wrapper.SimpleShearServo)
        shear_scene.set_servo(servo, spec.servo)
        servo.strain = 0.0
        L = O.cell.velGrad
        L[0, 1] = servo.shearRate
        O.cell.velGrad = L  # from the first step (the servo would set it only at its next update)
        O.dt = spec.dt
        _functors()[2].recordEndings = spec.endings
        shear_scene.set_runners(spec.runners)
        runfolder.RunFolder(out_dir).start(dict(
            _start_record(params, servo),
            continued_from=dict(folder=os.path.abspath(above), iter=meta["iter"], I=before.I, strain=meta["strain"])))
        print(f"shear: continued from {above} (I = {before.I:g}, strain {meta['strain']:.3f}) at I = {params.I:g}",
              file=log, flush=True)
        run = cls(params, out_dir, log)
        run.liquid = meta.get("liquid")
        run.first_iter = O.iter
        return run

    @classmethod
    def resume(cls, out_dir, strain=None, log=sys.stderr):
        """Load ``checkpoint.yade.gz`` and drop the rows recorded after it; ``strain``
        extends the run's target."""
        # Nothing in the folder changes before both files have loaded.
        meta = runfolder.RunFolder(out_dir).read_checkpoint(_load_scene, log)
        return cls._bind(out_dir, meta, log, strain)

    @classmethod
    def _bind(cls, out_dir, meta, log, strain=None):
        """The run of the loaded scene, whose checkpoint metadata is ``meta``: the folder cut
        back to it, the runners' commands and periods those of today."""
        params = ShearParams.from_record(meta["params"])
        if strain is not None:
            params = dataclasses.replace(params, strain=strain)
        runfolder.RunFolder(out_dir).truncate_from(meta["iter"])
        # The live functor and every pair take the recorded law: a checkpoint of an older
        # law version names its force model differently (ShearParams.from_record).
        _apply_liquid(scene_spec.liquid(params))
        for r in O.engines:
            if isinstance(r, wrapper.PyRunner) and r.label in shear_scene.RUNNERS:
                r.command = shear_scene.runner_command(r.label)  # format 2 called a module global
        run = cls(params, out_dir, log)
        run.wall_before, run.cpu_before = meta["wall"], meta["cpu"]
        run.changes = meta.get("changes", [])
        run.first_iter = meta.get("first_iter", 0)
        run.liquid = meta.get("liquid")
        if run.liquid is not None:
            run.conserve_liquid()  # change_liquid gave the pairs the initial V
        return run

    # ---- what the runners call --------------------------------------------------------
    def wall(self):
        return self.wall_before + time.time() - self._t0

    def cpu(self):
        return self.cpu_before + _cpu() - self._c0

    def record(self):
        """One time-series row; a diverged state pauses the run and marks it failed."""
        row = self.recorder.record(self.wall(), self.cpu(), _functors()[1].volumeRatio)
        problem = self.guard.message if self.guard.diverged else divergence(row)
        if problem and self.failure is None:
            O.pause()
            self.failure = f"diverged at strain {row['strain']:.4g} (iteration {O.iter}, time {O.time:.6g}): {problem}"
            print(f"shear: {self.failure}; the run stops (last row of timeseries.csv)", file=self.log, flush=True)

    def snapshot(self):
        """One frame of ``snapshots.h5`` (``Recorder.snapshot``)."""
        self.recorder.snapshot()

    def conserve_liquid(self):
        """The liquid-conserving variant (``liquid_every``): the bridge volume becomes
        ``liquid N / (2 n)`` for the ``n`` bridges now, so that z V keeps its value at the
        first call with bridges (or ``liquid_total``, when given); every pair takes it, and
        the time step shrinks if the capillary stiffness (larger for smaller V) asks for it."""
        n = self.recorder.measure.bridgeCount()
        if n == 0:
            return
        ip2 = _functors()[1]
        N = self.recorder.N
        if self.liquid is None:
            self.liquid = self.params.liquid_total or 2.0 * n * ip2.volumeRatio / N
        volume = self.liquid * N / (2.0 * n)
        ip2.volumeRatio = volume
        if self.params.D0 is not None:  # a given D0 stays put; the default follows V^(1/3)
            ip2.ruptureFactor = self.params.D0 / volume ** (1.0 / 3.0)
        ip2.updateLiquidAll()
        dt = scene_spec.time_step(self.params, volume)
        if dt < O.dt:
            O.dt = dt
            self._retime()

    # ---- driving --------------------------------------------------------------------
    def checkpoint(self):
        """``checkpoint.yade.gz`` (the scene, with its metadata in ``O.tags``) and
        ``checkpoint.json`` (``runfolder.RunFolder.write_checkpoint``). Endings still in the
        law's buffer are written first: the saved scene no longer holds them."""
        self.recorder.write_endings()
        meta = dict(iter=O.iter, first_iter=self.first_iter, strain=self.servo.strain, wall=self.wall(), cpu=self.cpu(),
                    params=self.params.to_record(), changes=self.changes, liquid=self.liquid)
        O.tags[CHECKPOINT_TAG] = json.dumps(meta, default=str)
        self.folder.write_checkpoint(meta, lambda path: O.save(path, quiet=True))
        self._saved_iter = O.iter

    def set_inertial_number(self, I):
        """Change I mid-run: the shear rate, the time step (its collision limit follows the
        flow, ``core.timestep``) and the recording periods follow."""
        self._change(I=I)
        spec = _spec(self.params)
        shear_scene.set_servo(self.servo, spec.servo)
        O.dt = spec.dt
        self._retime()

    def set_capillary_number(self, P_star):
        """Deprecated name of ``set_reduced_pressure`` (P* is the reduced pressure; a capillary
        number compares viscous with capillary forces). Kept for one release."""
        warnings.warn("set_capillary_number is deprecated: use set_reduced_pressure (it sets P*)",
                      DeprecationWarning, stacklevel=2)
        self.set_reduced_pressure(P_star)

    def set_reduced_pressure(self, P_star):
        """Change the reduced pressure P* mid-run (inf dries the grains); the pairs keep their
        contacts, tangential forces and ages, bridges form or break from the next step, and
        the time step follows the new capillary stiffness."""
        self._change(P_star=P_star)
        spec = scene_spec.spec(self.params)  # the liquid of params: V back to params.V
        _apply_liquid(spec.liquid)
        O.dt = spec.dt
        self._retime()

    def _change(self, **values):
        """New parameters (validated before anything changes), noted in ``changes``."""
        self.params = dataclasses.replace(self.params, **values)
        for name, value in values.items():
            self.changes.append(dict(iter=O.iter, strain=self.servo.strain, name=name, value=value))
            print(f"shear: {name} = {value:g} from strain {self.servo.strain:.3f}", file=self.log, flush=True)

    def record_every_steps(self, steps):
        """Record every ``steps`` steps instead of every ``record_every`` of strain: for short
        diagnostic stretches, too short in strain for a strain period."""
        _named("recorder").iterPeriod = max(1, int(steps))

    def _retime(self):
        """Runner periods (set in strain) for the current shear rate and time step."""
        for label, period in timestep.steps_per(scene_spec.runner_every(self.params), self.servo.shearRate, O.dt).items():
            _named(label).iterPeriod = period

    def run(self, progress_every=10.0):
        """Shear up to ``params.strain``; SIGINT/SIGTERM stop cleanly after a checkpoint. A run
        asked for more threads than cores are idle says so and runs on the idle ones
        (``threads.fit_to_idle_cores``)."""
        threads.fit_to_idle_cores(O.engines, self.log)
        gdot = self.servo.shearRate
        chunk = max(1, int(0.02 / (gdot * O.dt)))  # 0.02 strain: signals are seen within seconds
        every = self.params.checkpoint_every
        next_ckpt = self.servo.strain + every if every > 0 else math.inf
        check_every = stopping.CHECK_RECORDS * self.params.record_every
        next_check = self.servo.strain + check_every if self.params.targets else math.inf
        last_print, last_iter, t_last = time.time(), O.iter, time.time()
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            while self.servo.strain < self.params.strain - 0.5 * gdot * O.dt and self._stop is None and self.failure is None:
                O.run(min(chunk, max(1, int(math.ceil((self.params.strain - self.servo.strain) / (gdot * O.dt))))), True)
                if self.guard.diverged and self.failure is None:
                    self.record()  # between two records: the diverged state's row, and the failure
                if self.servo.strain >= next_ckpt:
                    self.checkpoint()
                    next_ckpt += every
                if self.servo.strain >= next_check:
                    next_check += check_every
                    if self.judge().met:
                        print(f"shear: targets met at strain {self.servo.strain:.3f}: {self.verdict.describe()}",
                              file=self.log, flush=True)
                        break
                now = time.time()
                if now - last_print >= progress_every:
                    rate = (O.iter - last_iter) / (now - t_last)
                    left = (self.params.strain - self.servo.strain) / (gdot * O.dt) / rate
                    print(f"shear: strain {self.servo.strain:.3f}/{self.params.strain:g}  {rate:.0f} steps/s  "
                          f"sigma22 error {self.servo.stressError:+.3f}  ~{left:.0f} s left", file=self.log, flush=True)
                    last_print, last_iter, t_last = now, O.iter, now
        finally:
            for s, h in old.items():
                signal.signal(s, h)
        if self._stop and self.failure is None:
            self.checkpoint()
            print(f"shear: stopped at strain {self.servo.strain:.3f} ({self._stop}); resume with ShearRun.resume",
                  file=self.log)
        elif every > 0 and self.failure is None and self._saved_iter != O.iter:
            self.checkpoint()  # the state the run ended in: a continuation down in I starts there
        return self.finish()

    def judge(self):
        """The ``core.stopping.Verdict`` on the window now (target runs), kept in ``verdict``."""
        self.verdict = stopping.judge(self.folder.timeseries(), self.params.targets, self.params.averaging_start)
        return self.verdict

    def _on_signal(self, signum, frame):
        self._stop = signal.Signals(signum).name

    def _reached(self):
        """The run has sheared to its ``strain`` (within a step)."""
        return self.servo.strain >= self.params.strain - self.servo.shearRate * O.dt

    def state(self):
        """The run's state now (``core.states``); a target run that met its targets, or
        reached its largest strain, is in ``stopping.verdict_state`` of its last verdict."""
        reached = self._reached()
        if self.failure or self._stop:
            return states.FAILED if self.failure else states.STOPPED
        if self.params.targets and self.verdict is not None and (reached or self.verdict.met):
            return stopping.verdict_state(self.verdict)
        return states.COMPLETE if reached else states.PARTIAL

    def stopped_by(self):
        """What ended the run: ``targets`` (met), ``strain`` (the largest strain), or None."""
        if self.failure or self._stop:
            return None
        if self.params.targets and self.verdict is not None and self.verdict.met:
            return "targets"
        return "strain" if self._reached() else None

    def finish(self):
        """Summary (steady-state averages with error bars, error against cost, from
        ``core.summary``) and figures.

        ``status`` is the run's state (``core.states``): ``complete`` (the target strain
        reached, or a target run's targets met in a steady, homogeneous window), ``partial``
        (finished before it, e.g. in the shell), ``stopped`` (a signal; resume it),
        ``failed`` (diverged: ``failure`` says what and when), and for target runs
        ``unsteady`` (the largest strain reached while drifting) or ``localised`` (steady,
        Delta > 0.1); ``stopped_by`` says whether the targets or the strain ended it and
        ``target_check`` holds the last verdict. ``problem`` says why there are no
        ``values``, ``notes`` what limits them. Both are printed too."""
        self.recorder.close()
        ts = self.folder.timeseries()
        start, rule = self.params.averaging_start, summary.averaging_rule(self.params)
        if self.params.targets and self.failure is None and len(ts):
            if self.verdict is None or not self.verdict.met:
                self.judge()  # the window as the run left it
            start, rule = self.verdict.start, stopping.RULE
        problem, notes = summary.window_problems(ts, start, rule, self.failure, self.changes)
        out = dict(params=self.params.to_record(), status=self.state(), failure=self.failure, problem=problem,
                   notes=notes, steps=O.iter - self.first_iter, dt=O.dt, wall=self.wall(), cpu=self.cpu(), strain=self.servo.strain,
                   stopped=self._stop, grains=self.recorder.N, changes=self.changes, stopped_by=self.stopped_by())
        if self.verdict is not None:
            out["target_check"] = self.verdict.as_record()
            notes.append(stopping.ending_note(self.verdict, out["stopped_by"]))
        if problem is None:
            out.update(summary.run_summary(self.folder, start, self.verdict if self.params.targets else None))
        for line in ([problem] if problem else []) + notes:
            print(f"shear: summary: {line}", file=self.log, flush=True)
        self.folder.write_summary(out)
        return out


def _load_scene(path):
    """``O.load`` a checkpoint's scene: (its iteration, the metadata saved in it or None)."""
    O.load(path, quiet=True)
    return O.iter, json.loads(O.tags[CHECKPOINT_TAG]) if CHECKPOINT_TAG in O.tags.keys() else None


def pause():
    """``O.pause()``, then wait until the step in progress has ended. YADE's ``O.pause()``
    only asks its worker thread to stop after the current step, and ``O.wait()`` returns as
    soon as it has asked: Python may then read the scene while that step still runs, e.g.
    before ``PendularSync`` has written the pairs back (measured: 3 reads in 5 half a step
    old on a busy machine). ``O.subStep`` is -1 between steps."""
    O.pause()
    O.wait()
    while O.subStep >= 0:
        time.sleep(1e-3)


def scene_for_shell(out_dir="results/shell", **params):
    """Interactive use: build a run with live ``plot.addData`` plots (``plot.plot()`` shows them)."""
    from yade import plot
    run = ShearRun.create(ShearParams(**params), out_dir, live_plot=True)
    plot.plots = {"strain": ("mu_star",), "strain ": ("Phi",), " strain": ("err22",)}
    return run
