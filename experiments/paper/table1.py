r"""Table 1 of Xu & Xu (Section 7): errors of the curvature schemes at regular vertices.

``python -m experiments.paper.table1 --config configs/table1.yaml --out results/table1``

For ``M`` random coefficient vectors ``a`` and each valence ``n`` and level
``l1 = 1/8, 1/16, ...`` the regular ring of :func:`curvature.sampling.regular_rings`
is evaluated by every scheme of ``schemes:`` (any registered name or
``package.module:function``, :func:`curvature.get_scheme`; mesh-level schemes
run on ``patch_rings``-ring patches around the same centres,
:func:`curvature.sampling.regular_patch`, :mod:`experiments.core.patch_eval`); the error is ``|G - truth|`` with ``Scheme.truth`` of the
patch's curvatures (``K`` for G1..G5, ``|H|`` for H1).  Per valence and scheme
we report mean (the paper's ``eps^(i)(n)``), median and max over the ``a``'s per
level, decide convergence from a power-law fit over the finest levels, and
compare with the leading-order theory (:mod:`experiments.paper.table1_theory`; "no
closed form" for a scheme it does not know) and with the published table
(``configs/published/table1.yaml``): every cell gets the published number of
that cell and its ratio to the best published scheme at that valence.

Orientation: the regular ring runs counter-clockwise about ``+z``; the library's
signed mean curvature is positive when the surface bends away from the ring's
normal (an outward sphere), so a signed scheme is compared with ``-H`` of
:func:`curvature.sampling.patch_curvature` (whose ``H > 0`` bends towards ``+z``),
which is :func:`curvature.sampling.ring_truth`.  The errors come from the one
regular-vertex sweep (:func:`experiments.core.sweep.sweep_samples`).

Outputs (written atomically): ``errors.csv``, ``summary.csv``, ``ratios.csv``,
``table1.md``, ``table1.tex``, ``comparison.md``, ``convergence.png``,
``provenance.json``.
"""

from __future__ import annotations

from typing import Annotated, Literal

import itertools
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from pydantic import AfterValidator, Field

import curvature

from ..core.fitting import (
    classify_convergence, exact_text, format_paper_cell, log_scale_factor, orientation_signed, sign_hint, table_schemes,
)
from ..core.config import (
    MAX_LIST, Chunk, ConfigError, CubicCoefficients, Distinct, ExistingFile, Fit, Levels, Model, Positive, Runner,
    DEFAULT_PATCH_RINGS, PatchRings, Samples, Schemes, Valences, check, level_values, load_config, overridden,
    resolve_path,
)  # fmt: skip
from ..core.outcome import Outcome, cli, write_outcome
from ..core.patch_eval import GUARD_SAMPLES, REGULAR_CONSTRUCTION, guard_rng, patch_section, regular_guard
from ..core.schemes import exact_truths
from ..core.sweep import sweep_samples
from ..core.verdict import Measure, compare
from ..core.runner import check_output_dir, derive_seeds, run_tasks, sha256_file
from ..core.report import fmt_pct, fmt_spec
from . import published as published_tables
from . import table1_theory as theory
from .table1_theory import NO_CLOSED_FORM, beta, ring_coefficients, theory_limit_errors

__all__ = ["Config", "SCHEMA", "load_table1_config", "load_published", "sample", "compute", "analyse", "ratio_rows", "calibrations",
           "level_scan", "n4_row_fits", "preasymptotic_ratios", "g4_area_evidence", "ranking", "run", "main"]

FAMILIES = ("uniform", "uniform_positive", "normal")



def _cell_names(xs):
    for x in xs:
        n, _, scheme = x.partition(":")
        if not n.isdigit() or not scheme:
            return f"{x!r} is not of the form 'n:scheme' with a valence n and a scheme name"
    return None


class Coefficients(CubicCoefficients):
    """How ``a = (a20, a11, a02)`` (and the cubic ``a30 .. a03``) are drawn: uniform on [-scale, scale],
    uniform_positive on [0, scale], or normal(0, scale^2)."""

    family: Literal[FAMILIES] = "uniform"
    scale: Positive = 10.0
    cubic_scale: Positive = 10.0


class SymmetryCheck(Model):
    """A second, smaller run on the other surface (cubic if the main one is quadratic)."""

    enabled: bool = True
    M: Samples = 2000
    cubic_scale: Annotated[Positive, AfterValidator(CubicCoefficients.check_scale)] = 10.0  #: the bound of coefficients.cubic_scale


class LevelScan(Model):
    """Each coefficient family (calibrated on the n = 4 G2 cell) on a finer l1 grid: the n = 4 row and the
    pre-asymptotic ratios of the printed n = 5, 7, 8 cells (:func:`level_scan`)."""

    enabled: bool = True
    M: Samples = 4000  #: coefficient vectors per family


class Config(Runner):
    """``configs/table1.yaml`` (cross-key checks: :func:`load_table1_config`)."""

    valences: Valences = list(range(3, 11))
    schemes: Schemes  #: registered names or package.module:function (required)
    M: Samples = 10_000  #: number of coefficient vectors
    chunk: Chunk = 2500  #: coefficient vectors per task
    coefficients: Coefficients = Coefficients()
    surface: Literal["quadratic", "cubic"] = "quadratic"
    levels: Levels = Levels(n_levels=10)  #: l1 = coarsest * ratio^k
    fit: Fit = Fit(min_order=0.5)
    symmetry_check: SymmetryCheck = SymmetryCheck()
    level_scan: LevelScan = LevelScan()
    published: ExistingFile = "configs/published/table1.yaml"
    calibration_cells: Annotated[list[str], Field(max_length=MAX_LIST), check(_cell_names), Distinct] = []
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the patches on which mesh-level schemes run


SCHEMA = Config  # (the name of the flat layout)

#: Largest number of errors a run keeps (M x valences x levels x schemes): 2*10^8 float64 = 1.6 GB.
MAX_ERROR_VALUES = 200_000_000


def load_table1_config(path) -> dict:
    """Load and check ``configs/table1.yaml`` (strict; :class:`ConfigError` names file and key).

    Besides :class:`Config`: ``fit.n_finest <= levels.n_levels``; every ``calibration_cells`` entry names a valence and a scheme
    that are run (a scheme left out by ``--schemes`` drops its cells); ``M x valences x levels.n_levels x schemes <=`` :data:`MAX_ERROR_VALUES`
    (the errors are kept in memory), also for ``symmetry_check.M``.
    """
    cfg = load_config(path, Config)
    # Registered names for the outputs; the names as written (package.module:function) for the workers.
    cfg["scheme_specs"] = list(cfg["schemes"])
    cfg["schemes"] = [r.name for r in table_schemes(cfg["schemes"])]
    if cfg["fit"]["n_finest"] > cfg["levels"]["n_levels"]:
        raise ConfigError(
            f"{path}: fit.n_finest: {cfg['fit']['n_finest']} exceeds levels.n_levels = {cfg['levels']['n_levels']}"
        )
    for cell in cfg["calibration_cells"]:
        n, _, scheme = cell.partition(":")
        if int(n) not in cfg["valences"]:
            raise ConfigError(f"{path}: calibration_cells: {cell!r} names valence {n}, which is not run "
                              f"(valences: {', '.join(map(str, cfg['valences']))})")
        if scheme not in cfg["schemes"]:
            if "schemes" in overridden(path) and scheme in curvature.list_schemes():
                continue  # --schemes / SCHEMES= without this scheme: its cell simply does not occur
            raise ConfigError(f"{path}: calibration_cells: {cell!r} names scheme {scheme}, which is not run "
                              f"(schemes: {', '.join(cfg['schemes'])})")
    per_sample = len(cfg["valences"]) * cfg["levels"]["n_levels"] * len(cfg["schemes"])
    sizes = [("M", cfg["M"])] + ([("symmetry_check.M", cfg["symmetry_check"]["M"])] if cfg["symmetry_check"]["enabled"] else [])
    for key, m in sizes:
        if m * per_sample > MAX_ERROR_VALUES:
            raise ConfigError(
                f"{path}: {key}: {m} x {len(cfg['valences'])} valences x {cfg['levels']['n_levels']} levels x "
                f"{len(cfg['schemes'])} schemes = {m * per_sample:.3g} errors exceeds {MAX_ERROR_VALUES:.0e} "
                f"(a bound on memory); reduce {key}, valences, levels.n_levels or schemes"
            )
    return cfg


def load_published(path) -> dict:
    """The published table (:mod:`.published`): ``{(n, scheme): {"value": float, "eta": bool, "text": str}}``, with
    ``columns``, the paper's schemes in its column order."""
    return published_tables.cells_by_scheme(published_tables.load(path))


def _estimates(name: str):
    try:
        return curvature.get_scheme(name).estimates
    except ValueError:
        return None


def best_published(published: dict, n: int, estimates) -> tuple[str, dict] | None:
    """The paper's best scheme at valence `n` among those estimating `estimates` (:func:`.published.best_published`):
    ``(name, cell)`` or None."""
    row = [(name, cell["value"], cell["eta"]) for (m, name), cell in published.items() if m == n]
    best = published_tables.best_published(row, _estimates, estimates)
    return None if best is None else (best[0], published[(n, best[0])])


def l1_levels(cfg: dict) -> np.ndarray:
    """``l1 = coarsest * ratio^k``, (L,)."""
    return level_values(cfg["levels"])


