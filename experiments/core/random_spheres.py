"""The random-sphere protocol of the paper's Table 2 (Section 7), shared by every experiment that uses it.

A mesh is the convex hull of ``N`` independent uniform points on the unit sphere, faces outward
(:func:`curvature.generate.random_sphere`).  Trial ``t`` of size ``N`` under master seed ``seed`` uses
:func:`trial_seeds` ``(seed, N, trials)[t]`` = ``derive_seeds(seed, trials, salt=(N,))[t]``
(:func:`experiments.core.runner.derive_seeds`), so a mesh depends only on ``(seed, N, t)``.  The outward unit
sphere has ``K = H = k_min = k_max = 1`` (:func:`sphere_exact`, :func:`sphere_truth`).

Used by :mod:`experiments.paper.table2`, :mod:`experiments.studies.noise`, :mod:`experiments.studies.valence3`,
:mod:`experiments.studies.leaderboard` and :mod:`experiments.studies.mesh_families`.
"""

from __future__ import annotations

import time

import numpy as np

from .runner import derive_seeds

__all__ = ["sphere_mesh", "trial_seeds", "sphere_exact", "sphere_truth", "sphere_curvature", "sphere_edge_length"]


def sphere_mesh(n_points: int, seed) -> tuple[np.ndarray, np.ndarray]:
    """One random sphere: (N, 3) float vertices on the unit sphere and (2N - 4, 3) int64 outward faces.

    `seed` is anything :func:`numpy.random.default_rng` takes (an int, a ``SeedSequence``).
    """
    from curvature.generate import random_sphere

    return random_sphere(n_points, seed)


def trial_seeds(seed: int, n_points: int, trials: int) -> list:
    """The seeds of trials ``0 .. trials - 1`` of size `n_points`: ``derive_seeds(seed, trials, salt=(N,))``."""
    return derive_seeds(seed, trials, salt=(n_points,))


def sphere_exact(n: int) -> dict:
    """The exact curvatures of the outward unit sphere at `n` points: ``K``, ``H``, ``k_min``, ``k_max``, each (n,)."""
    one = np.ones(n)
    return {"K": one, "H": one, "k_min": one, "k_max": one}


def sphere_truth(rec, n: int) -> np.ndarray:
    """What scheme record `rec` is compared with on the outward unit sphere (``K = H = 1``), (n,)."""
    return rec.truth(sphere_exact(n))


def sphere_curvature(n_points: int, seed: int, schemes, n_threads: int | None = None):
    """One random sphere and the pointwise values of `schemes` at its vertices.

    `n_threads` goes to :func:`curvature.mesh.vertex_curvature` (values are
    bit-identical for any thread count).

    Returns
    -------
    vertices : (N, 3) float ndarray
    faces : (2N - 4, 3) int64 ndarray
    values : dict name -> (N,) float ndarray
    hull_time_s : float
    """
    from curvature.mesh import vertex_curvature

    t0 = time.perf_counter()
    v, f = sphere_mesh(n_points, seed)
    t_hull = time.perf_counter() - t0
    vals = vertex_curvature(v, f, list(schemes), n_threads=n_threads)
    if not isinstance(vals, dict):  # a single scheme
        vals = {list(schemes)[0]: vals}
    return v, f, vals, t_hull


def sphere_edge_length(n: int) -> float:
    """An upper estimate of the mean edge length of :func:`sphere_mesh` ``(n)``.

    Equilateral triangles of the sphere's area ``4 pi`` (``2 n - 4`` of them), x 1.06: measured over 5 seeds, the
    mean edge length is 1.00 - 1.06 x that for ``30 <= n <= 20000`` and 0.55 - 0.88 x for smaller ``n``; at most 2
    (a chord of the unit sphere).
    """
    return min(2.0, 1.06 * float(np.sqrt(16.0 * np.pi / (np.sqrt(3.0) * (2 * n - 4)))))
