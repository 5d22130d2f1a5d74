"""Stress-controlled simple shear of (wet) grains in YADE's periodic cell.

One call builds a run and another drives it::

    from yade_scripts import shear
    run = shear.ShearRun.create(shear.ShearParams(N=500, I=0.1, P_star=1, strain=6), "results/my-run")
    run.run()              # unattended: progress, checkpoints, summary
    # or, in the yade shell: O.run(); then run.finish() for the summary

``ShearRun.resume(out_dir)`` continues from the last checkpoint. Batch mode (one job
per parameter-table line): ``yade-batch table.txt yade_scripts/cli/batch_job.py``.

The run folder's files, their columns, units and sign convention are those of
``yade_scripts.common.runfolder``, through which this module writes them; the summary at
the end comes from the analysis package (``analysis.summary.run_summary``).
"""
import dataclasses
import json
import math
import os
import resource
import signal
import sys
import time
import warnings

import numpy as np
from yade import wrapper

from . import packing, pendular, scene
from .common import model, runfolder, units
from .common.params import ShearParams

O = scene.O
ACTIVE = None  # the run PyRunners report to (there is one scene per process)
# Solid fractions no flow of this package reaches (dense flows: 0.4-0.64): outside, the cell
# has exploded or collapsed.
PHI_RANGE = (0.05, 0.80)
CHECKPOINT_TAG = "wetgran_checkpoint"  # O.tags entry: the checkpoint's metadata, saved with its scene


def divergence(row):
    """What diverged in a time-series row (a dict), or None: non-finite values, or a solid
    fraction outside PHI_RANGE."""
    bad = [k for k, v in row.items() if k != "Delta" and not math.isfinite(v)]  # Delta: NaN for empty slices
    if bad:
        return "non-finite " + ", ".join(bad[:10]) + (f" and {len(bad) - 10} more" if len(bad) > 10 else "")
    if not PHI_RANGE[0] < row["Phi"] < PHI_RANGE[1]:
        return (f"solid fraction Phi = {row['Phi']:.4g} outside {PHI_RANGE}: the cell has "
                + ("exploded" if row["Phi"] <= PHI_RANGE[0] else "collapsed") + f" (L2 = {row['L2']:.4g})")
    return None


def _cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _engine(cls):
    return next(e for e in O.engines if isinstance(e, cls))


def _functors():
    """(geometry, physics, law) functors of the scene's interaction loop."""
    return pendular.functors(pendular.interaction_loop(O.engines))


def _apply_liquid(params):
    """The liquid of ``params`` given to the running scene's functor and pairs."""
    pendular.change_liquid(_engine(wrapper.InsertionSortCollider), pendular.interaction_loop(O.engines),
                           scene.liquid_physics(params), scene.RADIUS)


