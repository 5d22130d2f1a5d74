"""The model's formulas (the package's ``MODEL.md``), as plain numpy functions.

They are the independent reference against which the C++ contact law is tested,
and the building blocks of the measurements. Sign convention: forces along the
line of centres are positive when repulsive, so capillary forces are negative.
Gap ``h`` between surfaces; ``h < 0`` is an overlap (deflection ``-h``).
"""
import numpy as np

PENDULAR_RANGE = (1e-4, 8e-3)  # V/a^3: below, no bridge forms on rough grains; above, bridges merge


def effective_diameter(r1, r2):
    """Diameter ``a`` of Eq. 4 for unequal spheres: ``4 R*``, ``R* = R1 R2 / (R1 + R2)``.

    ``R*`` is the Derjaguin radius of the pair (``a/4`` for equal spheres), which
    MODEL.md uses in place of ``a/4`` in ``F0`` and in the gap term.
    """
    return 4.0 * r1 * r2 / (r1 + r2)


def tensile_strength(gamma, a):
    """``F0 = pi Gamma a`` (``= 4 pi Gamma R*``), the capillary force at contact (perfect wetting)."""
    return np.pi * gamma * a


# Factor lambda of the gap term lambda V/(pi a h^2) of each form of the Maugis law.
MAUGIS_GAP_FACTOR = {"radius": 4.0, "printed": 2.0}


def maugis_force(h, a, volume, gamma, rupture, form="radius"):
    """Capillary force of the Maugis law (MODEL.md, Eq. 4), negative = attractive.

    ``F = -F0`` for ``h <= 0``; ``-F0 (1 - 1/sqrt(1 + lambda V/(pi a h^2)))`` for
    ``0 < h <= D0``; 0 beyond. ``form='radius'`` (the default law, ``maugis``):
    ``lambda = 4``, i.e. ``2V/(pi R h^2)`` with ``R = a/2``, the sphere-sphere form of
    Maugis and of Pitois et al. (J. Colloid Interface Sci. 231, 26, 2000);
    ``form='printed'`` (``maugis_printed``): ``lambda = 2``, the gap term as printed in
    Khamseh et al. (2015) with the diameter. For unequal spheres ``a = 4 R*``.
    """
    lam = MAUGIS_GAP_FACTOR[form]
    h = np.asarray(h, dtype=float)
    F0 = tensile_strength(gamma, a)
    with np.errstate(divide="ignore"):
        far = -F0 * (1.0 - 1.0 / np.sqrt(1.0 + lam * volume / (np.pi * a * h**2)))
    return np.where(h <= 0, -F0, np.where(h <= rupture, far, 0.0))


def soulie_force(h, r1, r2, volume, gamma, rupture):
    """Capillary force of Soulie et al. (2006) at zero contact angle, negative = attractive.

    ``F = -pi Gamma sqrt(R1 R2) [C + exp(A h/R2 + B)]`` with ``R2 = max(R1, R2)``,
    ``A = -1.1 (V/R2^3)^-0.53``, ``B = -0.0082 ln(V/R2^3) + 0.48``,
    ``C = 0.0018 ln(V/R2^3) + 0.078``; its contact value for ``h <= 0``; 0 beyond ``D0``.
    """
    h = np.asarray(h, dtype=float)
    R2, A, B, C = _soulie_coefficients(r1, r2, volume)
    f = -np.pi * gamma * np.sqrt(r1 * r2) * (C + np.exp(A * np.maximum(h, 0.0) / R2 + B))
    return np.where(h <= rupture, f, 0.0)


def _soulie_coefficients(r1, r2, volume):
    """(R2, A, B, C) of ``soulie_force``."""
    R2 = max(r1, r2)
    v = volume / R2**3
    return R2, -1.1 * v**-0.53, -0.0082 * np.log(v) + 0.48, 0.0018 * np.log(v) + 0.078


def hertz_prefactor(young, poisson, a):
    """``k`` of ``F_N = k h^(3/2)`` for equal spheres of diameter ``a`` (Eq. 2): ``Et sqrt(a)/3``,
    ``Et = E/(1-nu^2)``."""
    return young / (1.0 - poisson**2) * np.sqrt(a) / 3.0


def hertz_stiffness_at_force(force, young, poisson, a):
    """Tangent normal stiffness ``dF/d(delta)`` of ``hertz_force`` where it carries ``force``:
    ``K_N = 3/2 k^(2/3) F^(1/3)``."""
    k = hertz_prefactor(young, poisson, a)
    return 1.5 * k ** (2.0 / 3.0) * force ** (1.0 / 3.0)


def hertz_force(deflection, young, poisson, a):
    """Hertz normal force of Eq. 2 for equal spheres: ``k h^(3/2)``."""
    return hertz_prefactor(young, poisson, a) * np.asarray(deflection, dtype=float) ** 1.5


