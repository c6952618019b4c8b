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
    return np.einsum("...i,...i->...", a, b)


def _unit(a):
    with np.errstate(invalid="ignore", divide="ignore"):
        return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _scatter(idx: np.ndarray, w: np.ndarray, n: int) -> np.ndarray:
    """``out[v] = sum of w[..., c] over idx == v``; ``w`` (T, 3) or (T, 3, d) -> (n,) or (n, d)."""
    flat = idx.ravel()
    if w.ndim == 2:
        return np.bincount(flat, weights=w.ravel(), minlength=n)
    d = w.shape[-1]
    wf = w.reshape(-1, d)
    return np.stack([np.bincount(flat, weights=wf[:, c], minlength=n) for c in range(d)], axis=-1)


def _vertex_normals(v, f, n):
    """Max (1999) weights: each corner adds ``(a x b) / (|a|^2 |b|^2)`` for its two edges ``a, b``."""
    p = v[f]  # (T, 3, 3)
    a = np.roll(p, -1, axis=1) - p  # to the next corner
    b = np.roll(p, 1, axis=1) - p  # to the previous corner
    cr = np.cross(a, b)
    with np.errstate(invalid="ignore", divide="ignore"):
        w = cr / (_dot(a, a) * _dot(b, b))[..., None]
    return _unit(_scatter(f, w, n))


def _corner_areas(p):
    """Meyer et al.'s mixed (Voronoi) area of each corner of each face, (T, 3)."""
    e = np.roll(p, 1, axis=1) - np.roll(p, -1, axis=1)  # e[:, i] opposite corner i
    area = 0.5 * np.linalg.norm(np.cross(e[:, 0], e[:, 1]), axis=-1)
    l2 = _dot(e, e)
    ew = l2 * (np.roll(l2, -1, axis=1) + np.roll(l2, 1, axis=1) - l2)  # > 0: the angle at corner i is acute
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = 0.5 * area / ew.sum(axis=1)
        acute = scale[:, None] * (np.roll(ew, -1, axis=1) + np.roll(ew, 1, axis=1))
        out = acute.copy()
        for i in range(3):  # an obtuse corner i: the three corners of this face (a loop over the 3 corners)
            j, k = (i + 1) % 3, (i + 2) % 3
            ob = ew[:, i] <= 0.0
            cj = -0.25 * l2[:, k] * area / _dot(e[:, i], e[:, k])
            ck = -0.25 * l2[:, j] * area / _dot(e[:, i], e[:, j])
            out[ob, j], out[ob, k], out[ob, i] = cj[ob], ck[ob], (area - cj - ck)[ob]
    return out


def _rotate_frame(u, v, n_new):
    """Rotate the frame ``(u, v)`` (normal ``u x v``) about ``n_old x n_new`` so that its normal is ``n_new``."""
    n_old = np.cross(u, v)
    d = _dot(n_old, n_new)[..., None]
    perp = n_new - d * n_old
    with np.errstate(invalid="ignore", divide="ignore"):
        dperp = (n_old + n_new) / (1.0 + d)
    nu = u - dperp * _dot(perp, u)[..., None]
    nv = v - dperp * _dot(perp, v)[..., None]
    flip = (d <= -1.0)[..., 0]
    nu[flip], nv[flip] = -u[flip], -v[flip]
    return nu, nv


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
        boundary and unreferenced vertices.
    """
    v = np.asarray(V, dtype=np.float64)
    f = np.asarray(F, dtype=np.int64)
    n = v.shape[0]
    normal = _vertex_normals(v, f, n)
    p = v[f]
    # per-vertex frame: u_p = (an edge of some face) x n_p, normalised; v_p = n_p x u_p
    first = np.full(n, -1, dtype=np.int64)
    first[f[::-1, 0]], first[f[::-1, 1]], first[f[::-1, 2]] = f[::-1, 1], f[::-1, 2], f[::-1, 0]
    ref = np.where(first[:, None] >= 0, v[np.maximum(first, 0)] - v, np.array([1.0, 0.0, 0.0]))
    up = _unit(np.cross(ref, normal))
    vp = np.cross(normal, up)
    # per face: frame (t, b), least squares for (e, f, g) from the three edges
    e = np.roll(p, 1, axis=1) - np.roll(p, -1, axis=1)  # e[:, i] = p[i-1] - p[i+1], opposite corner i
    nf = np.cross(e[:, 0], e[:, 1])
    t = _unit(e[:, 0])
    b = _unit(np.cross(nf, t))
    nf = np.cross(t, b)
    nrm = normal[f]
    dn = np.roll(nrm, 1, axis=1) - np.roll(nrm, -1, axis=1)
    eu, ev = _dot(e, t[:, None]), _dot(e, b[:, None])
    du, dv = _dot(dn, t[:, None]), _dot(dn, b[:, None])
    w00, w01, w22 = (eu * eu).sum(1), (eu * ev).sum(1), (ev * ev).sum(1)
    w = np.zeros((f.shape[0], 3, 3))
    w[:, 0, 0], w[:, 0, 1], w[:, 1, 0] = w00, w01, w01
    w[:, 1, 1], w[:, 1, 2], w[:, 2, 1], w[:, 2, 2] = w00 + w22, w01, w01, w22
    rhs = np.stack([(du * eu).sum(1), (du * ev + dv * eu).sum(1), (dv * ev).sum(1)], axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ok = np.isfinite(w).all(axis=(1, 2)) & (np.abs(np.linalg.det(w)) > 0)
        sol = np.full((f.shape[0], 3), np.nan)
        if ok.any():
            sol[ok] = np.linalg.solve(w[ok], rhs[ok][..., None])[..., 0]
    # per corner: the vertex frame rotated into the face's plane, II projected onto it
    ru, rv = _rotate_frame(up[f], vp[f], np.broadcast_to(nf[:, None], (f.shape[0], 3, 3)))
    u1, v1 = _dot(ru, t[:, None]), _dot(ru, b[:, None])
    u2, v2 = _dot(rv, t[:, None]), _dot(rv, b[:, None])
    fe, ff, fg = sol[:, 0:1], sol[:, 1:2], sol[:, 2:3]
    ce = fe * u1 * u1 + ff * 2.0 * u1 * v1 + fg * v1 * v1
    cf = fe * u1 * u2 + ff * (u1 * v2 + u2 * v1) + fg * v1 * v2
    cg = fe * u2 * u2 + ff * 2.0 * u2 * v2 + fg * v2 * v2
    wt = _corner_areas(p)
    total = _scatter(f, wt, n)
    with np.errstate(invalid="ignore", divide="ignore"):
        ii = _scatter(f, np.stack([ce, cf, cg], axis=-1) * wt[..., None], n) / total[:, None]
    # NaN at boundary vertices (an edge with a single face) and at unreferenced ones
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(edges[:, 0] * n + edges[:, 1], return_counts=True)
    bad = np.bincount(f.ravel(), minlength=n) == 0
    once = uniq[count == 1]
    bad[once // n] = True
    bad[once % n] = True
    ii[bad] = np.nan
    return ii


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
