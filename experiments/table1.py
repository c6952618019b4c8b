r"""Table 1 of Xu & Xu (Section 7): errors of the curvature schemes at regular vertices.

``python -m experiments.table1 --config configs/table1.yaml --out results/table1``

For ``M`` random coefficient vectors ``a`` and each valence ``n`` and level
``l1 = 1/8, 1/16, ...`` the regular ring of :func:`curvature.sampling.regular_rings`
is evaluated by every scheme; the error is ``|G - K|`` (``|H1 - |H||`` for H1).
Per valence and scheme we report mean (the paper's ``eps^(i)(n)``), median and
max over the ``a``'s per level, decide convergence from a power-law fit over the
finest levels, and compare with the leading-order theory
(:mod:`experiments.table1_theory`) and with the published table
(``configs/published/table1.yaml``).

Outputs (written atomically): ``errors.csv``, ``summary.csv``, ``table1.md``,
``table1.tex``, ``comparison.md``, ``convergence.png``, ``provenance.json``.
"""

from __future__ import annotations

import itertools
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

import curvature
from curvature.sampling import patch_curvature, regular_rings

from .analysis import classify_convergence, format_paper_cell, log_scale_factor
from .config import (
    MAX_CHUNK, MAX_LEVELS, MAX_SAMPLES, ConfigError, Field, all_at_least, all_of, count_at_most, existing_file, list_of,
    load_config, no_duplicates, one_of, positive, resolve_path, validate, valences,
)  # fmt: skip
from ._common import Outcome, run_cli, write_outcome
from .runner import check_output_dir, check_runner_config, derive_seeds, run_tasks, runner_schema, sha256_file
from .table1_theory import beta, ring_coefficients, theory_limit_errors

__all__ = ["SCHEMA", "SCHEMES", "load_table1_config", "load_published", "compute", "analyse", "run", "main"]

SCHEMES = ("G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1")
FAMILIES = ("uniform", "uniform_positive", "normal")


def _in_open_unit(x):
    return None if 0.0 < x < 1.0 else "must be strictly between 0 and 1"


def _cell_names(xs):
    for x in xs:
        n, _, scheme = x.partition(":")
        if not n.isdigit() or scheme not in SCHEMES:
            return f"{x!r} is not of the form 'n:scheme' with a valence n and a scheme of {', '.join(SCHEMES)}"
    return None


SCHEMA = {
    "valences": Field(list_of(int), default=list(range(3, 11)), check=valences(3), doc="valences n >= 3"),
    "schemes": Field(list_of(str), default=list(SCHEMES), check=all_of(one_of(*SCHEMES), no_duplicates), doc="schemes"),
    "M": Field(int, default=10_000, check=count_at_most(MAX_SAMPLES), doc="number of coefficient vectors"),
    "chunk_size": Field(int, default=2500, check=count_at_most(MAX_CHUNK), doc="coefficient vectors per task"),
    "coefficients": Field(
        dict,
        default={},
        schema={
            "family": Field(str, default="uniform", check=one_of(*FAMILIES), doc="uniform on [-scale, scale], uniform_positive on [0, scale], or normal(0, scale^2)"),
            "scale": Field(float, default=10.0, check=positive, doc="scale of a"),
        },
    ),
    "surface": Field(
        dict,
        default={},
        schema={
            "kind": Field(str, default="quadratic", check=one_of("quadratic", "cubic"), doc="patch"),
            "cubic_scale": Field(float, default=10.0, check=positive, doc="scale of the cubic coefficients"),
        },
    ),
    "levels": Field(
        dict,
        default={},
        schema={
            "coarsest": Field(float, default=0.125, check=positive, doc="largest l1"),
            "n_levels": Field(int, default=10, check=count_at_most(MAX_LEVELS, lo=2), doc="number of levels"),
            "ratio": Field(float, default=0.5, check=_in_open_unit, doc="l1 ratio between levels"),
        },
    ),
    "fit": Field(
        dict,
        default={},
        schema={
            "n_finest": Field(int, default=4, check=lambda x: None if x >= 2 else "must be >= 2", doc="levels in the fit"),
            "min_order": Field(float, default=0.5, check=positive, doc="order counted as convergent"),
        },
    ),
    "symmetry_check": Field(
        dict,
        default={},
        schema={
            "enabled": Field(bool, default=True, doc="run the other surface too"),
            "M": Field(int, default=2000, check=count_at_most(MAX_SAMPLES), doc="coefficient vectors"),
            "cubic_scale": Field(float, default=10.0, check=positive, doc="cubic scale"),
        },
    ),
    "published": Field(str, default="configs/published/table1.yaml", check=existing_file, doc="published table"),
    "calibration_cells": Field(
        list_of(str), default=[], check=all_of(_cell_names, no_duplicates),
        doc="published cells 'n:scheme' that were used to choose the coefficient distribution",
    ),
    **runner_schema(),
}

