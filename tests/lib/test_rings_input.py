"""Degenerate rings (NaN + status flag, the rest of the batch untouched) and
structurally wrong input (ValueError saying what was expected and what came)."""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature import SCHEMES, RingStatus, ring_curvature, ring_status
from curvature.evaluate import CHUNK as _CHUNK

ALL = list(SCHEMES)


def good_rings(rng, m, n):
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.3, 0.3, (m, n))) / n
    r = rng.uniform(0.5, 1.5, (m, n))
    return np.stack([r * np.cos(t), r * np.sin(t), 0.4 * r * rng.standard_normal((m, n))], axis=-1)


def _zero_centre(ring):
    ring[2] = 0.0  # a neighbour on the centre: eta_3 = 0


def _coincident(ring):
    ring[3] = ring[2]  # two consecutive neighbours coincide: d_3 = 0


def _collinear_same_side(ring):
    ring[3] = 2.0 * ring[2]  # p_3, p, p_4 collinear (gamma = 0): exact zero cross product


def _collinear_through(ring):
    ring[1] = -0.5 * ring[0]  # p_1, p, p_2 collinear (gamma = pi)


def _sliver(ring):
    # sin(gamma) = 1e-14 <= DEGENERATE_SIN: flat in practice
    ring[1] = [1.0, 1e-14, 0.0]
    ring[0] = [1.0, 0.0, 0.0]


def _nan(ring):
    ring[4, 1] = np.nan


def _inf(ring):
    ring[0, 2] = -np.inf


def _nan_and_zero(ring):
    ring[0] = 0.0
    ring[3, 0] = np.nan


DEGENERATE = [
    (_zero_centre, RingStatus.ZERO_EDGE),
    (_coincident, RingStatus.ZERO_EDGE),
    (_collinear_same_side, RingStatus.DEGENERATE_TRIANGLE),
    (_collinear_through, RingStatus.DEGENERATE_TRIANGLE),
    (_sliver, RingStatus.DEGENERATE_TRIANGLE),
    (_nan, RingStatus.NONFINITE),
    (_inf, RingStatus.NONFINITE),
    (_nan_and_zero, RingStatus.NONFINITE),  # non-finite trumps: the other tests are meaningless
]


@pytest.mark.parametrize("n", [6, 9])  # n = 9 >= 8: numpy's pairwise summation would differ
def test_degenerate_rings_are_nan_with_their_flag_and_leave_the_batch_alone(n):
    rng = np.random.default_rng(n)
    rings = good_rings(rng, 40, n)
    where = {}
    for j, (spoil, flag) in enumerate(DEGENERATE):
        m = 3 + 4 * j
        spoil(rings[m])
        where[m] = flag
    values, status = ring_curvature(rings, ALL, return_status=True)
    np.testing.assert_array_equal(status, ring_status(rings))
    for m in range(len(rings)):
        alone = ring_curvature(rings[m : m + 1], ALL)
        if m in where:
            assert status[m] == where[m], (m, RingStatus.describe(status[m]))
            assert all(np.isnan(values[k][m]) for k in ALL)
        else:
            assert status[m] == 0
            for k in ALL:  # bit-identical to evaluating the ring on its own
                assert values[k][m].tobytes() == alone[k][0].tobytes(), (k, m)
                assert np.isfinite(values[k][m])
    # and to evaluating only the good rings
    good = np.array(sorted(set(range(len(rings))) - set(where)))
    clean = ring_curvature(rings[good], ALL)
    for k in ALL:
        np.testing.assert_array_equal(values[k][good], clean[k])


