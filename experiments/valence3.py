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

Outputs: ``summary.csv`` (scheme, target, converges, order, constant,
residual, err_finest), ``levels.csv``, ``ambiguity.csv`` (per patch: true K,
number of distinct K consistent with the leading-order ring, all candidates),
``valence3.png``, ``findings.md``, ``provenance.json``.

Run ``python -m experiments.valence3 --config configs/valence3.yaml --out results/valence3``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

import curvature
from curvature.rings import RingGeometry
from curvature.sampling import borrelli_coefficients, patch_curvature, quadratic_form_on_circle, regular_rings

from curvature.sampling import ring_truth

from ._common import Outcome, cli, fit_rows, fmt, fmt_order, md_table, mpl, save_figure
from ._schemes import exact_truths, listed, schemes_check, spec_names
from .analysis import fit_power_law
from .config import Field, all_positive, list_of, non_negative, one_of, positive
from .config import MAX_CHUNK, MAX_SAMPLES, count_at_most
from .runner import derive_seeds, run_tasks, runner_schema

#: Diagnostics measured besides the schemes (rows of summary.csv) and what they are compared with.
DIAGNOSTICS = {"G2_vs_H2": "H^2", "H_defect": "abs(H)", "G5_den_over_Sp": "0", "G5_num_over_Sp": "0", "m_k_error": "0"}
SURFACES = ("quadratic", "cubic")
THETA3 = 2.0 * np.pi * np.arange(3) / 3.0
#: B'_3 / eta^2 of the proof of Theorem 5.2 at n = 3 (theta = 2 pi / 3).
B3 = borrelli_coefficients(3)[1]

