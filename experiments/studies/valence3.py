r"""The open problem of Section 6: regular vertices of valence 3.

Set-up: the paper's regular vertex (Section 7, eq:lk, ``curvature.sampling``)
with ``n = 3`` on random quadratic patches (and, optionally, patches with
cubic terms), ``l_1 -> 0``.

Measured:

* every scheme's limit error and order: the config's ``schemes:`` (default
  ``G1``..``G5``, ``H1``, ``k_min``, ``k_max``; any registered scheme, ring- or
  mesh-level), each against :meth:`curvature.Scheme.truth` of
  :func:`curvature.sampling.ring_truth` (library sign, ``|H|`` for unsigned
  schemes);
* G5's denominator: ``2A' - S_p' = A' - 2B' = 0`` at ``n = 3`` (proof of
  Theorem 5.2), so ``(2A - S_p) / S_p -> 0``; its numerator
  ``defect - 2 (S_p - A) H1^2`` vanishes as well, and G5 is a 0/0 quotient;
* what the angular defect carries: with ``A' = 2B'`` Borrelli's expansion
  reads ``defect = 4 B' H^2 + o(eta^2)`` and ``S_p' = A' + 2B' = 4B'``, so
  ``G2 = defect / S_p -> H^2``: the defect sees the mean curvature only;
* whether *any* one-ring scheme could work: a regular valence-3 ring is fixed
  (up to rigid motion) by ``eta`` and the three edge lengths ``d_k``; to
  leading order ``d_k^2 = eta^2 (3 - m_k eta^2)`` with

  .. math:: m_k = \tfrac12 (e_k^2 + e_{k+1}^2) + 2 e_k e_{k+1},\qquad e_k = f_a(\cos\theta_k, \sin\theta_k)

  (derived from ``|p_k| = eta`` and the law of cosines; checked against the
  rings below).  ``e_1, e_2, e_3`` fix the quadratic form, and
  ``K = 4/3 (2 sum_{i<j} e_i e_j - sum e_i^2)``.  We solve ``m(e) = m``
  (vectorised Newton from many starts) and count the distinct ``K`` among the
  real solutions: if there are several, the leading-order geometry of the
  ring does not determine ``K``.

* G5 on the unit sphere (issue 13, point 5): regular valence-3 rings (all
  ``|p_k|`` equal, projected angles ``2 pi / 3``), rings perturbed by a
  relative amount ``delta`` (angles ``2 pi k / 3 + delta (pi / 6) u_k``, edge
  lengths ``eta (1 + delta v_k / 2)``, ``u, v ~ U(-1, 1)``: near-regular for
  small ``delta``, irregular at ``delta = 1``; also ``delta = eta^q``, rings
  that are regular up to ``O(eta^q)`` as on a smoothly refined mesh), and the valence-3 vertices of
  Table 2's random spheres (:func:`curvature.generate.random_sphere`); every
  scheme against ``K = H = 1`` (outward orientation), with G5's relative
  denominator ``|2A - S_p| / S_p``.

Outputs: ``summary.csv`` (scheme, target, converges, order, constant,
residual, err_finest), ``levels.csv``, ``ambiguity.csv`` (per patch: true K,
number of distinct K consistent with the leading-order ring, all candidates),
``sphere.csv`` (per setting, perturbation or N, level and scheme: mean and
median |error|, G5's relative denominator), ``sphere_summary.csv`` (orders),
``valence3.png``, ``valence3_sphere.png``, ``findings.md``, ``provenance.json``.

Run ``python -m experiments.studies.valence3 --config configs/valence3.yaml --out results/valence3``.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import Field

import curvature
from curvature.mesh import gather_rings, one_rings
from curvature.rings import RingGeometry
from curvature.sampling import (
    DEFAULT_PATCH_RINGS, borrelli_coefficients, patch_curvature, polar_patch, quadratic_form_on_circle, regular_rings,
)

from ..core.outcome import Outcome, cli
from ..core.fitting import fit_rows
from ..core.report import fmt, fmt_order, md_table
from ..core.plots import mpl, save_figure
from ..core.schemes import exact_truths, listed, spec_names
from ..core.patch_eval import REGULAR_CONSTRUCTION, evaluate_on_patches, patch_section, study_guard
from ..core.sweep import sweep_means, sweep_regular
from ..core.fitting import fit_power_law
from ..core.config import (
    DEFAULT_PATCH_RINGS, MAX_LIST, MAX_VERTICES, Chunk, CubicCoefficients, Fit, Float, Levels, Model, PatchRings, Runner,
    Samples, Schemes, Trials,
    check, level_values, nonempty,
)
from ..core import random_spheres
from ..core.random_spheres import sphere_exact
from ..core.runner import derive_seeds, run_tasks

#: Diagnostics measured besides the schemes (rows of summary.csv) and what they are compared with.
DIAGNOSTICS = {"G2_vs_H2": "H^2", "H_defect": "abs(H)", "G5_den_over_Sp": "0", "G5_num_over_Sp": "0", "m_k_error": "0"}
SURFACES = ("quadratic", "cubic")
THETA3 = 2.0 * np.pi * np.arange(3) / 3.0
#: B'_3 / eta^2 of the proof of Theorem 5.2 at n = 3 (theta = 2 pi / 3).
B3 = borrelli_coefficients(3)[1]

def _powers_check(xs):
    bad = [x for x in xs if not 1 <= x <= 4]
    return f"every power must be 1, 2, 3 or 4, {bad[0]!r} is not" if bad else None


class Ambiguity(Model):
    """The leading-order ambiguity of K: ``M`` patches whose leading-order ring is inverted."""

    M: Samples = 500
    n_starts: Annotated[int, Field(ge=1, le=4096)] = 64  #: Newton starts per patch
    max_iter: Annotated[int, Field(ge=1, le=10_000)] = 60


class Sphere(Model):
    """G5 on the unit sphere: ``M`` valence-3 rings per perturbation (levels: the l_1 values as eta), random spheres."""

    M: Samples = 4000
    perturbations: nonempty(Annotated[Float, Field(ge=0.0, le=1.0)]) = [0.0, 0.001, 0.01, 0.1, 1.0]  #: delta (0: regular)
    scaled_perturbations: Annotated[list[int], Field(max_length=MAX_LIST), check(_powers_check)] = [1, 2]  #: q of delta = eta^q
    N: nonempty(Annotated[int, Field(ge=100, le=MAX_VERTICES)]) = [1000, 4000, 16000, 64000]  #: Table 2's meshes
    trials: Trials = 4  #: random spheres per N


class Config(Runner):
    """``configs/valence3.yaml``."""

    M: Samples = 4000  #: random patches per kind
    chunk: Chunk = 1000  #: patches per task
    levels: Levels = Levels()  #: l_1 = 2^-3 .. 2^-10
    fit: Fit = Fit(n_finest=5)
    surfaces: nonempty(Literal[SURFACES]) = list(SURFACES)
    schemes: Schemes = ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max"]
    coefficients: CubicCoefficients = CubicCoefficients()
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the patches on which mesh-level schemes run (patch_eval)
    ambiguity: Ambiguity = Ambiguity()
    sphere: Sphere = Sphere()


# --- leading-order ring invariants --------------------------------------------


def m_of_e(e: np.ndarray) -> np.ndarray:
    """``m_k = (e_k^2 + e_{k+1}^2) / 2 + 2 e_k e_{k+1}``, (..., 3)."""
    en = np.roll(e, -1, axis=-1)
    return 0.5 * (e * e + en * en) + 2.0 * e * en


def k_of_e(e: np.ndarray) -> np.ndarray:
    """Gaussian curvature of the quadratic form with values ``e`` at ``theta = 0, 2pi/3, 4pi/3``, (...,)."""
    s1 = e.sum(axis=-1)
    s2 = (e * e).sum(axis=-1)
    return 4.0 / 3.0 * (s1 * s1 - 2.0 * s2)


def measured_m(rings: np.ndarray) -> np.ndarray:
    """``m_k = (3 - d_k^2 / eta^2) / eta^2`` from regular valence-3 rings, (M, 3).

    ``eta`` is the mean of ``|p_k|`` (all equal at a regular vertex), ``d_k = |p_{k+1} - p_k|``.
    """
    g = RingGeometry(rings)
    eta2 = g.eta2.mean(axis=1, keepdims=True)
    return (3.0 - g.d2 / eta2) / eta2


def solve_e(m: np.ndarray, starts: np.ndarray, max_iter: int) -> tuple[np.ndarray, np.ndarray]:
    """All Newton solutions of ``m_of_e(e) = m`` from the given starts, vectorised.

    Parameters
    ----------
    m : (P, 3) float ndarray
    starts : (S, 3) float ndarray
        Unit-scale starts; scaled by ``sqrt(max |m|)`` per patch.
    max_iter : int

    Returns
    -------
    e : (P, S, 3) float ndarray
    ok : (P, S) bool ndarray
        Converged: residual below ``1e-10`` times the scale of ``m``.
    """
    scale = np.sqrt(np.abs(m).max(axis=1))[:, None, None]
    e = starts[None, :, :] * scale
    mm = m[:, None, :]
    idx = np.arange(3)
    nxt = (idx + 1) % 3
    for _ in range(max_iter):
        en = np.roll(e, -1, axis=-1)
        res = m_of_e(e) - mm
        jac = np.zeros(e.shape + (3,))
        jac[..., idx, idx] = e + 2.0 * en
        jac[..., idx, nxt] = en + 2.0 * e
        with np.errstate(all="ignore"):
            try:
                step = np.linalg.solve(jac, res[..., None])[..., 0]
            except np.linalg.LinAlgError:
                step = np.linalg.lstsq(jac.reshape(-1, 3, 3)[0], res.reshape(-1, 3)[0], rcond=None)[0]  # pragma: no cover
        step = np.where(np.isfinite(step), step, 0.0)
        e = e - step
    res = np.abs(m_of_e(e) - mm).max(axis=-1)
    ok = res <= 1e-10 * np.maximum(scale[..., 0] ** 2, 1e-300)
    return e, ok


def distinct_k(kc: np.ndarray, ok: np.ndarray, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Distinct values per row of ``kc`` (only where ``ok``), vectorised.

    Returns
    -------
    count : (P,) int ndarray
    values : (P, S) float ndarray
        Sorted distinct values, NaN-padded.
    """
    v = np.sort(np.where(ok, kc, np.nan), axis=1)
    first = np.ones_like(v, dtype=bool)
    first[:, 1:] = ~(np.abs(np.diff(v, axis=1)) <= tol * (1.0 + np.abs(v[:, 1:])))
    keep = first & np.isfinite(v)
    count = keep.sum(axis=1)
    order = np.argsort(~keep, axis=1, kind="stable")
    vals = np.take_along_axis(np.where(keep, v, np.nan), order, axis=1)
    return count, vals