def hertz_stiffness(deflection, young, poisson, a):
    """``K_N = dF_N/dh = 3/2 k h^(1/2)``."""
    return 1.5 * hertz_prefactor(young, poisson, a) * np.sqrt(deflection)


def tangential_stiffness_ratio(poisson):
    """``K_T / K_N = (2 - 2 nu)/(2 - nu)`` (Mindlin, one material)."""
    return (2.0 - 2.0 * poisson) / (2.0 - poisson)


def stiffness_number(young, poisson, pressure):
    """``kappa = (Et/P)^(2/3)`` (Eq. 3)."""
    return (young / (1.0 - poisson**2) / pressure) ** (2.0 / 3.0)


def rupture_distance(volume_ratio, d0=None):
    """``D0`` in units of a: ``d0`` when given, else the study's default ``V^(1/3)``."""
    return volume_ratio ** (1.0 / 3.0) if d0 is None else d0


def mu_star(s12, s22):
    """``mu* = |sigma_12| / sigma_22``."""
    return np.abs(s12) / s22


def normal_stress_differences(s11, s22, s33):
    """``(N1, N2) = (sigma_11 - sigma_22, sigma_22 - sigma_33)`` (Eq. 11)."""
    return s11 - s22, s22 - s33


def solid_fraction(n_grains, volume, diameter):
    """``Phi = N pi a^3 / (6 Omega)``."""
    return n_grains * np.pi * diameter**3 / (6 * volume)


HOMOGENEOUS_DELTA = 0.1  # flow counted homogeneous when Delta <= 0.1


def is_homogeneous(delta):
    """The study's verdict: homogeneous flow when ``Delta <= HOMOGENEOUS_DELTA``."""
    return bool(delta <= HOMOGENEOUS_DELTA)


def deviation_from_linear(fluctuation, shear_rate_times_length):
    """``Delta`` of Eq. 8 from the mean fluctuation velocity of uniform slices.

    With ``u(x2) = v1(x2) - gdot x2``, ``Delta = 12/(L2^3 gdot^2) int (u - <u>)^2 dx2``
    = ``12 <(u - <u>)^2> / (gdot L2)^2``: 0 for a linear profile, ``(1 - H/L2)^2`` when a
    band of thickness H holds all the shear. ``u`` is periodic, so a shift of the profile
    or of the band changes nothing. Empty (NaN) slices are skipped.
    """
    u = np.asarray(fluctuation, dtype=float)
    u = u[np.isfinite(u)]
    if len(u) == 0 or shear_rate_times_length == 0:
        return np.nan
    return float(12.0 * np.mean((u - u.mean()) ** 2) / shear_rate_times_length**2)


def maugis_contact_slope(a, volume, gamma, form="radius"):
    """``|dF/dh|`` of ``maugis_force`` as the gap opens from contact (h -> 0+):
    ``F0 sqrt(pi a / (lambda V))`` (the time-step rule's capillary stiffness; the plugin's
    ``Ip2_FrictMat_FrictMat_CapillaryHertzPhys.contactSlope``)."""
    return tensile_strength(gamma, a) * np.sqrt(np.pi * a / (MAUGIS_GAP_FACTOR[form] * volume))


def soulie_contact_slope(r1, r2, volume, gamma):
    """``|dF/dh|`` of ``soulie_force`` as the gap opens from contact (h -> 0+):
    ``pi Gamma sqrt(R1 R2) |A| / R2 exp(B)``."""
    R2, A, B, _ = _soulie_coefficients(r1, r2, volume)
    return float(np.pi * gamma * np.sqrt(r1 * r2) * abs(A) / R2 * np.exp(B))


MAUGIS_FORMS = {"maugis": "radius", "maugis_printed": "printed"}  # force model -> form of maugis_force


def contact_slope(force_model, r1, r2, volume, gamma):
    """``|dF/dh|`` at contact of the bridge law ``force_model`` (a name of the plugin's
    registry, ``core.registry.FORCE_MODELS``) for spheres ``r1``, ``r2`` joined by a bridge of
    ``volume`` at surface tension ``gamma``: the capillary stiffness of the time-step rule (the
    plugin's ``Ip2_FrictMat_FrictMat_CapillaryHertzPhys.contactSlope``); 0 for ``none``."""
    if force_model == "none":
        return 0.0
    if force_model in MAUGIS_FORMS:
        return float(maugis_contact_slope(effective_diameter(r1, r2), volume, gamma, MAUGIS_FORMS[force_model]))
    if force_model == "soulie":
        return soulie_contact_slope(r1, r2, volume, gamma)
    raise ValueError(f"no contact slope for the force model {force_model!r}")
