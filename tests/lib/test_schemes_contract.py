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
"""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature.schemes import _load_entry_points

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


@pytest.fixture(scope="module", params=[6, 7])
def rings(request):
    return _rings(request.param)


@pytest.mark.parametrize("name", NAMES)
def test_output_shape_and_dtype(name, rings):
    out = _eval(name, rings)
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
    a = _eval(name, rings)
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
    a = _eval(name, rings)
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
    a = _eval(name, rings)
    b = _flipped(name, rings[:, ::-1].copy())
    if name in ORIENTATION_DEPENDENT:  # documented: not just a sign flip
        assert not np.allclose(b, a, rtol=1e-3), f"{name} is documented orientation-dependent but is not"
        return
    np.testing.assert_allclose(b, a, rtol=1e3 * _tol(rec), atol=1e3 * _tol(rec) * _scale(a), err_msg=name)


@pytest.mark.parametrize("name", NAMES)
def test_cyclic_shift(name, rings):
    rec = curvature.get_scheme(name)
    a = _eval(name, rings)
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