# --- per-task work ---------------------------------------------------------------


def chunk_errors(n: int, kinds: list, levels: list, schemes: list, qscale: float, cscale: float, seed: int,
                 patch_rings: int = DEFAULT_PATCH_RINGS) -> dict:
    """One task: ``n`` random patches at valence 3, every level; sums over the patches.

    ``schemes`` are the config's strings; the quantities are the registered
    names, then the diagnostics (whatever the schemes): ``G2_vs_H2``
    (|G2 - H^2|), ``H_defect`` (``sqrt(defect / 4 B'_3 eta^2)`` against
    ``|H|``), ``G5_den_over_Sp`` (``|2A - S_p| / S_p``), ``G5_num_over_Sp``
    (``|defect - 2 (S_p - A) H1^2| / S_p``), ``m_k_error`` (``max_k |m_k -
    m_k^exact|``) and ``eta_rms`` (the root mean square of the ``|p_k|``).

    Returns
    -------
    dict ``kind ->`` :func:`experiments.core.sweep.sweep_regular` table
    """
    rng = np.random.default_rng(seed)
    a = rng.uniform(-qscale, qscale, size=(n, 3))
    c3 = rng.uniform(-cscale, cscale, size=(n, 4))
    ex = patch_curvature(a)
    m_exact = m_of_e(quadratic_form_on_circle(a, THETA3))
    names = spec_names(schemes)

    def diagnostics(rings, vals):
        g2 = vals["G2"] if "G2" in names else curvature.ring_curvature(rings, "G2", n_threads=1)
        g = RingGeometry(rings)
        with np.errstate(all="ignore"):
            s_p, area = g.module, g.area_g5
            h1 = g.mean_curvature
            eta2 = g.eta2.mean(axis=1)
            h_defect = np.sqrt(np.maximum(g.defect, 0.0) / (4.0 * B3 * eta2))
            den = np.abs(2.0 * area - s_p) / s_p
            num = np.abs(g.defect - 2.0 * (s_p - area) * h1 * h1) / s_p
        return {"G2_vs_H2": (g2, ex["H"] ** 2), "H_defect": (h_defect, np.abs(ex["H"])),
                "G5_den_over_Sp": (den, None), "G5_num_over_Sp": (num, None),
                "m_k_error": (np.abs(measured_m(rings) - m_exact).max(axis=1), None), "eta_rms": (np.sqrt(eta2), None)}

    return {kind: sweep_regular([3], levels, schemes, {"coeffs": a, "cubic": c3 if kind == "cubic" else None},
                                extra=diagnostics, patch_rings=patch_rings) for kind in kinds}


