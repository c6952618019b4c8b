r"""Multi-ring patches around a centre vertex: the one-ring kept exactly, more rings lifted onto the same surface.

A mesh-level scheme (``f(V, F) -> (nV,)``) evaluated on a lone one-ring fan sees
every neighbour of the centre as a boundary vertex (a wrong vertex normal, no
ring of its own).  These builders give it what it was designed for: the
centre's one-ring exactly as given, surrounded by ``k - 1`` more rings of
vertices on the same surface ``z = f(x, y)``, so that the centre's
``k``-neighbourhood is complete.

Two constructions of the projected points (``x, y``), then ``z = height(x, y)``:

*lattice* (:func:`lattice_patch`)
    The one-ring comes from a lattice with basis ``b1, b2`` and the patch is
    that lattice's points within ``k`` hops of the centre.  ``valence=6``: the
    triangular lattice (cells split along ``b2 - b1``), one-ring
    ``b1, b2, b2 - b1, -b1, -b2, b1 - b2``; ``valence=4``: the 4-8 lattice
    (square cells split by alternating diagonals, the centre of valence 4),
    one-ring ``b1, b2, -b1, -b2``.
*polar* (:func:`polar_patch`)
    Ring ``j`` (``2 <= j <= k``) has ``n j`` vertices at radius ``j l1`` and
    angles ``2 pi i / (n j)``; consecutive rings are joined by the zipper
    triangulation that keeps the ``n`` spokes at angles ``2 pi s / n``.

:func:`curvature.sampling.regular_patch` uses the lattice for the paper's
regular vertices of valence 6 and 4 (``l1 (1, 0)``, ``l1 (1/2, sqrt 3 / 2)``,
resp. ``l1 (1, 0)``, ``l1 (0, 1)``) and polar rings for every other valence.

Layout (every builder).  ``M`` patches of ``P`` vertices each form one disjoint
mesh: patch ``m`` is vertices ``m P .. m P + P - 1``; its centre is vertex
``m P`` and its one-ring vertices ``m P + 1 .. m P + n`` in the given ring
order; faces are counter-clockwise about the ring's orientation.  So the
one-ring that :func:`curvature.one_rings` builds at the centre (it starts at
the neighbour of smallest index and runs counter-clockwise about the faces)
starts at ``p_1`` and runs in the given order: G5, which depends on the start,
is the same.  With ``separate=False`` (default) every patch is centred at the
origin, so the centre's ring offsets are the given coordinates bit for bit and
every ring-level scheme gives bit-identical values through
:func:`curvature.vertex_curvature` and :func:`curvature.ring_curvature`.
With ``separate=True`` patch ``m`` is translated to a point of a cubic grid of
spacing ``D`` (a power of two at least three times the patch's diameter), so
that estimators that search space (trimesh's balls) see one patch at a time;
this rounds the coordinates to ``ulp`` of the grid offset, about
``eps * D * M^(1/3)`` (measured: below ``1e-13`` relative to the edge length
for 2500 patches).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["lattice_patch", "polar_patch", "separate_patches", "MAX_PATCH_RINGS"]

#: Largest number of rings a patch may have (bounds memory: a polar patch of valence 64 and 32 rings has 33 793
#: vertices).
MAX_PATCH_RINGS = 32


def _check_rings(k) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
        raise ValueError(f"rings: the number of patch rings must be an integer, got {type(k).__name__} {k!r}")
    if not 1 <= int(k) <= MAX_PATCH_RINGS:
        raise ValueError(f"rings: the number of patch rings must be in [1, {MAX_PATCH_RINGS}], got {k}")
    return int(k)


@lru_cache(maxsize=64)
def _polar_template(n: int, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit polar patch: ``(radius (P,), angle (P,), faces (T, 3))``; ring ``j`` has ``n j`` vertices."""
    radius, angle, faces = [np.zeros(1)], [np.zeros(1)], []
    i = np.arange(n)
    faces.append(np.stack([np.zeros(n, dtype=np.int64), 1 + i, 1 + (i + 1) % n], axis=-1))
    start = {0: 0, 1: 1}
    for j in range(1, k + 1):  # a loop over rings (j <= k), each vectorized
        start[j] = 1 + n * j * (j - 1) // 2
        radius.append(np.full(n * j, float(j)))
        angle.append(2.0 * np.pi * np.arange(n * j) / (n * j))
        if j == 1:
            continue
        # zipper between ring j-1 (j-1 steps per sector) and ring j (j steps per sector), by step midpoints
        mid = np.concatenate([(np.arange(j - 1) + 0.5) / (j - 1), (np.arange(j) + 0.5) / j])
        outer = np.concatenate([np.zeros(j - 1, dtype=bool), np.ones(j, dtype=bool)])[np.argsort(mid, kind="stable")]
        u = np.concatenate([[0], np.cumsum(outer)[:-1]])  # outer steps before each step
        t = np.arange(2 * j - 1) - u  # inner steps before
        s = np.arange(n)[:, None]
        tin = start[j - 1] + (s * (j - 1) + t) % (n * (j - 1))
        uo = start[j] + (s * j + u) % (n * j)
        tin1 = start[j - 1] + (s * (j - 1) + t + 1) % (n * (j - 1))
        uo1 = start[j] + (s * j + u + 1) % (n * j)
        third = np.where(outer, uo1, tin1)
        faces.append(np.stack([tin, uo, third], axis=-1).reshape(-1, 3))
    return np.concatenate(radius), np.concatenate(angle), np.concatenate(faces).astype(np.int64)


