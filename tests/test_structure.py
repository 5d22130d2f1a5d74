"""analysis.structure and analysis.liquid on hand-built networks with known answers."""
import numpy as np
import pandas as pd
import pytest

from analysis import liquid, structure


def _table(rows):
    cols = ["id1", "id2", "bx", "by", "bz", "gap", "f_elastic", "f_viscous", "f_cap", "ft_x", "ft_y", "ft_z",
            "is_contact", "bridge"]
    return pd.DataFrame(rows, columns=cols)


def test_coordination_and_rattlers_of_a_small_network():
    pairs = _table([
        (0, 1, 1, 0, 0, -0.001, 1.0, 0, -0.3, 0, 0, 0, 1, 1),
        (1, 2, 0, 1, 0, -0.002, 2.0, 0, -0.3, 0, 0, 0, 1, 1),
        (2, 3, 0, 0, 1.05, 0.05, 0.0, 0, -0.1, 0, 0, 0, 0, 1),
        (4, 5, 1, 0, 0, -0.0, 0.0, 0, 0.0, 0, 0, 0, 1, 0),  # touching, no force: 4 and 5 are rattlers
    ])
    c = structure.coordination(pairs, n_grains=8)
    assert (c.z_c, c.z_d, c.z) == (0.75, 0.25, 1.0)
    assert structure.rattler_fraction(pairs, 8) == pytest.approx(4 / 8)  # 4, 5, 6, 7 carry nothing
    assert structure.distant_bridge_ratio(0.25, 1.25, 0.75) == pytest.approx(0.5)


def test_neighbour_gaps_of_a_lattice_in_a_sheared_cell():
    # A lattice whose rows along x2 shift by tilt/n: periodic only in the tilted cell
    # (columns n e1, n e2, n e3), so an orthogonal minimum image would miss neighbours.
    n, s, a, cutoff = 8, 1.05, 1.0, 0.6
    basis = np.array([[s, 0.5 * s / n, 0], [0, s, 0], [0, 0, s]])  # columns e1, e2, e3
    idx = np.array([(i, j, k) for i in range(n) for j in range(n) for k in range(n)])
    gaps = structure.neighbour_gaps(idx @ basis.T, n * basis, a, cutoff)
    m = np.array([(i, j, k) for i in range(-3, 4) for j in range(-3, 4) for k in range(-3, 4) if (i, j, k) != (0, 0, 0)])
    per_grain = np.linalg.norm(m @ basis.T, axis=1) - a  # every neighbour of one grain, counted directly
    per_grain = np.sort(per_grain[per_grain <= cutoff])
    np.testing.assert_allclose(np.sort(gaps), np.repeat(per_grain, len(idx) // 2), rtol=1e-12)
    z = structure.neighbours_within(gaps, len(idx), [0.051, 0.053, cutoff])
    np.testing.assert_allclose(z, [4, 6, len(per_grain)])  # +-e1, +-e3 at 0.05; +-e2 at 0.0520


def test_neighbour_gaps_of_random_grains_against_every_image():
    # Random centres in a sheared cell, each pair's 27 images measured directly.
    rng = np.random.default_rng(3)
    h = 7.0 * np.array([[1, 0.3, 0], [0, 1, 0], [0, 0, 1]])
    pos = rng.random((300, 3)) @ h.T
    shifts = np.array(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1])).reshape(3, -1).T @ h.T
    i, j = np.triu_indices(len(pos), 1)
    d = np.linalg.norm((pos[j] - pos[i])[:, None, :] + shifts[None], axis=2) - 1.0
    expected = np.sort(d[d <= 0.5])
    gaps = np.sort(structure.neighbour_gaps(pos, h, 1.0, 0.5))
    assert len(gaps) == len(expected) > 1000
    np.testing.assert_allclose(gaps, expected, atol=1e-12)


def test_fabric_of_known_normals():
    f = structure.fabric([[1, 0, 0], [0, 2, 0], [-1, 0, 0], [0, -1, 0]])
    np.testing.assert_allclose(f.tensor, np.diag([0.5, 0.5, 0]), atol=1e-15)
    diag = structure.fabric([[1, 1, 0], [-1, -1, 0]])
    assert diag.f12 == pytest.approx(0.5) and np.trace(diag.tensor) == pytest.approx(1)
    rng = np.random.default_rng(2)
    iso = structure.fabric(rng.normal(size=(40000, 3)))
    np.testing.assert_allclose(iso.tensor, np.eye(3) / 3, atol=4 / np.sqrt(40000))


def test_force_distribution_of_exponential_forces():
    rng = np.random.default_rng(8)
    f = rng.exponential(2.5, 200000)
    d = structure.force_distribution(f, bins=30, value_range=(0, 3))
    assert d.scale == pytest.approx(2.5, rel=0.01)
    inside = d.density > 0
    pull = (d.density - np.exp(-d.centres) * np.sinh(0.05) / 0.05) / d.error  # bin-averaged exp(-x)
    assert np.all(np.abs(pull[inside]) < 5) and abs(pull.mean()) < 1
    by_f0 = structure.force_distribution(f, scale=5.0, bins=30, value_range=(0, 3))
    assert np.sum(by_f0.density * 0.1) == pytest.approx(np.mean(f / 5.0 <= 3), rel=1e-12)


def test_saturation_and_pendular_range():
    assert liquid.saturation(6.0, 0.6, 1e-3) == pytest.approx(18 / np.pi * 1.5e-3, rel=1e-12)
    assert liquid.pendular_check(1e-3).pendular
    assert not liquid.pendular_check(1e-6).pendular and "1e-06" in liquid.pendular_check(1e-6).note
    assert not liquid.pendular_check(1e-2).pendular
