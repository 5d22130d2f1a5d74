"""The study's dimensionless results in the units of geomechanics, for one grain size
``a``, one liquid (surface tension ``Gamma``, density) and one grain material (Young
modulus, Poisson ratio, density), all in SI units; stresses come out in Pa.

The stress unit of a wet state is ``F0/a^2 = pi Gamma / a`` (``P* = a sigma_22/(pi Gamma)``,
MODEL.md), so a state at reduced pressure P* is at ``sigma_22 = P* pi Gamma / a``; the
stiffness number that grain material has there, ``kappa = (Et/sigma_22)^(2/3)``, is
``yade_scripts.core.units.from_physical``'s (the simulations hold kappa fixed instead).
"""
import math
from typing import NamedTuple

import numpy as np

from yade_scripts.core import units


class Material(NamedTuple):
    diameter: float                 # a, m
    surface_tension: float          # Gamma, N/m
    young: float                    # E, Pa
    poisson: float = 0.3
    grain_density: float = 2500.0   # kg/m^3 (glass)
    liquid_density: float = 1000.0  # kg/m^3 (water)


def stress_unit(material):
    """``F0/a^2 = pi Gamma / a`` in Pa."""
    return math.pi * material.surface_tension / material.diameter


def normal_stress(p_star, material):
    """``sigma_22`` in Pa of a state at reduced pressure ``P*``."""
    return p_star * stress_unit(material)


def stiffness_number(p_star, material):
    """The kappa the grains of ``material`` have at the normal stress of ``P*``."""
    return units.from_physical(material.young, material.poisson, material.diameter, material.grain_density,
                               material.surface_tension, normal_stress(p_star, material))["kappa"]


def stress_at_stiffness(kappa, material):
    """The normal stress in Pa at which grains of ``material`` have stiffness number kappa:
    ``Et / kappa^(3/2)`` (Eq. 3), the physical pressure of a dry run."""
    return material.young / (1 - material.poisson**2) / kappa**1.5


def friction_angle(mu):
    """``arctan(mu)`` in degrees."""
    return math.degrees(math.atan(mu))


def p_q(s11, s22, s33, s12):
    """Mean stress ``p = tr(sigma)/3`` and deviator ``q = sqrt(3/2 s:s)``, ``s = sigma - p 1``,
    of a simple-shear stress (components 11, 22, 33 and 12, compression positive)."""
    p = (np.asarray(s11) + s22 + s33) / 3
    dev = [np.asarray(s11) - p, np.asarray(s22) - p, np.asarray(s33) - p]
    return p, np.sqrt(1.5 * (dev[0] ** 2 + dev[1] ** 2 + dev[2] ** 2 + 2 * np.asarray(s12) ** 2))


def rumpf_tensile_strength(phi, z, material):
    """Rumpf's isotropic tensile strength of a wet packing, ``Phi z F0 / (pi a^2)``
    (every one of the z bridges per grain pulling with F0; the upper bound of Eq. 16) in Pa."""
    return phi * z * stress_unit(material) / math.pi


def water_content(z, volume_ratio, material):
    """Gravimetric water content of ``z`` bridges per grain of ``V/a^3`` (``units.water_content``)."""
    return units.water_content(z, volume_ratio, material.liquid_density, material.grain_density)
