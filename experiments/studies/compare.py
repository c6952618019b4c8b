"""``make compare SCHEMES="mymod:fn ..."``: a scorecard of new schemes against the paper, the built-ins and the peers.

``python -m experiments.studies.compare --config configs/compare.yaml --out runs/compare --schemes mymod:fn ...``

The schemes of ``schemes:`` (registered names or ``package.module:function``, ring- or mesh-level) run
through the protocols of Table 1 (:mod:`experiments.paper.table1`), Table 2
(:mod:`experiments.paper.table2`) and the leaderboard (:mod:`experiments.studies.leaderboard`), each with
the config file that target uses (``table1:``, ``table2:``, ``leaderboard:``), only ``schemes`` replaced.
Per protocol the scorecard gives, for each new scheme and each cell: its error (and order, or "exact"),
its rank among the built-ins and peers of that protocol estimating the same quantity, its verdict
against them and its verdict against the paper's published numbers (Tables 1 and 2): every verdict
is :func:`experiments.core.verdict.compare`, every convergence and "exact" decision
:mod:`experiments.core.fitting`'s.

**Reuse of the committed results.**  The reference schemes' numbers are read from
``references/<target>/`` (default ``results/``) when that folder is a previous output of the target
(its ``provenance.json``) whose recorded config equals the config loaded now, ``schemes`` aside and
``n_jobs``, ``backend``, ``scheduler`` aside (the numbers do not depend on them); for Table 1 also the
published table's SHA-256.  Even then one reference scheme (the first of the recorded list) is
recomputed beside the new schemes, and its numbers must match the committed ones to 1e-9 relative
(a spot check: code or data that changed since they were written fail it).  Otherwise, or with
``reuse: false``, the references are recomputed in the same run.  ``scorecard.md`` says which.

Outputs: ``summary.csv`` (one row per protocol, cell and new scheme), ``scorecard.md``,
``scorecard.png`` (per protocol: the new schemes' errors against the range of the references), the
new schemes' own tables (``table1_summary.csv``, ``table2_summary.csv``, ``leaderboard_summary.csv``,
``leaderboard_speed.csv``) and ``provenance.json``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import pandas as pd

import curvature

from ..core.config import ExistingFile, Model, Runner, Schemes, check, config_overrides
from ..core.fitting import EXACT_REL, exact_text, orientation_signed, sign_hint
from ..core.outcome import Outcome, cli
from ..core.outputs import sha256_file
from ..core.plots import mpl, save_figure
from ..core.report import fmt, fmt_order
from ..core.style import scheme_style
from ..core.verdict import Measure, compare
from ..core.yamlfile import experiment_loader, resolve_path

TARGETS = ("table1", "table2", "leaderboard")
#: Config keys that do not change a target's numbers (the backends give identical results).
_RUNTIME_KEYS = ("n_jobs", "backend", "scheduler")
#: Keys derived from the scheme list when a target's config is loaded (not inputs of the reference numbers).
_SCHEME_KEYS = ("schemes", "scheme_specs", "figure_scheme", "g5_starts")
#: Relative agreement the spot-checked reference scheme must reach with the committed numbers.
SPOT_TOL = 1e-9


def _distinct(xs):
    return next((f"{x!r} is listed twice" for k, x in enumerate(xs) if x in xs[:k]), None)


class Config(Runner):
    """``configs/compare.yaml``."""

    schemes: Schemes  #: the new schemes: registered names or package.module:function (make compare SCHEMES=...)
    targets: Annotated[list[Literal[TARGETS]], check(_distinct)] = list(TARGETS)  #: protocols run
    table1: ExistingFile = "configs/table1.yaml"  #: Table 1's config (its schemes replaced)
    table2: ExistingFile = "configs/table2.yaml"  #: Table 2's config
    leaderboard: ExistingFile = "configs/leaderboard.yaml"  #: the leaderboard's config
    #: top-level keys of a target's config replaced for this run (checked by that target's own model), e.g.
    #: ``{table1: {M: 1000}}``; a reference whose committed config differs by them is recomputed
    overrides: dict[Literal[TARGETS], dict[str, Any]] = {}
    references: str = "results"  #: folder of the committed results whose reference numbers may be reused
    reuse: bool = True  #: false: always recompute the references


# --- running one target --------------------------------------------------------------------------------------------
def _module(target):
    if target == "leaderboard":
        from . import leaderboard as m

        m._peers()
        return m
    from importlib import import_module

    return import_module(f"experiments.paper.{target}")


def _load(target: str, path: str, schemes=None, overrides=None) -> Model:
    """The target's config file, checked by its own loader, the keys of `overrides` and ``schemes`` replaced when
    given."""
    m = _module(target)
    values = {**(overrides or {}), **({"schemes": list(schemes)} if schemes is not None else {})}
    with config_overrides(path, values):
        return m.load_config(path)


def _comparable(cfg: dict) -> dict:
    """The keys of a config (``model_dump()``, or the one a provenance records) that decide the numbers."""
    return {k: v for k, v in cfg.items() if k not in _RUNTIME_KEYS + _SCHEME_KEYS}


def _jsonable(x):
    return json.loads(json.dumps(x, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))


def reusable(target: str, path: str, folder: Path, overrides=None) -> tuple[dict | None, str]:
    """``(provenance, why)``: the committed output of `target` in `folder` if its recorded config matches the config
    of `path` (module docstring), else ``(None, the reason)``."""
    prov_path = folder / "provenance.json"
    try:
        prov = json.loads(prov_path.read_text())
    except (OSError, ValueError):
        return None, f"no readable {prov_path}"
    if (prov.get("written_by") or {}).get("experiment") != target:
        return None, f"{prov_path} was not written by {target}"
    needed = ("summary.csv",) + (("levels.csv", "speed.csv") if target == "leaderboard" else ())
    if not all((folder / f).is_file() for f in needed):
        return None, f"{folder} lacks its summary files"
    recorded = prov.get("config") or {}
    now = _load(target, path, overrides=overrides)  # the reference schemes as configured
    a, b = _jsonable(_comparable(recorded)), _jsonable(_comparable(now.model_dump()))
    if a != b:
        keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        return None, (f"its config differs from {path}" + (" with this run's `overrides`" if overrides else "")
                      + f" in {', '.join(keys)}")
    rec_schemes = recorded.get("schemes") or []
    if _jsonable(list(rec_schemes)) != _jsonable(list(now.schemes or rec_schemes)):
        return None, f"its schemes differ from those of {path}"
    if target == "table1" and prov.get("published_sha256") != sha256_file(resolve_path(now.published)):
        return None, "the published table changed since it was written"
    return prov, "config and seed identical"


def _spot_check(target: str, name: str, new: dict, ref: dict) -> tuple[bool, float]:
    """The largest relative difference of `name`'s numbers between this run and the committed summary."""
    key = {"table1": ["valence", "scheme"], "table2": ["N", "scheme"],
           "leaderboard": ["protocol", "case", "scheme"]}[target]
    col = {"table1": "limit", "table2": "error_mean", "leaderboard": "error_mean"}[target]
    a = new["summary"][new["summary"].scheme == name].set_index(key)[col]
    b = ref["summary"][ref["summary"].scheme == name].set_index(key)[col]
    common = a.index.intersection(b.index)
    if len(common) == 0 or len(common) < len(b):
        return False, np.nan
    x, y = a.loc[common].to_numpy(float), b.loc[common].to_numpy(float)
    both_nan = np.isnan(x) & np.isnan(y)
    with np.errstate(all="ignore"):
        d = np.where(both_nan, 0.0, np.abs(x - y) / np.maximum(np.abs(y), 1e-300))
    worst = float(np.nanmax(d)) if d.size else np.nan
    return bool(np.isfinite(worst) and worst <= SPOT_TOL), worst