def _draw(rng: np.random.Generator, size: int, width: int, family: str, scale: float) -> np.ndarray:
    if family == "uniform":
        return rng.uniform(-scale, scale, (size, width))
    if family == "uniform_positive":
        return rng.uniform(0.0, scale, (size, width))
    return rng.normal(0.0, scale, (size, width))


def chunk_task(size, valences, l1s, schemes, family, scale, surface, cubic_scale, seed, patch_rings=DEFAULT_PATCH_RINGS):
    """One task: ``size`` coefficient vectors drawn from `seed`, every valence and level.

    `schemes`: names as written in the config (``package.module:function`` is
    imported here, in the worker).  The errors are those of the one
    regular-vertex sweep, :func:`experiments.core.sweep.sweep_samples` (truth:
    :meth:`curvature.Scheme.truth` of :func:`curvature.sampling.ring_truth`, the
    library's sign convention).  Returns a dict with ``errors`` (V, L, S, size),
    ``eta`` (L, size), ``theory`` (V, S, size) (leading-order limit errors, NaN
    without a closed form).
    """
    rng = np.random.default_rng(seed)
    a = _draw(rng, size, 3, family, scale)
    cubic = _draw(rng, size, 4, family, cubic_scale) if surface == "cubic" else None
    swept = sweep_samples(valences, l1s, schemes, {"coeffs": a, "cubic": cubic}, patch_rings=patch_rings)
    names = swept["schemes"]
    # sum of |truth| over the patches, per scheme (the scale of the rounding floor; the cubic terms do not change
    # the curvatures at the vertex)
    truth = exact_truths(schemes, curvature.sampling.ring_truth(a))
    truth_sum = np.array([float(np.abs(truth[s]).sum()) for s in names])
    theory = np.empty((len(valences), len(names), size))
    for i, n in enumerate(valences):
        th = theory_limit_errors(a, n, names)
        for k, s in enumerate(names):
            theory[i, k] = th[s]
    return {"errors": swept["errors"], "eta": swept["eta"], "theory": theory, "truth_sum": truth_sum}


def sample(cfg: dict, *, M=None, surface=None, cubic_scale=None, salt=0, desc="table1") -> dict:
    """Run every chunk through :func:`run_tasks`; concatenate along the sample axis."""
    M = cfg["M"] if M is None else M
    surface = cfg["surface"] if surface is None else surface
    cubic_scale = cfg["coefficients"]["cubic_scale"] if cubic_scale is None else cubic_scale
    cs = cfg["chunk"]
    sizes = [min(cs, M - s) for s in range(0, M, cs)]
    common = dict(
        valences=list(cfg["valences"]),
        l1s=l1_levels(cfg),
        schemes=list(cfg.get("scheme_specs", cfg["schemes"])),
        family=cfg["coefficients"]["family"],
        scale=cfg["coefficients"]["scale"],
        surface=surface,
        cubic_scale=cubic_scale,
        patch_rings=cfg["patch_rings"],
    )
    tasks = [dict(size=s, **common) for s in sizes]
    seed = cfg["seed"] if salt == 0 else derive_seeds(cfg["seed"], 1, salt=(salt,))[0]
    parts = run_tasks(
        chunk_task, tasks, seed=seed, n_jobs=cfg["n_jobs"], backend=cfg["backend"], scheduler=cfg["scheduler"], desc=desc
    )
    return {
        "errors": np.concatenate([p["errors"] for p in parts], axis=-1),
        "eta": np.concatenate([p["eta"] for p in parts], axis=-1),
        "theory": np.concatenate([p["theory"] for p in parts], axis=-1),
        "truth_scale": np.sum([p["truth_sum"] for p in parts], axis=0) / M,  # (S,) mean |truth| per scheme
        "l1": common["l1s"],
        "valences": common["valences"],
        "schemes": [r.name for r in table_schemes(common["schemes"])],
        "surface": surface,
        "M": M,
        "task_seeds": derive_seeds(seed, len(tasks)),
    }


def errors_frame(res: dict) -> pd.DataFrame:
    """Tidy per-level statistics (the ``errors.csv`` table)."""
    err = res["errors"]
    eta = res["eta"].mean(axis=-1)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN slices (degenerate rings only)
        mean, med, mx = np.nanmean(err, -1), np.nanmedian(err, -1), np.nanmax(err, -1)
    count = np.isfinite(err).sum(-1)
    rows = []
    for (i, n), (j, l1), (k, s) in itertools.product(
        enumerate(res["valences"]), enumerate(res["l1"]), enumerate(res["schemes"])
    ):
        rows.append(
            dict(valence=n, scheme=s, level=j, l1=float(l1), eta=float(eta[j]), mean_abs_error=float(mean[i, j, k]),
                 median_abs_error=float(med[i, j, k]), max_abs_error=float(mx[i, j, k]), n_samples=int(count[i, j, k]))
        )
    return pd.DataFrame(rows)


def _verdict(conv, limit, published, calibration: bool = False) -> tuple[str, str, float]:
    """(verdict, reason, ratio ours/published) for one cell.

    A `calibration` cell informed the choice of the coefficient distribution
    (config ``calibration_cells``), so agreement there is by construction and
    is not counted as a reproduction.
    """
    if published is None:
        return "not in the paper", "the paper prints no such cell", np.nan
    pv = published["value"]
    if published["eta"]:
        if conv.converges:
            return (
                "same behaviour, different order",
                f"both converge; ours ~ {conv.constant:.3e} eta^{conv.order:.2f}, the paper marks {published['text']} "
                f"(order 1): constants of different powers of eta are not comparable",
                np.nan,
            )
        return "contradicts", f"the paper says it converges ({published['text']}); ours stays at {limit:.4e} (order {conv.order:.2f})", np.nan
    if conv.converges:
        return "contradicts", f"the paper gives a constant error {published['text']}; ours converges (order {conv.order:.2f})", np.nan
    r = limit / pv
    if calibration:
        return (
            "calibration cell",
            f"the coefficient distribution was chosen to match this cell, so agreement is by construction; ours/paper = {r:.3f}",
            r,
        )
    if abs(r - 1.0) <= 0.10:
        return "reproduced within 10%", f"both bounded away from 0; ours/paper = {r:.3f}", r
    return "same behaviour, different constant", f"both bounded away from 0; ours/paper = {r:.3f}", r


def _theory_check(conv, limit, th, scheme: str = "") -> str:
    if not np.isfinite(th):
        return NO_CLOSED_FORM + (" (numerator and denominator vanish at leading order)"
                                 if theory.has_closed_form(scheme) else "")
    theory_value = th
    if conv.converges:
        return ("agrees (theory 0, converges)" if theory_value <= 1e-9 * max(1.0, limit)
                else f"disagrees: theory {theory_value:.4e} but converges")
    if theory_value <= 1e-9:
        return "disagrees: theory 0 but no convergence"
    d = abs(limit - theory_value) / theory_value
    return f"{'agrees' if d <= 0.02 else 'disagrees'} (rel. diff {d:.1e})"


def analyse(res: dict, cfg: dict, published: dict) -> pd.DataFrame:
    """Per (valence, scheme): convergence verdict, order, constant, limit, theory, published, verdict."""
    ef = errors_frame(res)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN theory (G5 at n = 3)
        theory_mean = np.nanmean(res["theory"], axis=-1)
    rows = []
    for i, n in enumerate(res["valences"]):
        for k, s in enumerate(res["schemes"]):
            sub = ef[(ef.valence == n) & (ef.scheme == s)]
            scale = float(res["truth_scale"][k]) if "truth_scale" in res else None
            conv = classify_convergence(sub.eta, sub.mean_abs_error, cfg["fit"]["n_finest"], cfg["fit"]["min_order"],
                                        truth_scale=scale)
            th = float(theory_mean[i, k])
            pub = published.get((n, s))
            verdict, reason, ratio = _verdict(conv, conv.limit, pub, f"{n}:{s}" in cfg["calibration_cells"])
            rows.append(
                dict(
                    valence=n, scheme=s, converges=conv.converges,
                    order=conv.order, constant=conv.constant, limit=conv.limit, theory_limit=th,
                    published=pub["text"] if pub else "", verdict=verdict,
                    fit_residual=conv.residual, fit_points=conv.n_points, limit_rel_change=conv.limit_change,
                    ratio_to_published=ratio, theory_check=_theory_check(conv, conv.limit, th, s), reason=reason,
                    published_value=pub["value"] if pub else np.nan, published_eta=bool(pub["eta"]) if pub else False,
                    median_limit=float(sub.sort_values("eta").median_abs_error.iloc[0]),
                    max_limit=float(sub.sort_values("eta").max_abs_error.iloc[0]),
                    exact=conv.exact, truth_scale=scale if scale is not None else np.nan,
                )
            )
    out = pd.DataFrame(rows)
    return _add_published_verdicts(_add_best_published(out, published), published, cfg.get("calibration_cells", ()))


def published_measures(published: dict, n: int, estimates) -> list:
    """The paper's cells at valence `n` of the schemes estimating `estimates`, as :class:`Measure` s.

    A constant cell is an error (printed with 5 significant digits: ``[p - h, p + h]``); a ``C eta`` cell
    converges and its constant is not an error comparable with ours (value NaN).
    """
    out = []
    for (m, name), cell in (published or {}).items():
        if m != n or curvature.get_scheme(name).estimates != estimates:
            continue
        if cell["eta"]:
            out.append(Measure(name, np.nan, converges=True, key=cell["value"]))
        else:
            out.append(Measure(name, cell["value"], halfwidth=published_tables.text_halfwidth(cell["text"]),
                                converges=False))
    return out