SCHEMA = {
    **runner_schema(),
    "n_surfaces": Field(int, default=4000, check=count_at_most(MAX_SAMPLES), doc="random patches per kind"),
    "chunk": Field(int, default=1000, check=count_at_most(MAX_CHUNK), doc="patches per task"),
    "levels": Field(list_of(float), default=[2.0**-k for k in range(3, 11)], check=all_positive, doc="l_1 values"),
    "fit_levels": Field(int, default=5, check=positive, doc="finest levels used by the power-law fit"),
    "min_order": Field(float, default=0.5, doc="'converges' if the fitted order is at least this"),
    "surfaces": Field(list_of(str), default=list(SURFACES), check=one_of(*SURFACES)),
    "schemes": Field(list_of(str), default=["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "k_min", "k_max"],
                     check=schemes_check(), doc="schemes (any registered name or package.module:function)"),
    "quadratic_scale": Field(float, default=1.0, check=positive),
    "cubic_scale": Field(float, default=1.0, check=non_negative),
    "ambiguity": Field(
        dict,
        default={},
        schema={
            "n_patches": Field(int, default=500, check=count_at_most(MAX_SAMPLES), doc="patches whose leading-order ring is inverted"),
            "n_starts": Field(int, default=64, check=count_at_most(4096), doc="Newton starts per patch"),
            "max_iter": Field(int, default=60, check=count_at_most(10_000)),
        },
    ),
}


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


def chunk_errors(n: int, kinds: list, levels: list, schemes: list, qscale: float, cscale: float, seed: int) -> dict:
    """One task: ``n`` random patches at valence 3, every level; sums over the patches.

    ``schemes`` are the config's strings; results are keyed by the registered
    names, then the diagnostics ``G2_vs_H2`` (|G2 - H^2|) and ``H_defect``
    (``sqrt(defect / 4 B'_3 eta^2)`` against ``|H|``), whatever the schemes.

    Returns
    -------
    dict ``kind -> {"sum": {name: (L,)}, "count": {name: (L,)}, "eta": (L,),
    "den": (L,) sum |2A - S_p| / S_p, "num": (L,) sum |defect - 2 (S_p - A) H1^2| / S_p,
    "m_err": (L,) sum max_k |m_k - m_k^exact|}``
    """
    rng = np.random.default_rng(seed)
    a = rng.uniform(-qscale, qscale, size=(n, 3))
    c3 = rng.uniform(-cscale, cscale, size=(n, 4))
    ex = patch_curvature(a)
    truth = exact_truths(schemes, ring_truth(a))
    truth.update({"G2_vs_H2": ex["H"] ** 2, "H_defect": np.abs(ex["H"])})
    m_exact = m_of_e(quadratic_form_on_circle(a, THETA3))
    out = {}
    for kind in kinds:
        cubic = c3 if kind == "cubic" else None
        L = len(levels)
        acc = {"sum": {s: np.zeros(L) for s in truth}, "count": {s: np.zeros(L, dtype=np.int64) for s in truth}}
        acc.update({k: np.zeros(L) for k in ("eta", "den", "num", "m_err")})
        for li, l1 in enumerate(levels):
            rings = regular_rings(a, 3, l1, cubic=cubic)
            vals = curvature.ring_curvature(rings, [*schemes, "G2"], n_threads=1)
            g = RingGeometry(rings)
            with np.errstate(all="ignore"):
                s_p, area = g.module, g.area_g5
                h1 = g.mean_curvature
                eta2 = g.eta2.mean(axis=1)
                vals["G2_vs_H2"] = vals.pop("G2") if "G2" not in truth else vals["G2"]
                vals["H_defect"] = np.sqrt(np.maximum(g.defect, 0.0) / (4.0 * B3 * eta2))
                den = np.abs(2.0 * area - s_p) / s_p
                num = np.abs(g.defect - 2.0 * (s_p - area) * h1 * h1) / s_p
            acc["eta"][li] = np.sqrt(eta2).sum()
            acc["den"][li] = den.sum()
            acc["num"][li] = num.sum()
            acc["m_err"][li] = np.abs(measured_m(rings) - m_exact).max(axis=1).sum()
            for s in truth:
                err = np.abs(vals[s] - truth[s])
                ok = np.isfinite(err)
                acc["sum"][s][li] = err[ok].sum()
                acc["count"][s][li] = int(ok.sum())
        out[kind] = acc
    return out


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


def compute(cfg: dict) -> Outcome:
    """Every scheme at regular valence-3 vertices, G5's 0/0, and the leading-order ambiguity of K."""
    levels = sorted(set(cfg["levels"]), reverse=True)
    if len(levels) < 2 or cfg["fit_levels"] < 2:
        raise ValueError("levels/fit_levels: a power-law fit needs at least 2 levels")
    kinds = list(dict.fromkeys(cfg["surfaces"]))
    specs = list(dict.fromkeys(cfg["schemes"]))
    schemes = spec_names(specs)
    sizes = [cfg["chunk"]] * (cfg["n_surfaces"] // cfg["chunk"]) + ([cfg["n_surfaces"] % cfg["chunk"]] if cfg["n_surfaces"] % cfg["chunk"] else [])
    tasks = [dict(n=k, kinds=kinds, levels=levels, schemes=specs, qscale=cfg["quadratic_scale"], cscale=cfg["cubic_scale"]) for k in sizes]
    seeds = derive_seeds(cfg["seed"], len(tasks) + 1)
    parts = run_tasks(chunk_errors, tasks, seed=cfg["seed"], n_jobs=cfg["n_jobs"], backend=cfg["backend"], scheduler=cfg["scheduler"], desc="valence3")
    amb_cfg = cfg["ambiguity"]
    amb, a_amb, a_alt = ambiguity(amb_cfg["n_patches"], amb_cfg["n_starts"], amb_cfg["max_iter"], cfg["quadratic_scale"], seeds[-1])
    has = np.isfinite(a_alt).all(axis=1)
    twins = twin_rings(a_amb[has], a_alt[has], levels) if has.any() else pd.DataFrame()

    N = cfg["n_surfaces"]
    targets = dict(DIAGNOSTICS)
    for name, spec in zip(schemes, specs):
        rec = curvature.get_scheme(spec)
        targets[name] = "abs(H)" if rec.estimates == "H" and not rec.signed else rec.estimates
    rows, lv_rows = [], []
    for kind in kinds:
        eta = sum(p[kind]["eta"] for p in parts) / N
        names = list(parts[0][kind]["sum"])
        mean_err = {}
        for s in names:
            tot = sum(p[kind]["sum"][s] for p in parts)
            cnt = sum(p[kind]["count"][s] for p in parts)
            mean_err[s] = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
        den = sum(p[kind]["den"] for p in parts) / N
        num = sum(p[kind]["num"] for p in parts) / N
        m_err = sum(p[kind]["m_err"] for p in parts) / N
        extra = {"G5_den_over_Sp": den, "G5_num_over_Sp": num, "m_k_error": m_err}
        for r in fit_rows(eta, {**mean_err, **extra}, cfg["fit_levels"], cfg["min_order"]):
            r["target"] = targets[r["scheme"]]
            rows.append({"surface": kind, **r})
        for li in range(len(levels)):
            lv_rows.append(
                {"surface": kind, "l1": levels[li], "eta": eta[li], **{f"err_{s}": mean_err[s][li] for s in names}, **{k: v[li] for k, v in extra.items()}}
            )
    summary = pd.DataFrame(rows)[["surface", "scheme", "target", "converges", "order", "constant", "residual", "err_coarsest", "err_finest", "n_points"]]
    lv = pd.DataFrame(lv_rows)
    return Outcome(
        tables={"summary.csv": summary, "levels.csv": lv, "ambiguity.csv": amb, "twins.csv": twins},
        figures={"valence3.png": lambda p: _plot(p, lv, amb, kinds, schemes)},
        findings=_findings(cfg, summary, lv, amb, kinds, twins, cfg["fit_levels"], schemes),
        seeds={"master": cfg["seed"], "tasks": seeds[:-1], "ambiguity": seeds[-1]},
        extra={"experiment": "valence3", "B3_over_eta2": B3},
    )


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
        f"{cfg['n_surfaces']} random patches per kind (a ~ U(+-{fmt(cfg['quadratic_scale'])})"
        + (f", cubic ~ U(+-{fmt(cfg['cubic_scale'])})" if "cubic" in kinds else "")
        + f"), l1 = {fmt(max(cfg['levels']))} .. {fmt(min(cfg['levels']))}, orders on the {cfg['fit_levels']} finest levels "
        f"(fit against eta; 'converges' = order >= {fmt(cfg['min_order'])}).",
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


def main(argv=None) -> int:
    return cli("valence3", SCHEMA, compute, argv)


if __name__ == "__main__":
    raise SystemExit(main())
