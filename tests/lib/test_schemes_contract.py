"""Contract tests run over every registered scheme: built-ins, the example plugin and the peers.

Each scheme must honour what its registry record declares:

* output: a ``(M,)`` float64 array, one value per ring;
* ``scale_power``: ``value(s ring) = s^p value(ring)``, measured at ``s = 2^300`` and
  ``2^-300`` (the library evaluates such rings rescaled by an exact power of two and
  scales back with the declared power, so a wrong declaration gives wrong numbers);
* invariance under rigid motions; under reflections and reversal of the ring
  (which flip the orientation) signed mean curvatures change sign and the signed
  principal pair becomes ``(-k_max, -k_min)``;
* invariance under cyclic shifts of the ring, unless ``start_dependent``;
* NaN for degenerate rings (a zero edge, a non-finite coordinate).

The built-ins are checked further on random rings (hypothesis; the tables come from their records: the scale
power, the start dependence, the signedness): rigid motions of the whole configuration (applied to absolute
points, so the offsets are recomputed in floating point) and reflections; scaling, bit-exact for ``s = 2^k``;
reversal and cyclic shifts, unless ``start_dependent``.  G5 (and everything built on it: the principal pairs,
the discriminant, G5_cyclic) is start dependent: the paper's ``phi_i = gamma_1 + ... + gamma_i`` measure angles
from ``p_1``, so G5 changes on an irregular ring when the ring is shifted (documented in ``ring_curvature``).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import curvature
from curvature import RingGeometry, ring_curvature
from curvature._registry import _load_entry_points

pytest.importorskip("examples.quadric_fit")  # the example plugin registers quadric_K, quadric_H
try:  # the peers (an extra) register through the entry points
    _load_entry_points()
except curvature.SchemeError:
    pass

NAMES = curvature.list_schemes()
PAIR = {"k_min": "k_max", "k_max": "k_min"}
try:  # documented exceptions of the peers (curvature.peers.SPATIAL, ORIENTATION_DEPENDENT)
    from curvature.peers import ORIENTATION_DEPENDENT, SPATIAL
except ImportError:  # pragma: no cover
    ORIENTATION_DEPENDENT, SPATIAL = (), ()
_NAN_ON_FANS = ("trimesh_ball",) + tuple(SPATIAL)


def _rings(n: int, m: int = 6, seed: int = 0) -> np.ndarray:
    """Slightly irregular rings on random quadratic patches, all well-shaped (no obtuse fans, S_p > 0)."""
    rng = np.random.default_rng([n, seed])
    a = rng.uniform(-1, 1, (m, 3))
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.15, 0.15, (m, n))) / n
    r = rng.uniform(0.08, 0.12, (m, n))
    x, y = r * np.cos(t), r * np.sin(t)
    z = a[:, :1] * x * x + a[:, 1:2] * x * y + a[:, 2:] * y * y
    return np.stack([x, y, z], axis=-1)


def _scale(values: np.ndarray) -> float:
    return float(np.nanmax(np.abs(values))) + 1e-300


def _tol(rec) -> float:
    return 1e-10 if rec.builtin else 1e-6


def _eval(name, rings):
    return curvature.ring_curvature(rings, name)


_BASE: dict = {}


def _base(name, rings):
    """``_eval(name, rings)`` on the unmoved rings of the `rings` fixture, computed once per scheme (record) and ring
    set and shared, read-only, by the tests below that compare a transformed evaluation with it."""
    key = (name, curvature.get_scheme(name).func, rings.shape, rings.tobytes())
    if key not in _BASE:
        out = _eval(name, rings)
        out.flags.writeable = False
        _BASE[key] = out
    return _BASE[key]


@pytest.fixture(scope="module", params=[6, 7])
def rings(request):
    return _rings(request.param)


@pytest.mark.parametrize("name", NAMES)
def test_output_shape_and_dtype(name, rings):
    out = _base(name, rings)
    assert isinstance(out, np.ndarray) and out.shape == (rings.shape[0],) and out.dtype == np.float64
    rec = curvature.get_scheme(name)
    if rec.name.startswith(_NAN_ON_FANS):  # a ball reaching a lone fan's boundary, or spanning other fans: NaN
        assert np.isnan(out).all(), name
    elif rec.name not in ("quadric_K", "quadric_H") or rings.shape[1] >= 5:
        assert np.isfinite(out).all(), name


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("k", [300, -300, 7])
def test_declared_scale_power_is_the_measured_one(name, k, rings):
    rec = curvature.get_scheme(name)
    a = _base(name, rings)
    b = _eval(name, np.ldexp(rings, k))
    back = np.ldexp(b, -rec.scale_power * k)
    np.testing.assert_allclose(back, a, rtol=_tol(rec), atol=_tol(rec) * _scale(a), err_msg=name)


def _rotation(seed: int) -> np.ndarray:
    q = np.random.default_rng(seed).standard_normal((3, 3))
    Q, R = np.linalg.qr(q)
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def _flipped(name: str, rings_flipped: np.ndarray) -> np.ndarray:
    """What the scheme should give on an orientation-flipped ring, expressed through the flipped ring."""
    rec = curvature.get_scheme(name)
    if rec.signed and rec.estimates in ("H", "k_min", "k_max"):
        if rec.estimates == "H":
            return -_eval(name, rings_flipped)
        partner = [s for s in curvature.list_schemes(estimates=PAIR[rec.estimates])
                   if curvature.get_scheme(s).signed and s.replace(PAIR[rec.estimates], rec.estimates) == name]
        if not partner:
            pytest.skip(f"{name}: no registered partner {PAIR[rec.estimates]} scheme to compare with")
        return -_eval(partner[0], rings_flipped)
    return _eval(name, rings_flipped)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("reflect", [False, True])
def test_rigid_motions_and_reflections(name, reflect, rings):
    rec = curvature.get_scheme(name)
    Q = _rotation(3)
    if reflect:
        Q = Q @ np.diag([1.0, 1.0, -1.0])
    moved = rings @ Q.T
    a = _base(name, rings)
    b = _flipped(name, moved) if reflect else _eval(name, moved)
    if reflect and name in ORIENTATION_DEPENDENT:  # documented: not just a sign flip
        assert not np.allclose(b, a, rtol=1e-3), f"{name} is documented orientation-dependent but is not"
        return
    np.testing.assert_allclose(b, a, rtol=1e3 * _tol(rec), atol=1e3 * _tol(rec) * _scale(a), err_msg=name)


@pytest.mark.parametrize("name", NAMES)
def test_reversal_flips_the_orientation(name, rings):
    rec = curvature.get_scheme(name)
    if rec.start_dependent:
        pytest.skip(f"{name} depends on the ring's start")
    a = _base(name, rings)
    b = _flipped(name, rings[:, ::-1].copy())
    if name in ORIENTATION_DEPENDENT:  # documented: not just a sign flip
        assert not np.allclose(b, a, rtol=1e-3), f"{name} is documented orientation-dependent but is not"
        return
    np.testing.assert_allclose(b, a, rtol=1e3 * _tol(rec), atol=1e3 * _tol(rec) * _scale(a), err_msg=name)


@pytest.mark.parametrize("name", NAMES)
def test_cyclic_shift(name, rings):
    rec = curvature.get_scheme(name)
    a = _base(name, rings)
    b = _eval(name, np.roll(rings, 2, axis=1))
    if rec.start_dependent:
        if name.startswith("G5") or name in ("discriminant",):
            assert not np.allclose(a, b, rtol=1e-9), f"{name} is declared start-dependent but is not"
        return
    np.testing.assert_allclose(b, a, rtol=1e3 * _tol(rec), atol=1e3 * _tol(rec) * _scale(a), err_msg=name)


@pytest.mark.parametrize("name", NAMES)
def test_degenerate_rings_give_nan(name):
    good = _rings(6, m=4)
    bad = good.copy()
    bad[1, 2] = 0.0  # a neighbour on the centre: zero edge
    bad[2, 3, 1] = np.nan  # a non-finite coordinate
    bad[3, 4] = bad[3, 3]  # two neighbours coincide
    out = _eval(name, bad)
    assert np.isnan(out[1:]).all(), name
    if not name.startswith(_NAN_ON_FANS):
        assert np.isfinite(out[0]), name


def test_every_registered_scheme_is_covered():
    assert {"G1", "G2", "G5", "H1", "H_mixed", "quadric_K", "quadric_H"} <= set(NAMES)
    try:
        import igl  # noqa: F401
    except ImportError:
        return
    assert {"igl_K_mixed", "igl_H", "vtk_K"} <= set(NAMES)  # the peers, through the entry points


# --- the built-ins on random rings (hypothesis), every table from the registry ---------------------------------
BUILTINS = curvature.list_schemes(builtin=True)
SYMMETRIC = [s for s in BUILTINS if not curvature.get_scheme(s).start_dependent]
#: value(s ring) = s^POWER value(ring)
POWER = {s: curvature.get_scheme(s).scale_power for s in BUILTINS}
#: the schemes built on G5 (whose tolerance carries G5's conditioning): the start-dependent ones
G5_BASED = [s for s in BUILTINS if curvature.get_scheme(s).start_dependent]

SETTINGS = settings(max_examples=50, deadline=None)


def random_ring(rng, n, irregular, z_scale):
    """Star-shaped ring (angular gaps < 0.9 pi), radii in [0.4, 1.5], heights z_scale * r * N(0, 1)."""
    while True:
        gaps = 2 * np.pi / n * (1 + irregular * rng.uniform(-1, 1, n))
        gaps *= 2 * np.pi / gaps.sum()
        if gaps.max() < 0.9 * np.pi:
            break
    t = rng.uniform(0, 2 * np.pi) + np.cumsum(gaps)
    r = rng.uniform(0.4, 1.5, n)
    return np.column_stack([r * np.cos(t), r * np.sin(t), z_scale * r * rng.standard_normal(n)])


def rotation(rng):
    q = rng.standard_normal(4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


rings_params = st.tuples(
    st.integers(3, 10),  # valence
    st.integers(0, 2**32 - 1),  # seed of the geometry
    st.floats(0.0, 0.6),  # irregularity of the angles
    st.floats(0.0, 1.0),  # height scale (0: flat)
)


def condition(ring):
    """Scale-free sizes used in tolerances: L = max |e_i|, and G5's conditioning |S_p| / |2A - S_p| (both readings)."""
    geo = RingGeometry(ring[None])
    c = max(float(np.abs(geo.module / (2 * a - geo.module))[0]) for a in (geo.area_g5, geo.area_g5_cyclic))
    return np.linalg.norm(ring, axis=1).max(), c