def _add_published_verdicts(summary: pd.DataFrame, published: dict, calibration=()) -> pd.DataFrame:
    """For every cell without a published number of its own: the verdict against the paper's schemes estimating the
    same quantity at that valence (:func:`experiments.core.verdict.compare`), in ``verdict`` and ``reason`` (and
    ``published_verdict``, ``published_verdict_ratio``, ``published_verdict_best``); ``published_verdict`` is empty
    for the paper's own cells, which keep their cell-by-cell verdict.  Where the best published cell is one of the
    `calibration` cells (``"n:scheme"``), the reason says that the agreement there is partly by construction."""
    keys, ratios, bests = [], [], []
    verdicts, reasons = list(summary.get("verdict", [])), list(summary.get("reason", []))
    for i, r in enumerate(summary.itertuples()):
        if r.published:
            keys.append(""), ratios.append(np.nan), bests.append("")
            continue
        ours = Measure(r.scheme, r.limit, converges=bool(r.converges), exact=bool(r.exact))
        v = compare(ours, published_measures(published, r.valence, curvature.get_scheme(r.scheme).estimates))
        keys.append(v.verdict), ratios.append(v.ratio), bests.append(v.best or "")
        verdicts[i] = v.verdict
        rec = curvature.get_scheme(r.scheme)
        hint = sign_hint(r.limit, r.truth_scale, orientation_signed(rec)) if not r.converges else None
        if v.key in ("none", "undefined"):
            reasons[i] = ("the paper prints no cell of a scheme estimating the same quantity at this valence"
                          if v.key == "none" else "NaN at every level (see the scheme's status flags)")
            reasons[i] += f"; {hint}" if hint else ""
            continue
        cell = published[(r.valence, v.best)]
        ours_txt = (exact_text() if r.exact else f"ours ~ {r.constant:.3e} eta^{r.order:.2f}" if r.converges
                    else f"ours stays at {r.limit:.4e}")
        reasons[i] = (f"{ours_txt}; best published {v.best}: {cell['text']}"
                      + (f"; ours / {v.best} = {v.ratio:.3g}" if np.isfinite(v.ratio) and not r.exact else "")
                      + ("; constants of different powers of eta are not comparable"
                         if v.key == "both_converge" else "")
                      + (f"; {hint}" if hint else "")
                      + (f"; the coefficient distribution was chosen to match {r.valence}:{v.best} (calibration cell), "
                         "so this comparison is partly by construction" if f"{r.valence}:{v.best}" in calibration
                         and v.key in ("better", "within", "worse") else ""))
    return summary.assign(verdict=verdicts, reason=reasons, published_verdict=keys, published_verdict_ratio=ratios,
                          published_verdict_best=bests)


def _add_best_published(summary: pd.DataFrame, published: dict) -> pd.DataFrame:
    """Columns ``best_published_scheme``, ``best_published`` (its printed cell), ``ratio_to_best_published``
    (our limit / its printed constant; NaN when either converges) and ``ratio_to_best_ours`` (our
    finest-level mean error / ours of that scheme, NaN if it was not run)."""
    if summary.empty:
        return summary.assign(best_published_scheme="", best_published="", ratio_to_best_published=np.nan,
                              ratio_to_best_ours=np.nan)
    ours = {(r.valence, r.scheme): r.limit for r in summary.itertuples()}
    names, texts, r_pub, r_ours = [], [], [], []
    for r in summary.itertuples():
        best = best_published(published, r.valence, curvature.get_scheme(r.scheme).estimates) if published else None
        if best is None:
            names.append(""), texts.append(""), r_pub.append(np.nan), r_ours.append(np.nan)
            continue
        name, cell = best
        names.append(name)
        texts.append(cell["text"])
        r_pub.append(r.limit / cell["value"] if not (cell["eta"] or r.converges) else np.nan)
        other = ours.get((r.valence, name), np.nan)
        r_ours.append(r.limit / other if np.isfinite(other) and other > 0 else np.nan)
    return summary.assign(best_published_scheme=names, best_published=texts, ratio_to_best_published=r_pub,
                          ratio_to_best_ours=r_ours)


# --- ratio analysis and calibration ------------------------------------------------

#: Columns of ``ratios.csv``.
RATIO_COLUMNS = ["scheme", "n", "m", "theory", "ours", "published", "theory_note", "ours_vs_theory",
                 "published_vs_theory"]


def ratio_rows(summary: pd.DataFrame, published: dict) -> list[dict]:
    """``eps(n) / eps(m)`` for every scheme run and every pair ``n < m`` of published valences (``ratios.csv``).

    A pair is listed when both of our cells have a constant (non-converging) limit.
    ``theory``: the distribution-free ratio of :func:`experiments.paper.table1_theory.ratio_theory`
    (G1: ``|rho(n) - 1| / |rho(m) - 1|``; G2/G3/G4/G4_mixed: ``|beta(n)| / |beta(m)|``),
    NaN with the reason in ``theory_note`` where there is none (n = 4: the limit
    depends on how ``a`` is drawn; a scheme without closed form).  ``published``:
    the ratio of the printed constants (NaN unless both cells are constants).
    """
    rows = []
    lim = {(r.valence, r.scheme): r for r in summary.itertuples()}
    pub_vals = sorted({n for n, _ in published}) if published else []
    vals = [v for v in pub_vals if v in set(summary.valence)]
    for s in dict.fromkeys(summary.scheme):
        for n, m in itertools.combinations(vals, 2):
            rn, rm = lim.get((n, s)), lim.get((m, s))
            if rn is None or rm is None or rn.converges or rm.converges or not rm.limit > 0:
                continue
            th, note = theory.ratio_theory(s, n, m)
            ours = rn.limit / rm.limit
            pn, pm = published.get((n, s)), published.get((m, s))
            pub = pn["value"] / pm["value"] if pn and pm and not pn["eta"] and not pm["eta"] else np.nan
            rows.append(dict(scheme=s, n=n, m=m, theory=th, ours=ours, published=pub, theory_note=note,
                             ours_vs_theory=ours / th - 1 if np.isfinite(th) else np.nan,
                             published_vs_theory=pub / th - 1 if np.isfinite(th) and np.isfinite(pub) else np.nan))
    return rows


#: Coefficient vectors per family for the side-by-side calibrations (leading-order theory, cheap).
CALIBRATION_M = 200_000


def family_calibrations(published: dict, seed: int, anchor=(4, "G2"), M: int = CALIBRATION_M) -> pd.DataFrame:
    """Every printed constant cell predicted under each coefficient family, calibrated on one cell.

    For each family of :data:`FAMILIES` (at scale 1: U[-1, 1], U[0, 1], N(0, 1)) the
    mean limit error of every published constant cell with a closed-form law
    (:func:`experiments.paper.table1_theory.error_law`) is evaluated on `M` draws; all
    of them are homogeneous of degree 2 in ``a``, so the scale of the family only
    multiplies them by ``s^2``, fixed here by the `anchor` cell (G2 at n = 4,
    whose limit is ``E[a11^2]``).

    Returns
    -------
    DataFrame
        One row per cell: ``n, scheme, published`` and per family ``<family>``
        (calibrated prediction) and ``<family>_ratio`` (prediction / published);
        ``attrs["s2"]``: family -> calibrated ``s^2``.
    """
    cells = sorted(k for k, c in published.items() if not c["eta"] and theory.error_law(k[1], k[0]) is not None)
    if anchor not in cells:
        return pd.DataFrame()
    out = pd.DataFrame({"n": [c[0] for c in cells], "scheme": [c[1] for c in cells],
                        "published": [published[c]["value"] for c in cells]})
    s2 = {}
    for k, fam in enumerate(FAMILIES):
        a = _draw(np.random.default_rng(derive_seeds(seed, 1, salt=(2, k))[0]), M, 3, fam, 1.0)
        unit = {}
        for n, sc in cells:
            law = theory.error_law(sc, n)
            unit[(n, sc)] = float(np.mean(law.factor * theory.law_quantity(law.quantity, a)))
        f = published[anchor]["value"] / unit[anchor]
        s2[fam] = f
        out[fam] = [f * unit[c] for c in cells]
        out[f"{fam}_ratio"] = out[fam] / out["published"]
    out.attrs["s2"] = s2
    out.attrs["anchor"] = anchor
    return out


def calibrations(summary: pd.DataFrame, published: dict) -> dict:
    """Scale factors s^2 of the run's own family (limits are homogeneous of degree 2 in a).

    ``ls``: least squares in log over the published constant cells that have a
    distribution-free theory ratio (:func:`experiments.paper.table1_theory.ratio_theory`
    with n != 4: G1, G2, G4 at n in {5, 7, 8}); ``g2_n4``: the single cell G2 at
    n = 4, whose limit is exactly ``E[a11^2]``.
    """
    out = {}
    lim = {(r.valence, r.scheme): r.limit for r in summary.itertuples()}
    cells = [(r.valence, r.scheme) for r in summary.itertuples()
             if (r.valence, r.scheme) in published and not published[(r.valence, r.scheme)]["eta"]
             and r.scheme in ("G2", "G4") and not r.converges
             and (law := theory.error_law(r.scheme, r.valence)) is not None and law.quantity != "a11^2"]
    if cells:
        s, rms = log_scale_factor([lim[c] for c in cells], [published[c]["value"] for c in cells])
        out["ls"] = dict(factor=s, rms_log10=rms, cells=cells)
    if (4, "G2") in lim and (4, "G2") in published and np.isfinite(lim[(4, "G2")]) and lim[(4, "G2")] > 0:
        out["g2_n4"] = dict(factor=published[(4, "G2")]["value"] / lim[(4, "G2")], rms_log10=0.0, cells=[(4, "G2")])
    return out


