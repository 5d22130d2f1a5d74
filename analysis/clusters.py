"""Clusters of grains joined by old bridges, and their mass-averaged size (Eq. 19).

A cluster at threshold ``tau_cl`` is a connected set of grains joined by bridges at
least ``tau_cl`` old; every grain belongs to one (a grain with no such bridge is a
cluster of 1). ``<S>_m = sum S_i^2 / sum S_i`` is the size of the cluster a grain picked
at random belongs to: 1 when no bridge is old enough, N when all grains hold together.
"""
from typing import NamedTuple

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def cluster_sizes(id1, id2, n_grains):
    """Sizes of the connected components of the graph of edges (id1, id2) on n_grains."""
    graph = coo_matrix((np.ones(len(id1)), (np.asarray(id1), np.asarray(id2))), shape=(n_grains, n_grains))
    _, labels = connected_components(graph, directed=False)
    return np.bincount(labels)


def mass_averaged_size(sizes):
    """Eq. 19: ``<S>_m = sum S_i^2 / sum S_i``."""
    s = np.asarray(sizes, dtype=float)
    return float(np.sum(s**2) / np.sum(s))


class SizeCurve(NamedTuple):
    thresholds: np.ndarray  # tau_cl * gdot, increasing
    sizes: np.ndarray       # <S>_m at each threshold


def size_against_age(id1, id2, bridge_age, n_grains, thresholds):
    """``<S>_m`` against ``tau_cl * gdot`` for one snapshot, all thresholds in one pass.

    Bridges are added oldest first into a union-find structure; ``sum S^2`` grows by
    ``2 S_a S_b`` at each merge, so the whole curve costs one sort and ~E merges.
    ``bridge_age`` is each bridge's age in strain units (``(now - bridge_start) * gdot``).
    """
    thresholds = np.asarray(thresholds, dtype=float)
    order = np.argsort(-np.asarray(bridge_age, dtype=float), kind="stable")
    ages, a, b = np.asarray(bridge_age, dtype=float)[order], np.asarray(id1)[order], np.asarray(id2)[order]
    parent = np.arange(n_grains)
    size = np.ones(n_grains, dtype=np.int64)

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    sum_sq, edge, out = float(n_grains), 0, np.empty(len(thresholds))
    for k in np.argsort(-thresholds, kind="stable"):  # decreasing thresholds admit more bridges
        while edge < len(ages) and ages[edge] >= thresholds[k]:
            ra, rb = root(a[edge]), root(b[edge])
            if ra != rb:
                if size[ra] < size[rb]:
                    ra, rb = rb, ra
                sum_sq += 2.0 * size[ra] * size[rb]
                parent[rb], size[ra] = ra, size[ra] + size[rb]
            edge += 1
        out[k] = sum_sq / n_grains
    return SizeCurve(thresholds, out)
