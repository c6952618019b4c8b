r"""Regular vertices on polynomial height patches (the set-up of the paper's Section 7).

For a coefficient vector ``a = (a20, a11, a02)`` the paper takes the graph of

.. math:: f_a(x, y) = a_{20} x^2 + a_{11} x y + a_{02} y^2

(optionally, here, plus cubic terms ``a30 x^3 + a21 x^2 y + a12 x y^2 + a03 y^3``),
places the centre vertex ``p_0`` at the origin and its ``n`` neighbours at

.. math:: q_k = l_k (\cos\theta_k, \sin\theta_k), \quad
          \theta_k = 2\pi (k-1)/n, \quad p_k = (q_k, f(q_k)),

with ``l_1`` given and the other ``l_k`` chosen so that every ``|p_k|`` equals
``eta = |p_1|`` (eq:lk).  Then the projected angles are ``beta_k = 2 pi / n`` and
all edges ``p_0 p_k`` have the same length: ``p_0`` is a *regular vertex*
(Definition 2.1).

Numerics of eq:lk.  For the pure quadratic patch
``|p_k|^2 = l_k^2 + e_k^2 l_k^4`` with ``e_k = f_a(cos theta_k, sin theta_k)``,
so ``l_k^2`` is the positive root of ``e_k^2 x^2 + x - eta^2 = 0``.  eq:lk
writes it as ``(sqrt(1 + 4 e_k^2 eta^2) - 1) / (2 e_k^2)``, which cancels
catastrophically when ``e_k^2 eta^2`` is tiny (at ``l1 = 2^-20`` the numerator
is below one ulp of 1) and is 0/0 at ``e_k = 0``.  We use the algebraically
identical

.. math:: l_k^2 = \frac{2\eta^2}{1 + \sqrt{1 + 4 e_k^2 \eta^2}},

which is accurate to a few ulps for every ``e_k`` (including 0).  With cubic
terms ``|p_k| = eta`` is solved per ray by a vectorised, bracketed Newton
iteration started from the quadratic solution.

:func:`regular_patch` surrounds that one-ring by ``k - 1`` more rings on the same
surface (for mesh-level schemes, which need the neighbours' own rings);
:func:`lattice_patch` and :func:`polar_patch` (:mod:`curvature._patch`) build
such patches around other rings.
"""

from __future__ import annotations

import numpy as np

from ._patch import MAX_PATCH_RINGS, lattice_patch, polar_patch, separate_patches

__all__ = [
    "MAX_VALENCE",
    "regular_rings",
    "regular_patch",
    "lattice_patch",
    "polar_patch",
    "separate_patches",
    "DEFAULT_PATCH_RINGS",
    "MAX_PATCH_RINGS",
    "patch_height",
    "patch_curvature",
    "ring_truth",
    "quadratic_form_on_circle",
    "cubic_form_on_circle",
    "borrelli_coefficients",
    "borrelli_valence4",
]

#: Largest valence :func:`regular_rings` builds.  The paper's regular vertices have valence 3 to about 10; 64
#: (angles 2 pi / 64, under 6 degrees) is far beyond, and bounds the memory of a request (``M x n x 3`` floats, with
#: ``(M, n)`` temporaries) so that a typo such as ``n=10**9`` is a ValueError, not an out-of-memory crash.  The
#: harness' configs use the same bound.
MAX_VALENCE = 64


