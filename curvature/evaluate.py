"""Evaluating schemes on batches of one-rings: :func:`ring_curvature`, :func:`ring_status` and the block runner.

Rings are evaluated in blocks of :data:`CHUNK` (the built-in kernels of :mod:`curvature.kernels` over one
:class:`curvature.rings.RingGeometry` per block, on threads; registered functions serially after them), tiny and
huge rings rescaled by an exact power of two and scaled back with each scheme's ``scale_power``.  Mesh-level
schemes run on the fan mesh of a batch (:func:`fan_mesh`).  A registered function is always called on read-only
copies of its input and what it returns is checked (:func:`call_scheme`).

Importing this module registers the built-ins (:data:`curvature.kernels.BUILTINS`) in the registry
(:mod:`curvature._registry`), each with ``func = lambda rings: ring_curvature(rings, name)``;
:mod:`curvature.schemes` imports it, so every way to the registry has them.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _jit
from ._registry import SchemeError, register_builtin, resolve_schemes
from ._rings_jit import CompiledRings
from ._threads import run_blocks
from ._validate import as_n_threads, as_rings
from .kernels import BUILTINS
from .rings import DEGENERACY, RingGeometry, RingStatus

__all__ = ["ring_curvature", "ring_status", "fan_mesh", "call_scheme", "readonly_inputs",
           "FAN_WARNING", "CHUNK"]

#: Chunk length (rings) of the blocked evaluation; keeps temporaries in cache.  Also the unit in which tiny and
#: huge rings are rescaled (:func:`_evaluate`), on both paths.
CHUNK = 8192
#: Block length (rings) of the compiled path (:mod:`curvature._rings_jit`): a multiple of :data:`CHUNK`, long
#: enough that the per-block numpy work on ``(M,)`` arrays (the kernels, masks) costs little per ring.
JIT_BLOCK = 8 * CHUNK
_BOUNDS = {b.name: b.bound for b in BUILTINS if b.bound is not None}

#: ``max eta_i^2`` of a ring within this range: no intermediate (at most
#: ``|e|^4``, at least ``|e|^-4``) can overflow or underflow, so the ring is
#: evaluated as it is.
_SAFE_ETA2 = (2.0**-400, 2.0**400)


def _exponents(rings: np.ndarray) -> np.ndarray:
    """Per-ring binary exponent ``k`` with ``max |coordinate| = f 2**k``, ``0.5 <= f < 1``.

    Scaling a ring by ``2**-k`` is exact and brings its coordinates to
    ``[0.5, 1)``, so no intermediate (``|e|^4`` in the cross product, say)
    overflows or underflows, whatever the ring's size; the values are scaled
    back exactly.  Non-finite rings get 0.
    """
    mag = np.abs(rings).max(axis=(1, 2))
    return np.frexp(np.where(np.isfinite(mag), mag, 0.0))[1]


#: The one warning per process about mesh-level schemes on lone fans (:func:`ring_curvature`).
FAN_WARNING = ("a mesh-level scheme evaluated on one-rings runs on lone fans (curvature.fan_mesh), whose "
               "neighbours are all boundary vertices: its centre values are not the surface's (a normal-based "
               "estimator gives K/4 at a regular valence-6 vertex); evaluate it on "
               "curvature.sampling.regular_patch instead")
_fan_warned = False


def _warn_fans(rec) -> None:
    """Warn once per process (:data:`FAN_WARNING`) that `rec` is being evaluated on lone fans."""
    global _fan_warned
    if not _fan_warned:
        _fan_warned = True
        warnings.warn(f"{rec.where}: {FAN_WARNING}", UserWarning, stacklevel=5)


def fan_mesh(rings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A batch of one-rings as one disjoint mesh of fans: all that a one-ring alone can give a mesh-level scheme.

    Every neighbour of a fan's centre is a boundary vertex (one face each side at most, no ring of its own), so a
    mesh-level scheme that looks beyond the centre's faces (vertex normals, quadric fits over several rings, balls)
    sees a truncated surface.  :func:`ring_curvature` uses it for mesh-level schemes (and warns once);
    the harness never does: it evaluates them on :func:`curvature.sampling.regular_patch` and the other patch
    builders, whose centres have the same one-ring and ``k`` complete rings around it.

    Parameters
    ----------
    rings : (M, n, 3) float ndarray

    Returns
    -------
    V : (M (n + 1), 3) float64 ndarray
        Fan ``m`` is vertices ``m (n + 1)`` (its centre, at the origin) to
        ``m (n + 1) + n`` (its ring, in order).
    F : (M n, 3) int64 ndarray
        Triangles ``(centre, p_i, p_{i+1})``, oriented like the ring.
    """
    m, n, _ = rings.shape
    v = np.zeros((m, n + 1, 3))
    v[:, 1:] = rings
    base = (np.arange(m) * (n + 1))[:, None]
    i = np.arange(n)
    f = np.stack([np.broadcast_to(base, (m, n)), base + 1 + i, base + 1 + (i + 1) % n], axis=-1)
    return v.reshape(-1, 3), f.reshape(-1, 3).astype(np.int64)


