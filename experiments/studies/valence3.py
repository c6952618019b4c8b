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
from curvature.rings import RingGeometry
from curvature.sampling import (
    DEFAULT_PATCH_RINGS,
    borrelli_coefficients,
    patch_curvature,
    quadratic_form_on_circle,
    regular_rings,
)

from ..core.config import (
    MAX_LIST,
    MAX_VERTICES,
    Chunk,
    CubicCoefficients,
    Fit,
    Float,
    Levels,
    Model,
    PatchRings,
    Runner,
    Samples,
    Schemes,
    Trials,
    check,
    nonempty,
)
from ..core.fitting import fit_rows
from ..core.outcome import Outcome, cli
from ..core.patch_eval import REGULAR_CONSTRUCTION, patch_section
from ..core.runner import derive_seeds
from ..core.schemes import spec_names
from ..core.sweep import run_study_sweep, sweep_levels, sweep_means, sweep_regular
from ..core.yamlfile import experiment_loader
from .valence3_report import _findings, _plot, _plot_sphere, _readings_text
from .valence3_sphere import THETA3, _sphere_text, sphere_study

#: Diagnostics measured besides the schemes (rows of summary.csv) and what they are compared with.
DIAGNOSTICS = {"G2_vs_H2": "H^2", "H_defect": "abs(H)", "G5_den_over_Sp": "0", "G5_num_over_Sp": "0", "m_k_error": "0"}
SURFACES = ("quadratic", "cubic")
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
    perturbations: nonempty(Annotated[Float, Field(ge=0.0, le=1.0)]) = [
        0.0,
        0.001,
        0.01,
        0.1,
        1.0,
    ]  #: delta (0: regular)
    scaled_perturbations: Annotated[list[int], Field(max_length=MAX_LIST), check(_powers_check)] = [
        1,
        2,
    ]  #: q of delta = eta^q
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
                step = np.linalg.lstsq(jac.reshape(-1, 3, 3)[0], res.reshape(-1, 3)[0], rcond=None)[
                    0
                ]  # pragma: no cover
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


def ambiguity(
    n_patches: int, n_starts: int, max_iter: int, qscale: float, seed: int
) -> tuple[pd.DataFrame, np.ndarray, np.ndarray]:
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


def compute(cfg: Config) -> Outcome:
    """Every scheme at regular valence-3 vertices, G5's 0/0, and the leading-order ambiguity of K."""
    levels = sweep_levels(cfg)
    kinds = list(dict.fromkeys(cfg.surfaces))
    specs = list(dict.fromkeys(cfg.schemes))
    schemes = spec_names(specs)
    parts, moved, n_tasks = run_study_sweep(cfg, chunk_errors, specs, [3], levels, kinds, where="valence3")
    seeds = derive_seeds(cfg.seed, n_tasks + 1)  # the tasks' seeds, then the ambiguity's
    amb_cfg = cfg.ambiguity
    amb, a_amb, a_alt = ambiguity(
        amb_cfg.M, amb_cfg.n_starts, amb_cfg.max_iter, cfg.coefficients.scale, seeds[-1]
    )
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
        for r in fit_rows(eta, {**mean_err, **extra}, cfg.fit.n_finest, cfg.fit.min_order):
            r["target"] = targets[r["scheme"]]
            rows.append({"surface": kind, **r})
        for li in range(len(levels)):
            lv_rows.append(
                {
                    "surface": kind,
                    "l1": levels[li],
                    "eta": eta[li],
                    **{f"err_{s}": mean_err[s][li] for s in names},
                    **{k: v[li] for k, v in extra.items()},
                }
            )
    summary = pd.DataFrame(rows)[
        [
            "surface",
            "scheme",
            "target",
            "converges",
            "order",
            "constant",
            "residual",
            "err_coarsest",
            "err_finest",
            "n_points",
        ]
    ]
    lv = pd.DataFrame(lv_rows)
    sph, sph_fits, sph_seeds = sphere_study(cfg, specs, levels)
    findings = _findings(cfg, summary, lv, amb, kinds, twins, cfg.fit.n_finest, schemes)
    text = _sphere_text(sph_fits, sph, schemes, cfg.fit.min_order)
    readings = _readings_text(sph, sph_fits, summary)
    if readings:
        text = (text + " " + readings) if text else readings
    if text:
        head, sep, rest = findings.partition("\n**Can any one-ring scheme work?**")
        findings = head + text + "\n" + sep + rest if sep else findings + "\n\n" + text
    findings += patch_section(specs, cfg.patch_rings, moved, REGULAR_CONSTRUCTION + "; on the unit sphere, "
                              "polar rings lifted onto the sphere around the perturbed rings (at most 0.9 / l1 "
                              "rings), and the random spheres themselves at their valence-3 vertices")
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": lv, "ambiguity.csv": amb, "twins.csv": twins,
                "sphere.csv": sph, "sphere_summary.csv": sph_fits},
        figures={"valence3.png": lambda p: _plot(p, lv, amb, kinds, schemes),
                 "valence3_sphere.png": lambda p: _plot_sphere(p, sph, schemes)},
        findings=findings,
        result_columns={"summary.csv": ["order", "err_finest"], "sphere.csv": ["mean", "median"]},
        seeds={"master": cfg.seed, "tasks": seeds[:-1], "ambiguity": seeds[-1], "sphere": sph_seeds},
        extra={"experiment": "valence3", "B3_over_eta2": B3},
    )


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("valence3", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