def test_large_batches_do_not_depend_on_blocks_or_threads():
    rng = np.random.default_rng(1)
    rings = good_rings(rng, 2 * _CHUNK + 77, 7)
    rings[_CHUNK - 1, 2] = np.nan  # a bad ring at a block boundary
    rings[_CHUNK, 3] = rings[_CHUNK, 4]
    one, s1 = ring_curvature(rings, ALL, n_threads=1, return_status=True)
    two, s2 = ring_curvature(rings, ALL, n_threads=2, return_status=True)
    np.testing.assert_array_equal(s1, s2)
    assert s1[_CHUNK - 1] == RingStatus.NONFINITE and s1[_CHUNK] == RingStatus.ZERO_EDGE
    assert np.count_nonzero(s1) == 2
    for k in ALL:
        np.testing.assert_array_equal(one[k], two[k])
    for m in rng.choice(len(rings), 40, replace=False):
        alone = ring_curvature(rings[m : m + 1], ALL)
        for k in ALL:
            assert one[k][m].tobytes() == alone[k][0].tobytes()


def test_describe_and_flags():
    assert RingStatus.describe(0) == "ok"
    assert RingStatus.describe(RingStatus.ZERO_EDGE) == "zero_edge"
    assert RingStatus.describe(RingStatus.NONFINITE | RingStatus.DEGENERATE_TRIANGLE) == "nonfinite|degenerate_triangle"
    assert ring_status(good_rings(np.random.default_rng(0), 5, 4)).dtype == np.uint16


def test_integer_and_float32_input_are_converted():
    ring = np.array([[[2, 0, 1], [0, 2, 1], [-2, 0, 1], [0, -2, 1]]])
    as_float = ring_curvature(ring.astype(float), ALL)
    for dtype in (np.int64, np.int32, np.float32):
        got = ring_curvature(ring.astype(dtype), ALL)
        for k in ALL:
            np.testing.assert_array_equal(got[k], as_float[k])
    # nested lists too
    got = ring_curvature(ring.tolist(), "G2")
    np.testing.assert_array_equal(got, as_float["G2"])


def test_single_name_gives_an_array_and_a_sequence_a_dict_in_order():
    rings = good_rings(np.random.default_rng(0), 3, 5)
    assert isinstance(ring_curvature(rings, "G5"), np.ndarray)
    d = ring_curvature(rings, ("H1", "G1", "H1"))
    assert list(d) == ["H1", "G1"]
    np.testing.assert_array_equal(d["G1"], ring_curvature(rings, "G1"))


# --- structurally wrong input ----------------------------------------------------

BAD_RINGS = [
    (np.zeros((2, 6, 2)), ["expected shape (M, n, 3)", "got shape (2, 6, 2)"]),
    (np.zeros((6, 3)), ["expected shape (M, n, 3)", "got shape (6, 3)", "rings[None]"]),
    (np.zeros((1, 2, 6, 3)), ["expected shape (M, n, 3)", "got shape (1, 2, 6, 3)"]),
    (np.zeros((2, 2, 3)), ["n >= 3", "got n = 2"]),
    (np.zeros((2, 0, 3)), ["n >= 3", "got n = 0"]),
    (np.zeros((0, 6, 3)), ["at least one ring", "got shape (0, 6, 3)"]),
    ([], ["expected shape (M, n, 3)", "got shape (0,)"]),
    (np.full((1, 3, 3), "a"), ["numeric (M, n, 3)", "dtype <U1"]),
    (np.zeros((1, 3, 3), complex), ["numeric (M, n, 3)", "dtype complex128"]),
    (np.zeros((1, 3, 3), bool), ["numeric (M, n, 3)", "dtype bool"]),
    ([[[1, 2, None]] * 3], ["numeric (M, n, 3)", "dtype object"]),
    (None, ["numeric (M, n, 3)", "dtype object"]),
    ([[[0, 0, 1], [1, 0, 0], [0, 1, 0]], [[1, 2, 3]]], ["numeric (M, n, 3)", "could not convert list", "valence"]),
    ([[[0, 0, 1], [1, 0, 0], [0, 1]]], ["numeric (M, n, 3)", "could not convert list"]),
]