def _as_coeff_array(x, width: int, name: str) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a numeric (M, {width}) array, could not convert ({exc})") from None
    if arr.ndim == 1 and arr.shape[0] == width:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != width or arr.shape[0] == 0:
        raise ValueError(f"{name}: expected shape (M, {width}) with M >= 1, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ValueError(f"{name}: non-finite coefficient in row {bad}: {arr[bad].tolist()}")
    return arr


def _angles(n: int) -> np.ndarray:
    """``theta_k = 2 pi (k-1) / n``, k = 1..n, (n,)."""
    return 2.0 * np.pi * np.arange(n) / n


def quadratic_form_on_circle(coeffs: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``e = a20 cos^2 + a11 cos sin + a02 sin^2`` at the angles `theta`, (M, n).

    Parameters
    ----------
    coeffs : (M, 3) float ndarray
        ``(a20, a11, a02)`` per row.
    theta : (n,) float ndarray
    """
    c, s = np.cos(theta), np.sin(theta)
    return coeffs[:, 0:1] * (c * c) + coeffs[:, 1:2] * (c * s) + coeffs[:, 2:3] * (s * s)


def cubic_form_on_circle(cubic: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``c = a30 cos^3 + a21 cos^2 sin + a12 cos sin^2 + a03 sin^3``, (M, n).

    Parameters
    ----------
    cubic : (M, 4) float ndarray
        ``(a30, a21, a12, a03)`` per row.
    theta : (n,) float ndarray
    """
    c, s = np.cos(theta), np.sin(theta)
    return (
        cubic[:, 0:1] * (c * c * c)
        + cubic[:, 1:2] * (c * c * s)
        + cubic[:, 2:3] * (c * s * s)
        + cubic[:, 3:4] * (s * s * s)
    )


def _quadratic_radius(e: np.ndarray, eta2: np.ndarray) -> np.ndarray:
    """Stable root of ``l^2 + e^2 l^4 = eta^2`` (eq:lk, rationalised), l >= 0."""
    return np.sqrt(2.0 * eta2 / (1.0 + np.sqrt(1.0 + 4.0 * (e * e) * eta2)))


def _cubic_radius(e, c, eta, l0, max_iter: int = 60):
    """Solve ``phi(l) = l sqrt(1 + (e l + c l^2)^2) - eta = 0`` per ray.

    ``|p(l)| = l sqrt(1 + s^2)`` with ``s = f(l u) / l = e l + c l^2``; ``phi(0) = -eta < 0``
    and ``phi(eta) >= 0``, so ``[0, eta]`` brackets a root.  Newton steps that leave the
    current bracket (or meet ``phi' <= 0``) are replaced by bisection; the bracket shrinks
    on every iteration, so the iteration cannot diverge.  For ``eta`` small compared with
    ``1 / |a|`` the root is unique and Newton converges quadratically from ``l0``.
    """
    lo = np.zeros_like(l0)
    hi = np.broadcast_to(eta, l0.shape).astype(np.float64, copy=True)
    eta_b = np.broadcast_to(eta, l0.shape)
    x = np.clip(l0, lo, hi)
    for _ in range(max_iter):
        s = e * x + c * x * x
        root = np.sqrt(1.0 + s * s)
        phi = x * root - eta_b
        dphi = root + x * s * (e + 2.0 * c * x) / root
        neg = phi < 0.0
        lo = np.where(neg, x, lo)
        hi = np.where(neg, hi, x)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = phi / dphi
        newton = x - step
        ok = (dphi > 0.0) & (newton > lo) & (newton < hi)
        x_new = np.where(ok, newton, 0.5 * (lo + hi))
        done = np.abs(x_new - x) <= 4.0 * np.finfo(np.float64).eps * np.abs(x_new)
        x = x_new
        if done.all():
            break
    return x


def regular_rings(coeffs, n: int, l1, cubic=None) -> np.ndarray:
    """One-rings of the paper's regular vertex (Section 7) on ``z = f(x, y)``.

    Parameters
    ----------
    coeffs : (M, 3) float array_like
        ``(a20, a11, a02)`` of ``f = a20 x^2 + a11 x y + a02 y^2``; a single
        ``(3,)`` vector is accepted as ``M = 1``.
    n : int
        Valence, ``3 <= n <=`` :data:`MAX_VALENCE` (64).
    l1 : float or (M,) float array_like
        ``l_1 > 0``, the projected length of the first edge.
    cubic : (M, 4) float array_like, optional
        ``(a30, a21, a12, a03)``: adds ``a30 x^3 + a21 x^2 y + a12 x y^2 + a03 y^3``
        to ``f``.  ``None`` (default) is the paper's pure quadratic patch.

    Returns
    -------
    rings : (M, n, 3) float ndarray
        ``rings[m, k-1] = p_k - p_0 = (l_k cos theta_k, l_k sin theta_k, f(q_k))``,
        ``theta_k = 2 pi (k-1)/n`` (counter-clockwise seen from +z), with
        ``l_1 = l1`` and ``|p_k| = |p_1| = eta`` for every ``k`` (eq:lk, in its
        stable rationalised form; Newton on each ray with cubic terms).  The
        centre ``p_0`` is the origin (an interior, regular vertex).

    Raises
    ------
    ValueError
        ``n < 3``, ``n >`` :data:`MAX_VALENCE` or not an integer, ``l1 <= 0`` or non-finite, wrongly shaped or
        non-finite `coeffs` / `cubic`.

    Notes
    -----
    ``eta = l1 sqrt(1 + (e_1 l1 + c_1 l1^2)^2)`` where ``e_1 = a20``, ``c_1 = a30``
    are the quadratic and cubic forms in the direction ``theta_1 = 0``; it is
    ``np.linalg.norm(rings[:, 0], axis=-1)``.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise ValueError(f"n: the valence must be an integer, got {type(n).__name__} {n!r}")
    n = int(n)
    if n < 3:
        raise ValueError(f"n: the valence must be >= 3, got {n}")
    if n > MAX_VALENCE:
        raise ValueError(f"n: the valence must be <= MAX_VALENCE = {MAX_VALENCE} (a bound on memory), got {n}")
    a = _as_coeff_array(coeffs, 3, "coeffs")
    m = a.shape[0]
    try:
        l1a = np.asarray(l1, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"l1: expected a positive number or an (M,) array, got {l1!r:.60}") from None
    if l1a.ndim == 0:
        l1a = np.full(m, float(l1a))
    if l1a.shape != (m,):
        raise ValueError(f"l1: expected a scalar or shape ({m},), got shape {l1a.shape}")
    if not (np.isfinite(l1a).all() and (l1a > 0.0).all()):
        bad = l1a[~(np.isfinite(l1a) & (l1a > 0.0))][0]
        raise ValueError(f"l1: must be finite and > 0, got {bad!r}")
    c3 = None
    if cubic is not None:
        c3 = _as_coeff_array(cubic, 4, "cubic")
        if c3.shape[0] != m:
            raise ValueError(f"cubic: expected {m} rows (one per coefficient vector), got shape {c3.shape}")

    theta = _angles(n)
    e = quadratic_form_on_circle(a, theta)  # (M, n)
    l1c = l1a[:, None]
    if c3 is None:
        eta2 = l1c * l1c * (1.0 + (e[:, :1] * l1c) ** 2)  # eta^2 = l1^2 + e_1^2 l1^4
        lk = _quadratic_radius(e, eta2)
    else:
        c = cubic_form_on_circle(c3, theta)
        s1 = e[:, :1] * l1c + c[:, :1] * l1c * l1c
        eta = l1c * np.sqrt(1.0 + s1 * s1)
        l0 = _quadratic_radius(e, eta * eta)
        lk = _cubic_radius(e, c, eta, l0)
    lk[:, 0] = l1a  # l_1 is given exactly
    x = lk * np.cos(theta)
    y = lk * np.sin(theta)
    z = lk * lk * e
    if c3 is not None:
        z = z + lk * lk * lk * c
    return np.stack([x, y, z], axis=-1)


#: Default number of rings of :func:`regular_patch`: one more than libigl's quadric-fit radius (5 rings), and far
#: more than a normal-based estimator needs (2 rings: the one-ring's vertex normals need their own one-rings).
DEFAULT_PATCH_RINGS = 6


def patch_height(coeffs, cubic=None):
    """``height(x, y)`` of ``z = a20 x^2 + a11 x y + a02 y^2`` (+ the cubic terms), row ``m`` for patch ``m``.

    Parameters
    ----------
    coeffs : (M, 3) float array_like
    cubic : (M, 4) float array_like, optional

    Returns
    -------
    callable
        ``height(x, y)`` on ``(M, P)`` float arrays, returning ``(M, P)``.
    """
    a = _as_coeff_array(coeffs, 3, "coeffs")
    c3 = None if cubic is None else _as_coeff_array(cubic, 4, "cubic")

    def height(x, y):
        z = a[:, 0:1] * (x * x) + a[:, 1:2] * (x * y) + a[:, 2:3] * (y * y)
        if c3 is not None:
            z = z + (c3[:, 0:1] * (x * x * x) + c3[:, 1:2] * (x * x * y)
                     + c3[:, 2:3] * (x * y * y) + c3[:, 3:4] * (y * y * y))
        return z

    return height


def regular_patch(coeffs, n: int, l1, rings: int = DEFAULT_PATCH_RINGS, cubic=None, *, separate: bool = False):
    """A ``k``-ring patch around the paper's regular vertex: its one-ring is exactly :func:`regular_rings`.

    What a mesh-level scheme (``f(V, F) -> (nV,)``) needs at the paper's
    regular vertex: the centre's one-ring bit for bit that of
    :func:`regular_rings` (``p_1`` first, counter-clockwise about ``+z``), and
    ``k - 1`` more rings on the same surface ``z = f(x, y)``, so that the
    neighbours are interior vertices with complete rings of their own (on a
    lone fan, :func:`curvature.fan_mesh`, every neighbour is a boundary vertex).

    Construction (:mod:`curvature._patch`): ``n = 6``, the triangular lattice of
    basis ``l1 (1, 0)``, ``l1 (1/2, sqrt 3 / 2)``; ``n = 4``, the 4-8 lattice of
    basis ``l1 (1, 0)``, ``l1 (0, 1)``; every other valence, polar rings (ring
    ``j`` has ``n j`` vertices at radius ``j l1``).  Every vertex but the
    one-ring (whose radii ``l_k`` are those of eq:lk) is at its lattice or
    polar position, lifted onto ``z = f(x, y)``.

    Parameters
    ----------
    coeffs, n, l1, cubic
        As in :func:`regular_rings` (``l1`` a scalar or ``(M,)``).
    rings : int
        ``k``, the number of rings around the centre (default
        :data:`DEFAULT_PATCH_RINGS`), ``1 <= k <= 32``; ``k = 1`` is the lone fan.
    separate : bool
        Translate the ``M`` patches apart on a grid (for estimators that search
        space, such as trimesh's balls); the centre's ring offsets are then
        rounded to the grid offset's ulp.  Default False: every patch at the
        origin, the one-ring bit-exact.

    Returns
    -------
    V : (M P, 3) float64 ndarray
        Patch ``m`` is vertices ``m P .. m P + P - 1``; its centre ``m P`` is the
        origin (unless `separate`), its one-ring vertices ``m P + 1 .. m P + n``
        are ``regular_rings(...)[m]``.
    F : (M T, 3) int64 ndarray
        Counter-clockwise about ``+z``.
    centres : (M,) int64 ndarray
        The centres' vertex indices ``m P``.  At a centre, the one-ring of
        :func:`curvature.one_rings` starts at ``p_1`` (the neighbour of smallest
        index) and is the ring above, so every ring-level scheme (G5 included)
        gives there through :func:`curvature.vertex_curvature` the same bits as
        :func:`curvature.ring_curvature` on :func:`regular_rings`.

    Raises
    ------
    ValueError
        As :func:`regular_rings`, and for `rings` outside ``[1, 32]``.

    Examples
    --------
    >>> import curvature
    >>> V, F, c = curvature.sampling.regular_patch([[1.0, 0.3, 2.0]], n=6, l1=1e-3, rings=6)
    >>> V.shape, F.shape, c.tolist()
    ((127, 3), (216, 3), [0])
    """
    one_ring = regular_rings(coeffs, n, l1, cubic=cubic)
    m = one_ring.shape[0]
    l1a = np.broadcast_to(np.asarray(l1, dtype=np.float64), (m,))
    height = patch_height(coeffs, cubic)
    if n == 6:
        basis = l1a[:, None, None] * np.array([[1.0, 0.0], [0.5, np.sqrt(3.0) / 2.0]])
        return lattice_patch(basis, height, valence=6, rings=rings, one_ring=one_ring, separate=separate)
    if n == 4:
        basis = l1a[:, None, None] * np.eye(2)
        return lattice_patch(basis, height, valence=4, rings=rings, one_ring=one_ring, separate=separate)
    return polar_patch(one_ring, height, l1a, rings=rings, separate=separate)


def patch_curvature(coeffs) -> dict:
    """Exact curvatures at the origin of ``z = f(x, y)``.

    Parameters
    ----------
    coeffs : (M, 3) float array_like
        ``(a20, a11, a02)``; cubic terms, if any, do not change the values at
        the origin (the gradient vanishes there, so only the Hessian
        ``[[2 a20, a11], [a11, 2 a02]]`` matters).

    Returns
    -------
    dict of str to (M,) float ndarray
        ``"K"``: Gaussian curvature ``4 a20 a02 - a11^2``;
        ``"H"``: mean curvature ``a20 + a02`` (signed, unit normal ``+z``: ``H > 0``
        where the patch bends towards ``+z``);
        ``"k_min"``, ``"k_max"``: principal curvatures ``H -/+ sqrt((a20 - a02)^2 + a11^2)``
        with the same orientation (``k_min <= k_max``).

    Notes
    -----
    The discrete ``H1`` of eq:dism is a norm, hence unsigned: compare it with
    ``|H|``.  Orientation-free comparisons of principal curvatures should use
    ``k_M^2 + k_m^2`` or ``(k_M - k_m)^2``.
    """
    a = _as_coeff_array(coeffs, 3, "coeffs")
    a20, a11, a02 = a[:, 0], a[:, 1], a[:, 2]
    h = a20 + a02
    r = np.hypot(a20 - a02, a11)
    return {"K": 4.0 * a20 * a02 - a11 * a11, "H": h, "k_min": h - r, "k_max": h + r}


def ring_truth(coeffs) -> dict:
    """Exact curvatures at the centre of :func:`regular_rings`, in the library's sign convention.

    The rings run counter-clockwise about ``+z``, so their oriented normal is
    ``+z``; the library's signed curvatures are positive where the surface bends
    *away* from the oriented normal (``Delta x = -2 H N``: positive on an
    outward-oriented sphere).  This is the input of :meth:`curvature.Scheme.truth`.

    Parameters
    ----------
    coeffs : (M, 3) float array_like
        ``(a20, a11, a02)``.

    Returns
    -------
    dict of str to (M,) float ndarray
        ``"K"`` (``4 a20 a02 - a11^2``), ``"H"`` (``-(a20 + a02)``), ``"k_min" <= "k_max"``.
    """
    pc = patch_curvature(coeffs)
    return {"K": pc["K"], "H": -pc["H"], "k_min": -pc["k_max"], "k_max": -pc["k_min"]}


def borrelli_coefficients(n):
    r"""Borrelli et al.'s coefficients ``A'(n)``, ``B'(n)`` per unit ``eta^2`` (proof of Theorem 5.2).

    At a regular vertex of valence ``n`` (Definition 2.1; ``theta = 2 pi / n``),
    Theorem 3 of Borrelli, Cazals and Morvan (the paper's reference [angular]),
    quoted in the proof of Theorem 5.2 (th:disg), expands the angular defect as

    .. math:: 2\pi - \sum_i \gamma_i = A' G + B' (k_M^2 + k_m^2) + o(\eta^2),

    .. math:: A' = \frac{2n - n\cos 2\theta - n\cos\theta}{16\sin\theta}\eta^2,\qquad
              B' = \frac{n + \frac n2\cos 2\theta - \frac{3n}2\cos\theta}{16\sin\theta}\eta^2,

    and ``S_p' = A' + 2B' = n (1 - cos theta) / (4 sin theta) eta^2`` is the
    leading term of G5's ``S_p``.  ``A' - 2B' = 0`` exactly at ``n = 3`` (G5's
    denominator ``2A' - S_p'`` vanishes there) and ``B' = 0`` at ``n = 6``.

    Parameters
    ----------
    n : int or int array_like
        Valence(s), every entry an integer ``>= 3``.

    Returns
    -------
    a, b : float64 ndarray, shaped like `n` (0-d for a scalar)
        ``A'(n) / eta^2`` and ``B'(n) / eta^2``.

    Raises
    ------
    ValueError
        If `n` is not numeric, or an entry is not an integer ``>= 3``.

    Notes
    -----
    ``n = 4`` is excluded from Borrelli's expansion: at valence 4 the defect
    also depends on the principal directions (Section 6), so
    ``A' G + B' (k_M^2 + k_m^2)`` is *not* its leading term there.  The closed
    forms are still evaluated at ``n = 4`` (``A' = 3/4``, ``B' = 1/8``,
    ``S_p' = A' + 2B' = 1`` still holds), but the ``A`` of G5 does not tend to
    ``3/4 eta^2`` at ``n = 4``: summed from its definition with
    ``gamma_i = theta`` it tends to ``eta^2 = S_p'`` (because
    ``sum_i cos 2phi_i cos 2phi_{i+1} = -n``, not ``(n/2) cos 2theta``).
    """
    try:
        nn = np.asarray(n, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"n: expected an integer valence or an array of them, got {n!r:.60}") from None
    bad = ~(np.isfinite(nn) & (nn == np.round(nn)) & (nn >= 3))
    if bad.any():
        raise ValueError(f"n: every valence must be an integer >= 3, got {nn[bad].ravel()[0]!r}")
    t = 2.0 * np.pi / nn
    s = 16.0 * np.sin(t)
    a = (2.0 * nn - nn * np.cos(2.0 * t) - nn * np.cos(t)) / s
    b = (nn + 0.5 * nn * np.cos(2.0 * t) - 1.5 * nn * np.cos(t)) / s
    return a, b


def borrelli_valence4(coeffs, axis_angle=0.0) -> np.ndarray:
    r"""Limit of ``defect / S_p`` at a regular valence-4 vertex (Borrelli, Cazals and Morvan 2003).

    At ``n = 4`` the expansion of :func:`borrelli_coefficients` does not hold: the
    defect depends on how the ring sits against the principal directions.  For a
    regular valence-4 ring whose directions are ``axis_angle + k pi / 2``
    (``S_p' = eta^2``),

    .. math:: \frac{2\pi - \sum_i \gamma_i}{S_p} \to K + \frac{(k_1 - k_2)^2}{4}\sin^2 2\psi,

    ``psi`` the angle between the ring's axes and the principal directions.  It
    equals ``K`` only for rings aligned with the principal directions (``psi = 0``
    or ``pi / 2``); at 45 degrees it is ``H^2``.  With ``f = a20 x^2 + a11 x y + a02 y^2``,
    ``(k_1 - k_2)^2 / 4 = (a20 - a02)^2 + a11^2`` and ``tan 2 phi = a11 / (a20 - a02)`` for
    a principal direction ``phi``, so the correction is
    ``(a11 cos 2 alpha - (a20 - a02) sin 2 alpha)^2`` (``alpha = axis_angle``): ``a11^2`` for
    the axis-aligned ring of Section 7, which the mesh cannot see (Section 6).

    Parameters
    ----------
    coeffs : (M, 3) float array_like
        ``(a20, a11, a02)`` (a single ``(3,)`` vector is ``M = 1``).
    axis_angle : float or (M,) float array_like
        Direction of the first ring neighbour from the x axis, radians.

    Returns
    -------
    (M,) float ndarray
        The pointwise limit of G2 (= G3 = G4 = G4_mixed = G5 at ``n = 4``) as ``eta -> 0``.
    """
    a = _as_coeff_array(coeffs, 3, "coeffs")
    a20, a11, a02 = a[:, 0], a[:, 1], a[:, 2]
    two_alpha = 2.0 * np.asarray(axis_angle, dtype=np.float64)
    k = 4.0 * a20 * a02 - a11 * a11
    return k + (a11 * np.cos(two_alpha) - (a20 - a02) * np.sin(two_alpha)) ** 2
