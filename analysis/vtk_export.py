"""A run's snapshots as VTK XML files that ParaView opens: ``python -m analysis export-vtk RUN``.

Per snapshot two unstructured grids, written with numpy only (the ``vtk`` module is not
needed to write them):

* ``grains-<iter>.vtu``: one vertex per grain at its position, point data ``id``,
  ``radius`` (a/2), ``velocity`` and ``fluctuation`` (velocity minus the mean shear flow
  ``gdot x2`` along x1);
* ``pairs-<iter>.vtu``: one line per real pair from grain 1 to grain 1 + branch vector (so a
  pair across the periodic boundary is drawn whole, sticking out of the cell), cell data
  ``f_elastic``, ``f_viscous``, ``f_cap``, ``f_normal`` (their sum), ``ft`` (the tangential
  force, a vector), ``gap``, ``is_contact``, ``bridge``, ``contact_age`` and ``bridge_age``
  (in strain; -1 for none);

and ``snapshots.pvd``, the collection ParaView opens as a time series (time = strain; part 0
the grains, part 1 the pairs). Units and signs are those of the run folder
(``yade_scripts.core.runfolder``).
"""
import base64
import os

import numpy as np

from yade_scripts.core import runfolder

_TYPES = {np.dtype("float64"): "Float64", np.dtype("int64"): "Int64", np.dtype("uint8"): "UInt8",
          np.dtype("int32"): "Int32"}
VTK_VERTEX, VTK_LINE = 1, 3


def _array(name, values, components=1):
    """A DataArray element, binary (base64 of a 64-bit length header and the data)."""
    a = np.ascontiguousarray(values)
    raw = a.tobytes()
    blob = base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode()
    return (f'<DataArray type="{_TYPES[a.dtype]}" Name="{name}" NumberOfComponents="{components}" '
            f'format="binary">{blob}</DataArray>')


def _grid(points, cell_size, cell_type, point_data=(), cell_data=()):
    """An UnstructuredGrid document: cells of ``cell_size`` consecutive points."""
    n_points = len(points)
    n_cells = n_points // cell_size
    pd_xml = "".join(_array(n, v, 1 if np.ndim(v) == 1 else np.shape(v)[1]) for n, v in point_data)
    cd_xml = "".join(_array(n, v, 1 if np.ndim(v) == 1 else np.shape(v)[1]) for n, v in cell_data)
    return ('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n<UnstructuredGrid>\n'
            f'<Piece NumberOfPoints="{n_points}" NumberOfCells="{n_cells}">\n'
            f'<PointData>{pd_xml}</PointData>\n<CellData>{cd_xml}</CellData>\n'
            f'<Points>{_array("Points", np.asarray(points, dtype=np.float64), 3)}</Points>\n'
            '<Cells>'
            + _array("connectivity", np.arange(n_points, dtype=np.int64))
            + _array("offsets", np.arange(cell_size, n_points + 1, cell_size, dtype=np.int64))
            + _array("types", np.full(n_cells, cell_type, dtype=np.uint8))
            + '</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n')


def _age(now, start, shear_rate):
    return np.where(np.isfinite(start), (now - np.nan_to_num(start)) * shear_rate, -1.0)


def grains_grid(grains, shear_rate):
    """The grains document of a snapshot (a DataFrame with runfolder.GRAIN_COLUMNS)."""
    pos = grains[["x", "y", "z"]].to_numpy(dtype=np.float64)
    vel = grains[["vx", "vy", "vz"]].to_numpy(dtype=np.float64)
    fluct = vel.copy()
    fluct[:, 0] -= shear_rate * pos[:, 1]
    return _grid(pos, 1, VTK_VERTEX, point_data=[("id", grains["id"].to_numpy(dtype=np.int64)),
                                                 ("radius", np.full(len(pos), 0.5)), ("velocity", vel),
                                                 ("fluctuation", fluct)])


def pairs_grid(grains, pairs, time, shear_rate):
    """The pairs document of a snapshot: lines from grain 1 along the branch vector."""
    pos = grains.set_index("id")[["x", "y", "z"]]
    p1 = pos.loc[pairs["id1"]].to_numpy(dtype=np.float64)
    p2 = p1 + pairs[["bx", "by", "bz"]].to_numpy(dtype=np.float64)
    points = np.empty((2 * len(pairs), 3))
    points[0::2], points[1::2] = p1, p2
    col = lambda c: pairs[c].to_numpy(dtype=np.float64)  # noqa: E731
    data = [(c, col(c)) for c in ("f_elastic", "f_viscous", "f_cap", "gap")]
    data += [("f_normal", col("f_elastic") + col("f_viscous") + col("f_cap")),
             ("ft", pairs[["ft_x", "ft_y", "ft_z"]].to_numpy(dtype=np.float64)),
             ("is_contact", pairs["is_contact"].to_numpy(dtype=np.uint8)),
             ("bridge", pairs["bridge"].to_numpy(dtype=np.uint8)),
             ("contact_age", _age(time, col("contact_start"), shear_rate)),
             ("bridge_age", _age(time, col("bridge_start"), shear_rate))]
    return _grid(points, 2, VTK_LINE, cell_data=data)


def export(run_path, out=None):
    """Write the VTK files of every snapshot of the run at ``run_path`` into ``out`` (default
    ``RUN/vtk``); return the path of ``snapshots.pvd``. FileNotFoundError without snapshots."""
    folder = runfolder.RunFolder(run_path)
    index = folder.snapshot_index()
    if index is None or not len(index):
        raise FileNotFoundError(f"{run_path} has no snapshots (run with snapshot_every > 0)")
    out = out or folder.vtk_dir()
    os.makedirs(out, exist_ok=True)
    entries = []
    for _, row in index.iterrows():
        grains, pairs, _ = folder.snapshot(row)
        it = int(row["iter"])
        for part, name, text in ((0, f"grains-{it}.vtu", grains_grid(grains, row["shear_rate"])),
                                 (1, f"pairs-{it}.vtu", pairs_grid(grains, pairs, row["time"], row["shear_rate"]))):
            runfolder.write_text(os.path.join(out, name), text)
            entries.append(f'<DataSet timestep="{row["strain"]:.10g}" part="{part}" file="{name}"/>')
    target = os.path.join(out, "snapshots.pvd")
    runfolder.write_text(target, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n'
                         "<Collection>\n" + "\n".join(entries) + "\n</Collection>\n</VTKFile>\n")
    return target