#: Schemes and valences of :func:`level_scan`: the n = 4 row (G2, G4 as G4_mixed, G5) and the distribution-free
#: ratios of the printed constants (G1, G2 at n = 5, 7, 8).
SCAN_SCHEMES = ("G1", "G2", "G4_mixed", "G5")
SCAN_VALENCES = (4, 5, 7, 8)


def _printed_range(pa: dict, pb: dict) -> tuple[float, float]:
    """Range of ``(b - a) / a`` allowed by two printed constants (each its true value rounded to the digits shown)."""
    ha, hb = published_tables.text_halfwidth(pa["text"]), published_tables.text_halfwidth(pb["text"])
    lo = (pb["value"] - hb - (pa["value"] + ha)) / (pa["value"] + ha)
    hi = (pb["value"] + hb - (pa["value"] - ha)) / (pa["value"] - ha)
    return tuple(0.0 if abs(x) < 1e-12 else float(x) for x in (lo, hi))  # rounding of the half-units


def level_scan(cfg: dict, published: dict, fam_cal: pd.DataFrame) -> pd.DataFrame | None:
    """Mean errors of :data:`SCAN_SCHEMES` at :data:`SCAN_VALENCES` per coefficient family and level.

    Each family of :data:`FAMILIES` is drawn at the scale calibrated on the n = 4 G2 cell
    (``sqrt(s^2)`` of :func:`family_calibrations`), ``level_scan.M`` vectors, on the config's
    range of ``l1`` with twice the levels (ratio ``sqrt(levels.ratio)``).  Errors are
    homogeneous in ``l1 a``, so this scans the pre-asymptotic regime of every scale too.

    Returns
    -------
    DataFrame or None
        ``family, scale, level, l1, valence, scheme, mean_abs_error`` (None when disabled, without
        the calibration, or when G2 is not run).
    """
    sc = cfg.get("level_scan", {"enabled": False})
    if not sc["enabled"] or fam_cal is None or not len(fam_cal) or "G2" not in cfg["schemes"]:
        return None
    schemes = [x for x in SCAN_SCHEMES if x in cfg["schemes"]]
    valences = [n for n in SCAN_VALENCES if n in cfg["valences"]]
    lv = cfg["levels"]
    levels = dict(coarsest=lv["coarsest"], n_levels=2 * lv["n_levels"] - 1, ratio=float(np.sqrt(lv["ratio"])))
    parts = []
    for k, fam in enumerate(FAMILIES):
        scale = float(np.sqrt(fam_cal.attrs["s2"][fam]))
        sub = dict(cfg, valences=valences, schemes=schemes, scheme_specs=schemes, levels=levels,
                   coefficients=dict(cfg["coefficients"], family=fam, scale=scale))
        res = sample(sub, M=sc["M"], surface="quadratic", salt=30 + k, desc=f"table1-scan ({fam})")
        ef = errors_frame(res)
        parts.append(ef[["level", "l1", "valence", "scheme", "mean_abs_error"]].assign(family=fam, scale=scale))
    out = pd.concat(parts, ignore_index=True)[["family", "scale", "level", "l1", "valence", "scheme", "mean_abs_error"]]
    out.attrs["M"] = sc["M"]
    return out


def n4_row_fits(scan: pd.DataFrame | None, published: dict) -> pd.DataFrame | None:
    """Per family and level: do our n = 4 mean errors reproduce both printed differences of the n = 4 row?

    The row prints eps2, eps4 and eps5; rounded to the digits shown, ``(eps4 - eps2) / eps2`` and
    ``(eps5 - eps2) / eps2`` each lie in a range (:func:`_printed_range`).  Columns ``rel4`` (the
    mixed-area G4, the only area that can move the 5th digit) and ``rel5`` (G5), ``fits4``,
    ``fits5``, ``fits_both``; ``attrs``: the two printed ranges.
    """
    if scan is None:
        return None
    p2, p4, p5 = (published.get((4, x)) for x in ("G2", "G4", "G5"))
    if not (p2 and p4 and p5) or any(p["eta"] for p in (p2, p4, p5)):
        return None
    w = scan[scan.valence == 4].pivot_table(index=["family", "scale", "level", "l1"], columns="scheme",
                                            values="mean_abs_error").reset_index()
    if not {"G2", "G4_mixed", "G5"} <= set(w.columns):
        return None
    r4, r5 = _printed_range(p2, p4), _printed_range(p2, p5)
    out = pd.DataFrame({"family": w["family"], "scale": w["scale"], "level": w["level"], "l1": w["l1"],
                        "rel4": (w["G4_mixed"] - w["G2"]) / w["G2"], "rel5": (w["G5"] - w["G2"]) / w["G2"]})
    out["fits4"] = (out["rel4"] >= r4[0]) & (out["rel4"] <= r4[1])
    out["fits5"] = (out["rel5"] >= r5[0]) & (out["rel5"] <= r5[1])
    out["fits_both"] = out["fits4"] & out["fits5"]
    out.attrs.update(range4=r4, range5=r5, p2=p2["text"], p4=p4["text"], p5=p5["text"], M=scan.attrs.get("M"))
    return out


def preasymptotic_ratios(scan: pd.DataFrame | None, published: dict,
                         pairs=((5, 7), (5, 8), (7, 8))) -> pd.DataFrame | None:
    """Per family and level: ``eps(n) / eps(m)`` of G1 and G2 before convergence, beside the printed ratio.

    The distribution-free ratios (:func:`experiments.paper.table1_theory.ratio_theory`) hold for the
    converged limits; at a coarse ``l1`` the ratio still moves (and depends on the family).
    """
    if scan is None:
        return None
    rows = []
    for (fam, lev, l1), d in scan.groupby(["family", "level", "l1"], sort=False):
        e = d.set_index(["scheme", "valence"])["mean_abs_error"]
        for s in ("G1", "G2"):
            for n, m in pairs:
                if (s, n) not in e.index or (s, m) not in e.index:
                    continue
                pn, pm = published.get((n, s)), published.get((m, s))
                pub = pn["value"] / pm["value"] if pn and pm and not pn["eta"] and not pm["eta"] else np.nan
                th, _ = theory.ratio_theory(s, n, m)
                rows.append(dict(family=fam, level=lev, l1=l1, scheme=s, n=n, m=m, ours=e[(s, n)] / e[(s, m)],
                                 theory=th, published=pub))
    return pd.DataFrame(rows)


def g4_area_evidence(ef: pd.DataFrame, published: dict, n: int = 4) -> pd.DataFrame | None:
    """Per level at valence `n`: relative difference of the mean errors of G4, G4_mixed and G5 from G2.

    Returns None unless G2 and G4_mixed were run at `n`.  ``attrs``: the printed
    ``p2, p4`` (``p5``) and the range ``[lo, hi]`` of ``(e4 - e2) / e2`` (``[lo5, hi5]`` of
    ``(e5 - e2) / e2``) the printed digits allow (each printed value is its true value
    rounded to the last digit shown); ``in_printed_range`` / ``in_printed_range5`` per level.
    """
    sub = ef[ef.valence == n]
    have = set(sub.scheme)
    if not {"G2", "G4_mixed"} <= have:
        return None
    w = sub.pivot_table(index=["level", "l1", "eta"], columns="scheme", values="mean_abs_error").reset_index()
    if not {"G2", "G4_mixed"} <= set(w.columns):  # pivot_table drops a scheme whose errors are all NaN
        return None
    out = pd.DataFrame({"level": w["level"], "l1": w["l1"], "eta": w["eta"],
                        "rel_mixed_minus_G2": (w["G4_mixed"] - w["G2"]) / w["G2"]})
    if "G4" in have:
        out["rel_G4_minus_G2"] = (w["G4"] - w["G2"]) / w["G2"]
    p2, p4, p5 = published.get((n, "G2")), published.get((n, "G4")), published.get((n, "G5"))
    if p2 and p4 and not p2["eta"] and not p4["eta"]:
        lo, hi = _printed_range(p2, p4)
        out["in_printed_range"] = (out["rel_mixed_minus_G2"] >= lo) & (out["rel_mixed_minus_G2"] <= hi)
        out.attrs.update(p2=p2["text"], p4=p4["text"], lo=lo, hi=hi)
    if "G5" in w.columns:
        out["rel_G5_minus_G2"] = (w["G5"] - w["G2"]) / w["G2"]
        if p2 and p5 and not p2["eta"] and not p5["eta"]:
            lo5, hi5 = _printed_range(p2, p5)
            out["in_printed_range5"] = (out["rel_G5_minus_G2"] >= lo5) & (out["rel_G5_minus_G2"] <= hi5)
            out.attrs.update(p5=p5["text"], lo5=lo5, hi5=hi5)
    return out


