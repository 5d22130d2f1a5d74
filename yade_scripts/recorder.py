"""What a shear run records, built by column name from the run folder's schema: the
time-series rows (``runfolder.TS_COLUMNS``), the endings log (``ENDING_COLUMNS``), the
snapshots (``GRAIN_COLUMNS``, ``PAIR_COLUMNS``) and the live ``plot.addData`` plot. A row
missing a column of the schema, or holding one it lacks, is an error of the writer
(``runfolder.CsvLog``, ``runfolder.SnapshotStore``), not a silent blank.
"""
import math

import numpy as np
from yade import wrapper
from yade.wrapper import Omega

from .core import model, runfolder, units

O = Omega()
# Solid fractions no flow of this package reaches (dense flows: 0.4-0.64): outside, the cell
# has exploded or collapsed.
PHI_RANGE = (0.05, 0.80)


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


class Recorder:
    """The records of one run in ``folder`` (a ``runfolder.RunFolder``): the scene's
    ``servo`` and ``law`` are read, the endings logged when ``endings``, the live plot fed
    when ``live_plot``."""

    def __init__(self, folder, servo, law, endings=False, live_plot=False):
        self.folder, self.servo, self.law, self.live_plot = folder, servo, law, live_plot
        self.measure = wrapper.ShearMeasurement()  # what is recorded; the servo only controls
        self.N = len(O.bodies)
        self.series = folder.series_log()
        self.endings = folder.endings_log() if endings else None

    def row(self, wall, cpu, volume_ratio):
        """The time-series row of the scene now (``wall`` and ``cpu`` seconds, the bridge
        volume ``volume_ratio`` V/a^3)."""
        parts = self.measure.stressParts()
        size = O.cell.size
        total = runfolder.compression(parts["contact"] + parts["distant"] + parts["kinetic"])
        row = dict(iter=O.iter, time=O.time, strain=self.servo.strain, wall=wall, cpu=cpu,
                   L1=size[0], L2=O.cell.hSize[1, 1], L3=size[2],
                   Phi=model.solid_fraction(self.N, parts["volume"], units.DIAMETER))
        row.update(runfolder.stress_columns("s", total))
        for part in runfolder.STRESS_PARTS:
            row.update(runfolder.stress_columns(f"{part}_", runfolder.compression(parts[part])))
        profile = self.measure.velocityProfile(runfolder.PROFILE_SLICES)
        row.update(z_c=2.0 * parts["nContacts"] / self.N, z_d=2.0 * parts["nDistant"] / self.N, n_real=parts["nReal"],
                   z_b=2.0 * parts["nBridges"] / self.N, V=volume_ratio,
                   Delta=model.deviation_from_linear(profile, self.servo.shearRate * O.cell.hSize[1, 1]),
                   err22=total[1, 1] / self.servo.pressure - 1, D22=self.servo.strainRate)
        return row

    def record(self, wall, cpu, volume_ratio):
        """Write the row of now (and the endings since the last record); returns the row."""
        row = self.row(wall, cpu, volume_ratio)
        self.series.write(row)
        self.write_endings()
        if self.live_plot:
            from yade import plot
            plot.addData(strain=row["strain"], mu_star=model.mu_star(row["s12"], row["s22"]), Phi=row["Phi"],
                         err22=row["err22"])
        return row

    def write_endings(self):
        """The contacts and bridges that ended since the last call, from the law's buffer."""
        if self.endings is None:
            return
        gdot = self.servo.shearRate
        self.endings.write_many(dict(id1=i1, id2=i2, kind=k, start=s, end=e, start_iter=si, end_iter=ei,
                                     lifetime_strain=(e - s) * gdot)
                                for i1, i2, k, s, e, si, ei in self.law.takeEndings())

    def snapshot(self):
        """Grains (position, velocity) and pairs (branch, normal, gap, force parts, start
        times) now, one frame of ``snapshots.h5``.

        Normals, gaps and forces are those the step computed, positions and branch vectors
        those at its end (they differ by one step of motion)."""
        grains = [dict(id=b.id, x=b.state.pos[0], y=b.state.pos[1], z=b.state.pos[2],
                       vx=b.state.vel[0], vy=b.state.vel[1], vz=b.state.vel[2]) for b in O.bodies]
        pairs = [self._pair(i) for i in O.interactions if i.isReal]
        h = O.cell.hSize
        frame = dict(iter=O.iter, time=O.time, strain=self.servo.strain, shear_rate=self.servo.shearRate,
                     **{f"h{i}{j}": h[i, j] for i in range(3) for j in range(3)})
        self.folder.snapshots.append(frame, _columns(grains, runfolder.GRAIN_COLUMNS),
                                     _columns(pairs, runfolder.PAIR_COLUMNS))

    @staticmethod
    def _pair(i):
        """One pair's values by column name."""
        g, ph = i.geom, i.phys
        b = O.bodies[i.id2].state.pos - O.bodies[i.id1].state.pos + O.cell.hSize * i.cellDist
        n, ft = g.normal, ph.shearForce
        return dict(id1=i.id1, id2=i.id2, bx=b[0], by=b[1], bz=b[2], nx=n[0], ny=n[1], nz=n[2], gap=-g.penetrationDepth,
                    f_elastic=ph.fElastic, f_viscous=ph.fViscous, f_cap=ph.fCap, ft_x=ft[0], ft_y=ft[1], ft_z=ft[2],
                    is_contact=ph.isContact, bridge=ph.bridge, contact_start=ph.contactStart,
                    bridge_start=ph.bridgeStart)

    def close(self):
        """Write what is buffered and close the files (writing again reopens them)."""
        self.series.close()
        if self.endings is not None:
            self.write_endings()
            self.endings.close()
        self.folder.snapshots.close()


def _columns(rows, schema):
    """Rows (dicts) as one array per column of ``schema``; a row whose names differ from the
    schema's raises ValueError."""
    names = set(schema)
    for r in rows:
        if set(r) != names:
            raise ValueError(f"a row has columns {sorted(set(r) - names)} the schema lacks, and lacks "
                             f"{sorted(names - set(r))}")
    return {c: np.array([r[c] for r in rows], dtype=dtype) for c, dtype in schema.items()}