class ShearRun:
    """A shear run bound to the current scene and its output folder."""

    def __init__(self, params, out_dir, log=sys.stderr, live_plot=False):
        self.p, self.out, self.log, self.live_plot = params, out_dir, log, live_plot
        self.servo = _engine(wrapper.SimpleShearServo)
        self.guard = _guard()
        self.measure = wrapper.ShearMeasurement()  # what is recorded; the servo only controls
        self.law = _functors()[2]
        self.N = len(O.bodies)
        self.wall_before = self.cpu_before = 0.0  # time spent before this process (resumed runs)
        self._t0, self._c0 = time.time(), _cpu()
        self._stop = None     # why the run stopped cleanly (a signal), checkpointed
        self.failure = None   # what diverged: no checkpoint of that state, summary marked failed
        self.changes = []  # parameters changed mid-run: dicts of iter, strain, name, value
        self.liquid = None  # liquid_every > 0: the total liquid z V (a^3 per grain) kept constant
        self.folder = runfolder.RunFolder(out_dir)
        self.series = self.folder.series_log()
        self.endings = self.folder.endings_log() if params.endings else None
        global ACTIVE
        ACTIVE = self

    # ---- construction -------------------------------------------------------------
    @classmethod
    def create(cls, params, out_dir, cache=None, log=sys.stderr, live_plot=False, start=None):
        """A new scene sheared from the cached dense packing of (N, seed, kappa, nu, aspect),
        or from ``start`` (a dict with ``positions``, ``hsize`` and optionally ``velocities``,
        ``angular_velocities`` and ``velgrad``, the velocity gradient whose mean flow the
        velocities include: e.g. a state sheared before, as the benchmarks use)."""
        from yade import Matrix3
        if start is None:
            cache = cache or os.environ.get("WETGRAN_PACKINGS", os.path.join("results", "packings"))
            start = packing.load_or_prepare(cache, params.N, params.seed, params.kappa, params.poisson, params.aspect,
                                            params.dt_factor, log=log)
        scene.new_periodic_scene(Matrix3(*np.asarray(start["hsize"]).flatten()), start["positions"],
                                 scene.grain_material(params.kappa, params.poisson, params.mu))
        if "velocities" in start:
            if "velgrad" not in start or "angular_velocities" not in start:
                raise ValueError("a start with velocities needs angular_velocities and velgrad (the mean flow they include)")
            scene.set_flowing_state(start["velocities"], start["angular_velocities"], start["velgrad"])
        O.cell.flipFlippable = True
        ip2 = scene.liquid_physics(params)
        gdot = units.shear_rate(params.I)
        O.dt = scene.step_size(ip2, params.kappa, params.poisson, params.dt_factor)
        servo = scene.shear_servo(gdot, params.servo_factor)
        O.engines, _ = scene.engines(ip2, servo, record_endings=params.endings, extra=cls._runners(params, gdot),
                                     loop=params.loop)
        runfolder.RunFolder(out_dir).start(dict(
            params.to_record(), packing_fraction=model.solid_fraction(params.N, O.cell.volume, units.DIAMETER), dt=O.dt,
            servo_gain=servo.gain, averaging_start=params.averaging_start, rupture_distance=params.rupture_distance,
            units=_units_note()))
        return cls(params, out_dir, log, live_plot)

    @staticmethod
    def _runners(p, gdot):
        every = lambda strain: max(1, int(round(strain / (gdot * O.dt))))  # noqa: E731
        runners = [wrapper.PyRunner(command="import yade_scripts.shear as s; s.ACTIVE.record()",
                                    iterPeriod=every(p.record_every), label="recorder")]
        if p.snapshot_every > 0:
            runners.append(wrapper.PyRunner(command="import yade_scripts.shear as s; s.ACTIVE.snapshot()",
                                            iterPeriod=every(p.snapshot_every), label="snapshotter"))
        if p.liquid_every > 0:  # before the recorder: a record of that step sees the rescaled V
            runners.insert(0, wrapper.PyRunner(command="import yade_scripts.shear as s; s.ACTIVE.conserve_liquid()",
                                               iterPeriod=every(p.liquid_every), label="liquid"))
        return runners

    @classmethod
    def resume(cls, out_dir, strain=None, log=sys.stderr):
        """Load ``checkpoint.yade.gz`` and drop the rows recorded after it; ``strain``
        extends the run's target."""
        meta = _load_checkpoint(out_dir, log)  # nothing in the folder changes before both files have loaded
        params = ShearParams.from_record(meta["params"])
        if strain is not None:
            params = dataclasses.replace(params, strain=strain)
        runfolder.RunFolder(out_dir).truncate_from(meta["iter"])
        # The live functor and every pair take the recorded law: a checkpoint of an older
        # law version names its force model differently (ShearParams.from_record).
        _apply_liquid(params)
        run = cls(params, out_dir, log)
        run.wall_before, run.cpu_before = meta["wall"], meta["cpu"]
        run.changes = meta.get("changes", [])
        run.liquid = meta.get("liquid")
        if run.liquid is not None:
            run.conserve_liquid()  # change_liquid gave the pairs the initial V
        return run

    # ---- recording (called by PyRunners) --------------------------------------------
    def wall(self):
        return self.wall_before + time.time() - self._t0

    def cpu(self):
        return self.cpu_before + _cpu() - self._c0

    def record(self):
        parts = self.measure.stressParts()
        size, vol = O.cell.size, parts["volume"]
        total = runfolder.compression(parts["contact"] + parts["distant"] + parts["kinetic"])
        row = dict(iter=O.iter, time=O.time, strain=self.servo.strain, wall=self.wall(), cpu=self.cpu(),
                   L1=size[0], L2=O.cell.hSize[1, 1], L3=size[2],
                   Phi=model.solid_fraction(self.N, vol, units.DIAMETER))
        row.update(runfolder.stress_columns("s", total))
        for part in runfolder.STRESS_PARTS:
            row.update(runfolder.stress_columns(f"{part}_", runfolder.compression(parts[part])))
        profile = self.measure.velocityProfile(runfolder.PROFILE_SLICES)
        row.update(z_c=2.0 * parts["nContacts"] / self.N, z_d=2.0 * parts["nDistant"] / self.N, n_real=parts["nReal"],
                   z_b=2.0 * parts["nBridges"] / self.N, V=_functors()[1].volumeRatio,
                   Delta=model.deviation_from_linear(profile, self.servo.shearRate * O.cell.hSize[1, 1]),
                   err22=total[1, 1] / self.servo.pressure - 1, D22=self.servo.strainRate)
        self.series.write(row)
        if self.endings is not None:
            self._write_endings()
        if self.live_plot:
            from yade import plot
            plot.addData(strain=row["strain"], mu_star=abs(row["s12"]) / row["s22"], Phi=row["Phi"], err22=row["err22"])
        problem = self.guard.message if self.guard.diverged else divergence(row)
        if problem and self.failure is None:
            O.pause()
            self.failure = f"diverged at strain {row['strain']:.4g} (iteration {O.iter}, time {O.time:.6g}): {problem}"
            print(f"shear: {self.failure}; the run stops (last row of timeseries.csv)", file=self.log, flush=True)

    def conserve_liquid(self):
        """The liquid-conserving variant (``liquid_every``): the bridge volume becomes
        ``liquid N / (2 n)`` for the ``n`` bridges now, so that z V keeps its value at the
        first call with bridges; every pair takes it, and the time step shrinks if the
        capillary stiffness (larger for smaller V) asks for it."""
        n = self.measure.bridgeCount()
        if n == 0:
            return
        ip2 = _functors()[1]
        if self.liquid is None:
            self.liquid = 2.0 * n * ip2.volumeRatio / self.N
        volume = self.liquid * self.N / (2.0 * n)
        ip2.volumeRatio = volume
        if self.p.D0 is not None:  # a given D0 stays put; the default follows V^(1/3)
            ip2.ruptureFactor = self.p.D0 / volume ** (1.0 / 3.0)
        ip2.updateLiquidAll()
        dt = scene.step_size(ip2, self.p.kappa, self.p.poisson, self.p.dt_factor)
        if dt < O.dt:
            O.dt = dt
            self._retime()

    def _write_endings(self):
        gdot = self.servo.shearRate
        self.endings.write_many(dict(id1=i1, id2=i2, kind=k, start=s, end=e, start_iter=si, end_iter=ei,
                                     lifetime_strain=(e - s) * gdot)
                                for i1, i2, k, s, e, si, ei in self.law.takeEndings())

    def snapshot(self):
        """Grains (position, velocity) and pairs (branch, normal, gap, force parts, start
        times) now, one frame of ``snapshots.h5``.

        Normals, gaps and forces are those the step computed, positions and branch vectors
        those at its end (they differ by one step of motion)."""
        grains = np.array([(b.id, *b.state.pos, *b.state.vel) for b in O.bodies], dtype=float).reshape(-1, 7)
        pairs = np.array([self._pair_row(i) for i in O.interactions if i.isReal], dtype=float).reshape(
            -1, len(runfolder.PAIR_COLUMNS))
        h = O.cell.hSize
        frame = dict(iter=O.iter, time=O.time, strain=self.servo.strain, shear_rate=self.servo.shearRate,
                     **{f"h{i}{j}": h[i, j] for i in range(3) for j in range(3)})
        self.folder.snapshots.append(frame, dict(zip(runfolder.GRAIN_COLUMNS, grains.T)),
                                     dict(zip(runfolder.PAIR_COLUMNS, pairs.T)))

    @staticmethod
    def _pair_row(i):
        """One pair's values in the order of ``runfolder.PAIR_COLUMNS``."""
        g, ph = i.geom, i.phys
        b = O.bodies[i.id2].state.pos - O.bodies[i.id1].state.pos + O.cell.hSize * i.cellDist
        return (i.id1, i.id2, *b, *g.normal, -g.penetrationDepth, ph.fElastic, ph.fViscous, ph.fCap, *ph.shearForce,
                ph.isContact, ph.bridge, ph.contactStart, ph.bridgeStart)

    # ---- driving --------------------------------------------------------------------
    def checkpoint(self):
        """``checkpoint.yade.gz`` (the scene, with its metadata in ``O.tags``) and
        ``checkpoint.json`` (the same metadata), each replaced atomically. Endings still in
        the law's buffer are written first: the saved scene no longer holds them."""
        if self.endings is not None:
            self._write_endings()
        meta = dict(iter=O.iter, strain=self.servo.strain, wall=self.wall(), cpu=self.cpu(), params=self.p.to_record(),
                    changes=self.changes, liquid=self.liquid)
        O.tags[CHECKPOINT_TAG] = json.dumps(meta, default=str)
        path = self.folder.file(runfolder.CHECKPOINT_SCENE)
        O.save(path + ".tmp.yade.gz", quiet=True)
        os.replace(path + ".tmp.yade.gz", path)
        self.folder.write_checkpoint_meta(meta)

    def set_inertial_number(self, I):
        """Change I mid-run (shear rate and recording periods follow)."""
        self._change(I=I)
        new = scene.shear_servo(units.shear_rate(I), self.p.servo_factor)
        self.servo.shearRate, self.servo.maxStrainRate, self.servo.gain = new.shearRate, new.maxStrainRate, new.gain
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
        _apply_liquid(self.p)
        O.dt = scene.step_size(_functors()[1], self.p.kappa, self.p.poisson, self.p.dt_factor)
        self._retime()

    def _change(self, **values):
        """New parameters (validated before anything changes), noted in ``changes``."""
        self.p = dataclasses.replace(self.p, **values)
        for name, value in values.items():
            self.changes.append(dict(iter=O.iter, strain=self.servo.strain, name=name, value=value))
            print(f"shear: {name} = {value:g} from strain {self.servo.strain:.3f}", file=self.log, flush=True)

    def record_every_steps(self, steps):
        """Record every ``steps`` steps instead of every ``record_every`` of strain: for short
        diagnostic stretches, too short in strain for a strain period."""
        _named("recorder").iterPeriod = max(1, int(steps))

    def _retime(self):
        """Runner periods (set in strain) for the current shear rate and time step."""
        for r in self._runners(self.p, self.servo.shearRate):
            _named(r.label).iterPeriod = r.iterPeriod

    def run(self, progress_every=10.0):
        """Shear up to ``params.strain``; SIGINT/SIGTERM stop cleanly after a checkpoint."""
        gdot = self.servo.shearRate
        chunk = max(1, int(0.02 / (gdot * O.dt)))  # 0.02 strain: signals are seen within seconds
        next_ckpt = self.servo.strain + self.p.checkpoint_every if self.p.checkpoint_every > 0 else math.inf
        last_print, last_iter, t_last = time.time(), O.iter, time.time()
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            while self.servo.strain < self.p.strain - 0.5 * gdot * O.dt and self._stop is None and self.failure is None:
                O.run(min(chunk, max(1, int(math.ceil((self.p.strain - self.servo.strain) / (gdot * O.dt))))), True)
                if self.guard.diverged and self.failure is None:
                    self.record()  # between two records: the diverged state's row, and the failure
                if self.servo.strain >= next_ckpt:
                    self.checkpoint()
                    next_ckpt += self.p.checkpoint_every
                now = time.time()
                if now - last_print >= progress_every:
                    rate = (O.iter - last_iter) / (now - t_last)
                    left = (self.p.strain - self.servo.strain) / (gdot * O.dt) / rate
                    print(f"shear: strain {self.servo.strain:.3f}/{self.p.strain:g}  {rate:.0f} steps/s  "
                          f"sigma22 error {self.servo.stressError:+.3f}  ~{left:.0f} s left", file=self.log, flush=True)
                    last_print, last_iter, t_last = now, O.iter, now
        finally:
            for s, h in old.items():
                signal.signal(s, h)
        if self._stop and self.failure is None:
            self.checkpoint()
            print(f"shear: stopped at strain {self.servo.strain:.3f} ({self._stop}); resume with ShearRun.resume",
                  file=self.log)
        return self.finish()

    def _on_signal(self, signum, frame):
        self._stop = signal.Signals(signum).name

    def finish(self):
        """Summary (steady-state averages with error bars, error against cost, from
        ``analysis.summary``) and figures.

        ``status`` is ``complete`` (the target strain reached), ``partial`` (finished before
        it, e.g. in the shell), ``stopped`` (a signal; resume it) or ``failed`` (diverged:
        ``failure`` says what and when); ``problem`` says why there are no ``values``,
        ``notes`` what limits them. Both are printed too."""
        from analysis import summary
        self.series.close()
        if self.endings is not None:
            self._write_endings()
            self.endings.close()
        self.folder.snapshots.close()
        start = self.p.averaging_start
        reached = self.servo.strain >= self.p.strain - self.servo.shearRate * O.dt
        status = "failed" if self.failure else "stopped" if self._stop else "complete" if reached else "partial"
        problem, notes = self._window_problems(self.folder.timeseries(), start)
        out = dict(params=self.p.to_record(), status=status, failure=self.failure, problem=problem, notes=notes,
                   steps=O.iter, dt=O.dt, wall=self.wall(), cpu=self.cpu(), strain=self.servo.strain,
                   stopped=self._stop, grains=self.N, changes=self.changes)
        if problem is None:
            out.update(summary.run_summary(self.out, start))
        for line in ([problem] if problem else []) + notes:
            print(f"shear: summary: {line}", file=self.log, flush=True)
        self.folder.write_summary(out)
        return out

    def _window_problems(self, ts, start):
        """(why the summary has no values, or None; notes on what limits them)."""
        n = int((ts["strain"] >= start).sum())
        rule = "steady_from" if self.p.steady_from is not None else f"half the target strain {self.p.strain:g}"
        problem = None
        if self.failure:
            problem = f"no steady-state values: the run failed, {self.failure}"
        elif n < 2:
            reached = float(ts["strain"].iloc[-1]) if len(ts) else 0.0
            problem = (f"no steady-state values: {n} record(s) after the averaging start at strain {start:g} ({rule}); "
                       f"the run reached strain {reached:.4g}: run on, or set steady_from")
        notes = [] if problem or n >= 16 else [f"only {n} records in the averaging window: no error bars "
                                                f"(blocking needs >= 16)"]
        inside = [c for c in self.changes if c["strain"] > start]
        if inside:
            notes.append("parameters changed inside the averaging window ("
                         + ", ".join(f"{c['name']} at strain {c['strain']:.4g}" for c in inside)
                         + "): its averages mix the states before and after")
        return problem, notes


