"""Issue 21 (hostile plugins, files and configs, round three): the library and the ``curvature`` command."""

from __future__ import annotations

import numpy as np
import pytest

import curvature
from curvature import SchemeError, ring_curvature, vertex_curvature
from curvature.generate import icosphere
from curvature.sampling import regular_rings

# A ring-level plugin that writes into its input, and one that first makes it writable again.
MUTATING = """
import numpy as np
import curvature

def scale_rings(rings):
    rings *= 3.0
    return np.zeros(rings.shape[0])

def sneaky_rings(rings):
    rings.flags.writeable = True
    rings *= 3.0
    rings[:, 0] = 0.0
    return np.zeros(rings.shape[0])

@curvature.scheme(level="mesh")
def scale_mesh(V, F):
    V *= 3.0
    return np.zeros(len(V))

@curvature.scheme(level="mesh")
def sneaky_mesh(V, F):
    V.flags.writeable = True
    V *= 3.0
    return np.zeros(len(V))
"""


def _rings():
    a = np.random.default_rng(0).uniform(-2, 2, (50, 3))
    return regular_rings(a, 7, 1e-2)


# --- 1. read-only inputs ------------------------------------------------------------------------------------------
def test_a_plugin_writing_into_its_rings_is_its_own_error_and_the_callers_array_is_untouched(plugin_dir):
    plugin_dir("mut1", MUTATING)
    rings = _rings()
    before = rings.copy()
    with pytest.raises(SchemeError, match=r"scheme 'scale_rings' \(module mut1\) raised ValueError: .*read-only"):
        ring_curvature(rings, ["G2", "mut1:scale_rings"])
    np.testing.assert_array_equal(rings, before)


def test_a_plugin_that_makes_its_rings_writable_changes_nothing_else(plugin_dir, handwritten):
    plugin_dir("mut2", MUTATING)
    rings = _rings()
    before = rings.copy()
    names = ["G2", handwritten + "G1_copy", handwritten + "G4_mixed_mesh"]
    clean = ring_curvature(rings, names)
    dirty = ring_curvature(rings, ["mut2:sneaky_rings", *names])
    np.testing.assert_array_equal(rings, before)
    for n in clean:
        np.testing.assert_array_equal(dirty[n], clean[n])


def test_a_mesh_plugin_cannot_change_the_mesh_of_later_schemes_or_the_caller(plugin_dir, handwritten):
    plugin_dir("mut3", MUTATING)
    v, f = icosphere(2)
    v0, f0 = v.copy(), f.copy()
    with pytest.raises(SchemeError, match=r"scheme 'scale_mesh' \(module mut3\) raised ValueError: .*read-only"):
        vertex_curvature(v, f, ["mut3:scale_mesh", "G2"])
    later = [handwritten + "G4_mixed_mesh", "G2"]
    if "igl_K_mixed" in curvature.list_schemes() or _has_igl():
        later.append("igl_K_mixed")
    clean = vertex_curvature(v, f, later)
    dirty = vertex_curvature(v, f, ["mut3:sneaky_mesh", *later])
    np.testing.assert_array_equal(v, v0)
    np.testing.assert_array_equal(f, f0)
    for n in clean:
        np.testing.assert_array_equal(dirty[n], clean[n])


def _has_igl() -> bool:
    try:
        import curvature.peers  # noqa: F401
        import igl  # noqa: F401
    except ImportError:
        return False
    return True