def _read_csv(path: Path) -> pd.DataFrame:
    """A committed table; an empty ``case`` (the leaderboard's protocols without cases) stays ``""``."""
    df = pd.read_csv(path)
    if "case" in df:
        df["case"] = df["case"].fillna("").astype(str)
    return df


def _read_ref(target: str, folder: Path) -> dict:
    out = {"summary": _read_csv(folder / "summary.csv")}
    if target == "leaderboard":
        out["levels"] = _read_csv(folder / "levels.csv")
        out["speed"] = _read_csv(folder / "speed.csv")
        out["summary"]["case"] = out["summary"]["case"].astype(str)
        out["levels"]["case"] = out["levels"]["case"].astype(str)
    return out


def _run(target: str, cfg: Model, n_jobs_cfg: dict) -> dict:
    """``compute`` of the target on `cfg` (its loaded config) with the runtime keys `n_jobs_cfg`: its summary (and
    the leaderboard's levels and speed)."""
    m = _module(target)
    cfg = cfg.model_copy(update=n_jobs_cfg)
    outcome = m.compute(cfg)
    out = {"summary": outcome.tables["summary.csv"].copy()}
    if target == "leaderboard":
        out["levels"] = outcome.tables["levels.csv"].copy()
        out["speed"] = outcome.tables["speed.csv"].copy()
        out["summary"]["case"] = out["summary"]["case"].fillna("").astype(str)
        out["levels"]["case"] = out["levels"]["case"].fillna("").astype(str)
    if target == "table2":
        from ..paper import table2_analysis as report

        fits = report.fit_orders(out["summary"], cfg.fit.n_finest)
        published = report.load_published(resolve_path(cfg.published)) if cfg.published else None
        out["over_n"] = report.over_n_verdicts(out["summary"], fits, published, cfg.fit.min_order)
        out["fits"] = fits
    return out


