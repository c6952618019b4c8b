"""A mesh-level scheme whose value depends on the whole connected component (test helper for the ring guard).

``component_mean_G2`` (estimates K): at every vertex, the mean of the built-in G2 over the interior vertices of its
connected component.  On a k-ring patch around a regular vertex the centre's value therefore changes with k: the
guard of :mod:`experiments.core.patch_eval` must say that it depends on more than k rings.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import curvature


@curvature.scheme(name="component_mean_G2", estimates="K", level="mesh")
def component_mean_G2(V, F):
    """Mean G2 over the interior vertices of the vertex's connected component, (nV,)."""
    n = len(V)
    f = np.asarray(F, dtype=np.int64)
    adj = coo_matrix((np.ones(3 * len(f)), (f.ravel(), np.roll(f, 1, axis=1).ravel())), shape=(n, n))
    _, label = connected_components(adj, directed=False)
    g2 = curvature.vertex_curvature(V, F, "G2")
    ok = np.isfinite(g2)
    total = np.bincount(label[ok], weights=g2[ok], minlength=label.max() + 1)
    count = np.bincount(label[ok], minlength=label.max() + 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (total / count)[label]
