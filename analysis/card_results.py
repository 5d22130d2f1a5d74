"""Results in the units of a material card (``yade_scripts.core.card``), and a user's own
test data beside them. Plain functions on the runs' table (``core.collect.batch_table``:
``mu_star``, ``N1``, ``N2``, ``Phi``, ``z_c``, ``z_d`` with ``_error``), no I/O but
``read_lab_data``.

Stresses of a run at normal stress sigma_22 (compression positive; MODEL.md's N1, N2):
``sigma_12 = mu* sigma_22``, ``sigma_11 = (1 + N1) sigma_22``, ``sigma_33 = (1 - N2) sigma_22``.
Two strength criteria from that full tensor, each labelled where it is shown:

* **simple shear** (the shear plane): ``tau = sigma_12`` against ``sigma_n = sigma_22``, the
  line ``tau = c + sigma_n tan(phi)``; what a direct or simple shear test measures;
* **Mohr circles** (triaxial): the principal stresses sigma_1 >= sigma_3 of the tensor, and the
  envelope tangent to the circles, ``(sigma_1 - sigma_3)/2 = c cos(phi) + (sigma_1 + sigma_3)/2 sin(phi)``.

Data files (``--data``): CSV with a first line ``# test: direct shear`` (or ``simple shear``,
``triaxial``); shear tests have columns ``normal_stress`` and ``shear_stress``, triaxial ones
``sigma_3`` and ``sigma_1`` (at failure), each with its unit in brackets (``normal_stress
[kPa]``) unless ``units`` is passed; optional ``error`` (of the shear stress, or of
sigma_1) and ``label``. The data are fitted with the same line in their test's own
variables, and the two lines compared by a Mahalanobis distance with both covariances.
"""
import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from yade_scripts.core.card import UNITS

from . import fits

SHEAR_TESTS = ("direct shear", "simple shear")
TRIAXIAL = "triaxial"
TESTS = SHEAR_TESTS + (TRIAXIAL,)


def stresses(table, card):
    """Per run of the card (rows of ``table`` named by ``card.points()``): its physical
    stresses in Pa with errors, principal stresses and the Mohr circle, and its P*. Runs the
    card does not name are left out."""
    names = card.run_stresses()
    rows = table[table["run"].isin(list(names))]
    s22 = rows["run"].map(names).to_numpy(dtype=float)
    mu, mue = (rows[c].to_numpy(dtype=float) for c in ("mu_star", "mu_star_error"))
    n1, n1e = (rows[c].to_numpy(dtype=float) for c in ("N1", "N1_error"))
    n2 = rows["N2"].to_numpy(dtype=float)
    s12, s11, s33 = mu * s22, (1 + n1) * s22, (1 - n2) * s22
    center, radius = (s11 + s22) / 2, np.hypot((s11 - s22) / 2, s12)
    s1, s3 = np.maximum(center + radius, s33), np.minimum(center - radius, s33)
    # errors: sigma_12 from mu*, the circle's radius from mu* and N1 (independent, first order)
    s12e = mue * s22
    d11 = (s11 - s22) / 2
    radius_e = np.hypot(d11 / radius * n1e * s22 / 2, s12 / radius * s12e)
    return pd.DataFrame(dict(run=rows["run"].to_numpy(), I=rows["I"].to_numpy(dtype=float), s22=s22,
                             P_star=[float(card.p_star(s)) for s in s22],
                             s12=s12, s12_error=s12e, s11=s11, s33=s33, sigma_1=s1, sigma_3=s3,
                             center=(s1 + s3) / 2, radius=(s1 - s3) / 2, radius_error=radius_e,
                             center_error=n1e * s22 / 2))


class Strength(NamedTuple):
    """A Mohr-Coulomb line: cohesion (Pa) and friction angle (degrees) with errors, and the
    fit it came from (``fits.LineFit`` in the criterion's own variables)."""
    criterion: str          # "simple shear" or "Mohr circles"
    cohesion: float
    cohesion_error: float
    angle: float
    angle_error: float
    fit: object


def simple_shear_strength(s22, s12, s12_error):
    """``tau = c + sigma_n tan(phi)`` through (sigma_22, sigma_12) points."""
    f = fits.line_fit(s22, s12, s12_error)
    c_err, t_err = f.errors
    return Strength("simple shear", f.intercept, c_err, math.degrees(math.atan(f.slope)),
                    math.degrees(t_err / (1 + f.slope**2)), f)


def mohr_envelope_strength(center, radius, radius_error, center_error=0.0):
    """The envelope tangent to Mohr circles: radius = A + B center, ``sin(phi) = B``,
    ``c = A / cos(phi)``; each radius's error with the centre's carried by the slope."""
    center, radius = np.asarray(center, float), np.asarray(radius, float)
    first = fits.line_fit(center, radius, radius_error)
    e = np.hypot(radius_error, first.slope * np.asarray(center_error, float) * np.ones_like(center))
    f = fits.line_fit(center, radius, e)
    b = f.slope
    if not -1 < b < 1:
        raise ValueError(f"the circles' envelope has slope {b:.3g}: no friction angle (|sin phi| < 1)")
    phi, cos = math.asin(b), math.sqrt(1 - b * b)
    c = f.intercept / cos
    # gradient of (c, phi) in (A, B)
    jac = np.array([[1 / cos, f.intercept * b / cos**3], [0.0, 1 / cos]])
    cov = jac @ f.cov @ jac.T
    return Strength("Mohr circles", c, float(np.sqrt(cov[0, 0])), math.degrees(phi),
                    math.degrees(float(np.sqrt(cov[1, 1]))), f)


