"""The compiled path (:mod:`curvature._rings_jit`, numba) against the numpy reference, bit for bit (issue 24).

Every built-in scheme (driven from :data:`curvature.kernels.BUILTINS`), its rounding bound and the ring statuses
must come out the same on both paths (``CURVATURE_NUMBA=0`` / ``1``), on batches that exercise every status:
degenerate rings (zero edges, flat triangles, non-finite coordinates), non-positive and ill-conditioned areas,
an ill-conditioned G5, tiny and huge rings that are rescaled, rings whose lengths span more than double
precision, subnormal rings and values that overflow; in batches longer than a block, on one and two threads.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import curvature
import curvature.evaluate as evaluate
from curvature import RingGeometry, RingStatus, regular_rings, ring_curvature, ring_status
from curvature._rings_jit import ROWS, CompiledRings  # (imports no numba: its kernels compile at the first call)
from curvature.kernels import BUILTINS
from tests.lib.test_hostile3 import _OBTUSE, _near_pi_ring
from tests.lib.test_rings_input import DEGENERATE, good_rings

#: These tests and the compiled ones of tests/lib/test_corner_path.py run in one xdist worker, which alone imports
#: numba (:func:`_numba`, not at collection) and loads the kernels.
pytestmark = pytest.mark.xdist_group("numba")


@pytest.fixture(autouse=True, scope="module")
def _numba():
    """Without numba, or with one that does not import, there is no compiled path to test: the module is skipped."""
    return pytest.importorskip("numba")

NAMES = [b.name for b in BUILTINS]
VALENCES = [3, 4, 5, 6, 7, 9, 12]


def _hostile(n: int, m: int = 48, seed: int = 0) -> np.ndarray:
    """``m`` good rings of valence `n`, then rings that exercise every status flag."""
    rng = np.random.default_rng([n, seed])
    good = good_rings(rng, m, n)
    bad = []
    for spoil, _ in DEGENERATE:  # ZERO_EDGE, DEGENERATE_TRIANGLE, NONFINITE (those that fit the valence)
        r = good_rings(rng, 1, n)[0]
        try:
            spoil(r)
        except IndexError:
            continue
        bad.append(r)
    sphere = regular_rings(np.array([[1.0, 0.0, 1.0], [1.0, 0.3, 0.5], [-0.7, 0.2, 0.4]]), n, 0.05)
    bad += list(sphere)
    bad += list(regular_rings(np.array([[1.0, 0.0, 1.0], [1.0, 0.3, 0.5]]), n, 1e-5))
    # at valence 3, 2A - S_p = 2e-10 S_p there: G5_ILL_CONDITIONED
    bad += list(sphere * 1e-170) + list(sphere * 1e170)  # rescaled; K of the tiny ones overflows (OVERFLOW)
    bad.append(sphere[1] * 1e-310)  # every coordinate subnormal: SCALE_RANGE
    wide = sphere[1] * 1e150
    wide[0] *= 1e-300  # lengths spanning 1e300: a squared length underflows once scaled (SCALE_RANGE)
    bad.append(wide)
    if n == 6:
        for s in (0.5, 0.7455409, 1.0):  # several obtuse triangles: NONPOSITIVE_AREA, AREA_ILL, mixed area
            bad.append(_OBTUSE * [1, 1, s])
        bad.append(-_OBTUSE)
    if n == 4:
        bad.append(_near_pi_ring()[0])  # S_p >> A: AREA_ILL_CONDITIONED
    flat = good_rings(rng, 2, n)
    flat[:, :, 2] = 0.0  # flat rings: defect 0, orientation 0
    bad += list(flat)
    obtuse = good_rings(rng, 8, n)
    obtuse[:, 1:, 2] *= 6.0  # tall, obtuse fans: non-positive areas
    bad += list(obtuse)
    return np.concatenate([good, np.array(bad)])


def _both(monkeypatch, fn):
    out = []
    for flag in ("0", "1"):
        monkeypatch.setenv("CURVATURE_NUMBA", flag)
        out.append(fn())
    return out


def _same_bits(a: np.ndarray, b: np.ndarray, what: str) -> None:
    """Equal bit for bit (so -0.0 and 0.0 differ), NaN where the other is NaN."""
    nan = np.isnan(a)
    np.testing.assert_array_equal(nan, np.isnan(b), err_msg=what)
    assert a[~nan].tobytes() == b[~nan].tobytes(), what


@pytest.mark.parametrize("layout", ["C", "corner-major"])
@pytest.mark.parametrize("n", VALENCES)
def test_every_scheme_bound_and_status_is_bit_identical_on_both_paths(n, layout, monkeypatch):
    rings = _hostile(n)
    if layout != "C":  # the mesh path's rings: an (M, n, 3) view of an (n, M, 3) array
        rings = np.ascontiguousarray(rings.transpose(1, 0, 2)).transpose(1, 0, 2)
    (v0, s0, b0), (v1, s1, b1) = _both(
        monkeypatch, lambda: ring_curvature(rings, NAMES, return_status=True, return_bound=True))
    np.testing.assert_array_equal(s0, s1)
    for name in NAMES:
        _same_bits(v0[name], v1[name], name)
        _same_bits(b0[name], b1[name], f"bound of {name}")
    st0, st1 = _both(monkeypatch, lambda: ring_status(rings))
    np.testing.assert_array_equal(st0, st1)
    np.testing.assert_array_equal(st0, s0 & ~np.uint16(RingStatus.OVERFLOW))


def test_the_hostile_batches_exercise_every_status():
    seen = 0
    for n in VALENCES:
        seen |= np.bitwise_or.reduce(ring_curvature(_hostile(n), NAMES, return_status=True)[1])
    # the mixed area is a sum of positive parts on a ring free of degeneracies (a Voronoi part of an acute
    # triangle, a half or a quarter of an obtuse one): NONPOSITIVE_MIXED_AREA is a guard no ring here reaches
    missing = [f.name for f in RingStatus if f and not seen & f and f != RingStatus.NONPOSITIVE_MIXED_AREA]
    assert not missing, missing


@pytest.mark.parametrize("n", [4, 6, 9])
def test_the_compiled_quantities_are_ring_geometrys(n, monkeypatch):
    monkeypatch.setenv("CURVATURE_NUMBA", "1")
    rings = _hostile(n)
    rings = rings[np.isfinite(rings).all(axis=(1, 2)) & (np.abs(rings).max(axis=(1, 2)) > 1e-100)
                  & (np.abs(rings).max(axis=(1, 2)) < 1e100)]  # unscaled rings: the attributes compare as they are
    g, c = RingGeometry(rings), CompiledRings(rings, evaluate.CHUNK, evaluate._SAFE_ETA2)
    assert c.exponent is None and c.n == g.n == n
    with np.errstate(all="ignore"):
        for name in (*ROWS, "mean_curvature", "mean_curvature_mixed"):
            _same_bits(getattr(g, name), getattr(c, name), name)
        np.testing.assert_array_equal(g.status, c.status)


def test_blocks_threads_and_rescaled_blocks_agree(monkeypatch):
    rng = np.random.default_rng(3)
    m = 2 * evaluate.JIT_BLOCK + 3 * evaluate.CHUNK + 11
    rings = good_rings(rng, m, 7)
    rings[evaluate.CHUNK + 5] *= 1e-200  # the second chunk is rescaled as a whole, the others are not
    rings[evaluate.JIT_BLOCK + 3, 2] = np.nan  # the same, in another compiled block
    rings[-1] *= 1e200
    names = ["G2", "G5", "H1_signed", "defect", "area_mixed"]
    (a, sa), (b, sb) = _both(monkeypatch, lambda: ring_curvature(rings, names, n_threads=1, return_status=True))
    monkeypatch.setenv("CURVATURE_NUMBA", "1")
    c, sc = ring_curvature(rings, names, n_threads=2, return_status=True)
    np.testing.assert_array_equal(sa, sb)
    np.testing.assert_array_equal(sa, sc)
    for name in names:
        _same_bits(a[name], b[name], name)
        _same_bits(a[name], c[name], f"{name}, two threads")


def test_jit_size_chooses_the_path_for_a_small_batch(monkeypatch):
    monkeypatch.delenv("CURVATURE_NUMBA", raising=False)
    built = []

    class Spy(CompiledRings):
        def __init__(self, *args):
            built.append(len(args[0]))
            super().__init__(*args)

    monkeypatch.setattr(evaluate, "CompiledRings", Spy)
    rings = _hostile(6)
    numpy_path = ring_curvature(rings, NAMES)
    assert built == []  # below MIN_SIZE: the numpy path
    compiled = ring_curvature(rings, NAMES, jit_size=curvature._jit.MIN_SIZE)
    assert built == [len(rings)]
    for name in NAMES:
        _same_bits(numpy_path[name], compiled[name], name)
    ring_status(rings, jit_size=curvature._jit.MIN_SIZE)
    assert built == [len(rings)] * 2
    for bad in (-1, 1.5, True, "10"):
        with pytest.raises(ValueError, match="jit_size"):
            ring_curvature(rings, "G2", jit_size=bad)


def test_small_calls_never_import_numba():
    code = ("import sys, numpy as np, curvature\n"
            "from curvature.kernels import BUILTINS\n"
            "rings = curvature.regular_rings(np.array([[1.0, 0.3, 0.5]] * 100), 6, 0.1)\n"
            "curvature.ring_curvature(rings, [b.name for b in BUILTINS], return_status=True, return_bound=True)\n"
            "curvature.ring_status(rings)\n"
            "curvature.vertex_curvature(*curvature.generate.icosphere(3), list(curvature.schemes.DEFAULT_SCHEMES))\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n")
    root = Path(__file__).parents[2]
    env = {k: v for k, v in os.environ.items() if k != "CURVATURE_NUMBA"} | {"PYTHONPATH": str(root)}
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root, env=env, timeout=120)
