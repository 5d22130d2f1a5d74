"""analysis.profiles on hand-built grains and profiles with known answers."""
import numpy as np
import pytest

from analysis import profiles


def test_linear_profile_has_no_deviation():
    # v1 = gdot x2 exactly: the fluctuation is uniform (here a shift), Delta = 0.
    assert profiles.deviation_from_linear(np.full(100, 0.3), 2.0) == pytest.approx(0, abs=1e-15)


@pytest.mark.parametrize("H", [0.2, 0.5, 0.8])
@pytest.mark.parametrize("centre", [0.0, 0.31])
def test_band_of_thickness_H_anywhere(H, centre):
    # All the shear in a band of thickness H L2 centred anywhere (the fluctuation is periodic):
    # v1 rises by gdot L2 across the band, flat outside; Delta = (1 - H/L2)^2.
    L2, gdot, n = 1.0, 1.0, 20000
    x = (np.arange(n) + 0.5) / n - 0.5
    d = (x - centre + 0.5) % 1.0 - 0.5  # distance to the band centre, periodic
    v = np.clip(d / H, -0.5, 0.5) * gdot * L2 + gdot * (x - d)  # the band's own centre moves at gdot*centre
    delta = profiles.deviation_from_linear(v - gdot * x, gdot * L2)
    assert delta == pytest.approx((1 - H) ** 2, rel=1e-3)
    assert profiles.band_thickness(delta, L2) == pytest.approx(H, rel=2e-3)
    assert profiles.is_homogeneous(delta) == (H >= 0.7)


def test_slices_split_each_grain_volume_exactly():
    R, L = 0.5, 10.0
    y = np.array([0.05, 3.33, 9.8, 5.05, -0.15, 12.4])  # across the periodic boundary too
    w = profiles.slice_volumes(y, R, L, 100)
    np.testing.assert_allclose(w.sum(axis=1), 4 / 3 * np.pi * R**3, rtol=1e-12)
    # a grain centred in a slice of 0.1 holds pi (R^2 t - t^3/3) between t = -0.05 and 0.05 there
    t = 0.05
    assert w[3, 50] == pytest.approx(np.pi * (2 * R**2 * t - 2 * t**3 / 3), rel=1e-12)
    assert np.count_nonzero(w[3]) == 11  # 4.55 ... 5.55: 9 whole slices and two partial ones
    np.testing.assert_allclose(w[4], np.roll(w[3], -52), atol=1e-15)  # -0.15 is 5.05 moved by -5.2


def test_solid_fraction_of_a_simple_cubic_lattice():
    # Grains on a cubic lattice of spacing 1 fill pi/6 on average in every direction.
    R, L = 0.5, 8.0
    g = np.arange(8) + 0.5
    y = np.repeat(g, 64)  # 8 x 8 grains per layer
    p = profiles.solid_fraction_profile(y, R, L, area=64.0, n_slices=80)
    assert p.values.mean() == pytest.approx(np.pi / 6, rel=1e-12)
    # a slice through the layer centres is denser than one through the gaps
    assert p.values[4] > np.pi / 6 > p.values[0]
    assert p.values[4] == pytest.approx(64 * profiles.slice_volumes([0.5], R, L, 80)[0, 4] / (64 * 0.1), rel=1e-12)


def test_velocity_profile_of_a_uniform_shear_is_flat_and_ignores_wrapping():
    rng = np.random.default_rng(1)
    y = rng.uniform(-3, 13, 4000)  # unwrapped heights; the cell is [0, 10)
    gdot = 0.2
    v1 = gdot * y + 0.05  # affine flow plus a uniform drift
    p = profiles.velocity_profile(y, v1, gdot, 0.5, 10.0, n_slices=50)
    np.testing.assert_allclose(p.values, 0.05, atol=1e-12)
    assert profiles.deviation_from_linear(p.values, gdot * 10.0) == pytest.approx(0, abs=1e-20)
