"""The grid of the study (MODEL.md, "The study's grid"; Khamseh, Roux & Chevoir 2015), the
one owner of its state points, written as parameter tables (``write_tables``).

``study.table`` holds the whole grid, ``study_local.table`` the subset a two-core machine
runs in about an hour (``make study-local``). Every line is a ``ShearParams``; ``*`` keeps a
default (``D0`` = V^(1/3), no liquid rescaling).

How long each run shears: to its error targets (``TARGETS``: 1% on mu*, 0.1% on Phi, the
error-target stop of ``core.stopping``: a steady, homogeneous window whose blocking error
bars meet them), at most to ``strain`` (10, 6 below I = 0.01), averaging from where the
data say (MSER-5, ``steady_from`` left to the default). At N = 4000 a 6-strain window
gives about 0.3% on mu* and 0.05% on Phi (a cell average's fluctuations fall as 1/sqrt(N)
from the 1.1% and 0.2% of a 4-strain window at N = 400), so the targets are usually met
well before the cap at high I. A strain costs ``1 / (gdot dt)`` steps: at kappa = 8400
the static limit of the step alone gives about 1100/I (measured 16262 steps for 8 strains at
I = 0.562), and the collision limit (``core.timestep``) adds a factor 3.7 at I = 0.562, 2.0
at 0.01, 1.4 at 1e-3 and none at 1e-4 (1.1e7 steps).

``study_local.table`` keeps fixed strains (8, averaged from 3): it is a check that
finishes in a known time.
"""
import math
import os

from .data import tables

N = 4000
KAPPA, KAPPA_STIFF = 8400.0, 39000.0
# 1e-4 ... 0.316 by factors of sqrt(10), and the study's quarter decades 0.178, 0.562.
INERTIAL_NUMBERS = (1e-4, 3.16e-4, 1e-3, 3.16e-3, 0.01, 0.0316, 0.1, 0.178, 0.316, 0.562)
REDUCED_PRESSURES = (0.1, 0.436, 1.0, 2.0, 5.0, 10.0, math.inf)
# The variants' reference state points: where the study varies V, and the standard run.
VARIANT_POINTS = ((0.436, 0.01), (1.0, 0.1))
VOLUMES = (1e-2, 5e-3, 2e-4, 1e-6)   # at (P* = 0.436, I = 0.01); 1e-3 is the main grid
RUPTURE_DISTANCES = (0.01, 0.0)      # D0/a at V = 1e-3 (default V^(1/3) = 0.1)
AGES_AT = 0.1                        # I where the runs log endings and snapshot densely

COLUMNS = ("description", "N", "aspect", "kappa", "I", "P_star", "V", "D0", "hysteresis", "force_model",
           "liquid_every", "strain", "steady_from", "target_mu", "target_phi", "snapshot_every", "endings")
TARGETS = dict(target_mu=0.01, target_phi=0.001)  # relative error bars the study's runs stop at
LOCAL = dict(I=(0.1, 0.178, 0.316, 0.562), P_star=(1.0, 2.0, 5.0, math.inf))
LOCAL_STRAINS = dict(strain=8.0, steady_from=3.0, target_mu=None, target_phi=None)
TABLES = {"study.table": "the whole grid", "study_local.table": "the subset of make study-local",
          "accuracy.table": "make accuracy", "accuracy_quick.table": "make accuracy QUICK=1",
          "quasistatic_local.table": "make quasistatic-local", "quasistatic_replicas.table": "make quasistatic-replicas",
          "finite_size.table": "make finite-size"}
# make quasistatic-local: one chain per P* = 1 and dry at N = 1000, from I = 0.1 down with the
# study's targets (what this machine reaches in a session: yade_scripts.cli.plan); the
# replicas' table runs I = 1e-3 and P* = 0.436 too, as K chains from K packings, each at the
# mu* target times sqrt(K) and no Phi target (quasistatic_grid says why)
QUASISTATIC = dict(N=1000, P_star=(1.0, math.inf), I=(0.1, 0.0316, 0.01, 3.16e-3), strain=8.0)
QUASISTATIC_REPLICAS = dict(K=5, I=(0.1, 0.0316, 0.01, 3.16e-3, 1e-3), P_star=(1.0, 0.436, math.inf))
# make finite-size: the replicas' chains at N = 500 and 2000, down to I = 0.01 (the same
# steps, so the same transients); N = 1000 is the replicas' own (MODEL.md, "Finite size").
FINITE_SIZE = dict(N=(500, 2000), I=(0.1, 0.0316, 0.01))
FOLDER = tables()


def _p_label(p_star):
    return "Pinf" if math.isinf(p_star) else f"P{p_star:g}"