def run_target(target: str, cfg: Config) -> dict:
    """Every number of the new schemes on `target`, and the references' (reused or recomputed)."""
    path, over = getattr(cfg, target), cfg.overrides.get(target, {})
    specs = list(cfg.schemes)
    new_names = [curvature.get_scheme(s).name for s in specs]
    runtime = {k: getattr(cfg, k) for k in _RUNTIME_KEYS}
    ref_cfg = _load(target, path, overrides=over)
    ref_specs = list(getattr(ref_cfg, "scheme_specs", None) or ref_cfg.schemes or _module(target).default_schemes())
    ref_specs = [s for s in ref_specs if curvature.get_scheme(s).name not in new_names]
    folder = resolve_path(cfg.references) / target
    prov, why = reusable(target, path, folder, over) if cfg.reuse else (None, "reuse: false")
    t0 = time.perf_counter()
    info = {"target": target, "config": path, "references_from": str(folder), "reused": False, "why": why}
    if prov is not None:
        spot = ref_specs[0]
        res = _run(target, _load(target, path, specs + [spot], over), runtime)
        ref = _read_ref(target, folder)
        ok, worst = _spot_check(target, curvature.get_scheme(spot).name, res, ref)
        info.update(spot_check=curvature.get_scheme(spot).name, spot_check_rel_diff=worst,
                    committed_commit=(prov.get("git") or {}).get("commit"), committed_utc=prov.get("created_utc"))
        if ok:
            info["reused"] = True
            spot_name = curvature.get_scheme(spot).name
            for k in res:
                if isinstance(res[k], pd.DataFrame) and "scheme" in res[k]:
                    res[k] = res[k][res[k].scheme != spot_name].reset_index(drop=True)
        else:
            info["why"] = (f"the spot check failed: {curvature.get_scheme(spot).name} recomputed differs from the "
                           f"committed numbers by {fmt(worst)} (relative)")
    if not info["reused"]:
        both = _run(target, _load(target, path, ref_specs + specs, over), runtime)
        res, ref = {}, {}
        for k, df in both.items():
            if isinstance(df, pd.DataFrame) and "scheme" in df:
                res[k] = df[df.scheme.isin(new_names)].reset_index(drop=True)
                ref[k] = df[~df.scheme.isin(new_names)].reset_index(drop=True)
            else:
                res[k] = ref[k] = df
    info["seconds"] = time.perf_counter() - t0
    return {"new": res, "ref": ref, "info": info, "cfg": ref_cfg, "names": new_names}


# --- the scorecard rows --------------------------------------------------------------------------------------------
def _estimates(name):
    return curvature.get_scheme(name).estimates


def _rank(value: float, others) -> str:
    others = [v for v in others if np.isfinite(v)]
    if not np.isfinite(value):
        return "–"
    return f"{1 + sum(v < value for v in others)} of {len(others) + 1}"


