"""The internal unit system of the shear runs, and the converter from physical values.

Internal units (every scene): grain diameter ``a = 1``, normal stress ``P = 1`` and
grain mass ``m = MASS = 1e4``, so the inertial time ``sqrt(m/(a P))`` is 100 time units
and the shear rate is ``gdot = I / 100``. Then ``Et = kappa^(3/2)`` and
``Gamma = 1/(pi P*)`` (MODEL.md).

Why m = 1e4 and not 1: YADE's collider takes the rate of change of the cell's size
(length per time unit) as a grain velocity and runs on every step once it exceeds 1.
A sheared cell of height L2 flipped at tilt 1/2 changes size at up to ~0.45 L2 gdot:
about 6.8 I for N = 4000 with m = 1, over 1 from I ~ 0.15, but 0.038 at I = 0.562
with m = 1e4. Only dimensionless numbers matter, so the choice changes no result.
"""
import math

MASS = 1.0e4
DIAMETER = 1.0
RADIUS = DIAMETER / 2
PRESSURE = 1.0
DENSITY = MASS / (math.pi / 6.0 * DIAMETER**3)
INERTIAL_TIME = math.sqrt(MASS / (DIAMETER * PRESSURE))


def young_modulus(kappa, poisson):
    """Internal Young modulus ``E = kappa^(3/2) P (1 - nu^2)`` (Eq. 3 inverted)."""
    return kappa**1.5 * PRESSURE * (1.0 - poisson**2)


def surface_tension(p_star):
    """Internal ``Gamma = a P / (pi P*)``; 0 for dry grains (``P* = inf``)."""
    return 0.0 if math.isinf(p_star) else DIAMETER * PRESSURE / (math.pi * p_star)


def shear_rate(inertial_number):
    """Internal ``gdot = I sqrt(a P / m)``."""
    return inertial_number / INERTIAL_TIME


def from_physical(young, poisson, diameter, density, surface_tension, sigma22, shear_rate=None):
    """Dimensionless parameters from physical values (SI or any consistent units).

    Returns a dict with ``kappa = (Et/sigma22)^(2/3)``, ``P_star = a sigma22/(pi Gamma)``
    (inf when ``surface_tension`` is 0) and, when ``shear_rate`` is given,
    ``I = gdot sqrt(m/(a sigma22))`` with ``m = rho pi a^3/6``; plus ``time_scale``,
    the physical duration of one internal time unit.
    """
    for name, v in dict(young=young, diameter=diameter, density=density, sigma22=sigma22).items():
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0, got {v}")
    if not (-1.0 < poisson <= 0.5):
        raise ValueError(f"poisson must be in (-1, 0.5], got {poisson}")
    if not (math.isfinite(surface_tension) and surface_tension >= 0):
        raise ValueError(f"surface_tension must be finite and >= 0, got {surface_tension}")
    mass = density * math.pi * diameter**3 / 6.0
    t_inertial = math.sqrt(mass / (diameter * sigma22))
    out = dict(kappa=(young / (1.0 - poisson**2) / sigma22) ** (2.0 / 3.0),
               P_star=math.inf if surface_tension == 0 else diameter * sigma22 / (math.pi * surface_tension),
               time_scale=t_inertial / INERTIAL_TIME)
    if shear_rate is not None:
        out["I"] = shear_rate * t_inertial
    return out


def water_content(z, volume_ratio, liquid_density, grain_density):
    """Gravimetric water content ``w = m_liquid / m_grains = (rho_l/rho_s) 3 z V / (pi a^3)``
    of ``z`` bridges per grain of ``V/a^3`` each (z/2 bridges per grain of volume pi a^3/6)."""
    return liquid_density / grain_density * 3 * z * volume_ratio / math.pi


def saturation(z, phi, volume_ratio):
    """Eq. 5: ``S = (3 z / pi) (Phi / (1 - Phi)) V/a^3``, the share of the pore volume that
    ``z`` bridges per grain of ``V/a^3`` each fill at solid fraction ``Phi``."""
    return 3 * z / math.pi * phi / (1 - phi) * volume_ratio


def volume_for_saturation(s, z, phi):
    """``V/a^3`` per bridge that fills the share ``s`` of the pores (the inverse of ``saturation``)."""
    return s * math.pi * (1 - phi) / (3 * z * phi)


def bridge_volume(water_content, z, liquid_density, grain_density):
    """``V/a^3`` per bridge of gravimetric water content ``w`` at ``z`` bridges per grain (the
    inverse of ``water_content``): ``V/a^3 = w pi rho_s / (3 z rho_l)``."""
    return water_content * math.pi * grain_density / (3 * z * liquid_density)