def readonly_inputs(args: tuple, fresh: bool = False) -> tuple:
    """The arrays of `args` as read-only arrays of their own, for a registered scheme function.

    A plugin that writes into its input (``V *= 3``, ``rings[...] = 0``) then
    raises inside itself (``ValueError: assignment destination is read-only``),
    which is reported as its error; neither the caller's arrays nor what later
    schemes see can change.  Each array is copied (a view, even read-only,
    could be made writable again), unless `fresh` (arrays made for this call
    only, such as a fan mesh).
    """
    out = []
    for a in args:
        if isinstance(a, np.ndarray):
            a = a if fresh else a.copy()
            a.flags.writeable = False
        out.append(a)
    return tuple(out)


def call_scheme(rec, args: tuple, size: int, *, fresh: bool = False) -> np.ndarray:
    """Call a registered (non-built-in) scheme function on read-only inputs and check what it returns.

    Parameters
    ----------
    rec : Scheme
    args : tuple of ndarray
        ``(rings,)`` or ``(V, F)``; passed as read-only copies (:func:`readonly_inputs`; `fresh`: not copied).
    size : int
        The expected length of the result.

    Raises
    ------
    SchemeError
        If it raises (a write into its read-only input included), or returns
        anything but a real ``(size,)`` float array; one line naming the
        scheme and its module.
    """
    args = readonly_inputs(args, fresh)
    try:
        out = rec.func(*args)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - a plugin may fail in any way (exit, GeneratorExit): one line
        msg = str(exc).splitlines()[0] if str(exc) else ""
        raise SchemeError(f"{rec.where} raised {type(exc).__name__}: {msg:.200}") from None
    if isinstance(out, np.ma.MaskedArray):  # masked entries are undefined values, not their hidden data
        out = out.astype(np.float64).filled(np.nan) if np.issubdtype(out.dtype, np.floating) else out
    arr = np.asarray(out) if isinstance(out, np.ndarray) or np.isscalar(out) or isinstance(out, (list, tuple)) else out
    if not isinstance(arr, np.ndarray):
        raise SchemeError(f"{rec.where} returned {type(out).__name__}; expected a ({size},) float array")
    if not np.issubdtype(arr.dtype, np.floating):
        raise SchemeError(f"{rec.where} returned dtype {arr.dtype}; expected a ({size},) float array")
    if arr.shape != (size,):
        raise SchemeError(f"{rec.where} returned shape {arr.shape}; expected ({size},)")
    # a view of its read-only input (`return rings[:, 0, 0]`) must not reach the caller read-only
    return arr.astype(np.float64, copy=not arr.flags.writeable)