PUBLISHED_SCHEMA = {
    "source": Field(str, default=""),
    "columns": Field(dict, default={}),
    "table": Field(dict, doc="valence -> scheme -> printed cell"),
}


#: Smallest l1 a config may reach (the errors are pure rounding long before).
MIN_L1 = 1e-30
#: Largest number of errors a run keeps (M x valences x levels x schemes): 2*10^8 float64 = 1.6 GB.
MAX_ERROR_VALUES = 200_000_000


def load_table1_config(path) -> dict:
    """Load and check ``configs/table1.yaml`` (strict; :class:`ConfigError` names file and key).

    Besides the schema: ``fit.n_finest <= levels.n_levels``; the finest ``l1 >=`` :data:`MIN_L1`;
    ``scheduler`` only with
    ``backend: dask``; every ``calibration_cells`` entry names a valence and a scheme
    that are run; ``M x valences x levels.n_levels x schemes <=`` :data:`MAX_ERROR_VALUES`
    (the errors are kept in memory), also for ``symmetry_check.M``.
    """
    cfg = load_config(path, SCHEMA)
    if cfg["fit"]["n_finest"] > cfg["levels"]["n_levels"]:
        raise ConfigError(
            f"{path}: fit.n_finest: {cfg['fit']['n_finest']} exceeds levels.n_levels = {cfg['levels']['n_levels']}"
        )
    check_runner_config(cfg, str(path))
    lv = cfg["levels"]
    finest = lv["coarsest"] * lv["ratio"] ** (lv["n_levels"] - 1)
    if finest < MIN_L1:
        raise ConfigError(
            f"{path}: levels: the finest l1 = coarsest x ratio^(n_levels - 1) = {finest:.3g} is below {MIN_L1:g} "
            f"(far below rounding); use fewer levels.n_levels or a levels.ratio closer to 1"
        )
    for cell in cfg["calibration_cells"]:
        n, _, scheme = cell.partition(":")
        if int(n) not in cfg["valences"]:
            raise ConfigError(f"{path}: calibration_cells: {cell!r} names valence {n}, which is not run "
                              f"(valences: {', '.join(map(str, cfg['valences']))})")
        if scheme not in cfg["schemes"]:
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
    """The published table: ``{(n, scheme): {"value": float, "eta": bool, "text": str}}``."""
    data = load_config(path, PUBLISHED_SCHEMA)
    out = {}
    for n, row in data["table"].items():
        if isinstance(n, bool) or not isinstance(n, int) or n < 3:
            raise ConfigError(f"{path}: table.{n}: valence keys must be integers >= 3")
        if not isinstance(row, dict):
            raise ConfigError(f"{path}: table.{n}: expected a mapping scheme -> cell")
        for s, text in row.items():
            where = f"{path}: table.{n}.{s}"
            if s not in SCHEMES:
                raise ConfigError(f"{where}: unknown scheme {s!r}; valid: {', '.join(SCHEMES)}")
            if not isinstance(text, str):
                raise ConfigError(f"{where}: expected the printed cell as a quoted string, got {text!r}")
            parts = text.split()
            if len(parts) not in (1, 2) or (len(parts) == 2 and parts[1] != "eta"):
                raise ConfigError(f"{where}: expected '<number>' or '<number> eta', got {text!r}")
            try:
                value = float(parts[0])
            except ValueError:
                raise ConfigError(f"{where}: {parts[0]!r} is not a number") from None
            out[(n, s)] = {"value": value, "eta": len(parts) == 2, "text": text}
    return out


