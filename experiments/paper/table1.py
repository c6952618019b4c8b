r"""Table 1 of Xu & Xu (Section 7): errors of the curvature schemes at regular vertices.

``python -m experiments.paper.table1 --config configs/table1.yaml --out results/table1``

For ``M`` random coefficient vectors ``a`` and each valence ``n`` and level
``l1 = 1/8, 1/16, ...`` the regular ring of :func:`curvature.sampling.regular_rings`
is evaluated by every scheme of ``schemes:`` (any registered name or
``package.module:function``, :func:`curvature.get_scheme`; mesh-level schemes
run on ``patch_rings``-ring patches around the same centres,
:func:`curvature.sampling.regular_patch`, :mod:`experiments.core.patch_eval`); the error is ``|G - truth|`` with
``Scheme.truth`` of the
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

import sys
import time
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import AfterValidator, Field, ValidationInfo, model_validator

import curvature

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    MAX_LIST,
    Chunk,
    CubicCoefficients,
    Distinct,
    ExistingFile,
    Fit,
    Levels,
    Model,
    PatchRings,
    Positive,
    Runner,
    Samples,
    Schemes,
    Valences,
    check,
    resolve_path,
)  # fmt: skip
from ..core.fitting import (
    table_schemes,
)
from ..core.outcome import Outcome, cli, write_outcome
from ..core.outputs import check_output_dir, sha256_file
from ..core.patch_eval import GUARD_SAMPLES, REGULAR_CONSTRUCTION, guard_rng, patch_section, regular_guard
from ..core.yamlfile import derived, experiment_loader
from .table1_analysis import (
    RATIO_COLUMNS,
    _table2_g4_rows,
    analyse,
    calibrations,
    family_calibrations,
    g4_g2_gap_per_level,
    level_scan,
    load_published,
    n4_row_fits,
    preasymptotic_ratios,
    ratio_rows,
)
from .table1_report import comparison_markdown, plot_convergence, published_markdown, table_markdown, table_tex
from .table1_sampling import FAMILIES, _draw, errors_frame, l1_levels, sample

__all__ = ["Config", "RunConfig", "load_config", "compute", "run", "main"]


def _cell_names(xs):
    for x in xs:
        n, _, scheme = x.partition(":")
        if not n.isdigit() or not scheme:
            return f"{x!r} is not of the form 'n:scheme' with a valence n and a scheme name"
    return None


#: Largest number of errors a run keeps (M x valences x levels x schemes): 2*10^8 float64 = 1.6 GB.
MAX_ERROR_VALUES = 200_000_000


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
    cubic_scale: Annotated[Positive, AfterValidator(CubicCoefficients.check_scale)] = (
        10.0  #: the bound of coefficients.cubic_scale
    )


class LevelScan(Model):
    """Each coefficient family (calibrated on the n = 4 G2 cell) on a finer l1 grid: the n = 4 row and the
    pre-asymptotic ratios of the printed n = 5, 7, 8 cells (:func:`level_scan`)."""

    enabled: bool = True
    M: Samples = 4000  #: coefficient vectors per family


class Config(Runner):
    """``configs/table1.yaml`` (cross-key checks: :meth:`_cross_keys`)."""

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

    @model_validator(mode="after")
    def _cross_keys(self, info: ValidationInfo):
        """``fit.n_finest <= levels.n_levels``; every ``calibration_cells`` entry names a valence and a scheme that
        are run (a scheme left out by ``--schemes`` drops its cells); ``M x valences x levels.n_levels x schemes <=``
        :data:`MAX_ERROR_VALUES` (the errors are kept in memory), also for ``symmetry_check.M``."""
        names = [r.name for r in table_schemes(self.schemes)]
        if self.fit.n_finest > self.levels.n_levels:
            raise ValueError(f"fit.n_finest: {self.fit.n_finest} exceeds levels.n_levels = {self.levels.n_levels}")
        for cell in self.calibration_cells:
            n, _, scheme = cell.partition(":")
            if int(n) not in self.valences:
                raise ValueError(f"calibration_cells: {cell!r} names valence {n}, which is not run "
                                 f"(valences: {', '.join(map(str, self.valences))})")
            if scheme not in names:
                if "schemes" in (info.context or {}).get("overridden", ()) and scheme in curvature.list_schemes():
                    continue  # --schemes / SCHEMES= without this scheme: its cell simply does not occur
                raise ValueError(f"calibration_cells: {cell!r} names scheme {scheme}, which is not run "
                                 f"(schemes: {', '.join(names)})")
        per_sample = len(self.valences) * self.levels.n_levels * len(names)
        sizes = [("M", self.M)] + ([("symmetry_check.M", self.symmetry_check.M)] if self.symmetry_check.enabled else [])
        for key, m in sizes:
            if m * per_sample > MAX_ERROR_VALUES:
                raise ValueError(
                    f"{key}: {m} x {len(self.valences)} valences x {self.levels.n_levels} levels x "
                    f"{len(names)} schemes = {m * per_sample:.3g} errors exceeds {MAX_ERROR_VALUES:.0e} "
                    f"(a bound on memory); reduce {key}, valences, levels.n_levels or schemes"
                )
        return self


class RunConfig(Config):
    """A checked :class:`Config` with the keys :func:`_derive` adds: what :func:`compute` runs (never read from a
    file)."""

    scheme_specs: list[str]  #: the names as written (package.module:function), what the workers import


def _derive(cfg: Config) -> RunConfig:
    """Registered names for the outputs (``schemes``); the names as written (package.module:function) for the
    workers (``scheme_specs``)."""
    return derived(cfg, RunConfig, scheme_specs=list(cfg.schemes), schemes=[r.name for r in table_schemes(cfg.schemes)])


#: ``load_config(path)`` (or a mapping): :class:`Config` with its cross-key checks, then :func:`_derive`.
load_config = experiment_loader(Config, _derive)


def compute(cfg: RunConfig) -> Outcome:
    """The paper's Table 1 at regular vertices: every table, text and figure of a config of :data:`load_config`."""
    published = load_published(resolve_path(cfg.published))
    specs = list(cfg.scheme_specs)
    g = guard_rng(cfg.seed)
    fam = cfg.coefficients
    g_a = _draw(g, GUARD_SAMPLES, 3, fam.family, fam.scale)
    g_c = _draw(g, GUARD_SAMPLES, 4, fam.family, fam.cubic_scale) if cfg.surface == "cubic" else None
    moved = regular_guard(specs, cfg.valences, l1_levels(cfg), cfg.patch_rings, g_a, cubic=g_c, where="table1")
    res = sample(cfg)
    summary = analyse(res, cfg, published)
    ef = errors_frame(res)
    sym_summary = None
    sym_res = None
    if cfg.symmetry_check.enabled:
        other = "cubic" if res["surface"] == "quadratic" else "quadratic"
        sym_res = sample(cfg, M=cfg.symmetry_check.M, surface=other,
                         cubic_scale=cfg.symmetry_check.cubic_scale, salt=1, desc="table1-symmetry")
        sym_summary = analyse(sym_res, cfg, {})
        sym_summary.attrs.update(surface=other, M=sym_res["M"])
    ratios = ratio_rows(summary, published)
    cal = calibrations(summary, published)
    fam_cal = family_calibrations(published, cfg.seed)
    area = g4_g2_gap_per_level(ef, published)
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
    schemes = list(cfg.schemes)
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
        + patch_section(specs, cfg.patch_rings, moved, REGULAR_CONSTRUCTION),
    }
    title = f"mean error vs eta, {res['surface']} surface, M = {res['M']}"
    return Outcome(
        tables=tables, texts=texts, findings=None, float_format=None,
        figures={"convergence.png": lambda path: plot_convergence(
            ef, path, title, published, dict(zip(res["schemes"], res["truth_scale"])))},
        seeds={"master": cfg.seed, "tasks": res["task_seeds"]},
        extra=dict(
            calibrations={k: {"factor": v["factor"], "rms_log10": v["rms_log10"]} for k, v in cal.items()},
            published_sha256=sha256_file(resolve_path(cfg.published)),
        ),
        result_columns=_RESULT_COLUMNS,
        stdout=ours_md + "\n" + published_markdown(published),
    )


def run(cfg: RunConfig, out: Path, config_path: str | None = None, t0: float | None = None) -> pd.DataFrame:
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


main = cli("table1", Config, compute, load=load_config, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    sys.exit(main())
