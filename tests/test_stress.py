"""analysis.stress on synthetic pair configurations with known answers."""
import numpy as np
import pandas as pd
import pytest

from analysis import stress
from yade_scripts.core import model


def _pairs(rng, n_contact=300, n_distant=200, a=1.0, overlap=1e-3, d0=0.1):
    """Random pairs: contacts with gaps in (-overlap, 0], bridges with gaps in (0, d0];
    tangential forces perpendicular to the branch."""
    n = n_contact + n_distant
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    gap = np.concatenate([-rng.uniform(0, overlap, n_contact), rng.uniform(1e-4, d0, n_distant)])
    b = u * (a + gap)[:, None]
    contact = np.arange(n) < n_contact
    f_el = np.where(contact, rng.exponential(1.0, n), 0.0)
    f_vi = np.where(contact, rng.normal(0, 0.05, n), 0.0)
    f_cap = -rng.uniform(0.1, 0.3, n)
    t = rng.normal(size=(n, 3))
    t -= np.sum(t * u, axis=1)[:, None] * u
    t *= np.where(contact, 0.3, 0.0)[:, None]
    return pd.DataFrame(dict(id1=np.arange(n), id2=np.arange(n) + 1, bx=b[:, 0], by=b[:, 1], bz=b[:, 2], gap=gap,
                             f_elastic=f_el, f_viscous=f_vi, f_cap=f_cap, ft_x=t[:, 0], ft_y=t[:, 1], ft_z=t[:, 2],
                             is_contact=contact.astype(int), bridge=1))


def test_partitions_add_up_to_the_sum_over_pairs():
    pairs = _pairs(np.random.default_rng(3))
    volume = 700.0
    s = stress.pair_stresses(pairs, volume)
    direct = np.zeros((3, 3))
    for _, p in pairs.iterrows():  # Eq. 7 pair by pair, force on grain 2 times the branch from 1 to 2
        b = np.array([p.bx, p.by, p.bz])
        f = (p.f_elastic + p.f_viscous + p.f_cap) * b / np.linalg.norm(b) + np.array([p.ft_x, p.ft_y, p.ft_z])
        direct += np.outer(f, b) / volume
    np.testing.assert_allclose(s["total"], direct, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(s["contact"] + s["distant"], s["total"], rtol=1e-12, atol=1e-15)
    by_force = s["capillary"] + s["elastic"] + s["viscous"] + s["tangential"]
    np.testing.assert_allclose(by_force, s["total"], rtol=1e-12, atol=1e-15)
    assert np.trace(s["capillary"]) < 0 < np.trace(s["elastic"])  # tension and compression, compression positive
    shares = stress.fractions({k: s[k] for k in ("contact", "distant")}, s["total"])
    assert shares["contact"] + shares["distant"] == pytest.approx(1, rel=1e-12)


@pytest.mark.parametrize("overlap", [1e-3, 1e-2])
def test_pressure_check_of_eq12_holds_up_to_the_contact_overlaps(overlap):
    rng = np.random.default_rng(4)
    pairs = _pairs(rng, overlap=overlap)
    n_grains, volume, a = 400, 380.0, 1.0
    c = stress.pressure_check(pairs, n_grains, volume, a)
    # Exact difference: Eq. 12 takes the branch of a contact as a, the true one is a + h (h < 0).
    contact = pairs[pairs.is_contact == 1]
    f_n = contact.f_elastic + contact.f_viscous + contact.f_cap
    assert c.direct - c.predicted == pytest.approx((f_n * contact.gap).sum() / (3 * volume), rel=1e-9)
    assert abs(c.direct / c.predicted - 1) < 2 * overlap  # h/a-sized, as Eq. 12 assumes
    assert c.distant < 0  # bridges across a gap pull


def test_beta_bounds_and_effective_friction():
    assert stress.capillary_beta(-0.5, 2.0) == pytest.approx(0.25)
    low, high = stress.rumpf_bounds(phi=0.6, z_c=4.0, z=6.0, p_star=1.0)
    assert (low, high) == (pytest.approx(2.4 / np.pi), pytest.approx(3.6 / np.pi))
    assert stress.effective_pressure_friction(0.5, 0.3) == pytest.approx(0.45)
    assert model.mu_star(-0.3, 1.5) == pytest.approx(0.2)
    assert model.normal_stress_differences(1.2, 1.0, 0.9) == (pytest.approx(0.2), pytest.approx(0.1))


def test_mohr_coulomb_recovers_a_line_and_rejects_a_curve():
    rng = np.random.default_rng(5)
    s22 = np.linspace(0.5, 10, 12)
    err = np.full_like(s22, 0.02)
    line = 0.4 + 0.35 * s22 + rng.normal(0, 0.02, len(s22))
    f = stress.mohr_coulomb_fit(s22, -line, err)  # |sigma_12| is fitted: the sign is the flow's
    assert abs(f.cohesion - 0.4) < 3 * f.cohesion_error and abs(f.friction - 0.35) < 3 * f.friction_error
    assert f.acceptable and f.dof == 10
    curve = 0.4 + 0.35 * s22 - 0.02 * s22**2 + rng.normal(0, 0.02, len(s22))
    assert not stress.mohr_coulomb_fit(s22, curve, err).acceptable
    with pytest.raises(ValueError):
        stress.mohr_coulomb_fit(s22[:2], line[:2], err[:2])


def test_kinetic_stress_counts_only_the_fluctuations():
    L = np.array([[0, 0.5, 0], [0, 0, 0], [0, 0, 0]])
    x = np.array([[0.0, 1.0, 0.0], [3.0, -2.0, 1.0]])
    v = x @ L.T + np.array([[0.1, 0.0, 0.0], [-0.1, 0.2, 0.0]])  # affine flow plus known fluctuations
    k = stress.kinetic_stress(x, v, mass=2.0, velocity_gradient=L, volume=4.0)
    np.testing.assert_allclose(k, 2.0 / 4.0 * np.array([[0.02, -0.02, 0], [-0.02, 0.04, 0], [0, 0, 0]]), atol=1e-15)