def assert_same(a, b, ring, names, *, rtol):
    """a[name] == b[name] up to rounding, compared in scale-free units (G L^2, H L, ...)."""
    L, cond5 = condition(ring)
    for k in names:
        x, y = a[k] * L ** -POWER[k], b[k] * L ** -POWER[k]
        if np.isnan(x) and np.isnan(y):  # undefined in both (a denominator <= 0): the same verdict
            continue
        tol = rtol * (1 + abs(x)) * (1 + cond5 if k in G5_BASED else 1)
        if curvature.get_scheme(k).estimates in ("k_min", "k_max"):  # sqrt(max(H^2 - G5, 0)) near 0 amplifies
            tol = max(tol, np.sqrt(rtol) * (1 + abs(x)))  # rounding to ~sqrt(eps)
        assert abs(x - y) <= tol, (k, x, y)


def evaluate(ring, names=BUILTINS):
    out = ring_curvature(ring[None], names)
    return {k: float(v[0]) for k, v in out.items()}


def as_flipped(values: dict) -> dict:
    """What each built-in gives on the orientation-flipped ring, from its values on the ring (:func:`_flipped`)."""
    out = {}
    for name, v in values.items():
        rec = curvature.get_scheme(name)
        if rec.signed and rec.estimates == "H":
            out[name] = -v
        elif rec.signed and rec.estimates in PAIR:
            out[name] = -values[name.replace(rec.estimates, PAIR[rec.estimates])]
        else:
            out[name] = v
    return out