def _geometry(rings: np.ndarray, compiled: bool):
    """The per-ring quantities of a block, its scaling exponents (None: not scaled) and its status codes.

    If some ring's ``max eta_i^2`` is outside :data:`_SAFE_ETA2` (tiny, huge or non-finite), every ring of the
    block is scaled exactly to ``[0.5, 1)`` (:func:`_exponents`); in the safe range the scaled and unscaled
    evaluations are bit-identical.  `compiled`: by :class:`curvature._rings_jit.CompiledRings` (the same numbers,
    the scaling decided per :data:`CHUNK` rings from the block's start, as here), else by
    :class:`RingGeometry`.
    """
    if compiled:
        g = CompiledRings(rings, CHUNK, _SAFE_ETA2)
        return g, g.exponent, g.status
    g = RingGeometry(rings)
    k = None
    with np.errstate(all="ignore"):
        big = g._eta2.max(axis=0)  # max eta_i^2 per ring
    if not ((big > _SAFE_ETA2[0]) & (big < _SAFE_ETA2[1])).all():
        k = _exponents(rings)
        g = RingGeometry(rings, _exponent=k)
    with np.errstate(all="ignore"):
        status = g.status
        if k is not None:  # a ring whose every coordinate is subnormal has lost its digits: SCALE_RANGE
            mag = np.abs(rings).max(axis=(1, 2))
            sub = (mag > 0.0) & (mag < np.finfo(np.float64).tiny)
            if sub.any():
                status = np.where(sub, np.uint16(RingStatus.SCALE_RANGE), status).astype(np.uint16)
    return g, k, status


def _store(out: dict, name: str, val: np.ndarray, mask: np.ndarray | None) -> None:
    """``out[name] = val`` with NaN where `mask` (None: nowhere); into the array ``out[name]`` if it holds one."""
    dst = out.get(name)
    if dst is None:
        out[name] = val if mask is None else np.where(mask, np.nan, val)
    else:
        np.copyto(dst, val)
        if mask is not None:
            dst[mask] = np.nan


def _evaluate(rings: np.ndarray, recs: list, plugins: bool = True, bounds: dict | None = None,
              compiled: bool = False, dest: dict | None = None) -> tuple[dict, np.ndarray]:
    """Every scheme of `recs` on one block of rings; NaN where the ring or the scheme's denominator is degenerate.

    With ``plugins=False`` only the built-ins are evaluated (the others are
    called serially by :func:`_blocked`, never from worker threads).  With a
    dict `bounds`, each scheme's rounding bound (:attr:`curvature.kernels.Builtin.bound`; NaN where none
    is derived) is put there under its name.  A value that is ``+-inf`` where
    the scheme is defined sets :attr:`RingStatus.OVERFLOW`.  `compiled`: the per-ring quantities by the compiled
    path (:func:`_geometry`).  `dest`: arrays (by scheme name, and in `bounds`) to write the values into, returned
    as the values.
    """
    g, k, status = _geometry(rings, compiled)
    out: dict[str, np.ndarray] = {} if dest is None else dest
    cache: dict[str, np.ndarray] = {}
    masks: dict[int, np.ndarray | None] = {}  # by the status bits that make a scheme NaN: where, None if nowhere
    with np.errstate(all="ignore"):
        for rec in recs:
            if rec.kernel is not None:
                val = rec.kernel(g, cache)
            elif not plugins:
                continue
            else:
                x = rings if k is None else np.ldexp(rings, -k[:, None, None])
                if rec.level == "ring":  # a read-only copy: the caller's array and later schemes are safe
                    val = call_scheme(rec, (x,), x.shape[0])
                else:
                    _warn_fans(rec)
                    v, f = fan_mesh(x)
                    val = call_scheme(rec, (v, f), v.shape[0], fresh=True)[:: x.shape[1] + 1]
            bnd = None
            if bounds is not None:
                fb = _BOUNDS.get(rec.name) if rec.kernel is not None else None
                bnd = fb(g, cache) if fb is not None else np.full(val.shape, np.nan)
            if k is not None and rec.scale_power:  # undo the exact per-ring scaling by 2**-k
                val = np.ldexp(val, rec.scale_power * k)
                bnd = None if bnd is None else np.ldexp(bnd, rec.scale_power * k)
            bits = int(DEGENERACY) | rec.denominators  # never OVERFLOW: the masks stay valid as it is set
            if bits not in masks:
                mask = (status & bits) != 0
                masks[bits] = mask if mask.any() else None
            mask = masks[bits]
            inf = np.isinf(val)
            if inf.any():
                over = inf if mask is None else inf & ~mask
                status = status | (over * np.uint16(RingStatus.OVERFLOW))
            _store(out, rec.name, val, mask)
            if bnd is not None:
                _store(bounds, rec.name, bnd, mask)
    return out, status