def table1_rows(run: dict) -> list[dict]:
    new, ref = run["new"]["summary"], run["ref"]["summary"]
    rows = []
    for r in new.itertuples():
        est = _estimates(r.scheme)
        peers = ref[(ref.valence == r.valence) & (ref.scheme != r.scheme)
                    & np.array([_estimates(s) == est for s in ref.scheme], dtype=bool)]
        refs = [Measure(p.scheme, p.limit, converges=bool(p.converges), exact=bool(getattr(p, "exact", False)))
                for p in peers.itertuples()]
        ours = Measure(r.scheme, r.limit, converges=bool(r.converges), exact=bool(r.exact))
        vr = compare(ours, refs, what="reference")
        rows.append(dict(protocol="table1", cell=f"n={r.valence}", scheme=r.scheme, estimates=est,
                         error=r.limit, lo=np.nan, hi=np.nan, order=r.order, converges=bool(r.converges),
                         exact=bool(r.exact), rank=_rank(r.limit, peers.limit), vs_references=vr.verdict,
                         best_reference=vr.best or "", ratio_to_best_reference=vr.ratio,
                         vs_published=r.published_verdict or r.verdict, best_published=r.published_verdict_best,
                         hint=(sign_hint(r.limit, r.truth_scale, orientation_signed(r.scheme))
                               if not r.converges else None)))
    return rows


def table2_rows(run: dict) -> list[dict]:
    new, ref = run["new"]["summary"], run["ref"]["summary"]
    rows = []
    for r in new.itertuples():
        est = _estimates(r.scheme)
        peers = ref[(ref.N == r.N) & (ref.scheme != r.scheme)
                    & np.array([_estimates(s) == est for s in ref.scheme], dtype=bool)]
        refs = [Measure(p.scheme, p.error_mean, p.ci_low, p.ci_high, exact=bool(getattr(p, "exact", False)))
                for p in peers.itertuples()]
        ours = Measure(r.scheme, r.error_mean, r.ci_low, r.ci_high, exact=bool(r.exact))
        vr = compare(ours, refs, what="reference")
        rows.append(dict(protocol="table2", cell=f"N={r.N}", scheme=r.scheme, estimates=est, error=r.error_mean,
                         lo=r.ci_low, hi=r.ci_high, order=r.local_order, converges=None, exact=bool(r.exact),
                         rank=_rank(r.error_mean, peers.error_mean), vs_references=vr.verdict,
                         best_reference=vr.best or "", ratio_to_best_reference=vr.ratio,
                         vs_published=r.published_verdict or r.verdict, best_published=r.best_published_scheme,
                         hint=sign_hint(r.error_mean, 1.0, orientation_signed(r.scheme))))
    for r in run["new"].get("over_n", pd.DataFrame()).itertuples():
        fo = run["new"]["fits"].set_index("scheme")
        rows.append(dict(protocol="table2", cell="all N", scheme=r.scheme, estimates=_estimates(r.scheme),
                         error=r.error_mean, lo=np.nan, hi=np.nan, order=r.order,
                         converges=bool(r.exact or (np.isfinite(r.order)
                                                    and r.order >= run["cfg"].fit.min_order)),
                         exact=bool(r.exact), rank="", vs_references="", best_reference="",
                         ratio_to_best_reference=np.nan, vs_published=r.verdict, best_published=r.best, hint=None)
                    if r.scheme in fo.index else {})
    return [r for r in rows if r]


def leaderboard_rows(run: dict) -> list[dict]:
    new, ref, lev_ref = run["new"]["summary"], run["ref"]["summary"], run["ref"]["levels"]
    lev_new = run["new"]["levels"]
    rows = []
    for r in new.itertuples():
        est = _estimates(r.scheme)
        col = f"error_{r.statistic}"
        others = ref[(ref.protocol == r.protocol) & (ref.case == r.case) & (ref.estimates == est)
                     & (ref.scheme != r.scheme)]
        at = lev_ref[(lev_ref.protocol == r.protocol) & (lev_ref.case == r.case) & (lev_ref["size"] == r.size)]
        refs = []
        for p in others.itertuples():
            v = at[at.scheme == p.scheme][col]
            if len(v):
                refs.append(Measure(p.scheme, float(v.iloc[0]), converges=bool(p.converges), exact=bool(p.exact)))
        err = float(getattr(r, col))
        ours = Measure(r.scheme, err, converges=bool(r.converges), exact=bool(r.exact))
        vr = compare(ours, refs, what="reference")
        mine = lev_new[(lev_new.protocol == r.protocol) & (lev_new.case == r.case) & (lev_new.scheme == r.scheme)]
        rows.append(dict(protocol=f"leaderboard {r.protocol}", cell=r.case or f"N <= {int(r.size)}",
                         scheme=r.scheme, estimates=est,
                         error=err, lo=np.nan, hi=np.nan, order=r.order, converges=bool(r.converges),
                         exact=bool(r.exact), rank=_rank(err, [m.value for m in refs]), vs_references=vr.verdict,
                         best_reference=vr.best or "", ratio_to_best_reference=vr.ratio, vs_published="",
                         best_published="", size=int(r.size), statistic=r.statistic, levels=len(mine),
                         hint=sign_hint(err, float(getattr(r, "truth_scale", 1.0)), orientation_signed(r.scheme))))
    return rows


