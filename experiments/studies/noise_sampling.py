"""The noise law of :mod:`experiments.studies.noise` and its per-task errors: the normals of a quadratic patch,
rings and patches displaced by ``sigma xi`` along them, and one task's mean errors at the regular vertex or on a
random unit sphere (the heuristic, the config and the analysis: :mod:`experiments.studies.noise`).
"""

from __future__ import annotations

import numpy as np

from curvature.mesh import mean_edge_length, vertex_curvature
from curvature.sampling import regular_patch, regular_rings, ring_truth, separate_patches

from ..core.config import DEFAULT_PATCH_RINGS
from ..core.patch_eval import evaluate_on_patches, split_levels
from ..core.random_spheres import sphere_exact, sphere_mesh
from ..core.schemes import exact_truths, spec_names


def noise_cases(powers, cs) -> list[tuple[int, float]]:
    """``(p, c)`` pairs, the noiseless case ``(0, 0.0)`` first."""
    return [(0, 0.0)] + [(int(p), float(c)) for p in powers for c in cs]


def patch_normals(coeffs: np.ndarray, rings: np.ndarray) -> np.ndarray:
    """Unit normals ``(-f_x, -f_y, 1) / |.|`` of ``z = f_a(x, y)`` at the ring vertices.

    Parameters
    ----------
    coeffs : (M, 3) float ndarray
    rings : (M, n, 3) float ndarray
        Ring vertices (the centre is the origin).

    Returns
    -------
    (M, n, 3) float ndarray
    """
    a20, a11, a02 = (coeffs[:, k : k + 1] for k in range(3))
    x, y = rings[..., 0], rings[..., 1]
    fx = 2.0 * a20 * x + a11 * y
    fy = a11 * x + 2.0 * a02 * y
    nrm = np.stack([-fx, -fy, np.ones_like(fx)], axis=-1)
    return nrm / np.linalg.norm(nrm, axis=-1, keepdims=True)


def noisy_rings(rings: np.ndarray, normals: np.ndarray, xi: np.ndarray, sigma: np.ndarray, displace_centre: bool):
    """Ring offsets after displacing the vertices along their normals.

    Parameters
    ----------
    rings : (M, n, 3) float ndarray
        Noiseless ``p_i - p`` with the centre ``p`` at the origin, normal ``+z``.
    normals : (M, n, 3) float ndarray
        Unit normals at the ring vertices.
    xi : (M, n + 1) float ndarray
        Standard normal draws; column 0 for the centre.
    sigma : (M,) float ndarray
        Noise level per ring.
    displace_centre : bool

    Returns
    -------
    (M, n, 3) float ndarray
        ``(p_i + sigma xi_i n_i) - (p + sigma xi_0 e_z)`` (no centre term if
        not `displace_centre`); exactly `rings` where ``sigma = 0``.
    """
    out = rings + (sigma[:, None] * xi[:, 1:])[..., None] * normals
    if displace_centre:
        out[..., 2] -= (sigma * xi[:, 0])[:, None]
    return out


def noisy_patch(coeffs: np.ndarray, n: int, l1: float, k: int, xi: np.ndarray, sigma: np.ndarray,
                displace_centre: bool):
    """The ``k``-ring :func:`curvature.sampling.regular_patch` with every vertex displaced by the noise law of the
    rings.

    Vertex ``v`` of patch ``m`` moves by ``sigma[m] xi[m, v]`` along the patch's normal there (the centre along
    ``e_z``, only if `displace_centre`), then the patch is translated so that its centre is the origin: its one-ring
    is then :func:`noisy_rings` of the same ``xi[:, :n + 1]`` (to rounding).  The vertex order of a patch does not
    depend on ``k`` beyond its size, so ``xi`` columns mean the same vertex for every ``k``.

    Parameters
    ----------
    xi : (M, P') float ndarray, ``P' >= P`` (the patch's vertex count)
    sigma : (M,) float ndarray

    Returns
    -------
    V, F, centres
        As :func:`curvature.sampling.regular_patch` (``separate=True``).
    """
    v, f, centres = regular_patch(coeffs, n, l1, rings=k)
    m = coeffs.shape[0]
    v = v.reshape(m, -1, 3)
    p = v.shape[1]
    normals = patch_normals(coeffs, v)
    normals[:, 0] = (0.0, 0.0, 1.0)  # the centre moves along e_z, as in noisy_rings
    w = sigma[:, None] * xi[:, :p]
    if not displace_centre:
        w[:, 0] = 0.0
    v = v + w[..., None] * normals
    v = v - v[:, :1]
    return separate_patches(v).reshape(-1, 3), f, centres


