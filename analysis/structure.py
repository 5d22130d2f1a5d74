"""Structure of the contact and bridge network: coordination numbers, z(h), rattlers,
fabric tensors (Eq. 20) and force distributions.

Pair tables are snapshot frames (``runfolder.PAIR_COLUMNS``, see ``analysis.stress``); grain positions an
``(N, 3)`` array and the periodic cell its 3x3 matrix ``hsize`` (columns = cell vectors).
"""
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from yade_scripts.core.model import solid_fraction  # noqa: F401 - owned there


def branch_and_normal(pairs):
    """Branch vectors and unit normals of a pair table, (n, 3) arrays each."""
    b = pairs[["bx", "by", "bz"]].to_numpy(dtype=float)
    if {"nx", "ny", "nz"} <= set(pairs.columns):
        return b, pairs[["nx", "ny", "nz"]].to_numpy(dtype=float)
    return b, b / np.linalg.norm(b, axis=1)[:, None]


class Coordination(NamedTuple):
    z_c: float   # contacts per grain
    z_d: float   # distant bridges (0 < h <= D0) per grain
    z: float     # z_c + z_d


def coordination(pairs, n_grains):
    """``z_c = 2 N_c / N`` (pairs in contact) and ``z_d = 2 N_d / N`` (bridges across a gap)."""
    contact = pairs["is_contact"].to_numpy() == 1
    distant = (~contact) & (pairs["bridge"].to_numpy() == 1)
    z_c, z_d = 2 * contact.sum() / n_grains, 2 * distant.sum() / n_grains
    return Coordination(float(z_c), float(z_d), float(z_c + z_d))


def neighbour_gaps(positions, hsize, diameter, cutoff):
    """Surface gaps ``h = |r_ij| - a`` of every pair of grains with ``h <= cutoff``, by the
    minimum image in the (possibly sheared) periodic cell. Needs ``a + cutoff`` below half
    the cell's smallest width, which holds for cells of a few hundred grains and more.

    Grains within reach of a face get ghost copies across it; a k-d tree then finds the
    pairs, and a pair across the boundary is kept once (from its lower-numbered grain)."""
    pos = np.asarray(positions, dtype=float)
    h = np.asarray(hsize, dtype=float)
    n = len(pos)
    frac = np.linalg.solve(h, pos.T).T
    frac -= np.floor(frac)
    reach = diameter + cutoff
    widths = np.abs(np.linalg.det(h)) / np.linalg.norm(np.cross(h[:, [1, 2, 0]].T, h[:, [2, 0, 1]].T), axis=1)
    if 2 * reach > widths.min():
        raise ValueError(f"a + cutoff = {reach:g} exceeds half the cell's smallest width {widths.min():g}")
    margin = reach / widths
    owners, points = [np.arange(n)], [frac]
    for shift in np.array(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1])).reshape(3, -1).T:
        if not shift.any():
            continue
        moved = frac + shift
        near = np.all((moved > -margin) & (moved < 1 + margin), axis=1)
        owners.append(np.nonzero(near)[0])
        points.append(moved[near])
    owner, cart = np.concatenate(owners), np.concatenate(points) @ h.T
    pairs = cKDTree(cart).query_pairs(reach, output_type="ndarray")
    p, q = pairs.min(axis=1), pairs.max(axis=1)
    keep = (p < n) & ((q < n) | (owner[q] > p))
    return np.linalg.norm(cart[q[keep]] - cart[p[keep]], axis=1) - diameter


def neighbours_within(gaps, n_grains, h):
    """``z(h)``: mean number of neighbours per grain at gap <= h (each h of an array)."""
    g = np.sort(np.asarray(gaps, dtype=float))
    return 2 * np.searchsorted(g, np.asarray(h, dtype=float), side="right") / n_grains


def distant_bridge_ratio(z_d, z_at_rupture, z_c):
    """``z_d / (z(D0) - z_c)``: the share of the neighbours within reach of a bridge (but
    not touching) that hold one; below 1 because bridges only form at contact."""
    return z_d / (z_at_rupture - z_c)


def rattler_fraction(pairs, n_grains):
    """Share of grains carrying no force: in no pair with a non-zero force."""
    f = pairs[["f_elastic", "f_viscous", "f_cap", "ft_x", "ft_y", "ft_z"]].to_numpy()
    loaded = np.any(f != 0, axis=1)
    carriers = np.union1d(pairs["id1"].to_numpy()[loaded], pairs["id2"].to_numpy()[loaded])
    return 1 - len(carriers) / n_grains


class Fabric(NamedTuple):
    tensor: np.ndarray  # <n_a n_b>, trace 1
    count: int

    @property
    def f12(self):
        return float(self.tensor[0, 1])


def fabric(normals):
    """``F_ab = <n_a n_b>`` (Eq. 20) of unit vectors (normalised here); 1/3 of the identity
    when isotropic. Its (1,2) component measures the orientation by the shear."""
    n = np.asarray(normals, dtype=float)
    if len(n) == 0:
        return Fabric(np.full((3, 3), np.nan), 0)
    n = n / np.linalg.norm(n, axis=1)[:, None]
    return Fabric(np.einsum("pi,pj->ij", n, n) / len(n), len(n))


def pair_fabrics(pairs):
    """Fabric of contacts and of distant bridges: ``{"contact": Fabric, "distant": Fabric}``."""
    _, n = branch_and_normal(pairs)
    contact = pairs["is_contact"].to_numpy() == 1
    distant = (~contact) & (pairs["bridge"].to_numpy() == 1)
    return {"contact": fabric(n[contact]), "distant": fabric(n[distant])}


class Distribution(NamedTuple):
    centres: np.ndarray
    density: np.ndarray   # probability density of the normalised values
    error: np.ndarray     # Poisson error of each bin's density
    scale: float          # what the values were divided by
    count: int


def force_distribution(forces, scale=None, bins=40, value_range=None):
    """Probability density of ``forces / scale`` (``scale`` defaults to their mean, as in
    ``F_N / <F_N>``; pass F0 for ``F_N / F0``), with Poisson error bars."""
    f = np.asarray(forces, dtype=float)
    scale = float(f.mean()) if scale is None else float(scale)
    x = f / scale
    counts, edges = np.histogram(x, bins=bins, range=value_range)
    widths = np.diff(edges)
    norm = max(len(x), 1) * widths
    return Distribution(0.5 * (edges[1:] + edges[:-1]), counts / norm, np.sqrt(counts) / norm, scale, len(x))


def normal_forces(pairs):
    """Normal forces by population: ``all``, ``contact``, ``distant`` (total normal force,
    positive repulsive) and ``elastic`` (Hertz force of contacts)."""
    f_n = (pairs["f_elastic"] + pairs["f_viscous"] + pairs["f_cap"]).to_numpy()
    contact = pairs["is_contact"].to_numpy() == 1
    return dict(all=f_n, contact=f_n[contact], distant=f_n[~contact], elastic=pairs["f_elastic"].to_numpy()[contact])