def _blocks(m: int, size: int = CHUNK):
    return range(0, m, size)


def _blocked(rings: np.ndarray, recs: list, n_threads: int | None, bounds: dict | None = None,
             compiled: bool = False):
    """Evaluate block by block: the built-ins on threads over blocks, the other schemes serially after them.

    `compiled`: the per-ring quantities by the compiled path, in blocks of :data:`JIT_BLOCK` rings (a multiple
    of :data:`CHUNK`, so that rings are rescaled in the same blocks as on the numpy path).
    """
    m = rings.shape[0]
    size = JIT_BLOCK if compiled else CHUNK
    if m <= CHUNK:
        return _evaluate(rings, recs, bounds=bounds, compiled=compiled)
    values = {r.name: np.empty(m) for r in recs}
    if bounds is not None:
        bounds.update({r.name: np.empty(m) for r in recs})
    status = np.zeros(m, dtype=np.uint16)

    def run(start: int, part: list, plugins: bool, size: int = CHUNK) -> None:
        stop = min(start + size, m)
        bnd = None if bounds is None else {r.name: bounds[r.name][start:stop] for r in part}
        _, code = _evaluate(rings[start:stop], part, plugins=plugins, bounds=bnd, compiled=compiled,
                            dest={r.name: values[r.name][start:stop] for r in part})
        status[start:stop] |= code  # the plugins' pass adds its OVERFLOW flags to the built-ins'

    run_blocks(run, [(s, recs, False, size) for s in _blocks(m, size)], n_threads)  # the built-ins, threaded
    plugins = [r for r in recs if r.kernel is None]
    for s in _blocks(m) if plugins else ():  # registered functions: serially, never from worker threads
        run(s, plugins, True)
    return values, status


def _compiled(m: int, jit_size) -> bool:
    """Whether a call on `m` rings, part of a computation of `jit_size` items (None: `m`), takes the compiled path."""
    if jit_size is not None and (isinstance(jit_size, bool) or not isinstance(jit_size, (int, np.integer))
                                 or jit_size < 0):
        raise ValueError(f"jit_size: expected None or a non-negative integer, got {jit_size!r:.80}")
    return _jit.enabled(m if jit_size is None else int(jit_size))