def l1_levels(cfg: dict) -> np.ndarray:
    """``l1 = coarsest * ratio^k``, (L,)."""
    lv = cfg["levels"]
    return lv["coarsest"] * lv["ratio"] ** np.arange(lv["n_levels"])


def _draw(rng: np.random.Generator, size: int, width: int, family: str, scale: float) -> np.ndarray:
    if family == "uniform":
        return rng.uniform(-scale, scale, (size, width))
    if family == "uniform_positive":
        return rng.uniform(0.0, scale, (size, width))
    return rng.normal(0.0, scale, (size, width))


def chunk_task(size, valences, l1s, schemes, family, scale, surface, cubic_scale, seed):
    """One task: ``size`` coefficient vectors drawn from `seed`, every valence and level.

    Returns a dict with ``errors`` (V, L, S, size), ``eta`` (L, size),
    ``theory`` (V, S, size) (leading-order limit errors).
    """
    rng = np.random.default_rng(seed)
    a = _draw(rng, size, 3, family, scale)
    cubic = _draw(rng, size, 4, family, cubic_scale) if surface == "cubic" else None
    pc = patch_curvature(a)
    exact = {s: (np.abs(pc["H"]) if s == "H1" else pc["K"]) for s in schemes}
    errors = np.empty((len(valences), len(l1s), len(schemes), size))
    eta = np.empty((len(l1s), size))
    theory = np.empty((len(valences), len(schemes), size))
    for i, n in enumerate(valences):
        th = theory_limit_errors(a, n, schemes)
        for k, s in enumerate(schemes):
            theory[i, k] = th[s]
        for j, l1 in enumerate(l1s):
            rings = regular_rings(a, n, float(l1), cubic=cubic)
            if i == 0:
                eta[j] = np.linalg.norm(rings[:, 0], axis=-1)
            vals = curvature.ring_curvature(rings, list(schemes), n_threads=1)
            for k, s in enumerate(schemes):
                errors[i, j, k] = np.abs(vals[s] - exact[s])
    return {"errors": errors, "eta": eta, "theory": theory}