def ambiguity(n_patches: int, n_starts: int, max_iter: int, qscale: float, seed: int) -> tuple[pd.DataFrame, np.ndarray, np.ndarray]:
    """Distinct K consistent with the leading-order data of a regular valence-3 ring, per patch.

    Returns
    -------
    table : DataFrame, one row per patch
    a : (P, 3) float ndarray
        The patches.
    a_alt : (P, 3) float ndarray
        Per patch, the other quadratic patch with the same ``m`` whose K is farthest
        from the true one (NaN where there is none).
    """
    rng = np.random.default_rng(seed)
    a = rng.uniform(-qscale, qscale, size=(n_patches, 3))
    k_true = patch_curvature(a)["K"]
    e_true = quadratic_form_on_circle(a, THETA3)
    m = m_of_e(e_true)
    starts = rng.normal(size=(n_starts, 3))
    e, ok = solve_e(m, starts, max_iter)
    kc = k_of_e(e)
    count, vals = distinct_k(kc, ok)
    found_true = (np.abs(vals - k_true[:, None]) <= 1e-6 * (1.0 + np.abs(k_true[:, None]))).any(axis=1)
    width = int(max(count.max(), 1))
    df = pd.DataFrame({"K_true": k_true, "K_from_e": k_of_e(e_true), "n_distinct_K": count, "true_K_found": found_true})
    for j in range(width):
        df[f"K_candidate_{j + 1}"] = vals[:, j]
    # The farthest alternative patch: e -> (a20, a11, a02) through the 3x3 system e_k = a . (c^2, c s, s^2).
    gap = np.where(ok, np.abs(kc - k_true[:, None]), -1.0)
    best = np.argmax(gap, axis=1)
    e_alt = np.take_along_axis(e, best[:, None, None], axis=1)[:, 0]
    c, sn = np.cos(THETA3), np.sin(THETA3)
    basis = np.stack([c * c, c * sn, sn * sn], axis=1)  # (3 directions, 3 coefficients)
    a_alt = np.linalg.solve(basis, e_alt.T).T
    has_alt = np.take_along_axis(gap, best[:, None], axis=1)[:, 0] > 1e-6 * (1.0 + np.abs(k_true))
    a_alt[~has_alt] = np.nan
    df["K_alt"] = np.where(has_alt, patch_curvature(np.where(has_alt[:, None], a_alt, 0.0))["K"], np.nan)
    return df, a, a_alt


def twin_rings(a: np.ndarray, a_alt: np.ndarray, levels: list) -> pd.DataFrame:
    """Regular valence-3 rings of two patches with the same ``m``, at equal eta: how far apart are they?

    For each level the first patch uses ``l_1 = level``; the second gets the ``l_1``
    giving the same ``eta = |p_1|`` (stable root of eq:lk).  Reported per level
    (means over the pairs): eta, ``max_k |d_k - d'_k| / eta``, ``max_k |gamma_k - gamma'_k|``,
    ``|defect - defect'| / defect``, ``|G2 - G2'|``, ``|G5 - G5'|`` and ``|K - K'|``.
    """
    k1, k2 = patch_curvature(a)["K"], patch_curvature(a_alt)["K"]
    e1_alt = a_alt[:, 0]  # e at theta_1 = 0 is a20
    rows = []
    for l1 in levels:
        r1 = regular_rings(a, 3, l1)
        eta2 = (r1[:, 0] ** 2).sum(axis=1)
        l1_alt = np.sqrt(2.0 * eta2 / (1.0 + np.sqrt(1.0 + 4.0 * e1_alt * e1_alt * eta2)))
        r2 = regular_rings(a_alt, 3, l1_alt)
        g1, g2 = RingGeometry(r1), RingGeometry(r2)
        v1 = curvature.ring_curvature(r1, ["G2", "G5", "defect"], n_threads=1)
        v2 = curvature.ring_curvature(r2, ["G2", "G5", "defect"], n_threads=1)
        rows.append(
            {
                "l1": l1,
                "eta": float(np.sqrt(eta2).mean()),
                "d_rel_diff": float((np.abs(np.sqrt(g1.d2) - np.sqrt(g2.d2)).max(axis=1) / np.sqrt(eta2)).mean()),
                "gamma_diff": float(np.abs(g1.gamma - g2.gamma).max(axis=1).mean()),
                "defect_rel_diff": float((np.abs(v1["defect"] - v2["defect"]) / np.abs(v1["defect"])).mean()),
                "G2_diff": float(np.abs(v1["G2"] - v2["G2"]).mean()),
                "G5_diff": float(np.abs(v1["G5"] - v2["G5"]).mean()),
                "K_diff": float(np.abs(k1 - k2).mean()),
            }
        )
    return pd.DataFrame(rows)


# --- valence 3 on the unit sphere: regular, near-regular, irregular -----------------


def sphere_rings(eta: float, u: np.ndarray, v: np.ndarray, delta: float) -> np.ndarray:
    """Valence-3 one-rings on the unit sphere about ``p = (0, 0, 1)``, counter-clockwise about the outward normal.

    Neighbour ``k`` lies at the geodesic distance ``psi_k = eta (1 + delta v_k / 2)``
    in the direction ``phi_k = 2 pi k / 3 + delta (pi / 6) u_k``; ``delta = 0``
    is a regular vertex (Definition 2.1), and for ``delta <= 1`` consecutive
    directions stay between ``pi / 3`` and ``pi`` apart.

    Parameters
    ----------
    eta : float
        Geodesic edge length of the regular ring.
    u, v : (M, 3) float ndarray
        Perturbation draws in ``[-1, 1]``.
    delta : float
        Relative perturbation, ``0 <= delta <= 1``.

    Returns
    -------
    rings : (M, 3, 3) float ndarray
        ``p_k - p``.
    """
    phi = THETA3[None, :] + delta * (np.pi / 6.0) * u
    psi = eta * (1.0 + 0.5 * delta * v)
    sp = np.sin(psi)
    return np.stack([sp * np.cos(phi), sp * np.sin(phi), -2.0 * np.sin(0.5 * psi) ** 2], axis=-1)