def ring_curvature(rings, scheme, *, n_threads: int | None = None, return_status: bool = False,
                   return_bound: bool = False, jit_size: int | None = None):
    """Discrete curvature of a batch of one-rings by one or several schemes.

    Parameters
    ----------
    rings : (M, n, 3) float array_like
        ``rings[m, i] = p_i - p``: the ``n >= 3`` neighbours of centre ``p`` of
        ring ``m``, relative to ``p``, in cyclic order (either orientation).
        ``rings[:, 0]`` is the paper's ``p_1``.  The fan must wind once around
        ``p``; a ring that winds twice is not detected (its defect is near
        ``-2 pi``).
    scheme : str, Scheme, or sequence of them
        A registered name (:func:`curvature.list_schemes`; the built-ins are
        :data:`curvature.SCHEMES`), ``package.module:function``, or several.
        Registered ring-level schemes get the rescaled ring (tiny and huge rings
        are scaled by an exact power of two and the values scaled back by the
        scheme's ``scale_power``); mesh-level schemes run on the fan mesh of the
        batch (:func:`fan_mesh`) and give the centres' values, with one warning
        per process: on a lone fan every neighbour is a boundary vertex, so the
        value is not the surface's (evaluate them on
        :func:`curvature.sampling.regular_patch` instead).  Built-in
        pointwise schemes:

        ``"G1"``  eq:k1, ``3 (2 pi - sum gamma_i) / A(p)``.
        ``"G2"``  eq:k2, defect over the module ``S_p``.
        ``"G3"``  eq:k3, defect over ``sum area / 2 - sum cot(gamma_i) d_i^2 / 8``
        (identical to G2; see the module docstring).
        ``"G4"``  defect over the circumcentric (pure) Voronoi area, the
        remark after Theorem 4.1 (identical to G2).
        ``"G4_mixed"`` defect over the mixed Voronoi area of Meyer et al. 2003
        (libigl's Voronoi mass matrix); equals G4 when no angle is obtuse.
        ``"G5"``  Section 5, ``(defect - 2 (S_p - A) H1^2) / (2A - S_p)`` with
        ``phi_i = gamma_1 + ... + gamma_i``.  **The only scheme that depends on
        which neighbour comes first**: ``A`` measures the angles ``phi_i`` from
        ``p_1 = rings[:, 0]``.  At valence 3, ``2A - S_p -> 0`` (the paper's
        ``A' - 2B' = 0``), so G5 is ill-conditioned there.  ``phi_{n+1}`` is read as
        ``phi_n + gamma_1`` (the sum continued with ``gamma_{n+1} = gamma_1``).
        ``"G5_cyclic"`` the same with the cyclic reading ``phi_{n+1} = phi_1``
        (:attr:`RingGeometry.area_g5_cyclic`): equal to G5 where the defect is 0,
        ``O(eta^2)`` from it at regular vertices of valence >= 5, but its regular
        valence-3 limit on the sphere diverges like ``eta^-2``.  NaN where its own
        denominator is lost (``|2A - S_p| <= G5_RTOL |S_p|``; no status bit of its own).
        ``"H1"``  eq:dism, the unsigned cotangent mean curvature
        ``|sum_i (cot alpha_i + cot delta_i) e_i| / (4 S_p)``.
        ``"H1_signed"``: H1 with the sign of the mean curvature, positive on
        an outward-oriented sphere (the ring counter-clockwise about the
        outward normal).  ``"H_mixed"``: the same over the mixed area
        (Meyer et al.; libigl's cotmatrix / Voronoi mass matrix), signed.
        ``"k_min_signed"``, ``"k_max_signed"``: ``H1_signed -/+ sqrt(max(H1_signed^2 - G5, 0))``.
        ``"k_min"``, ``"k_max"``: ``H1 -/+ sqrt(H1^2 - G5)`` (remark after
        Theorem 5.2).  A negative discriminant (``G5 > H1^2``, impossible for a
        smooth surface, it comes from discretisation error) is clamped to 0, so
        both equal ``H1``.  Since ``H1 >= 0`` the pair is oriented so that the
        mean curvature is non-negative.
        ``"discriminant"``: ``H1^2 - G5`` before that clamp, so the rings
        where it bites (``< 0``) can be found.

        Integrated / auxiliary: ``"defect"`` (angular defect, radians),
        ``"area_voronoi"``, ``"area_mixed"`` (areas).
    n_threads : int, optional
        Threads over blocks of rings (numpy releases the GIL); default
        ``min(2, cpu_count)``.  Results do not depend on it.
    return_status : bool
        Also return the ``(M,)`` uint16 :class:`RingStatus` codes.
    return_bound : bool
        Also return each value's rounding bound (:attr:`curvature.kernels.Builtin.bound`): the absolute
        error rounding can have put in it, in the value's units; NaN where the
        value is NaN or no bound is derived (the mean and principal
        curvatures, G5, registered functions).  A value with ``|value| <=
        bound`` has no correct digit: at ``l1 = 1e-10`` G2 of a ring of
        ``z = x^2 + 0.3 xy + 2 y^2`` is exactly 0 with a bound of about 1e5,
        while a flat unit hexagon is 0 with a bound of about 1e-14.
    jit_size : int, optional
        The size of the whole computation this batch is part of, for the choice of the compiled path
        (:func:`curvature._jit.enabled`: numba, for at least ``curvature._jit.MIN_SIZE`` items); default
        ``M``.  A caller that evaluates a large mesh in small batches passes the mesh's vertex count, so
        that every batch takes the same path.  The values, statuses and bounds are the same on both paths,
        bit for bit.

    Returns
    -------
    values : (M,) float ndarray, or dict of str to (M,) float ndarray
        An array for a single name, a dict (in the order asked, keyed by the
        registered names) for a sequence.  Degenerate rings (see
        :func:`ring_status`) give NaN in every scheme; a ring whose scheme's
        denominator is not positive or ill-conditioned (``NONPOSITIVE_AREA``,
        ``NONPOSITIVE_MIXED_AREA``, ``G5_ILL_CONDITIONED``,
        ``AREA_ILL_CONDITIONED``) gives NaN in the schemes of that denominator
        only.  The other rings are unaffected.
    status : (M,) uint16 ndarray
        Only with ``return_status=True``.  Besides the ring's flags,
        ``OVERFLOW`` where a scheme asked for gave ``+-inf`` (beyond double
        precision) on a usable ring.
    bound : (M,) float ndarray, or dict of str to (M,) float ndarray
        Only with ``return_bound=True``, shaped like `values` (after `status`
        when both are asked).

    Raises
    ------
    ValueError
        If `rings` is not a non-empty numeric ``(M, n, 3)`` array with
        ``n >= 3``, or `n_threads` (`jit_size`) is not None or a positive (non-negative) integer.
    SchemeError
        (a ``ValueError``) for an unknown or unimportable scheme, or a
        registered function that raises or returns anything but ``(M,)``
        floats; one line naming the scheme and its module.

    Examples
    --------
    >>> import numpy as np, curvature
    >>> t = np.linspace(0, 2 * np.pi, 7)[:-1]
    >>> flat = np.stack([np.cos(t), np.sin(t), 0 * t], axis=-1)[None]
    >>> float(curvature.ring_curvature(flat, "G2")[0])
    0.0
    """
    recs, single = resolve_schemes(scheme)
    arr = as_rings(rings)
    bounds = {} if return_bound else None
    values, status = _blocked(arr, recs, as_n_threads(n_threads), bounds, _compiled(arr.shape[0], jit_size))

    def pick(d):
        return d[recs[0].name] if single else {r.name: d[r.name] for r in recs}

    result = (pick(values),) + ((status,) if return_status else ()) + ((pick(bounds),) if return_bound else ())
    return result if len(result) > 1 else result[0]