COLUMNS = ["protocol", "cell", "scheme", "estimates", "error", "lo", "hi", "order", "converges", "exact", "rank",
           "vs_references", "best_reference", "ratio_to_best_reference", "vs_published", "best_published", "hint"]


# --- the text ------------------------------------------------------------------------------------------------------
def _order_cell(r) -> str:
    if r["exact"]:
        return "exact"
    if not np.isfinite(r["order"]):
        return "–"
    return fmt_order(0.0 if abs(r["order"]) < 0.005 else r["order"])  # no "-0.00"


def _error_cell(r) -> str:
    if not np.isfinite(r["error"]):
        return "undefined (NaN)"
    s = fmt(r["error"])
    if np.isfinite(r["lo"]) and np.isfinite(r["hi"]):
        s += f" [{fmt(r['lo'])}, {fmt(r['hi'])}]"
    return s + (" (exact)" if r["exact"] else "")


def _ratio_cell(r) -> str:
    if r["exact"]:
        return "exact"
    x = r["ratio_to_best_reference"]
    return fmt(x) if np.isfinite(x) else "–"


def scorecard_markdown(cfg: Config, runs: dict, rows: pd.DataFrame, speed: pd.DataFrame | None, wall: float) -> str:
    names = list(dict.fromkeys(rows.scheme)) if len(rows) else []
    L = ["# Scorecard: " + ", ".join(names), "",
         f"New schemes {', '.join(cfg.schemes)} through the protocols of {', '.join(cfg.targets)}, each with the "
         "config of that make target (only `schemes` replaced).  Per cell: the error (Table 1: mean |error| at the "
         "finest level; Table 2: mean over trials with its 95 % bootstrap interval; leaderboard: the protocol's "
         "statistic at the finest level the scheme ran), the order (Table 1 and the leaderboard: fitted over the "
         "finest levels; Table 2: local, from the next coarser N), `rank` among the new scheme and the built-ins and "
         "peers of that protocol estimating the same quantity (1 = smallest error), the verdict against them and "
         "against the paper's published numbers (experiments/core/verdict.py; 'exact' = "
         f"{exact_text()} at every level, experiments/core/fitting.py).", ""]
    for t, keys in cfg.overrides.items():
        if t in runs and keys:
            L.append(f"**{t} at a smaller size**: " + ", ".join(f"`{k}: {_jsonable(v)}`" for k, v in keys.items())
                     + f" replace those keys of `{getattr(cfg, t)}` in this run (configs/compare.yaml `overrides`); "
                     f"the new and the reference schemes all run at it.")
    L += [f"Wall time {wall:.1f} s.", ""]
    L += ["## Where the reference numbers come from", ""]
    for t, run in runs.items():
        i = run["info"]
        if i["reused"]:
            L.append(f"- **{t}**: reused from `{Path(i['references_from']).name}` of `{cfg.references}` (written "
                     f"{i.get('committed_utc')}, commit {str(i.get('committed_commit'))[:10]}): {i['why']} with "
                     f"`{i['config']}`; spot check: {i['spot_check']} recomputed in this run agrees to "
                     f"{fmt(i['spot_check_rel_diff'])} (relative, bound {fmt(SPOT_TOL)}).  {fmt(i['seconds'])} s.")
        else:
            L.append(f"- **{t}**: recomputed in this run ({i['why']}).  {fmt(i['seconds'])} s.")
    L.append("")
    for proto, g in rows.groupby("protocol", sort=False):
        L += [f"## {proto}", ""]
        for s, h in g.groupby("scheme", sort=False):
            conv = [c for c, x in zip(h.cell, h.converges) if x is True and c != "all N"]
            exact = [c for c, x in zip(h.cell, h.exact) if x and c != "all N"]
            if proto != "table2":
                L.append(f"**{s}** converges at " + (", ".join(conv) if conv else "no cell")
                         + (f" (exact at {', '.join(exact)})" if exact else "") + ".")
            else:
                over = h[h.cell == "all N"]
                if len(over):
                    o = over.iloc[0]
                    L.append(f"**{s}** over all N: order {_order_cell(o)}; against the paper: {o.vs_published}.")
            for hint in dict.fromkeys(x for x in h.hint if isinstance(x, str) and x):
                L.append(f"Hint: {hint}.")
            L.append("")
        pub = proto in ("table1", "table2")
        head = "| cell | scheme | error | order | rank | vs built-ins and peers | ours / best (" + "name) |"
        L.append(head + (" vs published (best) |" if pub else ""))
        L.append("|---|---|---|---|---|---|---|" + ("---|" if pub else ""))
        for _, r in g.iterrows():
            if r["cell"] == "all N":
                continue
            line = (f"| {r['cell']} | {r['scheme']} | {_error_cell(r)} | {_order_cell(r)} | {r['rank']} | "
                    f"{r['vs_references'] or '–'} | {_ratio_cell(r)}"
                    + (f" ({r['best_reference']})" if r["best_reference"] else "") + " |")
            if pub:
                best = f" ({r['best_published']})" if r["best_published"] else ""
                line += f" {r['vs_published'] or '–'}{best} |"
            L.append(line)
        L.append("")
    if speed is not None and len(speed):
        L += ["## Speed (leaderboard protocol)", ""]
        for r in speed.itertuples():
            L.append(f"- {r.scheme}: {fmt(r.seconds)} s per {int(r.vertices):,} vertices"
                     + (f" (scaled from {int(r.measured_vertices):,})" if r.scaled else "") + ".")
        L.append("")
    return "\n".join(L)


