"""The VTK export read back with the vtk module: every grain and pair, their data, and the
time series collection."""
import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from analysis import vtk_export
from tests.test_runfolder import REPO, _frame
from yade_scripts.core import runfolder
from yade_scripts.core.params import ShearParams

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def _read(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


@pytest.fixture
def run_with_snapshots(tmp_path):
    folder = runfolder.RunFolder(tmp_path)
    folder.start(ShearParams(N=40).to_record())
    frames = [_frame(k, n_grains=40, n_pairs=90) for k in range(3)]
    for frame, grains, pairs in frames:
        pairs["contact_start"][::2] = np.nan  # pairs not in contact have no contact age
        folder.snapshots.append(frame, grains, pairs)
    folder.snapshots.close()
    return tmp_path, frames


def test_export_reads_back_in_vtk(run_with_snapshots):
    path, frames = run_with_snapshots
    done = subprocess.run([sys.executable, "-m", "analysis", "export-vtk", str(path)], cwd=REPO, capture_output=True,
                          text=True, check=True)
    pvd = done.stdout.strip()
    entries = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    assert [(float(e.get("timestep")), e.get("part")) for e in entries] == \
        [(f["strain"], p) for f, _, _ in frames for p in ("0", "1")]
    frame, grains, pairs = frames[-1]
    g = _read(path / "vtk" / f"grains-{frame['iter']}.vtu")
    assert g.GetNumberOfPoints() == 40 and g.GetNumberOfCells() == 40
    np.testing.assert_array_equal(vtk_to_numpy(g.GetPoints().GetData()), np.column_stack([grains[c] for c in "xyz"]))
    fluct = vtk_to_numpy(g.GetPointData().GetArray("fluctuation"))
    np.testing.assert_allclose(fluct[:, 0], grains["vx"] - frame["shear_rate"] * grains["y"], rtol=1e-14)
    p = _read(path / "vtk" / f"pairs-{frame['iter']}.vtu")
    assert p.GetNumberOfCells() == 90 and p.GetCell(0).GetNumberOfPoints() == 2
    np.testing.assert_array_equal(vtk_to_numpy(p.GetCellData().GetArray("f_cap")), pairs["f_cap"])
    ends = vtk_to_numpy(p.GetPoints().GetData())
    start = np.column_stack([grains[c] for c in "xyz"])[pairs["id1"]]
    np.testing.assert_allclose(ends[1::2] - ends[0::2], np.column_stack([pairs[c] for c in ("bx", "by", "bz")]), atol=1e-14)
    np.testing.assert_array_equal(ends[0::2], start)
    age = vtk_to_numpy(p.GetCellData().GetArray("contact_age"))
    assert (age[::2] == -1).all()
    np.testing.assert_allclose(age[1::2], (frame["time"] - pairs["contact_start"][1::2]) * frame["shear_rate"], rtol=1e-12)


def test_export_without_snapshots_says_so(tmp_path):
    runfolder.RunFolder(tmp_path).start(ShearParams(N=40).to_record())
    with pytest.raises(FileNotFoundError, match="no snapshots"):
        vtk_export.export(str(tmp_path))
    assert json.loads((tmp_path / "params.json").read_text())["format_version"] == runfolder.FORMAT_VERSION