def _point(family, P_star, I, **changes):
    """One line as a dict of column -> value (``None``: the default)."""
    slow = I < 0.01
    row = dict(N=N, aspect=1.0, kappa=KAPPA, I=I, P_star=P_star, V=1e-3, D0=None, hysteresis=True,
               force_model="maugis", liquid_every=None, strain=6.0 if slow else 10.0, steady_from=None, **TARGETS,
               snapshot_every=0.1 if I == AGES_AT else 0.5, endings=I == AGES_AT)
    row.update(changes)
    tag = "".join(f"-{k}_{v:g}" for k, v in changes.items() if k in ("V", "D0"))
    row["description"] = f"{family}-{_p_label(P_star)}-I{I:g}{tag}"
    return row


def grid():
    """Every line of the study, in the order of the table (main grid first)."""
    rows = [_point("main", p, i) for p in REDUCED_PRESSURES for i in INERTIAL_NUMBERS]
    rows += [_point("stiff", p, i, kappa=KAPPA_STIFF) for p in (1.0, math.inf) for i in (1e-3, 0.01, 0.1)]
    p, i = VARIANT_POINTS[0]
    rows += [_point("volume", p, i, V=v) for v in VOLUMES]
    for p, i in VARIANT_POINTS:
        rows += [_point("rupture", p, i, D0=d) for d in RUPTURE_DISTANCES]
        rows += [_point("nohyst", p, i, hysteresis=False), _point("soulie", p, i, force_model="soulie"),
                 _point("tall", p, i, N=2 * N, aspect=2.0)]
    # The liquid-conserving variant: V rescaled every 0.01 strain so that z V stays put.
    rows += [_point("conserve", p, i, liquid_every=0.01) for p in (1.0, 0.436) for i in INERTIAL_NUMBERS if i >= 0.01]
    return rows


def local_grid():
    """The lines of ``make study-local``: N = 4000, four I and four P*, so that each P* has a
    fit of Eq. 10 with one degree of freedom and the Mohr-Coulomb line three points; sheared
    to strain 8 from 3 (a 5-strain window, about 0.35% on mu*) to fit in about an hour here
    (about 94000 steps per unit strain for the 16 runs together, ~220 steps/s on two cores)."""
    return [dict(r, **LOCAL_STRAINS) for r in grid() if r["description"].startswith("main-")
            and r["I"] in LOCAL["I"] and r["P_star"] in LOCAL["P_star"]]


def quasistatic_grid(replicas=1, inertial_numbers=QUASISTATIC["I"], n=QUASISTATIC["N"],
                     p_stars=QUASISTATIC["P_star"]):
    """Chains down in I (run with ``--continuation``): N = 1000, each P* of ``p_stars`` (P* = 1
    and dry unless told), the study's targets, ``replicas`` seeds per state point. Replicas
    run at the mu* target times sqrt(replicas), so that the replicas combined meet it, and
    with no Phi target: at N = 1000 Phi's correlation time is of the order of the strains a
    run can afford (a replica at I = 0.1 had no Phi error bar after 6 strains of window), so
    a Phi target would run every replica to its largest strain; the state point's Phi error
    is the replicas' scatter.
    A cell of ``n`` grains other than ``QUASISTATIC["N"]`` is named ``qsN<n>-...``."""
    rows = []
    family = "qs" if n == QUASISTATIC["N"] else f"qsN{n}"
    scale = math.sqrt(replicas)
    for p in p_stars:
        for seed in range(1, replicas + 1):
            for i in inertial_numbers:
                row = _point(family, p, i, N=n, strain=QUASISTATIC["strain"], snapshot_every=None,
                             endings=None, target_mu=TARGETS["target_mu"] * scale,
                             target_phi=TARGETS["target_phi"] if replicas == 1 else None)
                row["seed"] = seed if replicas > 1 else None
                if replicas > 1:
                    row["description"] += f"-seed{seed}"
                rows.append(row)
    return rows


def _cell(v):
    if v is None:
        return "*"
    if isinstance(v, str):
        return f"'{v}'"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return f"{v:g}" if isinstance(v, float) else str(v)


def table_text(rows, title, columns=COLUMNS, source=("python3 -m yade_scripts.cli.study_tables", "yade_scripts/core/study.py")):
    """The table of ``rows``; a column that keeps the default on every line is left out.
    ``source``: (the command that wrote it, the file to edit instead)."""
    columns = [c for c in columns if any(r.get(c) is not None for r in rows)]
    widths = [max(len(c), *(len(_cell(r[c])) for r in rows)) for c in columns]  # a description is not quoted
    lines = [f"# {title}: {len(rows)} runs. Written by {source[0]} from",
             f"# {source[1]} (edit that, not this).",
             " ".join(c.ljust(w) for c, w in zip(columns, widths)).rstrip()]
    lines += [" ".join((r[c] if c == "description" else _cell(r[c])).ljust(w) for c, w in zip(columns, widths)).rstrip()
              for r in rows]
    return "\n".join(lines) + "\n"