def sphere_height(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The unit sphere through the origin, outward normal ``+z`` there: ``z = sqrt(1 - x^2 - y^2) - 1``."""
    with np.errstate(invalid="ignore"):
        return np.sqrt(1.0 - x * x - y * y) - 1.0


def sphere_patches(rings: np.ndarray):
    """``build(k') -> (V, F, centres)``: polar patches on the unit sphere around valence-3 rings at its pole.

    The one-ring is `rings` verbatim; ring ``j`` has ``3 j`` vertices at radius ``j l1`` (``l1``: the ring's
    mean projected radius) lifted onto the sphere; at most ``floor(0.9 / max l1)`` rings, so that the patch
    stays on the upper hemisphere (at the paper's levels, ``l1 <= 1/8``, every ``k <= 7``).
    """
    l1 = np.hypot(rings[..., 0], rings[..., 1]).mean(axis=1)
    cap = max(int(0.9 / float(l1.max())), 1)
    return lambda kk: polar_patch(rings, sphere_height, l1, rings=min(kk, cap), separate=True)


def _sphere_stats(rings: np.ndarray, schemes: list, build, k: int = DEFAULT_PATCH_RINGS) -> dict:
    """Per ring: |error| of every scheme against K = H = 1, G5's relative denominator and the mean edge length.

    ``build(k) -> (V, F, centres)`` gives the mesh on which mesh-level schemes run (a whole mesh ignores ``k``).
    """
    vals = evaluate_on_patches(rings, schemes, build, k)
    truth = exact_truths(schemes, sphere_exact(rings.shape[0]))
    g = RingGeometry(rings)
    with np.errstate(all="ignore"):
        den = np.abs(2.0 * g.area_g5 - g.module) / g.module
    return {"err": {s: np.abs(vals[s] - truth[s]) for s in truth}, "den": den,
            "eta": np.sqrt(g.eta2).mean(axis=1)}


def sphere_perturbed(delta: float, power: int, n: int, levels: list, schemes: list, seed: int,
                     patch_rings: int = DEFAULT_PATCH_RINGS) -> list:
    """One task: `n` rings of perturbation ``delta * eta^power`` at every level (the same draws at every level).

    ``power = 0``: a fixed relative perturbation ``delta`` (setting ``perturbed``);
    ``power = q > 0``: ``delta = eta^q`` (setting ``delta = eta^q``, column delta NaN).

    Returns
    -------
    list of dict
        One row per level and scheme (see :func:`_sphere_rows`).
    """
    rng = np.random.default_rng(seed)
    u, v = rng.uniform(-1.0, 1.0, size=(2, n, 3))
    rows = []
    for li, eta in enumerate(levels):
        d = float(delta) if power == 0 else min(float(eta) ** power, 1.0)
        rings = sphere_rings(float(eta), u, v, d)
        st = _sphere_stats(rings, schemes, sphere_patches(rings), patch_rings)
        key = ({"setting": "perturbed", "delta": float(delta)} if power == 0
               else {"setting": f"delta = eta^{power}", "delta": np.nan})
        rows += _sphere_rows(st, {**key, "N": 0, "level": li})
    return rows


def sphere_mesh(N: int, trial: int, schemes: list, seed: int) -> dict:
    """One task: the valence-3 vertices of one random unit sphere (outward), per-ring statistics."""
    v, f = random_spheres.sphere_mesh(N, seed)
    vid, rid = one_rings(v, f).get(3, (np.empty(0, np.int64), np.empty((0, 3), np.int64)))
    if vid.size == 0:
        return {"N": N, "trial": trial, "n": 0}
    # mesh-level schemes run on the sphere itself (their values at its valence-3 vertices)
    return {"N": N, "trial": trial, "n": int(vid.size),
            **_sphere_stats(gather_rings(v, vid, rid), schemes, lambda k: (v, f, vid))}


def _sphere_rows(st: dict, key: dict) -> list:
    """Rows of sphere.csv from per-ring statistics `st` (mean and median |error| over the finite values)."""
    rows = []
    den = st["den"][np.isfinite(st["den"])]
    for s, e in st["err"].items():
        ok = np.isfinite(e)
        rows.append({**key, "eta": float(st["eta"].mean()), "scheme": s, "n_rings": int(e.size),
                     "n_undefined": int((~ok).sum()),
                     "mean": float(e[ok].mean()) if ok.any() else np.nan,
                     "median": float(np.median(e[ok])) if ok.any() else np.nan,
                     "G5_den_over_Sp_median": float(np.median(den)) if den.size else np.nan,
                     "G5_den_over_Sp_min": float(den.min()) if den.size else np.nan})
    return rows


def sphere_study(cfg: dict, specs: list, levels: list) -> tuple[pd.DataFrame, pd.DataFrame, list]:
    """Every scheme at valence-3 vertices of the unit sphere: perturbed rings and random spheres.

    Returns
    -------
    table : DataFrame
        sphere.csv: setting (``perturbed`` / ``random sphere``), delta, N, level, eta, scheme,
        n_rings, n_undefined, mean and median |error|, median and min of G5's ``|2A - S_p| / S_p``.
    fits : DataFrame
        sphere_summary.csv: per setting, delta and scheme, the fit of the mean (and median) |error|
        against eta (:func:`experiments.core.fitting.fit_rows`).
    seeds : list of int
    """
    sp = cfg["sphere"]
    cases = [(d, 0) for d in sorted(set(sp["perturbations"]))] + [(1.0, q) for q in sorted(set(sp["scaled_perturbations"]))]
    Ns = sorted(set(sp["N"]))
    n_pert = len(cases)
    seeds = derive_seeds(cfg["seed"], n_pert + len(Ns) * sp["trials"], salt=(3,))
    run = dict(n_jobs=cfg["n_jobs"], backend=cfg["backend"], scheduler=cfg["scheduler"])
    pert = run_tasks(sphere_perturbed, [dict(delta=d, power=q, n=sp["M"], levels=levels, schemes=specs, seed=sd,
                                             patch_rings=cfg["patch_rings"])
                                        for (d, q), sd in zip(cases, seeds)], desc="valence3/sphere", **run)
    mesh_tasks = [dict(N=N, trial=t, schemes=specs) for N in Ns for t in range(sp["trials"])]
    for t, sd in zip(mesh_tasks, seeds[n_pert:]):
        t["seed"] = sd
    meshes = run_tasks(sphere_mesh, mesh_tasks, desc="valence3/random spheres", **run)
    rows = [r for part in pert for r in part]
    tail = {}
    for li, N in enumerate(Ns):
        got = [m for m in meshes if m["N"] == N and m["n"] > 0]
        if not got:
            continue
        st = {"err": {s: np.concatenate([m["err"][s] for m in got]) for s in got[0]["err"]},
              "den": np.concatenate([m["den"] for m in got]), "eta": np.concatenate([m["eta"] for m in got])}
        rows += _sphere_rows(st, {"setting": "random sphere", "delta": np.nan, "N": int(N), "level": li})
        tail = {s: _tail(e, st["den"]) for s, e in st["err"].items()}  # at the largest N
    table = pd.DataFrame(rows)
    fits = []
    for (setting, delta), g in table.groupby(["setting", "delta"], sort=False, dropna=False):
        names = list(dict.fromkeys(g["scheme"]))
        per = {s: g[g.scheme == s].sort_values("eta") for s in names}
        eta = per[names[0]]["eta"].to_numpy()
        n_fit = min(cfg["fit"]["n_finest"], eta.size)
        if eta.size < 2:
            continue
        med = {r["scheme"]: r for r in fit_rows(eta, {s: per[s]["median"].to_numpy() for s in names}, n_fit, cfg["fit"]["min_order"])}
        for r in fit_rows(eta, {s: per[s]["mean"].to_numpy() for s in names}, n_fit, cfg["fit"]["min_order"]):
            fin = per[r["scheme"]].iloc[0]
            fits.append({"setting": setting, "delta": delta, **r, "order_median": med[r["scheme"]]["order"],
                         "median_finest": float(fin["median"]), "eta_finest": float(fin["eta"]),
                         "n_rings_finest": int(fin["n_rings"]),
                         "G5_den_over_Sp_median_finest": float(fin["G5_den_over_Sp_median"]),
                         **(tail.get(r["scheme"], {}) if setting == "random sphere" else {})})
    return table, pd.DataFrame(fits), seeds


def _tail(err: np.ndarray, den: np.ndarray) -> dict:
    """How much of the mean |error| the worst 1 % of the rings carry, how regular they are, and the rank correlation
    of |error| with G5's relative denominator (finite values)."""
    from scipy.stats import spearmanr

    ok = np.isfinite(err) & np.isfinite(den)
    e, d = err[ok], den[ok]
    if e.size < 2 or e.sum() == 0.0:
        return {"worst1pct_share": np.nan, "worst1pct_den_median": np.nan, "spearman_err_den": np.nan}
    k = max(1, int(np.ceil(0.01 * e.size)))
    worst = np.argsort(-e)[:k]
    return {"worst1pct_share": float(e[worst].sum() / e.sum()), "worst1pct_den_median": float(np.median(d[worst])),
            "spearman_err_den": float(spearmanr(e, d).statistic)}


def _sphere_text(fits: pd.DataFrame, table: pd.DataFrame, schemes: list, min_order: float) -> str:
    """The findings paragraph of the sphere measurement (G5 if run, and every scheme's verdict)."""
    if fits.empty:
        return ""
    pert = fits[fits.setting == "perturbed"]
    scaled = fits[fits.setting.str.startswith("delta = eta^")]
    mesh = fits[fits.setting == "random sphere"]

    def verdict(rows):
        return "; ".join(
            f"{r.scheme} exact to rounding (mean |error| {fmt(r.err_finest)})"
            if max(abs(r.err_finest), abs(r.err_coarsest)) < 1e-12 else
            f"{r.scheme} {'converges' if r.converges else 'does not converge'} (order {fmt_order(r.order)}, "
            f"mean |error| {fmt(r.err_coarsest)} -> {fmt(r.err_finest)})" for r in rows.itertuples())

    parts = []
    if "G5" in schemes:
        g5 = pert[pert.scheme == "G5"]
        by = ", ".join(
            f"delta = {fmt(r.delta)}: {'converges' if r.converges else 'fails'} (order {fmt_order(r.order)}, mean |G5 - 1| "
            f"{fmt(r.err_coarsest)} -> {fmt(r.err_finest)}, median {fmt(r.median_finest)}; median |2A - S_p| / S_p "
            f"{fmt(r.G5_den_over_Sp_median_finest)})" for r in g5.itertuples())
        gs = scaled[scaled.scheme == "G5"]
        by_s = ", ".join(
            f"{r.setting}: {'converges' if r.converges else 'fails'} (order {fmt_order(r.order)}, mean |G5 - 1| "
            f"{fmt(r.err_coarsest)} -> {fmt(r.err_finest)}; median |2A - S_p| / S_p {fmt(r.G5_den_over_Sp_median_finest)})"
            for r in gs.itertuples())
        fail = [r for r in g5.itertuples() if not r.converges]
        conv = [r for r in g5.itertuples() if r.converges]
        big = [r for r in conv if r.err_coarsest > 0.1]
        eta_f = fmt(float(g5["eta_finest"].iloc[0])) if len(g5) else "nan"
        eta_c = fmt(float(table[table.setting == "perturbed"]["eta"].max())) if len(g5) else "nan"
        gm = mesh[mesh.scheme == "G5"]
        sq = gs[gs.setting == "delta = eta^2"]
        # at the random spheres' vertices the verdict is on the median (the typical, irregular vertex): the mean is
        # carried by the few nearly regular ones (reported below)
        med_conv = bool(len(gm)) and bool((gm["order_median"] >= min_order).all())
        claim = (len(fail) > 0 and min(r.delta for r in fail) == 0.0 and med_conv
                 and (sq.empty or not bool(sq["converges"].any())))
        parts.append(
            ("**G5 on the sphere: regular and near-regular valence-3 rings fail, irregular ones converge.** " if claim
             else "**G5 at valence-3 vertices of the sphere.** ")
            + f"Valence-3 rings on the unit sphere (K = H = 1), edge lengths eta down to {eta_f}, perturbed by a relative "
            f"delta (angles 2 pi k / 3 + delta (pi / 6) u_k, lengths eta (1 + delta v_k / 2), u, v ~ U(-1, 1)): {by}"
            + (f"; with a perturbation that vanishes as the ring shrinks, {by_s}" if by_s else "") + ". "
            + ((f"So G5 fails on the regular ring (delta = 0)" if max(r.delta for r in fail) == 0.0
                else f"So G5 fails at delta <= {fmt(max(r.delta for r in fail))}") if fail
               else "G5 converges at every fixed delta")
            + (f"; at a fixed delta > 0 it converges eventually, with a constant that grows as delta shrinks "
               f"(mean error >= 0.1 at eta = {eta_c} for delta = {', '.join(fmt(r.delta) for r in big)})" if big else "")
            + ". The denominator 2A - S_p is O(delta) + O(eta^2) relative to S_p: G5 is the 0/0 of the regular ring "
            "until eta^2 is small against delta, so rings that are regular up to O(eta^2) never leave it.")
        if len(gm):
            r = gm.iloc[0]
            mt = table[(table.setting == "random sphere") & (table.scheme == "G5")].sort_values("N")
            parts.append(
                f"On Table 2's random spheres (N = {', '.join(str(int(n)) for n in mt['N'])}; "
                f"{', '.join(str(int(n)) for n in mt['n_rings'])} valence-3 vertices pooled over the trials), the "
                f"valence-3 vertices are irregular (median |2A - S_p| / S_p = {fmt(r.G5_den_over_Sp_median_finest)} at the "
                f"finest N, smallest {fmt(float(mt['G5_den_over_Sp_min'].iloc[-1]))}) and G5 "
                f"{'converges' if med_conv else 'does not converge'} there (typical vertex: median order "
                f"{fmt_order(r.order_median)}; mean {'converging' if r.converges else 'not converging'}): mean |G5 - 1| "
                f"{', '.join(fmt(x) for x in mt['mean'])} (order {fmt_order(r.order)} in eta; median "
                f"{', '.join(fmt(x) for x in mt['median'])}, order {fmt_order(r.order_median)}"
                + f"; at the finest N the worst 1 % of these vertices carry {fmt(100 * r.worst1pct_share)} % of the mean, "
                f"with median |2A - S_p| / S_p = {fmt(r.worst1pct_den_median)}: the nearly regular ones; Spearman "
                f"correlation of |G5 - 1| with |2A - S_p| / S_p {fmt(r.spearman_err_den, 2)}).")
    else:
        parts.append("**Valence 3 on the sphere.** G5 not run (not among the schemes).")
    reg = pert[pert.delta == pert.delta.min()] if len(pert) else pert
    if len(reg):
        parts.append(f"All schemes at delta = {fmt(float(reg.delta.iloc[0]))}: {verdict(reg)}.")
    if len(mesh):
        parts.append(f"At the random spheres' valence-3 vertices: {verdict(mesh)}.")
    if "G2" in schemes:
        parts.append("(On the sphere every point is umbilic, H^2 = K, so G2 = defect / S_p -> H^2 is right there even at "
                     "the regular ring; on the non-umbilic patches above it is not.)")
    return " ".join(parts)


def compute(cfg: dict) -> Outcome:
    """Every scheme at regular valence-3 vertices, G5's 0/0, and the leading-order ambiguity of K."""
    levels = sorted(set(level_values(cfg["levels"]).tolist()), reverse=True)
    if len(levels) < 2 or cfg["fit"]["n_finest"] < 2:
        raise ValueError("levels/fit.n_finest: a power-law fit needs at least 2 levels")
    kinds = list(dict.fromkeys(cfg["surfaces"]))
    specs = list(dict.fromkeys(cfg["schemes"]))
    schemes = spec_names(specs)
    sizes = [cfg["chunk"]] * (cfg["M"] // cfg["chunk"]) + ([cfg["M"] % cfg["chunk"]] if cfg["M"] % cfg["chunk"] else [])
    tasks = [dict(n=k, kinds=kinds, levels=levels, schemes=specs, qscale=cfg["coefficients"]["scale"], cscale=cfg["coefficients"]["cubic_scale"],
                  patch_rings=cfg["patch_rings"]) for k in sizes]
    seeds = derive_seeds(cfg["seed"], len(tasks) + 1)
    moved = study_guard(cfg, specs, [3], levels, kinds, where="valence3")
    parts = run_tasks(chunk_errors, tasks, seed=cfg["seed"], n_jobs=cfg["n_jobs"], backend=cfg["backend"], scheduler=cfg["scheduler"], desc="valence3")
    amb_cfg = cfg["ambiguity"]
    amb, a_amb, a_alt = ambiguity(amb_cfg["M"], amb_cfg["n_starts"], amb_cfg["max_iter"], cfg["coefficients"]["scale"], seeds[-1])
    has = np.isfinite(a_alt).all(axis=1)
    twins = twin_rings(a_amb[has], a_alt[has], levels) if has.any() else pd.DataFrame()

    targets = dict(DIAGNOSTICS)
    for name, spec in zip(schemes, specs):
        rec = curvature.get_scheme(spec)
        targets[name] = "abs(H)" if rec.estimates == "H" and not rec.signed else rec.estimates
    rows, lv_rows = [], []
    for kind in kinds:
        _, means = sweep_means([p[kind] for p in parts], 3)
        eta = means.pop("eta_rms")
        extra = {k: means.pop(k) for k in ("G5_den_over_Sp", "G5_num_over_Sp", "m_k_error")}
        names = list(means)  # the schemes, G2_vs_H2, H_defect
        mean_err = means
        for r in fit_rows(eta, {**mean_err, **extra}, cfg["fit"]["n_finest"], cfg["fit"]["min_order"]):
            r["target"] = targets[r["scheme"]]
            rows.append({"surface": kind, **r})
        for li in range(len(levels)):
            lv_rows.append(
                {"surface": kind, "l1": levels[li], "eta": eta[li], **{f"err_{s}": mean_err[s][li] for s in names}, **{k: v[li] for k, v in extra.items()}}
            )
    summary = pd.DataFrame(rows)[["surface", "scheme", "target", "converges", "order", "constant", "residual", "err_coarsest", "err_finest", "n_points"]]
    lv = pd.DataFrame(lv_rows)
    sph, sph_fits, sph_seeds = sphere_study(cfg, specs, levels)
    findings = _findings(cfg, summary, lv, amb, kinds, twins, cfg["fit"]["n_finest"], schemes)
    text = _sphere_text(sph_fits, sph, schemes, cfg["fit"]["min_order"])
    readings = _readings_text(sph, sph_fits, summary)
    if readings:
        text = (text + " " + readings) if text else readings
    if text:
        head, sep, rest = findings.partition("\n**Can any one-ring scheme work?**")
        findings = head + text + "\n" + sep + rest if sep else findings + "\n\n" + text
    findings += patch_section(specs, cfg["patch_rings"], moved, REGULAR_CONSTRUCTION + "; on the unit sphere, "
                              "polar rings lifted onto the sphere around the perturbed rings (at most 0.9 / l1 "
                              "rings), and the random spheres themselves at their valence-3 vertices")
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": lv, "ambiguity.csv": amb, "twins.csv": twins,
                "sphere.csv": sph, "sphere_summary.csv": sph_fits},
        figures={"valence3.png": lambda p: _plot(p, lv, amb, kinds, schemes),
                 "valence3_sphere.png": lambda p: _plot_sphere(p, sph, schemes)},
        findings=findings,
        result_columns={"summary.csv": ["order", "err_finest"], "sphere.csv": ["mean", "median"]},
        seeds={"master": cfg["seed"], "tasks": seeds[:-1], "ambiguity": seeds[-1], "sphere": sph_seeds},
        extra={"experiment": "valence3", "B3_over_eta2": B3},
    )


def _readings_text(sph: pd.DataFrame, sph_fits: pd.DataFrame, summary: pd.DataFrame) -> str:
    """G5 against G5_cyclic (the two readings of Section 5's phi_{n+1}) at the regular valence-3 ring, if both run."""
    if sph.empty or not {"G5", "G5_cyclic"} <= set(sph.scheme):
        return ""
    reg = sph[(sph.setting == "perturbed") & (sph.delta == 0.0)]
    c = reg[(reg.scheme == "G5_cyclic") & np.isfinite(reg["mean"])].sort_values("eta", ascending=False)
    g5 = reg[reg.scheme == "G5"].sort_values("eta")
    f = sph_fits[(sph_fits.setting == "perturbed") & (sph_fits.delta == 0.0)].set_index("scheme")
    if c.empty or g5.empty or "G5_cyclic" not in f.index:
        return ""
    scaled = (c["mean"] * c["eta"] ** 2).to_numpy()
    lost = reg[(reg.scheme == "G5_cyclic") & (reg.n_undefined == reg.n_rings)]
    out = (f"**The two readings of G5's phi_(n+1).** G5 reads it as phi_n + gamma_1, G5_cyclic as phi_1. At the "
           f"regular valence-3 ring of the unit sphere G5 tends to a wrong finite limit (mean |G5 - 1| = "
           f"{fmt(float(g5['mean'].iloc[0]))} at eta = {fmt(float(g5['eta'].iloc[0]))}), while G5_cyclic diverges: "
           f"mean |G5_cyclic - 1| = {', '.join(fmt(x) for x in c['mean'])} at eta = "
           f"{', '.join(fmt(x) for x in c['eta'])} (fitted order {fmt_order(f.loc['G5_cyclic', 'order'])}, i.e. like "
           f"eta^{fmt_order(f.loc['G5_cyclic', 'order'])}; |G5_cyclic - 1| eta^2 = "
           f"{', '.join(fmt(x) for x in scaled)})")
    if len(lost):
        out += (f", and from eta = {fmt(float(lost['eta'].max()))} its denominator is lost to rounding "
                "(|2A - S_p| <= 1e-9 S_p: NaN)")
    s = summary.set_index(["surface", "scheme"])
    quad = [k for k in s.index if k[1] == "G5_cyclic"]
    if quad:
        out += ("; on the quadratic and cubic patches neither reading converges (limit errors "
                + ", ".join(f"{k[0]}: G5 {fmt(s.loc[(k[0], 'G5'), 'err_finest'])}, G5_cyclic "
                            f"{fmt(s.loc[k, 'err_finest'])}" for k in quad if (k[0], "G5") in s.index) + ")")
    rs = sph_fits[(sph_fits.setting == "random sphere")].set_index("scheme")
    if {"G5", "G5_cyclic"} <= set(rs.index):
        out += (f". At Table 2's irregular valence-3 vertices both converge (median order "
                f"{fmt_order(rs.loc['G5', 'order_median'])} and {fmt_order(rs.loc['G5_cyclic', 'order_median'])})")
    return out + ". The readings agree to leading order wherever 2A - S_p stays away from 0 (n >= 5)."


def _scheme_text(s, name: str, what: str) -> str:
    """``name``'s order and limit error from the summary rows `s` (indexed by scheme), or 'not run'."""
    if name not in s.index:
        return f"{name} ({what}) not run"
    return (f"{name} {'converges' if s.loc[name, 'converges'] else 'does not converge'} (order "
            f"{fmt_order(s.loc[name, 'order'])}, limit error {fmt(s.loc[name, 'err_finest'])})")


def _findings(cfg, summary, lv, amb, kinds, twins, n_fit, schemes) -> str:
    k_schemes = [x for x in schemes if curvature.get_scheme(x).estimates == "K"]
    others = [x for x in schemes if x not in k_schemes and x not in ("H1", "k_min", "k_max")]
    lines = [
        "# Regular vertices of valence 3 (the open problem of Section 6)",
        "",
        f"{cfg['M']} random patches per kind (a ~ U(+-{fmt(cfg['coefficients']['scale'])})"
        + (f", cubic ~ U(+-{fmt(cfg['coefficients']['cubic_scale'])})" if "cubic" in kinds else "")
        + f"), l1 = {fmt(max(level_values(cfg['levels'])))} .. {fmt(min(level_values(cfg['levels'])))}, orders on the {cfg['fit']['n_finest']} finest levels "
        f"(fit against eta; 'converges' = order >= {fmt(cfg['fit']['min_order'])}).",
        "",
    ]
    for kind in kinds:
        s = summary[summary["surface"] == kind].set_index("scheme")
        conv_g = [x for x in k_schemes if s.loc[x, "converges"]]
        h1 = (f"H1 converges with order {fmt_order(s.loc['H1', 'order'])}" if "H1" in s.index and s.loc["H1", "converges"]
              else _scheme_text(s, "H1", "unsigned H"))
        if "k_min" in s.index and "k_max" in s.index:
            kk = (f"k_min/k_max (through G5) "
                  f"{'converge' if s.loc['k_min', 'converges'] and s.loc['k_max', 'converges'] else 'do not converge'} "
                  f"(limit errors {fmt(s.loc['k_min', 'err_finest'])}, {fmt(s.loc['k_max', 'err_finest'])})")
        else:
            kk = "; ".join(_scheme_text(s, x, "through G5") for x in ("k_min", "k_max"))
        g5 = (f"G5 is a 0/0 quotient whose limit is wrong (error {fmt(s.loc['G5', 'err_finest'])}, order "
              f"{fmt_order(s.loc['G5', 'order'])}) rather than a blow-up" if "G5" in s.index
              else "G5 (not run) is a 0/0 quotient")
        lines += [
            f"**{kind} patches.** Gaussian-curvature schemes converging: {', '.join(conv_g) or 'none'}; limit errors "
            + (", ".join(f"{x} {fmt(s.loc[x, 'err_finest'])}" for x in k_schemes) or "none (no scheme of K run)")
            + f" (mean |K| = {fmt(amb['K_true'].abs().mean())} on the ambiguity sample). "
            f"{h1}; {kk}. "
            + ("".join(f"{_scheme_text(s, x, curvature.get_scheme(x).estimates)}; " for x in others))
            + f"G5's denominator: mean |2A - S_p| / S_p falls with order {fmt_order(s.loc['G5_den_over_Sp', 'order'])} "
            f"(to {fmt(s.loc['G5_den_over_Sp', 'err_finest'])}), and so does its numerator / S_p (order {fmt_order(s.loc['G5_num_over_Sp', 'order'])}): "
            f"{g5}. The defect sees only H: |G2 - H^2| -> 0 with order {fmt_order(s.loc['G2_vs_H2', 'order'])} "
            f"(error {fmt(s.loc['G2_vs_H2', 'err_finest'])}), and sqrt(defect / 4B'_3) recovers |H| with order {fmt_order(s.loc['H_defect', 'order'])}.",
            "",
        ]
    n_amb = int((amb["n_distinct_K"] > 1).sum())
    found = float(amb["true_K_found"].mean())
    cnt = amb["n_distinct_K"].value_counts().sort_index()
    kc = amb[[c for c in amb.columns if c.startswith("K_candidate_")]].to_numpy()
    spread = np.nanmax(kc, axis=1) - np.nanmin(kc, axis=1)
    kt = amb["K_true"].to_numpy()
    is_max = float(np.mean(np.abs(np.nanmax(kc, axis=1) - kt) <= 1e-6 * (1.0 + np.abs(kt))))
    mk = summary[summary["scheme"] == "m_k_error"].set_index("surface")
    lines += [
        "**Can any one-ring scheme work?** To leading order a regular valence-3 ring is (eta, m_1, m_2, m_3) with "
        "m_k = (e_k^2 + e_{k+1}^2)/2 + 2 e_k e_{k+1} (checked: the measured m_k converge to it with order "
        + ", ".join(f"{fmt_order(mk.loc[k, 'order'])} on {k}" for k in kinds)
        + f" patches). Inverting m for {len(amb)} random quadratic patches ({cfg['ambiguity']['n_starts']} Newton starts each; "
        f"the true K was among the solutions for {fmt(100 * found)} % of them): {n_amb} patches ({fmt(100 * n_amb / len(amb))} %) "
        "admit more than one quadratic patch, with different K, giving the same leading-order ring; "
        + "counts of distinct K: "
        + ", ".join(f"{int(k)}: {int(v)}" for k, v in cnt.items())
        + f"; median spread max K - min K = {fmt(np.median(spread))}. The true K is the largest candidate for "
        f"{fmt(100 * is_max)} % of the patches, so not even a selection rule like 'take the largest' recovers it always. "
        + _twin_text(twins, n_fit)
        + "So, unlike valence 4, the valence-3 ring does depend on the surface beyond H, but only up to a finite ambiguity: "
        "K is not a function of the leading-order ring geometry, and a convergent scheme would have to separate candidates "
        "from O(eta^2)-relative corrections of the angles, which cubic terms perturb at O(eta). No linear combination of the "
        "defect, H1 and the areas can do it (the defect and S_p carry H^2 only, as above). This is evidence, not a proof, "
        "that no convergent one-ring scheme exists at regular valence-3 vertices.",
        "",
        "## Summary",
        "",
        md_table(summary),
    ]
    return "\n".join(lines)


def _twin_text(twins, n_fit) -> str:
    if twins.empty:
        return ""
    eta = twins["eta"].to_numpy()
    fo = {c: fit_power_law(eta, twins[c].to_numpy(), n_fit).order for c in ("d_rel_diff", "gamma_diff", "defect_rel_diff", "G2_diff", "G5_diff")}
    fin = twins.iloc[int(np.argmin(eta))]
    g5min = twins.iloc[int(np.argmin(twins["G5_diff"].to_numpy()))]
    return (
        f"Built explicitly (each patch against its farthest twin, mean |K - K'| = {fmt(fin['K_diff'])}), the two regular rings "
        f"at equal eta differ in edge lengths by {fmt(fin['d_rel_diff'])} eta (order {fmt_order(fo['d_rel_diff'])}) and in corner "
        f"angles by {fmt(fin['gamma_diff'])} rad (order {fmt_order(fo['gamma_diff'])}) at eta = {fmt(fin['eta'])}; their defects "
        f"differ by a relative {fmt(fin['defect_rel_diff'])} (order {fmt_order(fo['defect_rel_diff'])}), |G2 - G2'| = "
        f"{fmt(fin['G2_diff'])} (order {fmt_order(fo['G2_diff'])}; G1, G3, G4 divide the same defects by areas that are functions of eta and the d_k, which agree to relative O(eta^4)), "
        f"and |G5 - G5'| falls to {fmt(g5min['G5_diff'])} at eta = {fmt(g5min['eta'])} before round-off in its 0/0 quotient takes over "
        f"({fmt(fin['G5_diff'])} at the finest level): the schemes give both twins the same limit. "
    )


def _plot(path, lv, amb, kinds, schemes):
    plt = mpl()
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6))
    ax = axes[0]
    styles = {"quadratic": "-", "cubic": "--"}
    cmap = plt.get_cmap("tab10")
    shown = listed(["G1", "G2", "G4_mixed", "G5", "H1", "k_min"], schemes)
    shown += [x for x in schemes if not curvature.get_scheme(x).builtin] + ["G2_vs_H2"]
    for kind in kinds:
        d = lv[lv["surface"] == kind]
        for j, s in enumerate(shown):
            ax.loglog(d["eta"], d[f"err_{s}"], styles[kind], color=cmap(j), label=(s if s != "G2_vs_H2" else "|G2 - H^2|") if kind == kinds[0] else None)
    ax.set_xlabel("eta")
    ax.set_ylabel("mean |error|")
    ax.set_title("valence 3: errors (solid quadratic, dashed cubic)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[1]
    for kind in kinds:
        d = lv[lv["surface"] == kind]
        ax.loglog(d["eta"], d["G5_den_over_Sp"], styles[kind], color="C0", label="|2A - S_p| / S_p" if kind == kinds[0] else None)
        ax.loglog(d["eta"], d["G5_num_over_Sp"], styles[kind], color="C3", label="|defect - 2(S_p - A) H1^2| / S_p" if kind == kinds[0] else None)
        if "err_G5" in d.columns:
            ax.loglog(d["eta"], d["err_G5"], styles[kind], color="C2", label="|G5 - K|" if kind == kinds[0] else None)
    ax.set_xlabel("eta")
    ax.set_title("G5 at n = 3: numerator and denominator both -> 0", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[2]
    kc = amb[[c for c in amb.columns if c.startswith("K_candidate_")]].to_numpy()
    kt = np.repeat(amb["K_true"].to_numpy()[:, None], kc.shape[1], axis=1)
    ax.plot(kt.ravel(), kc.ravel(), ".", ms=2, color="0.4", label="K of another patch with the same leading-order ring")
    lim = [np.nanmin(amb["K_true"]), np.nanmax(amb["K_true"])]
    ax.plot(lim, lim, "r-", lw=1, label="true K")
    ax.set_xlabel("true K")
    ax.set_ylabel("K consistent with the ring (leading order)")
    ax.set_title("valence 3: K is not determined by the ring", fontsize=9)
    ax.legend(fontsize=7)
    save_figure(fig, path)


def _plot_sphere(path, table, schemes):
    """Mean |error| against eta on the sphere: G5 (if run, else the first scheme) per perturbation, and at the
    random spheres' valence-3 vertices; right panel: G5's relative denominator."""
    plt = mpl()
    shown = "G5" if "G5" in schemes else schemes[0]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    cmap = plt.get_cmap("viridis")
    pert = table[table.setting == "perturbed"]
    deltas = sorted(pert["delta"].unique())
    for j, d in enumerate(deltas):
        g = pert[(pert.delta == d) & (pert.scheme == shown)].sort_values("eta")
        col = cmap(j / max(len(deltas) - 1, 1))
        axes[0].loglog(g["eta"], g["mean"], "o-", ms=3, color=col, label=f"delta = {d:g}")
        axes[1].loglog(g["eta"], g["G5_den_over_Sp_median"], "o-", ms=3, color=col, label=f"delta = {d:g}")
    for k, st in enumerate(x for x in dict.fromkeys(table["setting"]) if x.startswith("delta = eta^")):
        g = table[(table.setting == st) & (table.scheme == shown)].sort_values("eta")
        ls = ":" if k % 2 else "-."
        axes[0].loglog(g["eta"], g["mean"], ls, color="0.4", label=st)
        axes[1].loglog(g["eta"], g["G5_den_over_Sp_median"], ls, color="0.4", label=st)
    m = table[(table.setting == "random sphere") & (table.scheme == shown)].sort_values("eta")
    if len(m):
        axes[0].loglog(m["eta"], m["mean"], "s--", color="C3", label="random spheres (valence-3 vertices)")
        axes[1].loglog(m["eta"], m["G5_den_over_Sp_median"], "s--", color="C3", label="random spheres")
    axes[0].set_xlabel("eta")
    axes[0].set_ylabel(f"mean |{shown} - 1|")
    axes[0].set_title(f"valence 3 on the unit sphere: {shown}", fontsize=9)
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("eta")
    axes[1].set_ylabel("median |2A - S_p| / S_p")
    axes[1].set_title("G5's relative denominator", fontsize=9)
    axes[1].legend(fontsize=7)
    save_figure(fig, path)


main = cli("valence3", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
