"""Localisation: velocity and solid-fraction profiles across the gradient direction x2.

Grains are spheres of radius ``R`` at heights ``y`` (the x2 coordinate, any real value:
the cell is periodic with period ``L2`` along x2, so heights are wrapped). Slices have
thickness ``L2 / n_slices`` (MODEL.md: 0.01 L2, ``n_slices = 100``); a grain's volume is
split exactly between the slices it crosses.
"""
from typing import NamedTuple

import numpy as np

from yade_scripts.core.model import HOMOGENEOUS_DELTA, deviation_from_linear, is_homogeneous  # noqa: F401 - owned there


def _volume_below(t, radius):
    """Volume of a sphere of radius R below a plane at signed distance t from its centre."""
    t = np.clip(t, -radius, radius)
    return np.pi * (radius**2 * t - t**3 / 3 + 2 * radius**3 / 3)


def slice_volumes(y, radius, length, n_slices):
    """Volume of each grain in each slice: an array (n_grains, n_slices).

    Exact sphere-slab intersections (spherical segments), periodic along x2: the rows
    sum to ``4/3 pi R^3``. Needs ``2 R <= length``.
    """
    y = np.asarray(y, dtype=float)
    r = np.broadcast_to(np.asarray(radius, dtype=float), y.shape)
    if np.any(2 * r > length):
        raise ValueError("a grain is thicker than the cell")
    width = length / n_slices
    first = np.floor((y - r) / width).astype(int)  # lowest slice (unwrapped index) each grain reaches
    span = int(np.ceil(2 * r.max() / width)) + 1
    k = first[:, None] + np.arange(span)[None, :]
    lower, upper = k * width - y[:, None], (k + 1) * width - y[:, None]
    part = _volume_below(upper, r[:, None]) - _volume_below(lower, r[:, None])
    out = np.zeros((len(y), n_slices))
    np.add.at(out, (np.repeat(np.arange(len(y)), span), (k % n_slices).ravel()), part.ravel())
    return out


class Profile(NamedTuple):
    centres: np.ndarray   # slice centres, in [0, L2)
    values: np.ndarray    # one value per slice (NaN where a slice holds no grain)


def solid_fraction_profile(y, radius, length, area, n_slices=100):
    """``Phi^s(x2)``: grain volume in each slice over the slice volume ``area * L2/n``
    (``area = L1 L3``, the cell's cross-section normal to x2)."""
    vol = slice_volumes(y, radius, length, n_slices).sum(axis=0)
    width = length / n_slices
    return Profile((np.arange(n_slices) + 0.5) * width, vol / (area * width))


def velocity_profile(y, v1, shear_rate, radius, length, n_slices=100):
    """``v^s(x2) - gdot x2``: the volume-weighted mean fluctuation of v1 in each slice.

    ``y`` and ``v1`` are the grains' x2 and velocity along x1 in the frame where the mean
    flow is ``v1 = gdot x2`` (YADE's periodic cell: ``v = L x``). The fluctuation
    ``v1 - gdot y`` does not change when a grain is wrapped across the Lees-Edwards boundary,
    which is why the profile is returned as a fluctuation: add ``gdot x2`` to plot ``v^s``.
    """
    y, v1 = np.asarray(y, dtype=float), np.asarray(v1, dtype=float)
    w = slice_volumes(y, radius, length, n_slices)
    mass = w.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = (w * (v1 - shear_rate * y)[:, None]).sum(axis=0) / mass
    width = length / n_slices
    return Profile((np.arange(n_slices) + 0.5) * width, np.where(mass > 0, u, np.nan))


def band_thickness(delta, length):
    """Shear band thickness ``H = L2 (1 - sqrt(Delta))``, inverting ``Delta = (1 - H/L2)^2``."""
    if not 0 <= delta <= 1:
        raise ValueError(f"Delta must lie in [0, 1] for a band, got {delta}")
    return length * (1 - np.sqrt(delta))