def compute(cfg: dict, *, M=None, surface=None, cubic_scale=None, salt=0, desc="table1") -> dict:
    """Run every chunk through :func:`run_tasks`; concatenate along the sample axis."""
    M = cfg["M"] if M is None else M
    surface = cfg["surface"]["kind"] if surface is None else surface
    cubic_scale = cfg["surface"]["cubic_scale"] if cubic_scale is None else cubic_scale
    cs = cfg["chunk_size"]
    sizes = [min(cs, M - s) for s in range(0, M, cs)]
    common = dict(
        valences=list(cfg["valences"]),
        l1s=l1_levels(cfg),
        schemes=list(cfg["schemes"]),
        family=cfg["coefficients"]["family"],
        scale=cfg["coefficients"]["scale"],
        surface=surface,
        cubic_scale=cubic_scale,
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
        "l1": common["l1s"],
        "valences": common["valences"],
        "schemes": common["schemes"],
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


def _theory_check(conv, limit, theory) -> str:
    if not np.isfinite(theory):
        return "no leading-order limit (0/0)"
    if conv.converges:
        return "agrees (theory 0, converges)" if theory <= 1e-9 * max(1.0, limit) else f"disagrees: theory {theory:.4e} but converges"
    if theory <= 1e-9:
        return "disagrees: theory 0 but no convergence"
    d = abs(limit - theory) / theory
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
            conv = classify_convergence(sub.eta, sub.mean_abs_error, cfg["fit"]["n_finest"], cfg["fit"]["min_order"])
            th = float(theory_mean[i, k])
            pub = published.get((n, s))
            verdict, reason, ratio = _verdict(conv, conv.limit, pub, f"{n}:{s}" in cfg["calibration_cells"])
            rows.append(
                dict(
                    valence=n, scheme=s, converges=conv.converges,
                    order=conv.order, constant=conv.constant, limit=conv.limit, theory_limit=th,
                    published=pub["text"] if pub else "", verdict=verdict,
                    fit_residual=conv.residual, fit_points=conv.n_points, limit_rel_change=conv.limit_change,
                    ratio_to_published=ratio, theory_check=_theory_check(conv, conv.limit, th), reason=reason,
                    published_value=pub["value"] if pub else np.nan, published_eta=bool(pub["eta"]) if pub else False,
                    median_limit=float(sub.sort_values("eta").median_abs_error.iloc[0]),
                    max_limit=float(sub.sort_values("eta").max_abs_error.iloc[0]),
                )
            )
    return pd.DataFrame(rows)


# --- ratio analysis and calibration ------------------------------------------------

#: Schemes whose limit error is |beta(n)| (k_M - k_m)^2 for every n != 4 (beta(6) = 0).
DIST_FREE = ("G2", "G3", "G4")


def ratio_rows(summary: pd.DataFrame, published: dict) -> list[dict]:
    """Distribution-free ratios eps(n)/eps(m) = |beta(n)|/|beta(m)| for G2/G3/G4 (and G4_mixed, n, m >= 5)."""
    rows = []
    lim = {(r.valence, r.scheme): r.limit for r in summary.itertuples()}
    vals = sorted({int(v) for v in summary.valence if v not in (4, 6)})
    for s in ("G2", "G3", "G4", "G4_mixed"):
        ok = [v for v in vals if (s != "G4_mixed" or v >= 5) and (v, s) in lim]
        for n, m in itertools.combinations(ok, 2):
            th = abs(beta(n)) / abs(beta(m))
            ours = lim[(n, s)] / lim[(m, s)]
            pn, pm = published.get((n, s)), published.get((m, s))
            pub = pn["value"] / pm["value"] if pn and pm and not pn["eta"] and not pm["eta"] else np.nan
            rows.append(dict(scheme=s, n=n, m=m, theory=th, ours=ours, published=pub))
    return rows


def calibrations(summary: pd.DataFrame, published: dict) -> dict:
    """Scale factors s^2 (limits are homogeneous of degree 2 in a).

    ``ls``: least squares in log over the distribution-free published cells
    (G2, G4 at n in {5, 7, 8}); ``g2_n4``: the single cell G2 at n = 4, whose limit is
    exactly ``E[a11^2]``.
    """
    out = {}
    cells = [(r.valence, r.scheme) for r in summary.itertuples()
             if r.scheme in ("G2", "G4") and r.valence not in (4, 6) and (r.valence, r.scheme) in published
             and not published[(r.valence, r.scheme)]["eta"]]
    lim = {(r.valence, r.scheme): r.limit for r in summary.itertuples()}
    if cells:
        s, rms = log_scale_factor([lim[c] for c in cells], [published[c]["value"] for c in cells])
        out["ls"] = dict(factor=s, rms_log10=rms, cells=cells)
    if (4, "G2") in lim and (4, "G2") in published:
        out["g2_n4"] = dict(factor=published[(4, "G2")]["value"] / lim[(4, "G2")], rms_log10=0.0, cells=[(4, "G2")])
    return out


# --- output ---------------------------------------------------------------------------


def _cell(r) -> str:
    return format_paper_cell(r.constant, r.order) if r.converges else format_paper_cell(r.limit)


def table_markdown(summary: pd.DataFrame, schemes, title: str) -> str:
    lines = [f"### {title}", "", "| n | " + " | ".join(schemes) + " |", "|---" * (len(schemes) + 1) + "|"]
    for n, g in summary.groupby("valence", sort=True):
        cells = {r.scheme: _cell(r) for r in g.itertuples()}
        lines.append(f"| {n} | " + " | ".join(cells.get(s, "") for s in schemes) + " |")
    return "\n".join(lines) + "\n"


def published_markdown(published: dict) -> str:
    cols = ["G1", "G2", "G4", "G5"]
    lines = ["### Published (Xu & Xu, Table 1)", "", "| n | " + " | ".join(cols) + " |", "|---" * 5 + "|"]
    for n in sorted({k[0] for k in published}):
        lines.append(f"| {n} | " + " | ".join(published.get((n, s), {}).get("text", "") for s in cols) + " |")
    return "\n".join(lines) + "\n"


def table_tex(summary: pd.DataFrame, schemes) -> str:
    head = {"G1": r"$\varepsilon^{(1)}(n)$", "G2": r"$\varepsilon^{(2)}(n)$", "G3": r"$\varepsilon^{(3)}(n)$",
            "G4": r"$\varepsilon^{(4)}(n)$", "G4_mixed": r"$\varepsilon^{(4m)}(n)$", "G5": r"$\varepsilon^{(5)}(n)$",
            "H1": r"$\varepsilon^{(H)}(n)$"}
    out = [r"\begin{tabular}{c|" + "|".join("c" for _ in schemes) + "}", r"\hline",
           "n & " + " & ".join(head[s] for s in schemes) + r" \\", r"\hline"]
    for n, g in summary.groupby("valence", sort=True):
        cells = {}
        for r in g.itertuples():
            if r.converges:
                p = round(r.order)
                ps = f"{p}" if abs(r.order - p) <= 0.1 else f"{r.order:.2f}"
                cells[r.scheme] = f"${r.constant:.4e}\\eta^{{{ps}}}$"
            else:
                cells[r.scheme] = f"${r.limit:.4e}$"
        out.append(f"{n} & " + " & ".join(cells.get(s, "") for s in schemes) + r" \\")
    out += [r"\hline", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def plot_convergence(ef: pd.DataFrame, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    vals = sorted(ef.valence.unique())
    ncol = min(4, len(vals))
    nrow = int(np.ceil(len(vals) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.1 * nrow), squeeze=False, sharex=True)
    for ax, n in zip(axes.flat, vals):
        sub = ef[ef.valence == n]
        for s, g in sub.groupby("scheme", sort=False):
            g = g.sort_values("eta")
            ax.loglog(g.eta, g.mean_abs_error, marker=".", lw=1, label=s)
        e = np.sort(sub.eta.unique())
        y0 = np.nanmax(sub.mean_abs_error) if np.isfinite(sub.mean_abs_error).any() else 1.0
        for p, st in ((1, ":"), (2, "--")):
            ax.loglog(e, 0.3 * y0 * (e / e[-1]) ** p, "k" + st, lw=0.8, label=f"slope {p}")
        ax.set_title(f"n = {n}")
        ax.grid(True, which="major", alpha=0.3)
    for ax in axes.flat[len(vals):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("eta")
    for ax in axes[:, 0]:
        ax.set_ylabel("mean |error|")
    axes.flat[0].legend(fontsize=6, ncol=2)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fmt(x, f=".4e"):
    return "" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, f)


def comparison_markdown(summary, ratios, cal, sym_summary, cfg, res, published) -> str:
    L = []
    fam = cfg["coefficients"]
    L.append("# Table 1: ours vs the paper\n")
    L.append(
        f"Regular vertices (Section 7) on z = f_a(x, y), surface `{res['surface']}`, M = {res['M']} coefficient vectors "
        f"a ~ {fam['family']}(scale {fam['scale']}) (the paper does not say how a is drawn), "
        f"l1 = {res['l1'][0]:.6g} ... {res['l1'][-1]:.6g} ({len(res['l1'])} levels). "
        f"'ours' is the mean |G - K| (|H1 - |H|| for H1) at the finest level for non-converging cells, "
        f"or C eta^p fitted over the {cfg['fit']['n_finest']} finest levels for converging ones "
        f"(order >= {cfg['fit']['min_order']}). 'theory' is the leading-order limit of the mean error from Borrelli et al.'s "
        f"expansion (n != 4) or the Gauss-map expansion (n = 4), evaluated on the same a's "
        f"(experiments/table1_theory.py).\n"
    )
    L.append("## Every cell\n")
    L.append("| n | scheme | ours | median | theory | published | ours/paper | verdict | theory check | reason |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for r in summary.itertuples():
        L.append(
            f"| {r.valence} | {r.scheme} | {_cell(r)} | {_fmt(r.median_limit)} | {_fmt(r.theory_limit)} | {r.published} | "
            f"{_fmt(r.ratio_to_published, '.3f')} | {r.verdict} | {r.theory_check} | {r.reason} |"
        )
    counts = summary[summary.published != ""].verdict.value_counts()
    L.append("\nPublished cells by verdict: " + ", ".join(f"{k}: {v}" for k, v in counts.items()) + ".\n")

    L.append("## Distribution-free ratio check\n")
    L.append(
        "For n != 4, G2 = G3 = G4 -> K + beta(n) (k_M - k_m)^2 with beta = B'/S_p' (proof of Theorem 5.2), so "
        "eps(n)/eps(m) = |beta(n)|/|beta(m)| whatever the distribution of a. "
        "beta(n): " + ", ".join(f"beta({n}) = {beta(n):+.4f}" for n in res["valences"]) + ". "
        "G4_mixed equals G4 for n >= 5 (no obtuse angle), so it obeys the same ratios; at n = 3 it is 2/3 G1 "
        "(obtuse 120-degree corners), and G1 -> rho(n) (K + beta (k_M - k_m)^2), rho = 3/(2(1 + cos(2pi/n))), mixes K "
        "and (k_M - k_m)^2, so neither gives distribution-free ratios.\n"
    )
    L.append("| scheme | n | m | theory |beta(n)/beta(m)| | ours | published | ours vs theory | published vs theory |")
    L.append("|---|---|---|---|---|---|---|---|")
    for q in ratios:
        ot = q["ours"] / q["theory"] - 1
        pt = q["published"] / q["theory"] - 1 if np.isfinite(q["published"]) else np.nan
        pv = "" if not np.isfinite(pt) else (f"{pt:+.1%} ({'agrees' if abs(pt) <= 0.1 else 'disagrees'})")
        L.append(f"| {q['scheme']} | {q['n']} | {q['m']} | {q['theory']:.4f} | {q['ours']:.4f} | {_fmt(q['published'], '.4f')} | {ot:+.2%} | {pv} |")
    L.append("")
    L.append("## Valence 4\n")
    b4 = ring_coefficients(4)
    lim = {(r.valence, r.scheme): r for r in summary.itertuples()}
    L.append(
        "At n = 4 the ring directions are the axes, e_k = (a20, a02, a20, a02) does not contain a11 (Section 6), the "
        "leading defect is 4 a20 a02 eta^2 (Gauss map), S_p' = eta^2, A(p) = 2 eta^2. Summing the definition of G5's A "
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
    L.append("## Calibrated comparison (labelled: CALIBRATED)\n")
    L.append(
        "Every non-converging limit is homogeneous of degree 2 in a, so a different scale of the (unknown) distribution "
        "multiplies all of them by one factor s^2. Two calibrations; each cell is then compared as s^2 * ours / paper.\n"
    )
    for key, label in (("g2_n4", "on the single cell G2, n = 4 (its limit is exactly E[a11^2])"),
                       ("ls", "by least squares in log over the distribution-free published cells G2, G4 at n = 5, 7, 8")):
        if key not in cal:
            continue
        c = cal[key]
        L.append(f"**CALIBRATED {label}: s^2 = {c['factor']:.4f}** (rms log10 misfit on the fitted cells {c['rms_log10']:.3f})\n")
        L.append("| n | scheme | s^2 ours | published | ratio | verdict |")
        L.append("|---|---|---|---|---|---|")
        for r in summary.itertuples():
            if not r.published or r.published_eta or r.converges:
                continue
            cr = c["factor"] * r.limit / r.published_value
            v = "within 10%" if abs(cr - 1) <= 0.1 else "off"
            L.append(f"| {r.valence} | {r.scheme} | {c['factor'] * r.limit:.4e} | {r.published} | {cr:.3f} | {v} |")
        L.append("")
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
    conv = summary[summary.converges]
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
    return "\n".join(L)


def run(cfg: dict, out: Path, config_path: str | None = None, t0: float | None = None) -> pd.DataFrame:
    """Compute, analyse and write every output into `out` (atomically, through
    :func:`experiments._common.write_outcome`: `out` must be new, empty or a previous table1
    output, and a run whose results are all NaN/inf fails, keeping the previous results).

    `t0`: ``time.perf_counter()`` at the start (default: now), for the provenance's wall time.
    """
    t0 = time.perf_counter() if t0 is None else t0
    check_output_dir(out, "table1")  # before computing
    published = load_published(resolve_path(cfg["published"]))
    res = compute(cfg)
    summary = analyse(res, cfg, published)
    ef = errors_frame(res)
    sym_summary = None
    sym_res = None
    if cfg["symmetry_check"]["enabled"]:
        other = "cubic" if res["surface"] == "quadratic" else "quadratic"
        sym_res = compute(cfg, M=cfg["symmetry_check"]["M"], surface=other,
                          cubic_scale=cfg["symmetry_check"]["cubic_scale"], salt=1, desc="table1-symmetry")
        sym_summary = analyse(sym_res, cfg, {})
        sym_summary.attrs.update(surface=other, M=sym_res["M"])
    ratios = ratio_rows(summary, published)
    cal = calibrations(summary, published)
    if "ls" in cal:
        s = cal["ls"]["factor"]
        summary["calibrated_ratio_ls"] = [
            s * r.limit / r.published_value if (r.published and not r.published_eta and not r.converges) else np.nan
            for r in summary.itertuples()
        ]
    schemes = list(cfg["schemes"])
    ours_md = table_markdown(summary, schemes, f"Ours ({res['surface']} surface, M = {res['M']})")
    tables = {"errors.csv": ef, "summary.csv": summary}
    if sym_res is not None:
        tables[f"errors_{sym_summary.attrs['surface']}.csv"] = errors_frame(sym_res)
    texts = {
        "table1.md": "# Table 1 (regular vertices): asymptotic error eps(n)\n\n"
        "Constant = limit of the mean |error| (finest level); `C eta^p` = fitted convergence.\n\n"
        + ours_md + "\n" + published_markdown(published),
        "table1.tex": table_tex(summary, schemes),
        "comparison.md": comparison_markdown(summary, ratios, cal, sym_summary, cfg, res, published),
    }
    title = f"mean error vs eta, {res['surface']} surface, M = {res['M']}"
    outcome = Outcome(
        tables=tables, texts=texts, findings=None, float_format=None,
        figures={"convergence.png": lambda path: plot_convergence(ef, path, title)},
        seeds={"master": cfg["seed"], "tasks": res["task_seeds"]},
        extra=dict(
            calibrations={k: {"factor": v["factor"], "rms_log10": v["rms_log10"]} for k, v in cal.items()},
            published_sha256=sha256_file(resolve_path(cfg["published"])),
        ),
        result_columns=_RESULT_COLUMNS,
    )
    write_outcome(outcome, Path(out), cfg, config_path, t0, experiment="table1")
    print(ours_md)
    print(published_markdown(published))
    return summary


#: The measured numbers of table1's outputs (all NaN/inf: the run fails and keeps the previous results).
_RESULT_COLUMNS = {
    "summary.csv": ["order", "constant", "limit", "median_limit", "max_limit"],
    "errors.csv": ["mean_abs_error", "median_abs_error", "max_abs_error"],
}


def main(argv=None) -> int:
    """``python -m experiments.table1 [--config C] [--out O] [--schemes NAME ...]`` (:func:`experiments._common.run_cli`)."""
    return run_cli(
        "table1",
        lambda config, out, t0: run(load_table1_config(config), Path(out), config_path=config, t0=t0),
        argv,
        description=__doc__.splitlines()[0],
    )


if __name__ == "__main__":
    sys.exit(main())