@SETTINGS
@given(rings_params, st.integers(0, 2**32 - 1), st.booleans())
def test_builtins_under_random_rigid_motions_and_reflections(params, seed, reflect):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    rng = np.random.default_rng(seed)
    Q = rotation(rng)
    if reflect:
        Q = Q @ np.diag([1.0, 1.0, -1.0])
    p = rng.uniform(-5, 5, 3)  # absolute position of the centre
    t = rng.uniform(-5, 5, 3)
    moved = ((ring + p) @ Q.T + t) - (p @ Q.T + t)  # offsets recomputed after the motion
    a = evaluate(ring)
    assert_same(as_flipped(a) if reflect else a, evaluate(moved), ring, BUILTINS, rtol=1e-9)


@SETTINGS
@given(rings_params, st.integers(-30, 30))
def test_builtins_power_of_two_scaling_is_bit_exact(params, k):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    s = 2.0**k
    # the claim is about an exactly scaled ring: not one whose subnormal coordinates lost digits in s * ring
    # (a flat ring with heights of 5e-324 becomes exactly flat at s = 1/2, and the sign of its H is then 0)
    assume(np.array_equal((s * ring) / s, ring))
    # and about arithmetic that neither underflows: a product of up to four coordinates of the ring or of s * ring
    # stays normal when every nonzero coordinate is at least 2^-200 (2^-230 at s = 2^-30, 2^-920 to the fourth).
    # Below, a product can flush to 0 at one scale and not at the other: heights of 5e-324 on an 8-ring give
    # H1_signed = -0.0 (the sign's dot product underflows), and 2.1e-19 at s = 2^10 (2.1e-16 scaled back).
    assume(not np.any((ring != 0) & (np.abs(ring) < 2.0**-200)))
    a, b = evaluate(ring), evaluate(s * ring)
    tiny = np.finfo(float).tiny
    for name in BUILTINS:
        if min(abs(a[name]), abs(b[name])) < tiny:  # a subnormal value has fewer digits: exactness cannot hold
            assert abs(b[name] * s ** -POWER[name] - a[name]) <= 2.0 ** abs(POWER[name] * k) * 2 * tiny, name
            continue
        assert np.array_equal(b[name] * s ** -POWER[name], a[name], equal_nan=True), name