def ranking(summary: pd.DataFrame) -> pd.DataFrame:
    """Every scheme run, by its finest-level mean error at each valence (rank within what it estimates).

    Returns one row per scheme: ``scheme, estimates, mean_rank`` and per valence
    ``n=<v>`` (``"<error> (<rank>)"``), sorted by ``estimates`` then ``mean_rank``.
    Equal errors (to 1e-9, e.g. G2 = G3 = G4) share a rank.
    """
    d = summary[["valence", "scheme", "limit"]].copy()
    d["estimates"] = [str(curvature.get_scheme(s).estimates) for s in d.scheme]
    d["key"] = np.round(np.log10(d["limit"].where(d["limit"] > 0)), 9)
    d["rank"] = d.groupby(["estimates", "valence"])["key"].rank(method="min")
    rows = []
    for s, g in d.groupby("scheme", sort=False):
        row = {"scheme": s, "estimates": g.estimates.iloc[0], "mean_rank": float(g["rank"].mean())}
        for r in g.itertuples():
            row[f"n={r.valence}"] = f"{r.limit:.3e} ({int(r.rank) if np.isfinite(r.rank) else '–'})"
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["estimates", "mean_rank"], kind="stable").reset_index(drop=True)


# --- output ---------------------------------------------------------------------------


def _cell(r) -> str:
    if getattr(r, "exact", False):
        return f"exact ({r.limit:.1e})"
    if not (r.converges or np.isfinite(r.limit)):
        return "undefined"
    return format_paper_cell(r.constant, r.order) if r.converges else format_paper_cell(r.limit)


def table_markdown(summary: pd.DataFrame, schemes, title: str) -> str:
    lines = [f"### {title}", "", "| n | " + " | ".join(schemes) + " |", "|---" * (len(schemes) + 1) + "|"]
    for n, g in summary.groupby("valence", sort=True):
        cells = {r.scheme: _cell(r) for r in g.itertuples()}
        lines.append(f"| {n} | " + " | ".join(cells.get(s, "") for s in schemes) + " |")
    return "\n".join(lines) + "\n"