def tables():
    """{file name: text} of the study's tables."""
    return {"study.table": table_text(grid(), "The study's grid"),
            "study_local.table": table_text(local_grid(), "make study-local"),
            "accuracy.table": table_text(accuracy_grid(), "make accuracy: time step, N, damping", ACCURACY_COLUMNS),
            "accuracy_quick.table": table_text(accuracy_grid(quick=True), "make accuracy QUICK=1", ACCURACY_COLUMNS),
            "quasistatic_local.table": table_text(quasistatic_grid(), "make quasistatic-local", COLUMNS + ("seed",)),
            "quasistatic_replicas.table": table_text(
                quasistatic_grid(QUASISTATIC_REPLICAS["K"], QUASISTATIC_REPLICAS["I"], p_stars=QUASISTATIC_REPLICAS["P_star"]),
                "make quasistatic-replicas",
                COLUMNS + ("seed",)),
            "finite_size.table": table_text(finite_size_grid(), "make finite-size", COLUMNS + ("seed",))}


def finite_size_grid():
    """The lines of ``make finite-size``: ``quasistatic_grid``'s replicas (K chains per P*, at
    the same targets) in cells of ``FINITE_SIZE["N"]`` grains, from I = 0.1 down to 0.01."""
    return [r for n in FINITE_SIZE["N"]
            for r in quasistatic_grid(QUASISTATIC_REPLICAS["K"], FINITE_SIZE["I"], n=n)]


def write_tables(folder=FOLDER):
    for name, text in tables().items():
        with open(os.path.join(folder, name), "w") as fh:
            fh.write(text)


def family(record):
    """Which part of the study a run belongs to, from its parameters (a ``params.json``
    record or table row): ``main`` (the standard model: kappa 8400, V = 1e-3, D0 = V^(1/3),
    hysteresis, Maugis, any N in a cubic cell) or the variant it departs in, first of
    ``conserve``, ``tall``, ``stiff``, ``volume``, ``rupture``, ``nohyst``, or the force model's name."""
    if float(record.get("liquid_every") or 0) > 0:
        return "conserve"
    if float(record.get("aspect", 1.0)) != 1.0:
        return "tall"
    if float(record.get("kappa", KAPPA)) != KAPPA:
        return "stiff"
    wet = math.isfinite(float(record.get("P_star", math.inf)))
    if wet and float(record.get("V", 1e-3)) != 1e-3:
        return "volume"
    d0 = record.get("D0")
    if wet and d0 is not None and not (isinstance(d0, float) and math.isnan(d0)):  # NaN: a table's None
        return "rupture"
    if wet and not record.get("hysteresis", True):
        return "nohyst"
    model = record.get("force_model", "maugis")
    return "main" if not wet or model == "maugis" else model


# ---- the accuracy study (make accuracy): systematic error against cost ----------------------
ACCURACY_POINTS = tuple((p, i) for p in (1.0, math.inf) for i in (0.1, 0.01))
# impact_fraction 0: the factor alone sets the step, so that its scan is one of the step
# (MODEL.md section 6; with the collision limit on it would set the step at I = 0.1)
ACCURACY_REFERENCE = dict(N=1000, dt_factor=0.1, impact_fraction=0.0, damping=1.5)
ACCURACY_SETTINGS = dict(dt_factor=(0.05, 0.1, 0.2, 0.3), N=(500, 1000, 2000, 4000, 8000), damping=(0.5, 1.0, 1.5, 3.0))
ACCURACY_COLUMNS = ("description", "N", "I", "P_star", "dt_factor", "impact_fraction", "damping", "strain", "steady_from")
# make accuracy QUICK=1: what this machine runs in about half an hour (I = 0.1, N <= 1000).
ACCURACY_QUICK = dict(I=(0.1,), N=(500, 1000), strain=6.0, steady_from=2.0)


def accuracy_grid(quick=False):
    """One line per (state point, setting): each setting of ``ACCURACY_SETTINGS`` varied
    alone from ``ACCURACY_REFERENCE`` (the reference itself once per point)."""
    rows, seen = [], set()
    for p_star, i in ACCURACY_POINTS:
        if quick and i not in ACCURACY_QUICK["I"]:
            continue
        for name, values in ACCURACY_SETTINGS.items():
            for v in values:
                if quick and name == "N" and v not in ACCURACY_QUICK["N"]:
                    continue
                row = dict(ACCURACY_REFERENCE, **{name: v}, I=i, P_star=p_star)
                if quick:
                    row.update(strain=ACCURACY_QUICK["strain"], steady_from=ACCURACY_QUICK["steady_from"])
                else:
                    row.update(strain=10.0 if i >= 0.1 else 6.0, steady_from=4.0 if i >= 0.1 else 3.0)
                key = (p_star, i, row["N"], row["dt_factor"], row["damping"])
                if key in seen:
                    continue
                seen.add(key)
                row["description"] = (f"acc-{_p_label(p_star)}-I{i:g}-N{row['N']}-dt{row['dt_factor']:g}"
                                      f"-damping{row['damping']:g}")
                rows.append(row)
    return rows


def accuracy_setting(record):
    """(name, value) of the setting a run varies from the reference, ('reference', None)
    for the reference itself."""
    for name in ACCURACY_SETTINGS:
        if float(record[name]) != float(ACCURACY_REFERENCE[name]):
            return name, record[name]
    return "reference", None