def regular_errors(n: int, M: int, coeff_range: float, l1: list, cases: list, schemes: list,
                   displace_centre: bool, seed: int, patch_rings: int = DEFAULT_PATCH_RINGS) -> list[dict]:
    """Mean ``|G - K|`` over `M` random patches at the regular vertex of valence `n`, per level and noise case.

    ``schemes`` are the config's strings; rows name the registered schemes.  Mesh-level schemes run on
    :func:`noisy_patch` (the outer vertices' ``xi`` drawn after every other draw, so the rings' noise is unchanged).
    """
    rng = np.random.default_rng(seed)
    coeffs = rng.uniform(-coeff_range, coeff_range, (M, 3))
    xi = rng.standard_normal((M, n + 1))
    if split_levels(schemes)[1]:
        size = regular_patch(coeffs[:1], n, 1.0, rings=patch_rings)[0].shape[0]
        xi = np.concatenate([xi, rng.standard_normal((M, size - n - 1))], axis=1)
    truth = exact_truths(schemes, ring_truth(coeffs))
    names = spec_names(schemes)
    rows = []
    for level, lv in enumerate(l1):
        rings0 = regular_rings(coeffs, n, lv)
        eta = np.linalg.norm(rings0[:, 0], axis=-1)  # every edge has this length (regular vertex)
        normals = patch_normals(coeffs, rings0)
        for p, c in cases:
            sigma = c * eta**p if p > 0 else np.zeros(M)
            rings = noisy_rings(rings0, normals, xi[:, : n + 1], sigma, displace_centre)
            vals = evaluate_on_patches(rings, schemes, lambda k, lv=lv, sigma=sigma: noisy_patch(
                coeffs, n, lv, k, xi, sigma, displace_centre), patch_rings)
            for s in names:
                err = np.abs(vals[s] - truth[s])
                ok = np.isfinite(err)
                rows.append({"setting": f"regular n={n}", "level": level, "eta": float(eta.mean()), "p": p, "c": c,
                             "sigma_mean": float(sigma.mean()), "scheme": s,
                             "mean": float(err[ok].mean()) if ok.any() else np.nan,
                             "median": float(np.median(err[ok])) if ok.any() else np.nan,
                             "n_undefined": int((~ok).sum()), "n_samples": int(M)})
    return rows


def sphere_errors(N: int, trial: int, cases: list, schemes: list, seed: int) -> list[dict]:
    """Mean ``|G - 1|`` over the vertices of one random unit sphere, per noise case (radial noise).

    The sphere is oriented outward, so every scheme's truth is 1 (``K = H = 1``,
    principal curvatures 1).
    """
    mesh_seed, noise_seed = np.random.SeedSequence(seed).spawn(2)
    v, f = sphere_mesh(N, mesh_seed)
    xi = np.random.default_rng(noise_seed).standard_normal(N)
    eta = mean_edge_length(v, f)
    truth = exact_truths(schemes, sphere_exact(v.shape[0]))
    names = spec_names(schemes)
    rows = []
    for p, c in cases:
        sigma = c * eta**p if p > 0 else 0.0
        vals = vertex_curvature(v * (1.0 + sigma * xi)[:, None], f, schemes)
        for s in names:
            err = np.abs(vals[s] - truth[s])
            ok = np.isfinite(err)
            rows.append({"setting": "sphere", "N": N, "trial": trial, "eta": eta, "p": p, "c": c, "sigma_mean": sigma,
                         "scheme": s, "mean": float(err[ok].mean()) if ok.any() else np.nan,
                         "median": float(np.median(err[ok])) if ok.any() else np.nan,
                         "n_undefined": int((~ok).sum()), "n_samples": int(N)})
    return rows