# --- the figure ----------------------------------------------------------------------------------------------------
def _panels(runs: dict) -> list:
    """(title, x label, {scheme: (x, y)}, {quantity: (x, lo, hi)}) per protocol."""
    out = []
    if "table1" in runs:
        r = runs["table1"]
        new, ref = r["new"]["summary"], r["ref"]["summary"]
        out.append(("Table 1: finest-level mean |error| by valence", "valence n",
                    {s: (g.valence.to_numpy(), g.limit.to_numpy()) for s, g in new.groupby("scheme", sort=False)},
                    _bands(ref, new, "valence", "limit")))
    if "table2" in runs:
        r = runs["table2"]
        new, ref = r["new"]["summary"], r["ref"]["summary"]
        out.append(("Table 2: random spheres, mean |error|", "N",
                    {s: (g.N.to_numpy(), g.error_mean.to_numpy()) for s, g in new.groupby("scheme", sort=False)},
                    _bands(ref, new, "N", "error_mean")))
    if "leaderboard" in runs:
        r = runs["leaderboard"]
        lev_new, lev_ref, summ = r["new"]["levels"], r["ref"]["levels"], r["new"]["summary"]
        for (p, c), g in summ.groupby(["protocol", "case"], sort=False):
            if p == "regular" and c != f"n={r['cfg'].plot.regular_valence}":
                continue
            stat = g.statistic.iloc[0]
            col = f"error_{stat}"
            ln = lev_new[(lev_new.protocol == p) & (lev_new.case == c)]
            lr = lev_ref[(lev_ref.protocol == p) & (lev_ref.case == c)]
            out.append((f"{p}{' ' + c if c else ''} ({stat} |error|)", "mean edge length eta",
                        {s: (h.eta.to_numpy(), h[col].to_numpy()) for s, h in ln.groupby("scheme", sort=False)},
                        _bands(lr, ln, "eta", col, by="l1" if p == "regular" else "size")))
    return out


def _bands(ref: pd.DataFrame, new: pd.DataFrame, x: str, y: str, by: str | None = None) -> dict:
    """Per quantity of the new schemes: the references' [min, max] of `y` at each `x` (grouped by `by`)."""
    out = {}
    for est in dict.fromkeys(_estimates(s) for s in new.scheme):
        r = ref[np.array([_estimates(s) == est for s in ref.scheme], dtype=bool)] if len(ref) else ref
        r = r[np.isfinite(r[y]) & (r[y] > 0)] if len(r) else r
        if not len(r):
            continue
        g = r.groupby(by or x)
        xs = g[x].mean().to_numpy()
        order = np.argsort(xs)
        out[est] = (xs[order], g[y].min().to_numpy()[order], g[y].max().to_numpy()[order])
    return out


