"""analysis.fits recovers the parameters of synthetic power laws, with honest error bars."""
import numpy as np
import pytest

from analysis import fits

I = 10.0 ** np.arange(-4, -0.2, 0.5)  # 1e-4 ... 0.316 by factors of sqrt(10), as in the study


def _pulls(fit_fn, truth, make, trials=200):
    rng = np.random.default_rng(11)
    pulls = []
    for _ in range(trials):
        y, err = make(rng)
        f = fit_fn(I, y, err)
        pulls.append((f.values - truth) / f.errors)
    return np.array(pulls)


def test_friction_law_recovers_mu0_c_alpha_with_calibrated_errors():
    truth = np.array([0.3, 0.7, 0.6])
    err = 0.004 * np.ones_like(I)
    pulls = _pulls(fits.friction_law, truth, lambda rng: (truth[0] + truth[1] * I ** truth[2] + rng.normal(0, err), err))
    assert np.all(np.abs(np.median(pulls, axis=0)) < 0.3)  # unbiased
    assert np.all(np.abs(pulls.std(axis=0) - 1) < 0.2)     # error bars of the right size


def test_dilatancy_law_recovers_phi0_e_nu():
    truth = np.array([0.6, 0.5, 0.8])
    phi = 1 / (1 / truth[0] + truth[1] * I ** truth[2])
    err = 5e-4 * np.ones_like(I)
    pulls = _pulls(fits.dilatancy_law, truth, lambda rng: (phi + rng.normal(0, err), err))
    assert np.all(np.abs(np.median(pulls, axis=0)) < 0.3)
    assert np.all(np.abs(pulls.std(axis=0) - 1) < 0.25)
    f = fits.dilatancy_law(I, phi, err)
    np.testing.assert_allclose(fits.dilatancy_curve(f, I), phi, rtol=1e-8)
    assert f.chi2 == pytest.approx(0, abs=1e-8) and f.as_dict()["Phi_0"] == pytest.approx(0.6, rel=1e-8)


def test_fits_refuse_too_few_runs_or_missing_error_bars():
    with pytest.raises(ValueError):
        fits.friction_law(I[:3], np.ones(3), np.ones(3))
    with pytest.raises(ValueError):
        fits.friction_law(I, np.ones_like(I), np.zeros_like(I))