@lru_cache(maxsize=64)
def _lattice_template(valence: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Integer lattice patch: ``(ij (P, 2) int, faces (T, 3))``; centre first, then the one-ring in ring order."""
    r = np.arange(-k, k + 1)
    i, j = (a.ravel() for a in np.meshgrid(r, r, indexing="ij"))
    if valence == 6:
        ring = np.array([[1, 0], [0, 1], [-1, 1], [-1, 0], [0, -1], [1, -1]])
        hops = np.maximum(np.maximum(np.abs(i), np.abs(j)), np.abs(i + j))
    else:
        ring = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])
        hops = np.maximum(np.abs(i), np.abs(j))  # 4-8 lattice: each hop changes the Chebyshev distance by <= 1
    keep = hops <= k
    i, j, hops = i[keep], j[keep], hops[keep]
    rank = np.full(i.size, 2, dtype=np.int64)
    rank[hops == 0] = 0
    pos = np.full(i.size, -1)
    for m, (a, b) in enumerate(ring):  # the n one-ring points, in ring order
        pos[(i == a) & (j == b)] = m
    rank[pos >= 0] = 1
    # centre, the one-ring in ring order, then ring by ring (so inner indices do not depend on k)
    order = np.lexsort((j, i, np.where(pos >= 0, pos, hops), rank))
    i, j = i[order], j[order]
    index = np.full((2 * k + 1, 2 * k + 1), -1, dtype=np.int64)
    index[i + k, j + k] = np.arange(i.size)
    ci, cj = (a.ravel() for a in np.meshgrid(np.arange(-k, k), np.arange(-k, k), indexing="ij"))
    v00, v10 = index[ci + k, cj + k], index[ci + 1 + k, cj + k]
    v01, v11 = index[ci + k, cj + 1 + k], index[ci + 1 + k, cj + 1 + k]
    if valence == 6:  # cells split along b2 - b1
        tri = np.concatenate([np.stack([v00, v10, v01], -1), np.stack([v10, v11, v01], -1)])
    else:  # 4-8: the diagonal joins the two corners with i + j odd, so the centre (0, 0) has valence 4
        odd = ((ci + cj) % 2 == 1)[:, None]
        tri = np.concatenate([np.where(odd, np.stack([v00, v10, v11], -1), np.stack([v00, v10, v01], -1)),
                              np.where(odd, np.stack([v00, v11, v01], -1), np.stack([v10, v11, v01], -1))])
    tri = tri[(tri >= 0).all(axis=1)]
    return np.stack([i, j], axis=-1), tri.astype(np.int64)


def _as_one_ring(one_ring, n: int | None = None) -> np.ndarray:
    arr = np.asarray(one_ring, dtype=np.float64)
    if arr.ndim != 3 or arr.shape[2] != 3 or arr.shape[1] < 3 or arr.shape[0] == 0:
        raise ValueError(f"one_ring: expected an (M, n, 3) array with M >= 1 and n >= 3, got shape {arr.shape}")
    if n is not None and arr.shape[1] != n:
        raise ValueError(f"one_ring: a lattice of valence {n} needs n = {n} ring vertices, got {arr.shape[1]}")
    return arr


def _lift(x: np.ndarray, y: np.ndarray, height) -> np.ndarray:
    z = np.asarray(height(x, y), dtype=np.float64)
    if z.shape != x.shape:
        raise ValueError(f"height: expected an (M, P) = {x.shape} array of heights, got shape {z.shape}")
    return z


def _assemble(xy: np.ndarray, height, tri: np.ndarray, one_ring, separate: bool):
    """Lift ``xy`` (M, P, 2), put the exact one-ring in place, batch: ``(V, F, centres)``."""
    m, p, _ = xy.shape
    x, y = xy[..., 0], xy[..., 1]
    v = np.stack([x, y, _lift(x, y, height)], axis=-1)
    v[:, 0] = 0.0  # the centre is the origin (height(0, 0) = 0): the one-ring's offsets are then its coordinates
    if one_ring is not None:
        v[:, 1 : 1 + one_ring.shape[1]] = one_ring
    if separate:
        v = separate_patches(v)
    base = (np.arange(m, dtype=np.int64) * p)[:, None, None]
    f = (tri[None] + base).reshape(-1, 3)
    return v.reshape(-1, 3), f, np.arange(m, dtype=np.int64) * p


def separate_patches(v: np.ndarray) -> np.ndarray:
    """Translate ``M`` patches apart: patch ``m`` to a point of a centred cubic grid (module docstring).

    Parameters
    ----------
    v : (M, P, 3) float ndarray
        The patches' vertices (each about its own origin).

    Returns
    -------
    (M, P, 3) float ndarray
        Spacing ``D``: the smallest power of two at least 6 times the largest
        ``|coordinate|`` (so patches are at least 4 patch radii apart); ``D``
        is exact, so the patches differ only by the rounding of ``v + D g``.
    """
    m = v.shape[0]
    finite = v[np.isfinite(v)]
    size = float(np.abs(finite).max()) if finite.size else 1.0
    spacing = 2.0 ** np.ceil(np.log2(6.0 * max(size, np.finfo(float).tiny)))
    side = max(int(np.ceil(m ** (1.0 / 3.0) - 1e-9)), 1)
    idx = np.arange(m)
    grid = np.stack([idx % side, (idx // side) % side, idx // (side * side)], axis=-1) - (side - 1) // 2
    return v + (grid * spacing)[:, None, :]


def lattice_patch(basis, height, *, valence: int = 6, rings: int = 6, one_ring=None, separate: bool = False):
    """Patches of a lattice around the origin, lifted onto ``z = height(x, y)``; the one-ring optionally exact.

    Parameters
    ----------
    basis : (M, 2, 2) float array_like
        ``basis[m, 0] = b1``, ``basis[m, 1] = b2`` (projected lattice vectors,
        ``b1 x b2 > 0`` for counter-clockwise faces).  A ``(2, 2)`` array is
        ``M = 1``.
    height : callable
        ``height(x, y) -> z`` on ``(M, P)`` float arrays (row ``m``: patch
        ``m``), with ``height(0, 0) = 0``.
    valence : {6, 4}
        6: the triangular lattice, one-ring ``b1, b2, b2 - b1, -b1, -b2, b1 - b2``
        (Theorem 4.1's parallelogram ring; the paper's regular valence-6
        vertex); 4: the 4-8 lattice, one-ring ``b1, b2, -b1, -b2`` (Section 6).
    rings : int
        ``k``: every lattice point within ``k`` hops of the centre, ``1 <= k <=``
        :data:`MAX_PATCH_RINGS`.
    one_ring : (M, valence, 3) float array_like, optional
        The centre's one-ring offsets, put in place verbatim (vertices ``1..n``
        of each patch); default: the lifted lattice points.
    separate : bool
        Translate the patches apart (module docstring); default False: every
        patch centred at the origin, the one-ring bit-exact.

    Returns
    -------
    V : (M P, 3) float64 ndarray
    F : (M T, 3) int64 ndarray
        Counter-clockwise about ``+z`` (seen from above) when ``b1 x b2 > 0``.
    centres : (M,) int64 ndarray
        ``m P``; the one-ring of patch ``m`` is vertices ``m P + 1 .. m P + n``.
    """
    if valence not in (4, 6):
        raise ValueError(f"valence: a lattice patch has valence 6 (triangular) or 4 (4-8 lattice), got {valence!r}")
    k = _check_rings(rings)
    b = np.asarray(basis, dtype=np.float64)
    if b.shape == (2, 2):
        b = b[None]
    if b.ndim != 3 or b.shape[1:] != (2, 2) or b.shape[0] == 0 or not np.isfinite(b).all():
        raise ValueError(f"basis: expected a finite (M, 2, 2) array, got shape {b.shape}")
    ring = None if one_ring is None else _as_one_ring(one_ring, valence)
    if ring is not None and ring.shape[0] != b.shape[0]:
        raise ValueError(f"one_ring: expected {b.shape[0]} rings (one per basis), got {ring.shape[0]}")
    ij, tri = _lattice_template(valence, k)
    xy = ij[None, :, 0, None] * b[:, None, 0] + ij[None, :, 1, None] * b[:, None, 1]  # (M, P, 2)
    return _assemble(xy, height, tri, ring, separate)


def polar_patch(one_ring, height, l1, *, rings: int = 6, separate: bool = False):
    """Polar patches around the origin: the given one-ring, then ring ``j`` of ``n j`` vertices at radius ``j l1``.

    Parameters
    ----------
    one_ring : (M, n, 3) float array_like
        The centre's one-ring offsets (any valence ``n >= 3``), counter-clockwise
        about ``+z`` and starting near angle 0 (as :func:`curvature.regular_rings`);
        put in place verbatim (vertices ``1..n`` of each patch).
    height : callable
        ``height(x, y) -> z`` on ``(M, P)`` float arrays, ``height(0, 0) = 0``.
    l1 : float or (M,) float array_like
        Radial spacing of the outer rings (ring ``j`` at radius ``j l1``).
    rings : int
        ``k``, ``1 <= k <=`` :data:`MAX_PATCH_RINGS`: the one-ring and ``k - 1``
        polar rings (``1 + n k (k + 1) / 2`` vertices).
    separate : bool
        As in :func:`lattice_patch`.

    Returns
    -------
    V, F, centres
        As :func:`lattice_patch`.
    """
    ring = _as_one_ring(one_ring)
    k = _check_rings(rings)
    m, n, _ = ring.shape
    l1a = np.broadcast_to(np.asarray(l1, dtype=np.float64), (m,))
    if not (np.isfinite(l1a).all() and (l1a > 0).all()):
        raise ValueError(f"l1: the ring spacing must be finite and > 0, got {l1!r:.60}")
    radius, angle, tri = _polar_template(n, k)
    r = l1a[:, None] * radius[None]
    xy = np.stack([r * np.cos(angle), r * np.sin(angle)], axis=-1)
    return _assemble(xy, height, tri, ring, separate)