def plot_scorecard(runs: dict, path) -> None:
    """One panel per protocol: each new scheme's error (its registry style) over the references' range per quantity;
    points at rounding level are drawn at the floor (:data:`EXACT_REL`) with a down-pointing marker and labelled
    'exact', and the references' band is clipped there (exact references)."""
    from matplotlib.ticker import NullFormatter

    plt = mpl()
    panels = _panels(runs)
    ncol = min(3, max(1, len(panels)))
    nrow = int(np.ceil(len(panels) / ncol)) or 1
    fig, axs = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 4.0 * nrow), squeeze=False)
    shades = {"K": "0.80", "H": "#c6dbef", "k_min": "#fdd0a2", "k_max": "#fdd0a2"}
    for ax, (title, xlabel, curves, bands) in zip(axs.flat, panels):
        floor_y = []
        for est, (x, lo, hi) in bands.items():
            lo, hi = np.maximum(lo, EXACT_REL), np.maximum(hi, EXACT_REL)  # exact references: at the floor, not 1e-14
            ax.fill_between(x, lo, hi, color=shades.get(est, "0.85"), alpha=0.7, lw=0,
                            label=f"built-ins and peers ({est})")
            for edge in (lo, hi):  # a band of one reference is a line
                ax.plot(x, edge, color=shades.get(est, "0.85"), lw=1.5)
            floor_y.append(np.nanmin(lo))
        for s, (x, y) in curves.items():
            st = scheme_style(s)
            ok = np.isfinite(y)
            y = np.asarray(y, float)
            floor = EXACT_REL * 1.0  # relative floor; errors below it are drawn there, marked
            low = ok & (y <= floor)
            shown = np.where(low, floor, y)
            ax.plot(np.asarray(x)[ok], shown[ok], color=st["color"], marker=st["marker"], ls=st["linestyle"], lw=1.4,
                    ms=5, label=s)
            if low.any():
                ax.plot(np.asarray(x)[low], shown[low], ls="none", marker="v", ms=9, mfc="none", color=st["color"])
                ax.annotate(f"{s}: exact (<= {floor:.0e})", (np.asarray(x)[low][0], floor), fontsize=9,
                            xytext=(4, 6), textcoords="offset points", color=st["color"])
        ax.set_xscale("log" if xlabel != "valence n" else "linear")
        ax.set_yscale("log")
        ax.set_title(title, fontsize=11)
        ax.set_xlabel(xlabel, fontsize=10)
        ax.tick_params(labelsize=9)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    for ax in list(axs.flat)[len(panels):]:
        ax.set_visible(False)
    fig.suptitle("Scorecard: new schemes (lines) against the built-ins' and peers' range (bands)", fontsize=12)
    save_figure(fig, path, dpi=100)


# --- compute -------------------------------------------------------------------------------------------------------
def compute(cfg: Config) -> Outcome:
    """Run the new schemes through every target's protocol and build the scorecard."""
    t0 = time.perf_counter()
    for s in cfg.schemes:
        curvature.get_scheme(s)  # imports package.module:function (one line if it fails)
    runs = {t: run_target(t, cfg) for t in cfg.targets}
    rows = []
    if "table1" in runs:
        rows += table1_rows(runs["table1"])
    if "table2" in runs:
        rows += table2_rows(runs["table2"])
    if "leaderboard" in runs:
        rows += leaderboard_rows(runs["leaderboard"])
    summary = pd.DataFrame(rows)
    summary = summary.reindex(columns=COLUMNS + [c for c in summary.columns if c not in COLUMNS])
    speed = runs["leaderboard"]["new"]["speed"] if "leaderboard" in runs else None
    wall = time.perf_counter() - t0
    tables = {"summary.csv": summary}
    for t, run in runs.items():
        tables[f"{t}_summary.csv"] = run["new"]["summary"]
        if t == "leaderboard":
            tables["leaderboard_speed.csv"] = run["new"]["speed"]
    text = scorecard_markdown(cfg, runs, summary, speed, wall)
    return Outcome(tables=tables, figures={"scorecard.png": lambda path: plot_scorecard(runs, path)}, findings=None,
                   texts={"scorecard.md": text}, float_format=None,
                   result_columns={"summary.csv": ["error"]},
                   extra={"references": {t: run["info"] for t, run in runs.items()}},
                   stdout=text.split("\n## Where")[0].strip())


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("compare", Config, compute, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    raise SystemExit(main())
