"""Constitutive fits of Eq. 10 over a set of runs at one P*:
``mu* = mu_0 + c I^alpha`` and ``1/Phi = 1/Phi_0 + e I^nu``.

Weighted least squares (``scipy.optimize.curve_fit`` with the blocking error bars as
absolute sigmas), so the parameter uncertainties are those the error bars imply.
"""
from typing import NamedTuple

import numpy as np
from scipy import optimize, stats


class PowerLawFit(NamedTuple):
    names: tuple
    values: np.ndarray
    errors: np.ndarray
    covariance: np.ndarray
    chi2: float
    dof: int
    p_value: float

    def as_dict(self):
        out = {n: float(v) for n, v in zip(self.names, self.values)}
        out.update({f"{n}_error": float(e) for n, e in zip(self.names, self.errors)})
        return out


def _offset_power_law(x, y0, c, exponent):
    return y0 + c * x**exponent


def _fit(x, y, err, guess, names):
    x, y, err = (np.asarray(v, dtype=float) for v in (x, y, err))
    if len(x) < 4:
        raise ValueError(f"fitting 3 parameters needs >= 4 runs, got {len(x)}")
    if np.any(~(err > 0)) or np.any(~(x > 0)):
        raise ValueError("every run needs I > 0 and a positive error bar")
    popt, pcov = optimize.curve_fit(_offset_power_law, x, y, p0=guess, sigma=err, absolute_sigma=True,
                                    bounds=([-np.inf, -np.inf, 0.0], [np.inf, np.inf, 5.0]), maxfev=20000)
    chi2 = float(np.sum(((y - _offset_power_law(x, *popt)) / err) ** 2))
    dof = len(x) - 3
    return PowerLawFit(names, popt, np.sqrt(np.diag(pcov)), pcov, chi2, dof,
                       float(stats.chi2.sf(chi2, dof)) if dof > 0 else np.nan)


def friction_law(inertial_number, mu, mu_error):
    """Fit ``mu* = mu_0 + c I^alpha``; returns names ``mu_0, c, alpha``."""
    mu = np.asarray(mu, dtype=float)
    guess = (mu.min(), max(mu.max() - mu.min(), 1e-3), 0.5)
    return _fit(inertial_number, mu, mu_error, guess, ("mu_0", "c", "alpha"))


def dilatancy_law(inertial_number, phi, phi_error):
    """Fit ``1/Phi = 1/Phi_0 + e I^nu`` (error of 1/Phi: ``dPhi / Phi^2``); returns
    names ``Phi_0, e, nu`` with Phi_0's uncertainty propagated from that of 1/Phi_0."""
    phi, phi_error = np.asarray(phi, dtype=float), np.asarray(phi_error, dtype=float)
    inv = 1 / phi
    guess = (inv.min(), max(inv.max() - inv.min(), 1e-3), 0.5)
    f = _fit(inertial_number, inv, phi_error / phi**2, guess, ("Phi_0", "e", "nu"))
    values, errors = f.values.copy(), f.errors.copy()
    values[0], errors[0] = 1 / f.values[0], f.errors[0] / f.values[0] ** 2
    jac = np.diag([-1 / f.values[0] ** 2, 1.0, 1.0])
    return f._replace(values=values, errors=errors, covariance=jac @ f.covariance @ jac.T)


def friction_curve(fit, inertial_number):
    """``mu*(I)`` of a ``friction_law`` fit."""
    return _offset_power_law(np.asarray(inertial_number, dtype=float), *fit.values)


def dilatancy_curve(fit, inertial_number):
    """``Phi(I)`` of a ``dilatancy_law`` fit."""
    phi0, e, nu = fit.values
    return 1 / _offset_power_law(np.asarray(inertial_number, dtype=float), 1 / phi0, e, nu)


class LineFit(NamedTuple):
    """``y = intercept + slope x``, weighted; ``cov`` the 2x2 covariance of (intercept, slope)."""
    intercept: float
    slope: float
    cov: np.ndarray
    chi2: float
    dof: int
    p_value: float         # probability of a chi2 this large if the line is right

    @property
    def errors(self):
        return float(np.sqrt(self.cov[0, 0])), float(np.sqrt(self.cov[1, 1]))


def line_fit(x, y, error):
    """Weighted least-squares straight line through points with absolute error bars on y
    (needs 3 points, for a goodness-of-fit test)."""
    x, y, e = (np.asarray(v, dtype=float) for v in (x, y, error))
    if len(x) < 3:
        raise ValueError("a straight line with a goodness-of-fit test needs >= 3 points")
    if np.any(~(e > 0)):
        raise ValueError("every point needs a positive error bar")
    w = 1 / e**2
    design = np.column_stack([np.ones_like(x), x])
    cov = np.linalg.inv(design.T @ (design * w[:, None]))
    coef = cov @ design.T @ (w * y)
    chi2 = float(np.sum(w * (y - design @ coef) ** 2))
    dof = len(x) - 2
    return LineFit(float(coef[0]), float(coef[1]), cov, chi2, dof, float(stats.chi2.sf(chi2, dof)))