def ring_status(rings, *, jit_size: int | None = None) -> np.ndarray:
    """Per-ring degeneracy codes, the mask behind the NaNs of :func:`ring_curvature`.

    Parameters
    ----------
    rings : (M, n, 3) float array_like
        As for :func:`ring_curvature`.
    jit_size : int, optional
        As for :func:`ring_curvature`: the size of the whole computation, for the choice of the compiled path.

    Returns
    -------
    status : (M,) uint16 ndarray
        Bitwise OR of :class:`RingStatus` flags; 0 where the ring is usable.
        ``RingStatus.describe(code)`` turns a code into words.
    """
    arr = as_rings(rings)
    compiled = _compiled(arr.shape[0], jit_size)
    size = JIT_BLOCK if compiled else CHUNK
    with np.errstate(all="ignore"):
        blocks = (arr[s : s + size] for s in _blocks(arr.shape[0], size))
        return np.concatenate([_geometry(b, compiled)[2] for b in blocks])


def _builtin_function(name: str):
    """The public ``f(rings) -> (M,)`` of a built-in (what :attr:`Scheme.func` holds)."""

    def func(rings):
        return ring_curvature(rings, name)

    func.__name__ = func.__qualname__ = name
    func.__module__ = "curvature"
    func.__doc__ = f"``ring_curvature(rings, {name!r})``."
    return func


for _row in BUILTINS:
    register_builtin(_builtin_function(_row.name), name=_row.name, kernel=_row.kernel, estimates=_row.estimates,
                     signed=_row.signed, scale_power=_row.scale_power, start_dependent=_row.start_dependent,
                     label=_row.label, latex=_row.latex, reference=_row.reference, denominators=_row.denominators,
                     default=_row.default)
del _row
