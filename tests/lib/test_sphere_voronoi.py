"""On the convex hull of points on the unit sphere, the angular defect is the spherical Voronoi area (exactly).

The hull's face normals are the circumcentres of the spherical Delaunay triangles, i.e. the spherical
Voronoi vertices, so the Gauss image of a vertex (area = its defect) is its Voronoi cell.  Checked
against scipy's SphericalVoronoi to rounding (~1e-11 relative at N = 20000, where cells are ~6e-4 sr).
"""

import numpy as np
import pytest
from scipy.spatial import SphericalVoronoi

import curvature
from curvature.generate import random_sphere


@pytest.mark.parametrize("n, seed", [(20, 0), (300, 1), (4000, 2),
                                     pytest.param(20000, 3, marks=pytest.mark.slow)])  # slow: a larger input
def test_defect_equals_spherical_voronoi_area(n, seed):
    v, f = random_sphere(n, seed=seed)
    a = SphericalVoronoi(v, radius=1.0, center=np.zeros(3)).calculate_areas()
    d = curvature.vertex_curvature(v, f, "defect")
    np.testing.assert_allclose(d, a, rtol=1e-10, atol=1e-14)
    assert np.abs(d - a).max() < 64 * np.finfo(float).eps * 2 * np.pi  # rounding of the defect itself


def test_g2_is_the_ratio_of_spherical_and_planar_voronoi_areas():
    v, f = random_sphere(2000, seed=7)
    a = SphericalVoronoi(v, radius=1.0, center=np.zeros(3)).calculate_areas()
    out = curvature.vertex_curvature(v, f, ["G2", "area_voronoi"])
    np.testing.assert_allclose(out["G2"], a / out["area_voronoi"], rtol=1e-10)
