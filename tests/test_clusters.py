"""analysis.clusters on hand-built bridge graphs."""
import numpy as np
import pytest

from analysis import clusters


def test_mass_averaged_size_against_age_on_a_small_graph():
    # 10 grains; bridges 0-1 (age 3), 1-2 (age 1), 3-4 (age 0.5); the rest alone.
    curve = clusters.size_against_age([0, 1, 3], [1, 2, 4], [3.0, 1.0, 0.5], 10, [0.0, 0.75, 2.0, 4.0])
    # sizes {3, 2, 1 x5}: (9 + 4 + 5)/10; {3, 1 x7}: 16/10; {2, 1 x8}: 12/10; all alone: 1
    np.testing.assert_allclose(curve.sizes, [1.8, 1.6, 1.2, 1.0])
    assert clusters.mass_averaged_size(clusters.cluster_sizes([0, 1, 3], [1, 2, 4], 10)) == pytest.approx(1.8)


def test_union_find_curve_agrees_with_connected_components_on_a_large_graph():
    rng = np.random.default_rng(9)
    n, e = 8000, 12000
    i, j = rng.integers(0, n, e), rng.integers(0, n, e)
    age = rng.exponential(1.0, e)
    taus = np.linspace(0, 3, 13)
    curve = clusters.size_against_age(i, j, age, n, taus)
    for t, s in zip(taus, curve.sizes):
        keep = age >= t
        assert s == pytest.approx(clusters.mass_averaged_size(clusters.cluster_sizes(i[keep], j[keep], n)), rel=1e-12)
    assert curve.sizes[0] > 100 * curve.sizes[-1] / 2  # 1.5 edges per grain percolates; old bridges do not
