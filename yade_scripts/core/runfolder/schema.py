"""The run folder's schema: its file names, the format version, the columns of its logs and
snapshots, and the one place the sign changes (``compression``)."""
import numpy as np

from ..registry import STRESS_PARTS

FORMAT_VERSION = 3
PARAMS, TIMESERIES, ENDINGS, SUMMARY, COST = "params.json", "timeseries.csv", "endings.csv", "summary.json", "cost.csv"
TIMESERIES_GZ = TIMESERIES + ".gz"  # the compressed form reference data keep (core.reference)
CHECKPOINT_SCENE, CHECKPOINT_META = "checkpoint.yade.gz", "checkpoint.json"
SNAPSHOTS = "snapshots.h5"
RUN_LOG, ATTEMPTS, LOCK = "run.log", "attempts.json", ".sweep-lock"
REPORT_DIR, VTK_DIR = "report", "vtk"
FIGURES = ("timeseries.png", "cost.png")  # drawn by run_figures when the run ends
V1_SNAPSHOTS = "snapshots"  # folder of format version 1
V2_STATE = "state"  # a sweep folder of format 2: its runs' states, state/<name>.json (migrate_sweep_v2)

COMPONENTS = (("11", 0, 0), ("22", 1, 1), ("33", 2, 2), ("12", 0, 1), ("13", 0, 2), ("23", 1, 2))
# The recorded Delta is Eq. 8 on the mass-weighted velocity of grains binned by their centres
# in PROFILE_SLICES slices (ShearMeasurement.velocityProfile); the report's Delta_vol is
# Eq. 8 on the volume-weighted profile of the snapshots.
PROFILE_SLICES = 100
TS_COLUMNS = (["iter", "time", "strain", "wall", "cpu", "L1", "L2", "L3", "Phi"]
              + [f"s{c}" for c, _, _ in COMPONENTS]
              + [f"{p}_{c}" for p in STRESS_PARTS for c, _, _ in COMPONENTS]
              + ["z_c", "z_d", "n_real", "Delta", "err22", "D22", "z_b", "V"])
ENDING_COLUMNS = ["id1", "id2", "kind", "start", "end", "start_iter", "end_iter", "lifetime_strain"]
# Snapshot columns and their types; a frame's row: iteration, time, strain, shear rate, cell.
GRAIN_COLUMNS = {"id": "i8", "x": "f8", "y": "f8", "z": "f8", "vx": "f8", "vy": "f8", "vz": "f8"}
PAIR_COLUMNS = {"id1": "i8", "id2": "i8", "bx": "f8", "by": "f8", "bz": "f8", "nx": "f8", "ny": "f8", "nz": "f8",
                "gap": "f8", "f_elastic": "f8", "f_viscous": "f8", "f_cap": "f8", "ft_x": "f8", "ft_y": "f8",
                "ft_z": "f8", "is_contact": "i1", "bridge": "i1", "contact_start": "f8", "bridge_start": "f8"}
FRAME_COLUMNS = ["iter", "time", "strain", "shear_rate"] + [f"h{i}{j}" for i in range(3) for j in range(3)]


# ---- sign convention and tensors ---------------------------------------------------------
def as_array(m):
    """3x3 numpy array from a 3x3 matrix indexable as ``m[i, j]`` (a YADE Matrix3), same sign."""
    return np.array([[m[i, j] for j in range(3)] for i in range(3)])


def compression(m):
    """3x3 numpy array, compression positive, from a tension-positive matrix (YADE's)."""
    return -as_array(m)


def stress_columns(prefix, s):
    """``{prefix}11 ... {prefix}23``; off-diagonal parts symmetrised (the kinetic and
    contact tensors of a pair sum are symmetric only on average)."""
    return {f"{prefix}{name}": 0.5 * (s[i, j] + s[j, i]) for name, i, j in COMPONENTS}
