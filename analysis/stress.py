"""Stress measurements: Eq. 7 from pair forces, its partitions (Eq. 13, 14), the pressure
check (Eq. 12), the effective-pressure picture (Eq. 16, 17) and the Mohr-Coulomb fit (Eq. 1).

Convention: compression positive (the study's), so sigma_22 = P > 0, the capillary part
is negative and sigma_12 < 0 in simple shear with v1 = gdot x2. Pair tables are the
``pairs-*.csv`` snapshots (one row per interaction): branch vector ``bx, by, bz`` from
grain 1 to grain 2, optionally the unit normal ``nx, ny, nz`` the forces act along (else
the branch direction), ``gap``, normal force parts ``f_elastic, f_viscous, f_cap`` (positive
repulsive), tangential force ``ft_x, ft_y, ft_z`` on grain 2, ``is_contact``, ``bridge``.
"""
from typing import NamedTuple

import numpy as np

from . import fits
from .structure import branch_and_normal, solid_fraction


def pair_stresses(pairs, volume):
    """Eq. 7 without its kinetic term, ``(1/Omega) sum F_ij (x) r_ij``, split every way the
    study does. Returns a dict of 3x3 arrays: ``total``; ``contact`` and ``distant``
    (Eq. 13: pairs in contact, and bridges across a gap); ``capillary``, ``elastic``,
    ``viscous``, ``tangential`` (Eq. 14, with the normal viscous force apart)."""
    b, n = branch_and_normal(pairs)
    forces = dict(capillary=pairs["f_cap"].to_numpy()[:, None] * n,
                  elastic=pairs["f_elastic"].to_numpy()[:, None] * n,
                  viscous=pairs["f_viscous"].to_numpy()[:, None] * n,
                  tangential=pairs[["ft_x", "ft_y", "ft_z"]].to_numpy(dtype=float))
    out = {k: np.einsum("pi,pj->ij", f, b) / volume for k, f in forces.items()}
    total_f = sum(forces.values())
    contact = pairs["is_contact"].to_numpy() == 1
    out["contact"] = np.einsum("pi,pj->ij", total_f[contact], b[contact]) / volume
    out["distant"] = np.einsum("pi,pj->ij", total_f[~contact], b[~contact]) / volume
    out["total"] = out["contact"] + out["distant"]
    return out


def kinetic_stress(positions, velocities, mass, velocity_gradient, volume):
    """The kinetic term of Eq. 7, ``(1/Omega) sum_i m v'_i (x) v'_i``, with the velocity
    fluctuation ``v' = v - L x`` about the mean flow of the cell (``L`` its velocity
    gradient, ``x`` the grain's position in the same frame). Compression positive."""
    v = np.asarray(velocities, dtype=float) - np.asarray(positions, dtype=float) @ np.asarray(velocity_gradient).T
    return mass * np.einsum("pi,pj->ij", v, v) / volume


def fractions(parts, total, component=(1, 1)):
    """Each part's share of the total in one component: ``{name: part[c] / total[c]}``."""
    return {name: float(p[component] / total[component]) for name, p in parts.items()}


class PressureCheck(NamedTuple):
    direct: float     # trace(sigma)/3 of the pair stress (Eq. 7 without kinetic part)
    contact: float    # Phi z <F_N> / (pi a^2), <F_N> over all z pairs per grain
    distant: float    # Phi z_d <F_N h>_d / (pi a^3), over distant bridges
    predicted: float  # contact + distant: Eq. 12


def pressure_check(pairs, n_grains, volume, diameter):
    """Eq. 12, ``P = Phi z <F_N>/(pi a^2) + Phi z_d <F_N h>_d/(pi a^3)``, against the mean
    pressure of the same pairs. The two agree up to the overlaps of contacts (Eq. 12 takes
    their branch length as ``a``): a relative difference ~ h/a ~ 1/kappa."""
    f_n = (pairs["f_elastic"] + pairs["f_viscous"] + pairs["f_cap"]).to_numpy()
    phi = solid_fraction(n_grains, volume, diameter)
    z = 2 * len(pairs) / n_grains
    distant = pairs["is_contact"].to_numpy() == 0
    z_d = 2 * distant.sum() / n_grains
    mean_fn = f_n.mean() if len(f_n) else 0.0
    mean_fh = (f_n[distant] * pairs["gap"].to_numpy()[distant]).mean() if distant.any() else 0.0
    c = phi * z * mean_fn / (np.pi * diameter**2)
    d = phi * z_d * mean_fh / (np.pi * diameter**3)
    return PressureCheck(float(np.trace(pair_stresses(pairs, volume)["total"]) / 3), float(c), float(d), float(c + d))


def capillary_beta(capillary_22, s22):
    """``beta = -sigma_22^cap / sigma_22``: the capillary tension in units of the pressure."""
    return -np.asarray(capillary_22) / np.asarray(s22)


def rumpf_bounds(phi, z_c, z, p_star):
    """Eq. 16: ``Phi z_c / (pi P*) <= beta <= Phi z / (pi P*)`` (every contact, or every
    bridge, pulling with F0)."""
    return phi * z_c / (np.pi * p_star), phi * z / (np.pi * p_star)


def effective_pressure_friction(beta, mu0_dry):
    """Eq. 17: ``mu_0*(P*) = (1 + beta) mu_0*(inf)``: the dry friction acting on the
    pressure plus the capillary tension."""
    return (1 + np.asarray(beta)) * mu0_dry


class MohrCoulomb(NamedTuple):
    cohesion: float
    cohesion_error: float
    friction: float        # mu_1
    friction_error: float
    chi2: float
    dof: int
    p_value: float         # probability of a chi2 this large if the line is right
    acceptable: bool       # p_value >= 0.05


def mohr_coulomb_fit(s22, s12, s12_error):
    """Weighted straight line ``|sigma_12| = c + mu_1 sigma_22`` (Eq. 1) through critical
    states, with a chi-square goodness-of-fit verdict (needs 3 points or more)."""
    try:
        f = fits.line_fit(s22, np.abs(np.asarray(s12, dtype=float)), s12_error)
    except ValueError as e:
        raise ValueError(f"{e} (a Mohr-Coulomb fit through states)") from None
    (ce, fe) = f.errors
    return MohrCoulomb(f.intercept, ce, f.slope, fe, f.chi2, f.dof, f.p_value, f.p_value >= 0.05)
