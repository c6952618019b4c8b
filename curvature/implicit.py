"""Implicit surfaces ``F(x) = 0`` with exact curvature, and the closest-point projection onto them.

An :class:`ImplicitSurface` is a smooth function ``F : R^3 -> R``, negative inside, with its gradient and
Hessian in closed form.  At a point of the surface (where ``grad F != 0``) the outward unit normal is
``n = grad F / |grad F|`` and the curvatures are those of Goldman 2005 ("Curvature formulas for implicit
curves and surfaces", Computer Aided Geometric Design 22, eqs. for K and H):

* Gaussian curvature ``K = -det([[Hess F, grad F], [grad F^T, 0]]) / |grad F|^4``
  ``= (grad F . adj(Hess F) . grad F) / |grad F|^4``;
* mean curvature ``H = (|grad F|^2 trace(Hess F) - grad F . Hess F . grad F) / (2 |grad F|^3)``
  ``= div(n) / 2``, in the library's sign convention (:mod:`curvature.schemes`): positive where the surface
  bends away from the outward normal, ``H = 1 / rho`` on a sphere of radius ``rho``.  Goldman's ``H`` has the
  opposite sign with the normal ``grad F / |grad F|``.

Both are pointwise, exact to rounding on the surface; off the surface they are the curvatures of the level
set through the point, which is why a mesh vertex that is not on the surface is compared with the
curvature at its closest surface point, :meth:`ImplicitSurface.project`.

Surfaces: :func:`sphere`, :func:`ellipsoid` and :func:`torus` (the ones :mod:`curvature.generate` has in
parametric form, for cross-checks) and :func:`wobbly_torus`, a genus-1 surface without symmetry: the torus
quartic plus a cubic polynomial with generic coefficients.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["ImplicitSurface", "PROJECTION_TOL", "PROJECTION_MAX_ITER", "sphere", "ellipsoid", "torus",
           "wobbly_torus", "WOBBLE"]

#: Newton projection stops when both residuals are below ``PROJECTION_TOL x scale`` (``scale``: the
#: surface's size, :attr:`ImplicitSurface.scale`): the distance to the surface estimated to first order,
#: ``|F(x)| / |grad F(x)|``, and the part of ``x - p`` orthogonal to the normal at ``x`` (``x`` is the
#: closest point when ``x - p`` is parallel to the normal).  1e-12 is about 5000 ulp of a unit coordinate:
#: the residuals of the converged iterates measured on every family here are 1e-16 .. 1e-14.
PROJECTION_TOL = 1e-12
#: Newton iterations before a point counts as not converged (quadratic convergence needs ~5 from a mesh vertex).
PROJECTION_MAX_ITER = 50


@dataclass(frozen=True)
class ImplicitSurface:
    """A closed surface ``F(x) = 0`` (``F < 0`` inside), with exact derivatives.

    Attributes
    ----------
    name : str
    value : callable
        ``value(x (N, 3) float ndarray) -> (N,) float ndarray``: ``F``.
    gradient : callable
        ``(N, 3) -> (N, 3)``: ``grad F``.
    hessian : callable
        ``(N, 3) -> (N, 3, 3)``: ``Hess F`` (symmetric).
    bounds : (2, 3) float ndarray
        A box containing the surface (lower and upper corners), for marching cubes.
    chi : int
        Euler characteristic (2 for a sphere, 0 for a torus).
    params : dict
        The parameters the surface was built from (for provenance).
    """

    name: str
    value: Callable
    gradient: Callable
    hessian: Callable
    bounds: np.ndarray
    chi: int
    params: dict = field(default_factory=dict)

    @property
    def scale(self) -> float:
        """The length of the bounding box's diagonal: the unit of the projection tolerance."""
        return float(np.linalg.norm(self.bounds[1] - self.bounds[0]))

    def curvature(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Exact pointwise ``K`` and signed ``H`` (library convention) at `points` on the surface (Goldman 2005).

        Parameters
        ----------
        points : (N, 3) float array_like
            Points on the surface (off it: the curvatures of the level set of ``F`` through each point).

        Returns
        -------
        K, H : (N,) float64 ndarray
            NaN where ``grad F = 0`` (a singular point of the level set).
        """
        x = _points(points)
        g, h = self.gradient(x), self.hessian(x)
        g2 = np.einsum("ni,ni->n", g, g)
        adj = _adjugate(h)
        with np.errstate(divide="ignore", invalid="ignore"):
            K = np.einsum("ni,nij,nj->n", g, adj, g) / (g2 * g2)
            H = (g2 * np.trace(h, axis1=1, axis2=2) - np.einsum("ni,nij,nj->n", g, h, g)) / (2.0 * g2 ** 1.5)
        bad = ~(g2 > 0)
        K[bad], H[bad] = np.nan, np.nan
        return K, H

    def normal(self, points) -> np.ndarray:
        """Outward unit normal ``grad F / |grad F|`` at `points`: (N, 3) float64 ndarray."""
        g = self.gradient(_points(points))
        return g / np.linalg.norm(g, axis=1, keepdims=True)

    def project(self, points, *, tol: float = PROJECTION_TOL, max_iter: int = PROJECTION_MAX_ITER):
        """The closest point of the surface to each of `points`, by Newton's method.

        Solves ``x - p = lam grad F(x)``, ``F(x) = 0`` for ``(x, lam)`` (the Lagrange conditions of
        ``min |x - p|`` on ``F = 0``): first foot-point steps ``x <- x - F grad F / |grad F|^2`` onto the
        surface, then Newton on the 4 x 4 system, every point at once.  Stops when both residuals of
        :data:`PROJECTION_TOL` are below ``tol x scale``.

        Parameters
        ----------
        points : (N, 3) float array_like
            Points near the surface (within its reach: closer than the smallest radius of curvature, where the
            closest point is unique).
        tol : float
            Relative tolerance (x :attr:`scale`).
        max_iter : int

        Returns
        -------
        foot : (N, 3) float64 ndarray
            The closest points.
        distance : (N,) float64 ndarray
            ``|foot - p|``.

        Raises
        ------
        ValueError
            If a point does not converge in `max_iter` iterations (one line naming the first such point), or a
            point is not finite.
        """
        p = _points(points)
        if not np.isfinite(p).all():
            i = int(np.flatnonzero(~np.isfinite(p).all(axis=1))[0])
            raise ValueError(f"{self.name}: project: point {i} is not finite ({p[i].tolist()})")
        eps = tol * self.scale
        x = p.copy()
        for _ in range(max_iter):  # foot-point steps: onto the surface (quadratic near it)
            f, g = self.value(x), self.gradient(x)
            g2 = np.einsum("ni,ni->n", g, g)
            step = (f / g2)[:, None] * g
            x = x - step
            if np.all(np.abs(f) <= eps * np.sqrt(g2)):
                break
        g = self.gradient(x)
        lam = np.einsum("ni,ni->n", x - p, g) / np.einsum("ni,ni->n", g, g)
        eye = np.eye(3)
        for _ in range(max_iter):
            f, g, h = self.value(x), self.gradient(x), self.hessian(x)
            gn = np.linalg.norm(g, axis=1)
            r = x - p - lam[:, None] * g
            done = (np.abs(f) <= eps * gn) & (np.linalg.norm(np.cross(x - p, g), axis=1) <= eps * gn)
            if done.all():
                return x, np.linalg.norm(x - p, axis=1)
            jac = np.zeros((p.shape[0], 4, 4))
            jac[:, :3, :3] = eye - lam[:, None, None] * h
            jac[:, :3, 3] = -g
            jac[:, 3, :3] = g
            rhs = np.concatenate([r, f[:, None]], axis=1)
            with np.errstate(all="ignore"):
                delta = np.linalg.solve(jac, rhs[:, :, None])[:, :, 0]
            delta[done] = 0.0
            x = x - delta[:, :3]
            lam = lam - delta[:, 3]
        i = int(np.flatnonzero(~done)[0])
        raise ValueError(f"{self.name}: project: point {i} ({p[i].tolist()}) did not converge to its closest surface "
                         f"point in {max_iter} Newton iterations (is it within the surface's reach?)")


def _points(points) -> np.ndarray:
    x = np.asarray(points, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"points: expected an (N, 3) array, got shape {x.shape}")
    return x


def _adjugate(m: np.ndarray) -> np.ndarray:
    """Adjugate of symmetric (N, 3, 3) matrices (exact cofactors, no inverse)."""
    a, b, c = m[:, 0, 0], m[:, 0, 1], m[:, 0, 2]
    d, e, f = m[:, 1, 1], m[:, 1, 2], m[:, 2, 2]
    adj = np.empty_like(m)
    adj[:, 0, 0] = d * f - e * e
    adj[:, 1, 1] = a * f - c * c
    adj[:, 2, 2] = a * d - b * b
    adj[:, 0, 1] = adj[:, 1, 0] = c * e - b * f
    adj[:, 0, 2] = adj[:, 2, 0] = b * e - c * d
    adj[:, 1, 2] = adj[:, 2, 1] = b * c - a * e
    return adj


def sphere(radius: float = 1.0) -> ImplicitSurface:
    """``F = |x|^2 - radius^2``."""
    rho = float(radius)
    if not (np.isfinite(rho) and rho > 0):
        raise ValueError(f"sphere: radius must be positive, got {radius!r}")
    return ImplicitSurface(
        "sphere",
        lambda x: np.einsum("ni,ni->n", x, x) - rho * rho,
        lambda x: 2.0 * x,
        lambda x: np.broadcast_to(2.0 * np.eye(3), (x.shape[0], 3, 3)).copy(),
        np.array([[-rho] * 3, [rho] * 3]), 2, {"radius": rho})


def ellipsoid(axes=(1.0, 1.5, 2.0)) -> ImplicitSurface:
    """``F = x^2/a^2 + y^2/b^2 + z^2/c^2 - 1`` (the same surface as :func:`curvature.generate.random_ellipsoid`)."""
    ax = np.asarray(axes, dtype=np.float64)
    if ax.shape != (3,) or not (np.isfinite(ax).all() and (ax > 0).all()):
        raise ValueError(f"ellipsoid: axes must be three positive numbers, got {axes!r}")
    w = 1.0 / ax**2
    return ImplicitSurface(
        "ellipsoid",
        lambda x: (x * x) @ w - 1.0,
        lambda x: 2.0 * x * w,
        lambda x: np.broadcast_to(np.diag(2.0 * w), (x.shape[0], 3, 3)).copy(),
        np.stack([-ax, ax]), 2, {"axes": ax.tolist()})


def _torus_parts(R: float, r: float):
    """``T = (|x|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2)`` and its gradient and Hessian."""
    c = R * R - r * r

    def value(x):
        s = np.einsum("ni,ni->n", x, x) + c
        return s * s - 4.0 * R * R * (x[:, 0] ** 2 + x[:, 1] ** 2)

    def gradient(x):
        s = np.einsum("ni,ni->n", x, x) + c
        g = 4.0 * s[:, None] * x
        g[:, :2] -= 8.0 * R * R * x[:, :2]
        return g

    def hessian(x):
        s = np.einsum("ni,ni->n", x, x) + c
        h = 8.0 * x[:, :, None] * x[:, None, :] + 4.0 * s[:, None, None] * np.eye(3)
        h[:, 0, 0] -= 8.0 * R * R
        h[:, 1, 1] -= 8.0 * R * R
        return h

    return value, gradient, hessian


def _check_torus(R, r, who):
    if not (np.isfinite(R) and np.isfinite(r) and R > r > 0):
        raise ValueError(f"{who}: radii must satisfy R > r > 0, got R={R!r}, r={r!r}")


def torus(R: float = 1.0, r: float = 0.4) -> ImplicitSurface:
    """The torus of revolution about ``z``, ``(|x|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2) = 0``
    (the surface of :func:`curvature.generate.random_torus`; ``|grad F| = 8 R r rho`` on it, ``rho >= R - r``)."""
    _check_torus(R, r, "torus")
    value, gradient, hessian = _torus_parts(float(R), float(r))
    b = R + r
    return ImplicitSurface("torus", value, gradient, hessian, np.array([[-b, -b, -r], [b, b, r]]), 0,
                           {"R": float(R), "r": float(r)})


#: The cubic added to the torus quartic by :func:`wobbly_torus`: ``sum c x^i y^j z^k`` as ``((i, j, k), c)``.
#: Generic coefficients with odd and even terms in every variable, so no reflection or rotation maps the
#: surface to itself.
WOBBLE = (((1, 0, 0), 0.30), ((0, 1, 1), 0.45), ((2, 1, 0), 0.35), ((0, 0, 3), -0.50), ((1, 0, 1), 0.25),
          ((0, 2, 0), -0.20), ((1, 1, 1), 0.40))


def _polynomial(terms):
    """Value, gradient and Hessian of ``sum c x^i y^j z^k`` (vectorized over points)."""
    exps = np.array([t[0] for t in terms], dtype=np.int64)  # (T, 3)
    coef = np.array([t[1] for t in terms], dtype=np.float64)

    top = int(exps.max())

    def mono(x, e):  # (N, T): prod_k x_k^e_k; a derivative's exponent -1 gives 0 (its coefficient is 0 too)
        pw = np.concatenate([np.zeros((x.shape[0], 1, 3)), np.cumprod(
            np.concatenate([np.ones((x.shape[0], 1, 3)), np.broadcast_to(x[:, None, :], (x.shape[0], top, 3))],
                           axis=1), axis=1)], axis=1)  # (N, top + 2, 3): [0, 1, x, x^2, ...] per coordinate
        return pw[:, e[:, 0] + 1, 0] * pw[:, e[:, 1] + 1, 1] * pw[:, e[:, 2] + 1, 2]

    def value(x):
        return mono(x, exps) @ coef

    def gradient(x):
        g = np.empty_like(x)
        for k in range(3):  # three partial derivatives, not a loop over points
            e = exps.copy()
            e[:, k] -= 1
            g[:, k] = mono(x, e) @ (coef * exps[:, k])
        return g

    def hessian(x):
        h = np.empty((x.shape[0], 3, 3))
        for k in range(3):
            for m in range(k, 3):
                e = exps.copy()
                e[:, k] -= 1
                factor = exps[:, k].astype(float)
                factor = factor * e[:, m]
                e[:, m] -= 1
                h[:, k, m] = h[:, m, k] = mono(x, e) @ (coef * factor)
        return h

    return value, gradient, hessian


def wobbly_torus(R: float = 1.0, r: float = 0.4, amplitude: float = 0.5) -> ImplicitSurface:
    """A genus-1 surface without symmetry: ``T(x) + amplitude * W(x) = 0``.

    ``T`` is the torus quartic of :func:`torus` and ``W`` the cubic :data:`WOBBLE`.  Measured on the closest
    points of a marching-cubes mesh (spacing 0.03, 26592 vertices) with the defaults: one component, Euler
    characteristic 0, within 0.098 of the torus, ``|grad F| >= 1.73``, ``K`` in ``[-5.56, 2.09]``, ``H`` in
    ``[0.23, 1.78]``; at ``amplitude = 1``: still one component of genus 1, within 0.21 of the torus,
    ``|grad F| >= 1.47``, ``K`` in ``[-8.5, 2.5]``, ``H`` down to 0.058 (nearly flat in the mean somewhere).
    Amplitudes above 1 are refused: not checked, the surface may pinch.

    Parameters
    ----------
    R, r : float
        Radii of the underlying torus, ``R > r > 0``.
    amplitude : float
        Weight of the cubic, in ``[0, 1]``.
    """
    _check_torus(R, r, "wobbly_torus")
    if not (np.isfinite(amplitude) and 0.0 <= amplitude <= 1.0):
        raise ValueError(f"wobbly_torus: amplitude must be in [0, 1], got {amplitude!r}")
    tv, tg, th = _torus_parts(float(R), float(r))
    wv, wg, wh = _polynomial(WOBBLE)
    a = float(amplitude)
    b = 1.1 * (R + r)
    return ImplicitSurface(
        "wobbly_torus",
        lambda x: tv(x) + a * wv(x),
        lambda x: tg(x) + a * wg(x),
        lambda x: th(x) + a * wh(x),
        np.array([[-b, -b, -1.5 * r], [b, b, 1.5 * r]]), 0, {"R": float(R), "r": float(r), "amplitude": a})