def published_markdown(published: dict) -> str:
    cols = list(getattr(published, "columns", None) or dict.fromkeys(s for _, s in published))
    lines = ["### Published (Xu & Xu, Table 1)", "", "| n | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for n in sorted({k[0] for k in published}):
        lines.append(f"| {n} | " + " | ".join(published.get((n, s), {}).get("text", "") for s in cols) + " |")
    return "\n".join(lines) + "\n"


def table_tex(summary: pd.DataFrame, schemes) -> str:
    # Column heads from the registry: eps(n) of the scheme's LaTeX symbol.
    head = {s: r"$\varepsilon(n;\," + curvature.get_scheme(s).latex + ")$" for s in schemes}
    out = [r"\begin{tabular}{c|" + "|".join("c" for _ in schemes) + "}", r"\hline",
           "n & " + " & ".join(head[s] for s in schemes) + r" \\", r"\hline"]
    for n, g in summary.groupby("valence", sort=True):
        cells = {}
        for r in g.itertuples():
            if getattr(r, "exact", False):
                cells[r.scheme] = r"exact"
            elif r.converges:
                p = round(r.order)
                ps = f"{p}" if abs(r.order - p) <= 0.1 else f"{r.order:.2f}"
                cells[r.scheme] = f"${r.constant:.4e}\\eta^{{{ps}}}$"
            else:
                cells[r.scheme] = f"${r.limit:.4e}$"
        out.append(f"{n} & " + " & ".join(cells.get(s, "") for s in schemes) + r" \\")
    out += [r"\hline", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def plot_convergence(ef: pd.DataFrame, path: Path, title: str, published: dict | None = None,
                     truth_scale: dict | None = None) -> None:
    """Mean |error| against eta per valence, every scheme in its registry style
    (:func:`experiments.core.style.scheme_style`), with the paper's cells: a constant as a horizontal line at its value, a ``C eta`` cell as the line ``C eta``
    (hollow markers, the scheme's colour).  Errors at rounding level (:func:`experiments.core.fitting.rounding_floor` of
    the scheme's mean |truth|, `truth_scale`) are drawn at the floor with a down-pointing marker, never below it."""
    from ..core.fitting import rounding_floor
    from ..core.plots import mpl, save_figure
    from ..core.style import scheme_style

    plt = mpl()
    vals = sorted(ef.valence.unique())
    ncol = min(4, len(vals))
    nrow = int(np.ceil(len(vals) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.4 * ncol, 3.8 * nrow), squeeze=False, sharex=True)
    handles = {}
    for ax, n in zip(axes.flat, vals):
        sub = ef[ef.valence == n]
        for k, (s, g) in enumerate(sub.groupby("scheme", sort=False)):
            g = g.sort_values("eta")
            st = scheme_style(s)
            y = g.mean_abs_error.to_numpy(dtype=float)
            floor = float(rounding_floor((truth_scale or {}).get(s, 1.0)))
            low = np.isfinite(y) & (y <= floor)
            y = np.where(low, floor, y)
            # identical curves (G2 = G3 = G4) stay visible: each its own marker and dashes, markers staggered
            h, = ax.loglog(g.eta, y, color=st["color"], marker=st["marker"], ls=st["linestyle"], lw=1.2, ms=4,
                           markevery=(k % 3, 3), label=s)
            handles.setdefault(s, h)
            if low.any():
                ax.loglog(g.eta[low], y[low], ls="none", marker="v", ms=8, mfc="none", color=st["color"])
            cell = (published or {}).get((n, s))
            if cell is not None:
                e = g.eta.to_numpy()
                py = cell["value"] * e if cell["eta"] else np.full(e.shape, cell["value"])
                hp, = ax.loglog(e, py, color=st["color"], ls=":", lw=1.6, marker=st["marker"], mfc="none", ms=6,
                                markevery=[len(e) - 1], label=f"paper {s}" + (" (C eta)" if cell["eta"] else ""))
                handles.setdefault(f"paper {s}", hp)
        e = np.sort(sub.eta.unique())
        y0 = np.nanmax(sub.mean_abs_error) if np.isfinite(sub.mean_abs_error).any() else 1.0
        for p, st in ((1, ":"), (2, "--")):
            h, = ax.loglog(e, 0.3 * y0 * (e / e[-1]) ** p, "k" + st, lw=0.8, label=f"slope {p}")
            handles.setdefault(f"slope {p}", h)
        ax.set_title(f"n = {n}", fontsize=11)
        ax.tick_params(labelsize=9)
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes.flat[len(vals):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("eta", fontsize=10)
    for ax in axes[:, 0]:
        ax.set_ylabel("mean |error|", fontsize=10)
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=min(8, len(handles)), fontsize=9,
               frameon=False)
    fig.suptitle(title + "; dotted, hollow: the paper's value (a constant, or C eta)", fontsize=12)
    save_figure(fig, path, tight_layout={"rect": (0, 0.06 + 0.03 * (len(handles) // 8), 1, 0.97)})


def _label(name: str) -> str:
    lab = curvature.get_scheme(name).label
    return lab if lab.startswith(name) else f"{name} ({lab})"


def _truth_name(name: str) -> str:
    rec = curvature.get_scheme(name)
    if rec.estimates in ("K", None):
        return str(rec.estimates)
    return rec.estimates if rec.signed else {"H": "|H|", "k_min": "k_min (H >= 0)", "k_max": "k_max (H >= 0)"}[rec.estimates]


def _theory_cell(r) -> str:
    return fmt_spec(r.theory_limit) if np.isfinite(r.theory_limit) else NO_CLOSED_FORM


def _n4_row_section(area, n4_fits, table2_published) -> list[str]:
    """The n = 4 row: which of its printed differences our mean errors can reproduce, at which level."""
    L = ["## The n = 4 row: unexplained\n"]
    if area is None:
        return L + ["Not determined: G2 and G4_mixed must both be run at n = 4.\n"]
    has5 = "rel_G5_minus_G2" in area
    L.append("Mean errors at n = 4 per level, relative to G2's (G4 = circumcentric Voronoi area, G4_mixed = mixed area "
             "of Meyer et al.), with the default coefficient family, and whether they fall in the range the printed "
             "digits allow:\n")
    cols = ["level", "l1", "eta", "(G4_mixed - G2)/G2"] + (["(G4 - G2)/G2"] if "rel_G4_minus_G2" in area else []) \
        + (["(G5 - G2)/G2"] if has5 else []) + (["fits eps4"] if "in_printed_range" in area else []) \
        + (["fits eps5"] if "in_printed_range5" in area else [])
    L.append("| " + " | ".join(cols) + " |")
    L.append("|" + "---|" * len(cols))
    yn = lambda b: "yes" if b else "no"  # noqa: E731
    for r in area.itertuples():
        cells = [str(r.level), f"{r.l1:.6g}", f"{r.eta:.4g}", f"{r.rel_mixed_minus_G2:+.2e}"]
        if "rel_G4_minus_G2" in area:
            cells.append(f"{r.rel_G4_minus_G2:+.1e}")
        if has5:
            cells.append(f"{r.rel_G5_minus_G2:+.2e}")
        if "in_printed_range" in area:
            cells.append(yn(r.in_printed_range))
        if "in_printed_range5" in area:
            cells.append(yn(r.in_printed_range5))
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    if "lo" not in area.attrs:
        return L
    g4max = float(area["rel_G4_minus_G2"].abs().max()) if "rel_G4_minus_G2" in area else np.nan
    fit4 = area[area.in_printed_range]
    text = (f"The paper prints eps2 = {area.attrs['p2']}, eps4 = {area.attrs['p4']}"
            + (f" and eps5 = {area.attrs['p5']}" if "p5" in area.attrs else "") + " at n = 4. Rounded to the digits "
            f"shown, (eps4 - eps2)/eps2 lies in [{area.attrs['lo']:+.1e}, {area.attrs['hi']:+.1e}]"
            + (f" and (eps5 - eps2)/eps2 in [{area.attrs['lo5']:+.2e}, {area.attrs['hi5']:+.2e}]" if "lo5" in area.attrs
               else "") + ". "
            + (("The circumcentric G4 equals G2 " + ("exactly" if g4max == 0 else f"to {g4max:.0e}")
                + " at every level, so it cannot give the eps4 cell. ") if np.isfinite(g4max) else "")
            + "The mixed-area difference falls in the eps4 range at "
            + (", ".join(f"l1 = {r.l1:.6g}" for r in fit4.itertuples()) if len(fit4) else "no level") + ".")
    if "in_printed_range5" in area:
        fit5 = area[area.in_printed_range5]
        both = area[area.in_printed_range & area.in_printed_range5]
        at4 = fit4["rel_G5_minus_G2"]
        text += (" But the eps5 cell needs G5 above G2 by a relative "
                 f"{area.attrs['lo5']:+.2e} .. {area.attrs['hi5']:+.2e}, and "
                 + (f"at the levels where the mixed area fits eps4 our (eps5 - eps2)/eps2 is {at4.max():+.1e} or "
                    "smaller" if len(fit4) else "")
                 + ("; " if len(fit4) else "")
                 + "G5's difference falls in the eps5 range at "
                 + (", ".join(f"l1 = {r.l1:.6g}" for r in fit5.itertuples()) if len(fit5) else "no level")
                 + f"; both cells at {len(both)} level(s).")
    L.append(text)
    if n4_fits is not None and len(n4_fits):
        labels = {"uniform": "U[-s, s]", "uniform_positive": "U[0, s]", "normal": "N(0, s^2)"}
        parts = []
        for fam, d in n4_fits.groupby("family", sort=False):
            equal = d["rel4"].abs().max() < 1e-12
            parts.append(f"{labels.get(fam, fam)} (s = {d['scale'].iloc[0]:.3g}): eps4 fits at {int(d.fits4.sum())}, "
                         f"eps5 at {int(d.fits5.sum())}, both at {int(d.fits_both.sum())} of {len(d)} levels"
                         + (f" (here max |(G4_mixed - G2)/G2| = {d['rel4'].abs().max():.1e}: no corner of the ring is "
                            "obtuse, the mixed area is S_p, and eps4 = eps2 meets the printed range only at its "
                            "boundary)" if equal else "")
                         )
        L.append(
            " A scan with twice the levels (l1 = " + f"{n4_fits['l1'].max():.4g} .. {n4_fits['l1'].min():.4g}"
            + f") under the three coefficient families, each calibrated on the n = 4 G2 cell "
            f"({n4_fits.attrs.get('M')} samples per family; n4_row.csv): " + "; ".join(parts) + ".")
        nb = int(n4_fits.fits_both.sum())
        L.append(
            (" No family and no level reproduces both printed differences of the row. " if nb == 0 else
             f" {nb} (family, level) pairs reproduce both printed differences; see n4_scan in the results. ")
            + "We therefore leave the n = 4 row unexplained: a misprint, or a protocol the paper does not state (a "
            "different l1, coefficient distribution or area); in particular it is no evidence that the paper's G4 "
            "used the mixed area.")
    if table2_published is not None:
        L.append(
            f" Table 2 does decide the area: the paper prints eps4 = eps2 to all 4 digits in {table2_published[0]} "
            f"of {table2_published[1]} rows, while on random spheres the mixed-area G4 differs from G2 far beyond "
            "the 4th digit at every N and the circumcentric one not at all (results/table2/comparison.md, 'Which area "
            "the paper's G4 used'): the circumcentric area.")
    L.append("\n")
    return L


def _preasymptotic_section(pre: pd.DataFrame | None, ef: pd.DataFrame, published: dict, family: str) -> list[str]:
    """The distribution-free ratios hold for converged limits: how they move before convergence."""
    if pre is None or not len(pre):
        return []
    L = ["### Before convergence\n"]
    labels = {"uniform": "U[-s, s]", "uniform_positive": "U[0, s]", "normal": "N(0, s^2)"}
    d57 = pre[(pre.n == 5) & (pre.m == 7)]
    pub = {s: d57[d57.scheme == s]["published"].iloc[0] for s in ("G1", "G2") if len(d57[d57.scheme == s])}
    rows = []
    for (fam, l1), d in d57.groupby(["family", "l1"], sort=False):
        v = d.set_index("scheme")["ours"]
        rows.append((fam, l1, v.get("G1", np.nan), v.get("G2", np.nan)))
    L.append("The ratios above are those of the converged limits; the printed cells may be values at a finite l1 "
             "(the paper does not give its levels), where the ratio still moves. eps(5)/eps(7) per level of the "
             "scan (each family calibrated on the n = 4 G2 cell), printed: "
             + ", ".join(f"{s} {v:.4f}" for s, v in pub.items()) + ":\n")
    fams = list(dict.fromkeys(r[0] for r in rows))
    L.append("| l1 | " + " | ".join(f"G1 {labels.get(f, f)} | G2 {labels.get(f, f)}" for f in fams) + " |")
    L.append("|---|" + "---|---|" * len(fams))
    for l1 in sorted({r[1] for r in rows}, reverse=True):
        cells = []
        for f in fams:
            r = [x for x in rows if x[0] == f and x[1] == l1]
            cells += [f"{r[0][2]:.4f}", f"{r[0][3]:.4f}"] if r else ["", ""]
        L.append(f"| {l1:.6g} | " + " | ".join(cells) + " |")
    sub = ef[(ef.scheme.isin(["G1", "G2"])) & (ef.valence.isin([5, 7]))]
    w = sub.pivot_table(index=["l1", "scheme"], columns="valence", values="mean_abs_error").reset_index()
    w["r"] = w[5] / w[7]
    l64 = w[np.isclose(w["l1"], 1.0 / 64)]
    if len(l64):
        v = l64.set_index("scheme")["r"]
        L.append(f"\nWith the default family ({family}, errors.csv, M = 10^4-sample means) at l1 = 1/64 the 5:7 ratio "
                 "is " + ", ".join(f"{s} {v[s]:.3f}" for s in ("G2", "G1") if s in v)
                 + " (printed " + ", ".join(f"{s} {pub[s]:.3f}" for s in ("G2", "G1") if s in pub) + ").")
    if {"G1", "G2"} <= set(pub):
        miss = [(max(abs(g1 / pub["G1"] - 1), abs(g2 / pub["G2"] - 1)), fam, l1, g1, g2) for fam, l1, g1, g2 in rows]
        best = min(miss)
        L.append(f" The level of the scan where both 5:7 ratios come closest to the printed ones at once: "
                 f"{labels.get(best[1], best[1])}, l1 = {best[2]:.4g}: G1 {best[3]:.3f}, G2 {best[4]:.3f} (worst of "
                 f"the two {best[0]:.0%} off). So the statement that the printed n = 5 column is inconsistent with "
                 "the n = 7 and n = 8 columns holds for converged limits, whatever the distribution. Values at a "
                 "coarse l1 move the ratios by tens of percent and can meet either printed ratio, but in this scan "
                 f"no single level meets both (the closest is {best[0]:.0%} off).")
    L.append("\n")
    return L


def comparison_markdown(summary, ratios, cal, sym_summary, cfg, res, published, *, fam_cal=None, area=None,
                        table2_published=None, n4_fits=None, pre=None, ef=None) -> str:
    L = []
    fam = cfg["coefficients"]
    L.append("# Table 1: ours vs the paper\n")
    L.append(
        f"Regular vertices (Section 7) on z = f_a(x, y), surface `{res['surface']}`, M = {res['M']} coefficient vectors "
        f"a ~ {fam['family']}(scale {fam['scale']}) (the paper does not say how a is drawn), "
        f"l1 = {res['l1'][0]:.6g} ... {res['l1'][-1]:.6g} ({len(res['l1'])} levels). Schemes, each compared with "
        "the truth of what it estimates (registry `Scheme.truth`): "
        + ", ".join(f"{_label(s)} vs {_truth_name(s)}" for s in res["schemes"]) + ". "
        f"'ours' is the mean |error| at the finest level for non-converging cells, "
        f"or C eta^p fitted over the {cfg['fit']['n_finest']} finest levels for converging ones "
        f"(order >= {cfg['fit']['min_order']}). 'theory' is the leading-order limit of the mean error from Borrelli et al.'s "
        f"expansion (n != 4) or Borrelli et al.'s valence-4 result defect/S_p -> K + (k_1 - k_2)^2 sin^2(2 psi)/4 "
        f"(n = 4; psi = angle between the ring's axes and the principal directions), evaluated on the same a's "
        f"(experiments/paper/table1_theory.py); '{NO_CLOSED_FORM}' for a scheme it has no formula for. "
        "'best published' is the paper's best scheme estimating the same quantity at that valence (a converging "
        "'C eta' cell beats any constant); 'vs best' = our finest-level error / ours of that scheme. A cell without a "
        "published number of its own gets the verdict against the paper's schemes estimating the same quantity at "
        "that valence (experiments/core/verdict.py): better than every published scheme there, within the published "
        "range, worse than every one, does not converge where a published scheme does, converges where none does, "
        "or converges as a published scheme does (a 'C eta' constant is not an error: not compared); "
        f"'{exact_text()}' at every level is 'exact', with no order.\n"
    )
    L.append("## Every cell\n")
    L.append("| n | scheme | ours | median | theory | published | ours/paper | best published | vs best | verdict | theory check | reason |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in summary.itertuples():
        best = f"{r.best_published_scheme}: {r.best_published}" if r.best_published_scheme else ""
        L.append(
            f"| {r.valence} | {r.scheme} | {_cell(r)} | {fmt_spec(r.median_limit)} | {_theory_cell(r)} | {r.published} | "
            f"{fmt_spec(r.ratio_to_published, '.3f')} | {best} | {fmt_spec(r.ratio_to_best_ours, '.3g')} | {r.verdict} | "
            f"{r.theory_check} | {r.reason} |"
        )
    counts = summary[summary.published != ""].verdict.value_counts()
    L.append("\nPublished cells by verdict: " + ", ".join(f"{k}: {v}" for k, v in counts.items()) + ".\n")

    L.append("## Distribution-free ratios (ratios.csv)\n")
    L.append(
        "For n != 4 two schemes have a limit error that is a fixed multiple of one non-negative invariant of the patch, "
        "so eps(n)/eps(m) does not depend on how a is drawn (experiments/paper/table1_theory.py, `error_law`): "
        "G2 = G3 = G4 -> K + beta(n) (k_M - k_m)^2, beta = B'/S_p' (proof of Theorem 5.2), so "
        "|G2 - K| -> |beta(n)| (k_M - k_m)^2; and G1 -> rho (K + beta (k_M - k_m)^2) with rho = 3/(2(1 + cos theta)), "
        "theta = 2 pi/n, and the identity 8 B'/A(p) = rho - 1 give G1 - K -> (rho - 1)(3H^2 - K)/2, where "
        "3H^2 - K = (3k_1^2 + 2k_1k_2 + 3k_2^2)/4 >= 0. So eps1(n)/eps1(m) = |rho(n) - 1|/|rho(m) - 1| and "
        "eps2(n)/eps2(m) = |beta(n)|/|beta(m)|. G4_mixed equals G4 for n >= 4. At n = 4 (Borrelli et al.) the "
        "errors are "
        "a11^2 (G2, G4, G5) and |2 a20 a02 + a11^2| (G1): ratios with n = 4 depend on the distribution. "
        "beta(n): " + ", ".join(f"{beta(n):+.4f}" for n in res["valences"]) + "; rho(n) - 1: "
        + ", ".join(f"{theory.rho(n) - 1:+.4f}" for n in res["valences"]) + f" (n = {', '.join(map(str, res['valences']))}). "
        "Rows: every scheme run, every pair of published valences where both of our cells have a constant limit.\n"
    )
    L.append("| scheme | n | m | theory | ours | published | ours vs theory | published vs theory | note |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for q in ratios:
        pv = q["published_vs_theory"]
        pvs = "" if not np.isfinite(pv) else f"{pv:+.1%} ({'agrees' if abs(pv) <= 0.1 else 'disagrees'})"
        th = f"{q['theory']:.4f}" if np.isfinite(q["theory"]) else NO_CLOSED_FORM
        L.append(f"| {q['scheme']} | {q['n']} | {q['m']} | {th} | {q['ours']:.4f} | {fmt_spec(q['published'], '.4f')} | "
                 f"{fmt_pct(q['ours_vs_theory'])} | {pvs} | {q['theory_note']} |")
    df = [q for q in ratios if np.isfinite(q["theory"])]
    if df:
        worst = max(abs(q["ours_vs_theory"]) for q in df)
        pub = [q for q in df if np.isfinite(q["published"])]
        L.append(f"\nOur measured ratios agree with the closed forms to {worst:.1e} (relative) in all {len(df)} "
                 "distribution-free rows.")
        if pub:
            bad = [q for q in pub if abs(q["published_vs_theory"]) > 0.1]
            L.append(
                f" Of the {len(pub)} published distribution-free ratios, {len(bad)} miss the theory by more than 10 %"
                + (": " + ", ".join(f"{q['scheme']} {q['n']}:{q['m']} {q['published_vs_theory']:+.1%}" for q in bad)
                   if bad else "") +
                ". Whatever the distribution of a, such printed columns cannot all be converged limits of the schemes "
                "they name: for limits, this inconsistency is the one statement about the printed constants that does "
                "not depend on the unknown distribution (values at a finite l1 behave differently: 'Before "
                "convergence').")
        L.append("\n")
    if ef is not None:
        L += _preasymptotic_section(pre, ef, published, cfg["coefficients"]["family"])
    L.append("## Valence 4\n")
    b4 = ring_coefficients(4)
    lim = {(r.valence, r.scheme): r for r in summary.itertuples()}
    L.append(
        "At n = 4 the ring directions are the axes, e_k = (a20, a02, a20, a02) does not contain a11 (Section 6), the "
        "leading defect is (K + (k_1 - k_2)^2 sin^2(2 psi)/4) eta^2 = 4 a20 a02 eta^2 (Borrelli et al.'s valence-4 "
        "result with the axes along x and y: (k_1 - k_2)^2 sin^2(2 psi)/4 = a11^2; the Gauss map gives the same), "
        "S_p' = eta^2, A(p) = 2 eta^2. Summing the definition of G5's A "
        f"with phi_i = i pi/2 gives A -> {b4['A_sum']:.4f} eta^2, not the paper's closed form A' = {b4['A']:.4f} eta^2 "
        "(sum_i cos 2phi_i cos 2phi_(i+1) = -4 instead of (n/2) cos 2theta); hence 2A - S_p -> S_p, S_p - A -> 0 and "
        "G5 -> G2. Limits: G2 = G3 = G4 = G4_mixed = G5 -> 4 a20 a02, error exactly a11^2; G1 -> 6 a20 a02, error "
        "|2 a20 a02 + a11^2|. So the published G2/G4/G5 at n = 4 all measure E[a11^2]:"
    )
    if (4, "G2") in lim:
        L.append(
            f" paper {published.get((4, 'G2'), {}).get('text', '?')}, ours {lim[(4, 'G2')].limit:.4e} "
            f"(sample E[a11^2] = {lim[(4, 'G2')].theory_limit:.4e} for {fam['family']}(scale {fam['scale']})).\n"
        )
    L += _n4_row_section(area, n4_fits, table2_published)
    L.append("## Calibrations side by side (labelled: CALIBRATED)\n")
    L.append(
        "Every non-converging limit is homogeneous of degree 2 in a, so the scale of the (unknown) distribution "
        "multiplies all of them by one factor s^2, but the shape of the distribution changes their relative sizes "
        "(except the distribution-free ratios above). Each family below is calibrated on the single cell G2, n = 4 "
        "(its limit is exactly E[a11^2], so s^2 = printed / E[a11^2]); every other printed constant is then predicted "
        f"from the leading-order theory on {CALIBRATION_M} draws of that family (the theory agrees with our measured "
        "limits: see 'theory check'). Ratio = prediction / printed.\n"
    )
    if fam_cal is not None and len(fam_cal):
        labels = {"uniform": "U[-s, s]", "uniform_positive": "U[0, s]", "normal": "N(0, s^2)"}
        fams = [f for f in FAMILIES if f in fam_cal]
        L.append("| n | scheme | printed | " + " | ".join(f"{labels[f]} | ratio" for f in fams) + " |")
        L.append("|---|---|---|" + "---|---|" * len(fams))
        for r in fam_cal.itertuples():
            cells = " | ".join(f"{getattr(r, f):.4e} | {getattr(r, f + '_ratio'):.3f}" for f in fams)
            L.append(f"| {r.n} | {r.scheme} | {r.published:.4e} | {cells} |")
        anchor = fam_cal.attrs["anchor"]
        L.append("")
        L.append("s^2 per family: " + ", ".join(f"{labels[f]}: {fam_cal.attrs['s2'][f]:.4g}" for f in fams) + ".")
        rest = fam_cal[(fam_cal.n != anchor[0])]
        for f in fams:
            rr = rest[f + "_ratio"]
            within = rest[(rr - 1).abs() <= 0.1]
            L.append(f" {labels[f]}: away from n = 4, ratios {rr.min():.2f} .. {rr.max():.2f}; within 10 % at "
                     + (", ".join(f"n = {r.n} {r.scheme}" for r in within.itertuples()) or "no cell") + ".")
        if "ls" in cal:
            L.append(f" The run's own family ({fam['family']}) calibrated instead by least squares in log over the "
                     f"distribution-free printed cells (G2, G4 at n = 5, 7, 8): s^2 = {cal['ls']['factor']:.4f}, "
                     f"rms log10 misfit {cal['ls']['rms_log10']:.3f}.")
        L.append(
            "\n\nWhat survives: which distribution the paper used, and hence whether its constants 'reproduce', "
            "cannot be decided from the table: one family matches one valence and misses another (see the ranges "
            "above), so no published column can be singled out as the wrong one. What does not depend on the "
            "distribution is the inconsistency of the printed ratios with the distribution-free theory (previous "
            "sections): the printed constants cannot all be limits of the schemes they are printed for.\n"
        )
    else:
        L.append("Not computed: the published table has no constant G2 cell at n = 4.\n")
    L.append("## Orders and the z -> -z symmetry\n")
    L.append(
        "A pure quadratic patch satisfies ring(-a, l1) = mirror image of ring(a, l1), and ring(a, l1) = l1 ring(l1 a, 1); "
        "every scheme is invariant under the mirror and scales like 1/length^2 (1/length for H1, whose square is analytic), "
        "so G(a, l1) = F(l1 a)/l1^2 with F even: the error expansion has only even powers of eta (eta = l1 times an even "
        "function of l1). Converging cells should show order 2, not the paper's 'eta'. Cubic terms c break the symmetry: "
        "the term linear in l1 is bilinear in (a, c). To first order it is a sum over the ring of circulant weights times "
        "e_j c_k; the quadratic form has angular frequencies 0, +-2 and the cubic one +-1, +-3, so only frequency "
        "differences 1, 3, 5 can occur and ring sums of exp(i m theta_k) vanish unless n divides m: a linear term can survive "
        "only at n = 3 and n = 5. Elsewhere even the cubic surface gives order 2 (for even n also by the symmetry "
        "(x, y) -> (-x, -y), which maps c to -c).\n"
    )
    conv = summary[summary.converges & ~summary.exact.astype(bool)]
    L.append("| n | scheme | order (" + res["surface"] + ") | C | fit residual |" + (" order (" + sym_summary.attrs["surface"] + ") | C |" if sym_summary is not None else ""))
    L.append("|---|---|---|---|---|" + ("---|---|" if sym_summary is not None else ""))
    for r in conv.itertuples():
        extra = ""
        if sym_summary is not None:
            o = sym_summary[(sym_summary.valence == r.valence) & (sym_summary.scheme == r.scheme)]
            if len(o):
                o = o.iloc[0]
                extra = f" {o.order:.3f}{'' if o.converges else ' (not converging)'} | {o.constant:.4e} |"
        L.append(f"| {r.valence} | {r.scheme} | {r.order:.3f} | {r.constant:.4e} | {r.fit_residual:.1e} |{extra}")
    orders = conv.order.to_numpy()
    if orders.size:
        L.append(f"\nOn the {res['surface']} surface the {orders.size} converging cells have orders "
                 f"{orders.min():.3f} .. {orders.max():.3f}.")
    if sym_summary is not None:
        sc = sym_summary[sym_summary.converges]
        if len(sc):
            low = sc[sc.order < 1.5]
            L.append(f" On the {sym_summary.attrs['surface']} surface (M = {sym_summary.attrs['M']}) the {len(sc)} converging cells "
                     f"have orders {sc.order.min():.3f} .. {sc.order.max():.3f}; order < 1.5 only at: "
                     + (", ".join(f"n = {r.valence} {r.scheme} ({r.order:.3f})" for r in low.itertuples()) or "none") + ".")
    L.append("\n")
    rk = ranking(summary)
    if len(rk):
        vcols = [c for c in rk.columns if c.startswith("n=")]
        L.append(f"## Ranking at the finest level (l1 = {res['l1'][-1]:.6g})\n")
        L.append("Every scheme run: mean |error| at the finest level and its rank among the schemes estimating the "
                 "same quantity at that valence (equal errors share a rank); sorted by the mean rank. A converging "
                 "cell's finest-level error is its value at that l1, not a limit.\n")
        L.append("| scheme | estimates | mean rank | " + " | ".join(vcols) + " |")
        L.append("|---|---|---|" + "---|" * len(vcols))
        for d in rk.to_dict("records"):
            L.append(f"| {d['scheme']} | {d['estimates']} | {d['mean_rank']:.2f} | "
                     + " | ".join("" if pd.isna(d[c]) else str(d[c]) for c in vcols) + " |")
        L.append("")
    return "\n".join(L)


def _table2_g4_rows(path="configs/published/table2.yaml"):
    """``(rows where the paper's Table 2 prints eps4 == eps2, rows)`` for the G4-area text, or None."""
    try:
        from .table2_report import load_published as load_t2, published_of

        pub = load_t2(resolve_path(path))
    except (ValueError, OSError):
        return None
    c2, c4 = published_of(pub, "G2"), published_of(pub, "G4")
    if not (c2 and c4):
        return None
    return int((pub[c2] == pub[c4]).sum()), len(pub)


def compute(cfg: dict) -> Outcome:
    """The paper's Table 1 at regular vertices: every table, text and figure of a checked config."""
    published = load_published(resolve_path(cfg["published"]))
    specs = list(cfg.get("scheme_specs", cfg["schemes"]))
    g = guard_rng(cfg["seed"])
    fam = cfg["coefficients"]
    g_a = _draw(g, GUARD_SAMPLES, 3, fam["family"], fam["scale"])
    g_c = _draw(g, GUARD_SAMPLES, 4, fam["family"], fam["cubic_scale"]) if cfg["surface"] == "cubic" else None
    moved = regular_guard(specs, cfg["valences"], l1_levels(cfg), cfg["patch_rings"], g_a, cubic=g_c, where="table1")
    res = sample(cfg)
    summary = analyse(res, cfg, published)
    ef = errors_frame(res)
    sym_summary = None
    sym_res = None
    if cfg["symmetry_check"]["enabled"]:
        other = "cubic" if res["surface"] == "quadratic" else "quadratic"
        sym_res = sample(cfg, M=cfg["symmetry_check"]["M"], surface=other,
                         cubic_scale=cfg["symmetry_check"]["cubic_scale"], salt=1, desc="table1-symmetry")
        sym_summary = analyse(sym_res, cfg, {})
        sym_summary.attrs.update(surface=other, M=sym_res["M"])
    ratios = ratio_rows(summary, published)
    cal = calibrations(summary, published)
    fam_cal = family_calibrations(published, cfg["seed"])
    area = g4_area_evidence(ef, published)
    t2pub = _table2_g4_rows()
    scan = level_scan(cfg, published, fam_cal)
    n4_fits = n4_row_fits(scan, published)
    pre = preasymptotic_ratios(scan, published)
    if "ls" in cal:
        s = cal["ls"]["factor"]
        summary["calibrated_ratio_ls"] = [
            s * r.limit / r.published_value if (r.published and not r.published_eta and not r.converges) else np.nan
            for r in summary.itertuples()
        ]
    schemes = list(cfg["schemes"])
    ours_md = table_markdown(summary, schemes, f"Ours ({res['surface']} surface, M = {res['M']})")
    tables = {"errors.csv": ef, "summary.csv": summary, "ratios.csv": pd.DataFrame(ratios, columns=RATIO_COLUMNS)}
    if scan is not None:
        tables["level_scan.csv"] = scan
    if n4_fits is not None:
        tables["n4_row.csv"] = n4_fits
    if sym_res is not None:
        tables[f"errors_{sym_summary.attrs['surface']}.csv"] = errors_frame(sym_res)
    texts = {
        "table1.md": "# Table 1 (regular vertices): asymptotic error eps(n)\n\n"
        "Constant = limit of the mean |error| (finest level); `C eta^p` = fitted convergence.\n\n"
        + ours_md + "\n" + published_markdown(published),
        "table1.tex": table_tex(summary, schemes),
        "comparison.md": comparison_markdown(summary, ratios, cal, sym_summary, cfg, res, published, fam_cal=fam_cal,
                                             area=area, table2_published=t2pub, n4_fits=n4_fits, pre=pre, ef=ef)
        + patch_section(specs, cfg["patch_rings"], moved, REGULAR_CONSTRUCTION),
    }
    title = f"mean error vs eta, {res['surface']} surface, M = {res['M']}"
    return Outcome(
        tables=tables, texts=texts, findings=None, float_format=None,
        figures={"convergence.png": lambda path: plot_convergence(
            ef, path, title, published, dict(zip(res["schemes"], res["truth_scale"])))},
        seeds={"master": cfg["seed"], "tasks": res["task_seeds"]},
        extra=dict(
            calibrations={k: {"factor": v["factor"], "rms_log10": v["rms_log10"]} for k, v in cal.items()},
            published_sha256=sha256_file(resolve_path(cfg["published"])),
        ),
        result_columns=_RESULT_COLUMNS,
        stdout=ours_md + "\n" + published_markdown(published),
    )


def run(cfg: dict, out: Path, config_path: str | None = None, t0: float | None = None) -> pd.DataFrame:
    """:func:`compute` and write every output into `out` (atomically, through
    :func:`experiments.core.outcome.write_outcome`: `out` must be new, empty or a previous table1
    output, and a run whose results are all NaN/inf fails, keeping the previous results); returns the summary.

    `t0`: ``time.perf_counter()`` at the start (default: now), for the provenance's wall time.
    """
    t0 = time.perf_counter() if t0 is None else t0
    check_output_dir(out, "table1")  # before computing
    outcome = compute(cfg)
    write_outcome(outcome, Path(out), cfg, config_path, t0, experiment="table1")
    print(outcome.stdout)
    return outcome.tables["summary.csv"]


#: The measured numbers of table1's outputs (all NaN/inf: the run fails and keeps the previous results).
_RESULT_COLUMNS = {
    "summary.csv": ["order", "constant", "limit", "median_limit", "max_limit"],
    "errors.csv": ["mean_abs_error", "median_abs_error", "max_abs_error"],
}


main = cli("table1", Config, compute, load=lambda path: load_table1_config(path), description=__doc__.splitlines()[0])


if __name__ == "__main__":
    sys.exit(main())