def _load_checkpoint(out_dir, log):
    """Load the folder's checkpoint into Omega and return its metadata. A missing, truncated
    or corrupted ``checkpoint.json`` or ``checkpoint.yade.gz`` raises ValueError naming the
    file. When the scene holds newer metadata than ``checkpoint.json`` (a run killed between
    writing the two), the scene's is used."""
    folder = runfolder.RunFolder(out_dir)
    meta_path, scene_path = folder.file(runfolder.CHECKPOINT_META), folder.file(runfolder.CHECKPOINT_SCENE)
    try:
        meta = folder.checkpoint_meta()
        missing = [k for k in ("iter", "params", "wall", "cpu") if k not in meta]
        if missing:
            raise KeyError(f"no {missing}")
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"cannot resume from {meta_path}: {type(e).__name__}: {e}") from None
    try:
        O.load(scene_path, quiet=True)
    except Exception as e:  # YADE raises RuntimeError and boost archive errors
        raise ValueError(f"cannot resume from {scene_path}: {type(e).__name__}: {e}") from None
    saved = json.loads(O.tags[CHECKPOINT_TAG]) if CHECKPOINT_TAG in O.tags.keys() else None
    if saved is not None and saved["iter"] != meta["iter"]:
        print(f"shear: {meta_path} is for iteration {meta['iter']}, the scene for {saved['iter']}: "
              f"using the scene's metadata", file=log)
        meta = saved
    if O.iter != meta["iter"]:
        raise ValueError(f"cannot resume: {scene_path} holds iteration {O.iter}, {meta_path} iteration {meta['iter']}")
    return meta


def _guard():
    """The scene's FiniteStateGuard; scenes saved before it existed get one after Newton."""
    found = [e for e in O.engines if isinstance(e, wrapper.FiniteStateGuard)]
    if found:
        return found[0]
    engines = list(O.engines)
    at = next(k for k, e in enumerate(engines) if isinstance(e, wrapper.NewtonIntegrator)) + 1
    guard = wrapper.FiniteStateGuard(label="guard")
    O.engines = engines[:at] + [guard] + engines[at:]
    return guard


def _named(label):
    return next(e for e in O.engines if getattr(e, "label", "") == label)


def _units_note():
    return (f"a = {units.DIAMETER}, P = {units.PRESSURE}, m = {units.MASS:g}: inertial time "
            f"{units.INERTIAL_TIME:g} time units, gdot = I/{units.INERTIAL_TIME:g}")


def scene_for_shell(out_dir="results/shell", **params):
    """Interactive use: build a run with live ``plot.addData`` plots (``plot.plot()`` shows them)."""
    from yade import plot
    run = ShearRun.create(ShearParams(**params), out_dir, live_plot=True)
    plot.plots = {"strain": ("mu_star",), "strain ": ("Phi",), " strain": ("err22",)}
    return run