@pytest.mark.parametrize(("rings", "words"), BAD_RINGS, ids=range(len(BAD_RINGS)))
def test_wrong_rings_raise_value_error_saying_what_was_expected_and_what_came(rings, words):
    for call in (lambda: ring_curvature(rings, "G2"), lambda: ring_status(rings)):
        with pytest.raises(ValueError) as info:
            call()
        msg = str(info.value)
        assert msg.startswith("rings: ")
        for w in words:
            assert w in msg, (w, msg)


BAD_SCHEMES = [
    ("G7", ["unknown name 'G7'", "valid names are G1, G2"]),
    ("g2", ["unknown name 'g2'"]),
    ([], ["empty sequence", "valid names are"]),
    ((), ["empty sequence"]),
    (["G1", "nope"], ["unknown name 'nope'"]),
    (["G1", 3], ["expected names (str)", "int 3"]),
    (5, ["expected a name or a sequence of names", "int 5"]),
    (None, ["expected a name or a sequence of names", "NoneType"]),
]


@pytest.mark.parametrize(("scheme", "words"), BAD_SCHEMES, ids=range(len(BAD_SCHEMES)))
def test_wrong_scheme_raises_value_error_listing_the_valid_names(scheme, words):
    with pytest.raises(ValueError) as info:
        ring_curvature(good_rings(np.random.default_rng(0), 2, 5), scheme)
    msg = str(info.value)
    assert msg.startswith("scheme: ")
    for w in words:
        assert w in msg, (w, msg)
    if "empty" not in msg and "sequence of names" not in msg:
        assert all(s in msg for s in SCHEMES)


@pytest.mark.parametrize("n_threads", [0, -1, 1.5, "2", True])
def test_wrong_n_threads(n_threads):
    with pytest.raises(ValueError, match="n_threads: expected None or a positive integer, got"):
        ring_curvature(good_rings(np.random.default_rng(0), 2, 5), "G1", n_threads=n_threads)


def test_exports():
    assert set(curvature.SCHEMES) == set(ALL)
    assert curvature.DEGENERATE_SIN == 1e-12


def test_ring_geometry_validates_like_ring_curvature():
    import curvature

    g = curvature.RingGeometry([[[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]])
    assert g.defect.shape == (1,) and g.defect[0] == 0.0
    with pytest.raises(ValueError, match=r"expected shape \(M, n, 3\)"):
        curvature.RingGeometry([[1, 0, 0], [0, 1, 0]])


def test_describe_names_unknown_bits():
    import curvature

    assert curvature.RingStatus.describe(0) == "ok"
    assert curvature.RingStatus.describe(3) == "nonfinite|zero_edge"
    assert curvature.RingStatus.describe(99) == "nonfinite|zero_edge|g5_ill_conditioned|scale_range"
    assert curvature.RingStatus.describe(0x8003) == "nonfinite|zero_edge|unknown(0x8000)"
    assert curvature.VertexStatus.describe(0x8000 + 128) == "nonpositive_area|unknown(0x8000)"


def test_extreme_but_nonzero_edges_are_scale_range_not_zero_edge():
    """A neighbour 1e200 times farther than another: no edge is zero, the squared lengths underflow."""
    import curvature
    from curvature.sampling import regular_rings

    ring = regular_rings([[1.0, 0.3, 2.0]], 6, 1e-3)
    far = ring.copy()
    far[0, 2] *= 1e200
    sub = ring * 1e-318  # every coordinate subnormal: the digits are gone
    vals, status = ring_curvature(np.concatenate([ring, far, sub]), ["G1", "G2", "H1"], return_status=True)
    assert status[0] == 0 and np.isfinite(vals["G2"][0])
    for m in (1, 2):
        assert RingStatus.describe(status[m]) == "scale_range", (m, RingStatus.describe(status[m]))
        assert all(np.isnan(vals[k][m]) for k in vals)
    assert np.array_equal(curvature.ring_status(np.concatenate([ring, far, sub])), status)
