r"""Rusinkiewicz (2004), "Estimating curvatures and their derivatives on triangle meshes", as mesh-level schemes.

The field's standard normal-based estimator, written from the paper (3DPVT 2004,
Sections 3-4; trimesh2's ``TriMesh::need_curvatures`` is its reference code):

1. **Vertex normals**: the face normals averaged with the weights of Max (1999),
   which the paper uses: ``(a x b) / (|a|^2 |b|^2)`` for the two edges ``a, b``
   of the face at the vertex (exact on a sphere).
2. **Per face**, in the frame ``t = e_0 / |e_0|``, ``b = n_f x t``, the second
   fundamental form ``II = [[e, f], [f, g]]`` is the least-squares solution of
   ``II (e_i . t, e_i . b) = ((n_i' - n_i'') . t, (n_i' - n_i'') . b)`` over the
   three edges ``e_i = p_i' - p_i''`` (six equations, three unknowns).
3. **Per vertex**, each incident face's ``II`` is expressed in the vertex's
   tangent frame (the face frame rotated about ``n_f x n_p`` onto the vertex's
   tangent plane, then ``II`` projected) and averaged with the face's Voronoi
   (mixed, Meyer et al. 2003) corner area at that vertex over the vertex's
   total.

``K = e g - f^2`` and ``H = (e + g) / 2`` of the averaged form.  With ``II`` the
derivative of the normal, ``H`` is positive on an outward-oriented sphere: the
library's sign convention (:mod:`curvature.schemes`).  Pointwise values.
Boundary vertices (an edge with one face) and unreferenced vertices get NaN:
their normal and their averaged form lack the faces beyond the boundary.  On a
lone fan (:func:`curvature.ring_curvature` of this scheme) every neighbour is a
boundary vertex and the centre's value is wrong (``K/4`` at a regular valence-6
vertex): evaluate it on :func:`curvature.sampling.regular_patch`.

Everything is vectorized over faces and vertices (``np.bincount`` sums).
"""

from __future__ import annotations

import numpy as np

import curvature

__all__ = ["second_fundamental_form", "rusink_K", "rusink_H"]


def _dot(a, b):
    return (a * b).sum(axis=-1)


def _unit(a):
    with np.errstate(invalid="ignore", divide="ignore"):
        return a / np.sqrt(_dot(a, a))[..., None]


def _sum3(idx: np.ndarray, w: np.ndarray, n: int) -> np.ndarray:
    """``out[v] = sum of w[t] over idx[t] == v``: (T,) -> (n,) or (T, d) -> (n, d)."""
    if w.ndim == 1:
        return np.bincount(idx, weights=w, minlength=n)
    return np.stack([np.bincount(idx, weights=w[:, c], minlength=n) for c in range(w.shape[1])], axis=-1)


def _corner_areas(l2, area, e):
    """Meyer et al.'s mixed (Voronoi) area of each corner, [(T,)] * 3; ``e[i]`` opposite corner ``i``, ``l2[i]``."""
    ew = [l2[i] * (l2[(i + 1) % 3] + l2[(i + 2) % 3] - l2[i]) for i in range(3)]  # > 0: acute at corner i
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = 0.5 * area / (ew[0] + ew[1] + ew[2])
        out = [scale * (ew[(i + 1) % 3] + ew[(i + 2) % 3]) for i in range(3)]
        for i in range(3):  # an obtuse corner i (at most one per face): its face's three corners
            j, k = (i + 1) % 3, (i + 2) % 3
            ob = ew[i] <= 0.0
            if ob.any():
                cj = -0.25 * l2[k] * area / _dot(e[i], e[k])
                ck = -0.25 * l2[j] * area / _dot(e[i], e[j])
                out[j], out[k], out[i] = (np.where(ob, cj, out[j]), np.where(ob, ck, out[k]),
                                          np.where(ob, area - cj - ck, out[i]))
    return out


def _rotate_frame(u, v, n_new):
    """Rotate the frame ``(u, v)`` (normal ``u x v``) about ``n_old x n_new`` so that its normal is ``n_new``."""
    n_old = np.cross(u, v)
    d = _dot(n_old, n_new)[:, None]
    perp = n_new - d * n_old
    with np.errstate(invalid="ignore", divide="ignore"):
        dperp = (n_old + n_new) / (1.0 + d)
    nu = u - dperp * _dot(perp, u)[:, None]
    nv = v - dperp * _dot(perp, v)[:, None]
    flip = d[:, 0] <= -1.0
    if flip.any():
        nu[flip], nv[flip] = -u[flip], -v[flip]
    return nu, nv


_CACHE: dict = {}