@SETTINGS
@given(rings_params, st.floats(1e-3, 1e3))
def test_builtins_scaling(params, s):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    a, b = evaluate(ring), evaluate(s * ring)
    scaled = {k: b[k] * s ** -POWER[k] for k in BUILTINS}
    assert_same(a, scaled, ring, BUILTINS, rtol=1e-11)


@SETTINGS
@given(rings_params, st.integers(1, 9))
def test_builtins_reversal_and_cyclic_shift(params, shift):
    n, gseed, irregular, z_scale = params
    ring = random_ring(np.random.default_rng(gseed), n, irregular, z_scale)
    a = evaluate(ring, SYMMETRIC)
    assert_same(as_flipped(a), evaluate(ring[::-1].copy(), SYMMETRIC), ring, SYMMETRIC, rtol=1e-11)
    assert_same(a, evaluate(np.roll(ring, shift % n, axis=0), SYMMETRIC), ring, SYMMETRIC, rtol=1e-11)


def test_the_tables_come_from_the_records():
    assert POWER["G2"] == -2 and POWER["H1"] == -1 and POWER["defect"] == 0 and POWER["area_mixed"] == 2
    assert "G5" not in SYMMETRIC and "G1" in SYMMETRIC and {"G5", "k_min", "k_max", "G5_cyclic"} <= set(G5_BASED)


def test_g5_depends_on_the_first_neighbour_of_an_irregular_ring():
    rng = np.random.default_rng(3)
    rings = np.stack([random_ring(rng, 6, 0.5, 0.5) for _ in range(200)])
    g5 = ring_curvature(rings, "G5")
    shifted = ring_curvature(np.roll(rings, 1, axis=1), "G5")
    rel = np.abs(shifted - g5) / np.abs(g5)
    assert np.mean(rel > 1e-6) > 0.95
    assert np.median(rel) > 1e-2  # not a rounding effect: a different number
    # ... whereas G5 of the shifted ring is still invariant under rigid motions (checked above)
    # and, on a regular ring of a symmetric surface (a sphere), does not change with the shift:
    t = 2 * np.pi * np.arange(6) / 6
    a = 0.1
    sph = np.column_stack([np.sin(a) * np.cos(t), np.sin(a) * np.sin(t), np.full(6, np.cos(a) - 1.0)])[None]
    assert ring_curvature(np.roll(sph, 2, axis=1), "G5")[0] == pytest.approx(ring_curvature(sph, "G5")[0], rel=1e-12)