def mahalanobis(a, b):
    """Distance between two fitted lines ``fits.LineFit`` (intercept, slope) in units of their
    combined covariance: ``sqrt(d^T (C_a + C_b)^-1 d)``; about 1 or less: they agree."""
    d = np.array([a.intercept - b.intercept, a.slope - b.slope])
    return float(np.sqrt(d @ np.linalg.solve(a.cov + b.cov, d)))


class LabData(NamedTuple):
    test: str
    x: np.ndarray           # Pa: normal stress (shear tests) or sigma_3 (triaxial)
    y: np.ndarray           # Pa: shear stress, or sigma_1
    error: np.ndarray       # Pa, of y (None: not given)
    label: np.ndarray


def _unit_of(column, units):
    name = column.split("[")[0].strip()
    unit = column.split("[")[1].rstrip("] ").strip() if "[" in column else units
    if unit is None:
        raise ValueError(f"column {column!r} has no unit: write it as '{name} [kPa]' or pass units")
    factor = UNITS["pressure"].get(unit)
    if factor is None:
        raise ValueError(f"column {column!r}: {unit!r} is not a stress unit ({', '.join(UNITS['pressure'])})")
    return name, factor


def read_lab_data(path, units=None):
    """A ``LabData`` from a CSV file (the module's format); ValueError naming what is wrong."""
    with open(path) as fh:
        first = fh.readline().strip()
    if not first.startswith("#") or ":" not in first or first[1:].split(":")[0].strip() != "test":
        raise ValueError(f"{path}: the first line must name the test: '# test: {' | '.join(TESTS)}'")
    test = first.split(":", 1)[1].strip().lower()
    if test not in TESTS:
        raise ValueError(f"{path}: unknown test {test!r} (known: {', '.join(TESTS)})")
    raw = pd.read_csv(path, comment="#")
    cols = {}
    for c in raw.columns:
        if c.strip() == "label":
            cols["label"] = (c, 1.0)
            continue
        name, factor = _unit_of(c, units)
        cols[name] = (c, factor)
    want = ("sigma_3", "sigma_1") if test == TRIAXIAL else ("normal_stress", "shear_stress")
    missing = [w for w in want if w not in cols]
    if missing:
        raise ValueError(f"{path}: a {test} file needs columns {', '.join(want)}; missing {', '.join(missing)}")
    x, y = (raw[cols[w][0]].to_numpy(float) * cols[w][1] for w in want)
    err = raw[cols["error"][0]].to_numpy(float) * cols["error"][1] if "error" in cols else None
    label = raw[cols["label"][0]].astype(str).to_numpy() if "label" in cols else np.array([""] * len(x))
    return LabData(test, x, y, err, label)


def lab_strength(data):
    """The data's Mohr-Coulomb line in their test's own variables: the shear line for shear
    tests, the circles' envelope for triaxial ones (errors 1 of the y unit when none given:
    the fit's covariance is then scaled by its reduced chi-square)."""
    err = data.error if data.error is not None else np.ones_like(data.y)
    if data.test in SHEAR_TESTS:
        s = simple_shear_strength(data.x, data.y, err)
    else:
        s = mohr_envelope_strength((data.y + data.x) / 2, (data.y - data.x) / 2, np.asarray(err) / 2)
    if data.error is None and s.fit.dof > 0:  # no error bars: their size from the scatter
        scale = math.sqrt(s.fit.chi2 / s.fit.dof)
        s = s._replace(cohesion_error=s.cohesion_error * scale, angle_error=s.angle_error * scale,
                       fit=s.fit._replace(cov=s.fit.cov * scale**2))
    return s


def simulated_strength(states, test):
    """The simulation's line in the variables of ``test``."""
    if test in SHEAR_TESTS:
        return simple_shear_strength(states["s22"], states["s12"], states["s12_error"])
    return mohr_envelope_strength(states["center"], states["radius"], states["radius_error"], states["center_error"])


def quasistatic_limits(table, card):
    """A quasistatic card's runs (a chain in I per stress) reduced to one row per stress:
    its lowest-I run with mu* and its error replaced by Eq. 10's mu_0 (``study.fits_by_p_star``)
    and I set to 0; stresses without a fit (fewer than ``study.MIN_FIT_POINTS`` state points) are left
    out. Returns (rows, {run: why left out})."""
    from . import study
    runs = table[table["run"].isin(list(card.run_stresses()))]
    fitted = {f.p_star: f for f in study.fits_by_p_star(runs)}
    rows, why = [], {}
    for ps, group in runs.groupby("P_star"):
        low = group.loc[group["I"].idxmin()].copy()
        f = fitted.get(float(ps))
        if f is None or f.friction is None:
            why[low["run"]] = f.note if f is not None else "no fit"
            continue
        low["mu_star"], low["mu_star_error"], low["I"] = f.friction.values[0], f.friction.errors[0], 0.0
        rows.append(low)
    return pd.DataFrame(rows).reset_index(drop=True), why


def ended_liquid(table, card):
    """Per wet run of the card: the water content and saturation it ended with (its own z)."""
    from . import liquid
    rows = table[table["run"].isin(list(card.run_stresses()))]
    z = (rows["z_c"] + rows["z_d"]).to_numpy(float)
    return pd.DataFrame(dict(run=rows["run"].to_numpy(), z=z, w=card.water_content(z),
                             S=liquid.saturation(z, rows["Phi"].to_numpy(float), card.volume_ratio)))