def second_fundamental_form(V, F):
    """Rusinkiewicz's per-vertex second fundamental form in a per-vertex tangent frame.

    Parameters
    ----------
    V : (nV, 3) float ndarray
    F : (nF, 3) int ndarray
        Consistently oriented triangles.

    Returns
    -------
    ii : (nV, 3) float ndarray
        ``(e, f, g)`` of ``II`` in the frame ``(u_p, v_p)`` of each vertex; NaN at
        boundary and unreferenced vertices.  One result is cached (keyed by the
        arrays' bytes), so ``rusink_K`` and ``rusink_H`` on one mesh fit once.
    """
    import hashlib

    v = np.ascontiguousarray(V, dtype=np.float64)
    f = np.ascontiguousarray(F, dtype=np.int64)
    key = (v.shape, f.shape, hashlib.blake2b(v.tobytes() + f.tobytes(), digest_size=16).digest())
    if key in _CACHE:
        return _CACHE[key].copy()
    n = v.shape[0]
    p = [v[f[:, i]] for i in range(3)]
    e = [p[2] - p[1], p[0] - p[2], p[1] - p[0]]  # e[i] = p[i-1] - p[i+1], opposite corner i
    l2 = [_dot(x, x) for x in e]
    nf = np.cross(e[0], e[1])  # twice the area times the unit normal
    area = 0.5 * np.sqrt(_dot(nf, nf))
    # vertex normals, Max (1999): corner i adds nf / (|a|^2 |b|^2) for its two edges
    with np.errstate(invalid="ignore", divide="ignore"):
        w = [1.0 / (l2[(i + 1) % 3] * l2[(i + 2) % 3]) for i in range(3)]
    idx = f.T.ravel()
    normal = _unit(_sum3(idx, np.concatenate([nf * w[i][:, None] for i in range(3)]), n))
    # per-vertex frame: u_p = (an edge from p) x n_p normalised, v_p = n_p x u_p
    nbr = np.full(n, -1, dtype=np.int64)
    nbr[f[::-1, 0]], nbr[f[::-1, 1]], nbr[f[::-1, 2]] = f[::-1, 1], f[::-1, 2], f[::-1, 0]
    ref = np.where(nbr[:, None] >= 0, v[np.maximum(nbr, 0)] - v, np.array([1.0, 0.0, 0.0]))
    up = _unit(np.cross(ref, normal))
    vp = np.cross(normal, up)
    # per face: frame (t, b); least squares for (e, f, g) from the three edges and their normal differences
    t = _unit(e[0])
    b = _unit(np.cross(nf, t))
    nfu = np.cross(t, b)
    nrm = [normal[f[:, i]] for i in range(3)]
    dn = [nrm[2] - nrm[1], nrm[0] - nrm[2], nrm[1] - nrm[0]]
    eu, ev = [_dot(x, t) for x in e], [_dot(x, b) for x in e]
    du, dv = [_dot(x, t) for x in dn], [_dot(x, b) for x in dn]
    a = sum(x * x for x in eu)  # normal equations [[a, c, 0], [c, a + g, c], [0, c, g]] x = r
    c = sum(x * y for x, y in zip(eu, ev))
    g = sum(y * y for y in ev)
    r0 = sum(x * y for x, y in zip(du, eu))
    r1 = sum(x * y + z * q for x, y, z, q in zip(du, ev, dv, eu))
    r2 = sum(x * y for x, y in zip(dv, ev))
    with np.errstate(invalid="ignore", divide="ignore"):
        det = a * ((a + g) * g - c * c) - c * c * g
        fe = (r0 * ((a + g) * g - c * c) - c * (r1 * g - c * r2)) / det  # Cramer's rule
        ff = (a * (r1 * g - c * r2) - r0 * c * g) / det
        fg = (a * ((a + g) * r2 - c * r1) - c * c * r2 + r0 * c * c) / det
        singular = ~(np.abs(det) > 0)
        fe[singular], ff[singular], fg[singular] = np.nan, np.nan, np.nan
    # per corner: the vertex frame rotated into the face's plane, II projected onto it
    wt = _corner_areas(l2, area, e)
    acc = []
    for i in range(3):  # a loop over the three corners of every face
        ru, rv = _rotate_frame(up[f[:, i]], vp[f[:, i]], nfu)
        u1, v1, u2, v2 = _dot(ru, t), _dot(ru, b), _dot(rv, t), _dot(rv, b)
        acc.append(np.stack([fe * u1 * u1 + ff * 2.0 * u1 * v1 + fg * v1 * v1,
                             fe * u1 * u2 + ff * (u1 * v2 + u2 * v1) + fg * v1 * v2,
                             fe * u2 * u2 + ff * 2.0 * u2 * v2 + fg * v2 * v2], axis=-1) * wt[i][:, None])
    total = _sum3(idx, np.concatenate(wt), n)
    with np.errstate(invalid="ignore", divide="ignore"):
        ii = _sum3(idx, np.concatenate(acc), n) / total[:, None]
    # NaN at boundary vertices (an edge with a single face) and at unreferenced ones
    lo = np.minimum(f, np.roll(f, -1, axis=1)).ravel()
    hi = np.maximum(f, np.roll(f, -1, axis=1)).ravel()
    keys = np.sort(lo * n + hi)
    single = np.ones(keys.size, dtype=bool)
    same = keys[1:] == keys[:-1]
    single[1:] &= ~same
    single[:-1] &= ~same
    once = keys[single]
    bad = np.bincount(idx, minlength=n) == 0
    bad[once // n] = True
    bad[once % n] = True
    ii[bad] = np.nan
    _CACHE.clear()
    _CACHE[key] = ii
    return ii.copy()


@curvature.scheme(name="rusink_K", estimates="K", level="mesh", label="Rusinkiewicz 2004, K",
                  latex=r"K^{\mathrm{Rus}}", reference="Rusinkiewicz, 3DPVT 2004 (normal-based, per-face II)")
def rusink_K(V, F):
    """Gaussian curvature ``e g - f^2`` of Rusinkiewicz's averaged second fundamental form, (nV,) pointwise."""
    ii = second_fundamental_form(V, F)
    return ii[:, 0] * ii[:, 2] - ii[:, 1] * ii[:, 1]


@curvature.scheme(name="rusink_H", estimates="H", level="mesh", signed=True, label="Rusinkiewicz 2004, H",
                  latex=r"H^{\mathrm{Rus}}", reference="Rusinkiewicz, 3DPVT 2004 (normal-based, per-face II)")
def rusink_H(V, F):
    """Signed mean curvature ``(e + g) / 2`` (positive on an outward sphere), (nV,) pointwise."""
    ii = second_fundamental_form(V, F)
    return 0.5 * (ii[:, 0] + ii[:, 2])
