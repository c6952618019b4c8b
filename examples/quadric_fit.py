"""An example scheme plugin: curvature from a quadric fitted to the one-ring.

The paper's schemes (G1-G5, H1) use angles and areas of the fan.  A common
alternative it does not study is to fit a height function to the ring: take
the fan normal ``N = sum_i e_i x e_{i+1}`` as the local ``w`` axis, write each
neighbour as ``(u_i, v_i, w_i)`` in an orthonormal frame ``(t_1, t_2, N)`` and
fit the graph ``w = f(u, v) = d u + e v + a u^2 + b u v + c v^2`` through the
centre by least squares (the linear terms absorb the error of the fan normal).
Then, by the Monge-patch formulas at the origin,

    K = (f_uu f_vv - f_uv^2) / (1 + f_u^2 + f_v^2)^2,
    H = -((1 + f_v^2) f_uu - 2 f_u f_v f_uv + (1 + f_u^2) f_vv) / (2 (1 + f_u^2 + f_v^2)^(3/2)),

with the library's sign for ``H`` (positive where the surface bends away from
the oriented normal, as on an outward sphere).

Use it from anywhere a scheme name is accepted::

    make table1 SCHEMES="G2 G5 examples.quadric_fit:quadric_K"
    make table2 SCHEMES="G2 examples.quadric_fit:quadric_K examples.quadric_fit:quadric_H"
    curvature bunny.obj --scheme G2 examples.quadric_fit:quadric_K

Five coefficients need five neighbours in general position: valences 3 and 4,
and rings whose fit is ill-posed (e.g. the regular valence-4 ring, where ``u v``
vanishes at every neighbour), give NaN.
"""

from __future__ import annotations

import numpy as np

import curvature


def _fit(rings: np.ndarray):
    """``(f_u, f_v, f_uu, f_uv, f_vv)`` of the least-squares graph per ring, each (M,); NaN where ill-posed."""
    normal = np.cross(rings, np.roll(rings, -1, axis=1)).sum(axis=1)  # (M, 3), the fan's orientation
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    # a tangent t1: the first neighbour projected onto the tangent plane; t2 = N x t1
    t1 = rings[:, 0] - np.einsum("mk,mk->m", rings[:, 0], normal)[:, None] * normal
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normal, t1)
    u, v, w = (np.einsum("mik,mk->mi", rings, axis) for axis in (t1, t2, normal))
    design = np.stack([u, v, u * u, u * v, v * v], axis=-1)  # (M, n, 5)
    coef = np.full((rings.shape[0], 5), np.nan)
    if rings.shape[1] >= 5:
        # scale-free conditioning: columns divided by the ring size (u ~ L, u^2 ~ L^2)
        size = np.abs(design[..., :2]).max(axis=(1, 2))[:, None]
        scaled = design / np.concatenate([size, size, size**2, size**2, size**2], axis=1)[:, None, :]
        gram = np.einsum("mij,mik->mjk", scaled, scaled)
        with np.errstate(all="ignore"):
            ok = np.isfinite(gram).all(axis=(1, 2))
            ok[ok] = np.linalg.cond(gram[ok]) < 1e10
        if ok.any():
            rhs = np.einsum("mij,mi->mj", scaled[ok], w[ok])
            sol = np.linalg.solve(gram[ok], rhs[..., None])[..., 0]
            coef[ok] = sol / np.concatenate([size, size, size**2, size**2, size**2], axis=1)[ok]
    d, e, a, b, c = coef.T
    return d, e, 2.0 * a, b, 2.0 * c


@curvature.scheme(name="quadric_K", estimates="K", label="one-ring quadric fit, K",
                  latex=r"K^{(\mathrm{quad})}", reference="examples/quadric_fit.py")
def quadric_K(rings):
    """Gaussian curvature of the fitted graph at the centre (pointwise), (M,)."""
    fu, fv, fuu, fuv, fvv = _fit(rings)
    g = 1.0 + fu * fu + fv * fv
    return (fuu * fvv - fuv * fuv) / (g * g)


@curvature.scheme(name="quadric_H", estimates="H", signed=True, label="one-ring quadric fit, H",
                  latex=r"H^{(\mathrm{quad})}", reference="examples/quadric_fit.py")
def quadric_H(rings):
    """Signed mean curvature of the fitted graph at the centre (pointwise), (M,)."""
    fu, fv, fuu, fuv, fvv = _fit(rings)
    g = 1.0 + fu * fu + fv * fv
    return -((1.0 + fv * fv) * fuu - 2.0 * fu * fv * fuv + (1.0 + fu * fu) * fvv) / (2.0 * g**1.5)
