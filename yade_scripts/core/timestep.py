"""The time-step rule (pure arithmetic, no YADE).

``dt = factor * sqrt(m / K_max)`` with ``m`` the grain mass and ``K_max`` the
largest stiffness a grain meets:

* Hertz: the tangent stiffness ``K_N = 3/2 k^(2/3) F^(1/3)`` (``k = Et sqrt(a)/3``)
  at the reference force ``F = force_ratio * P a^2``. The mean contact force is
  about ``P a^2``; ``force_ratio = 10`` covers the exponential tail of the force
  distribution, so stiffer (more loaded) contacts are rare and still resolved.
* Capillary: the slope ``|dF_cap/dh|`` at contact (Maugis, default form: ``F0 / sqrt(4V/(pi a))``),
  steepest for small volumes; a bridge just off contact is a stiff spring too.

With ``factor = 0.1`` and ``kappa = 8400`` this gives ``dt ~ 9e-4 sqrt(m/(aP))``,
the ``gdot dt ~ 1e-3 I`` of MODEL.md; rotations (moment of inertia ``m a^2/10``,
arm ``a/2``) are resolved too, since ``K_T < K_N``.
"""
import math

from .model import hertz_prefactor


def time_step(mass, young, poisson, a, pressure, capillary_slope=0.0, factor=0.1, force_ratio=10.0):
    """Time step for grains of mass ``mass``, diameter ``a`` at normal stress ``pressure``.

    ``capillary_slope`` is ``|dF/dh|`` of the bridge law at contact (0 when dry), e.g.
    ``Ip2_FrictMat_FrictMat_CapillaryHertzPhys.contactSlope(a/2, a/2)``.
    """
    for name, v in dict(mass=mass, young=young, a=a, pressure=pressure, factor=factor, force_ratio=force_ratio).items():
        if not (v > 0 and math.isfinite(v)):
            raise ValueError(f"{name} must be finite and > 0, got {v}")
    if not (capillary_slope >= 0 and math.isfinite(capillary_slope)):
        raise ValueError(f"capillary_slope must be finite and >= 0, got {capillary_slope}")
    k = hertz_prefactor(young, poisson, a)
    k_hertz = 1.5 * k ** (2.0 / 3.0) * (force_ratio * pressure * a * a) ** (1.0 / 3.0)
    return factor * math.sqrt(mass / max(k_hertz, capillary_slope))
