"""The regular-vertex sweep: every valence, level and scheme on the paper's regular rings (Section 7).

:func:`sweep_regular` is what cubic, valence3 and twomesh run per chunk of random
patches, and :func:`sweep_samples` what Table 1 runs (it keeps every patch's
error, for medians and maxima).  Both are one loop (:func:`_sweep`): build :func:`curvature.sampling.regular_rings`
for every valence and
level ``l_1``, evaluate the schemes (any registered scheme: ring-level ones on
the rings, mesh-level ones on the ``k``-ring patches of
:func:`curvature.sampling.regular_patch` around them, through
:func:`experiments.core.patch_eval.evaluate_on_patches`), and sum ``|value - truth|`` over the patches, the truth being
:meth:`curvature.Scheme.truth` of :func:`curvature.sampling.ring_truth`.  The
result is a tidy table of *sums and counts*, so that the chunks of a run are
combined by adding them in task order (the means are then bit-for-bit those
of the per-study loops it replaces).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import pandas as pd

from curvature.sampling import DEFAULT_PATCH_RINGS, regular_patch, regular_rings, ring_truth

from .config import Model, level_values
from .patch_eval import evaluate_on_patches, study_guard
from .runner import chunk_sizes, run_tasks
from .schemes import exact_truths, spec_names

__all__ = ["sweep_regular", "sweep_samples", "sweep_means", "sweep_levels", "run_study_sweep"]

#: Columns of :func:`sweep_regular`'s table.
COLUMNS = ["valence", "level", "l1", "quantity", "sum", "count", "eta_sum", "n"]


def _sweep(valences, levels, schemes, draw: dict, extra: Callable | None, combine: Callable | None, n_threads: int,
           patch_rings: int = DEFAULT_PATCH_RINGS):
    """The one loop over levels and valences: yields ``(level index, l1, valence, errors, eta)``.

    ``errors`` maps each quantity (the schemes by registered name, then
    `extra`'s) to its per-patch ``|value - truth|`` (or the value itself where
    the truth is None), ``(M,)``; ``eta`` is ``|p_1|`` per patch, ``(M,)``.
    After the valences of a level comes, if `combine` is given, one item with
    valence 0 and the first valence's ``eta``.
    """
    coeffs = np.asarray(draw["coeffs"], dtype=float)
    cubic = draw.get("cubic")
    names = spec_names(schemes)
    truth = exact_truths(schemes, ring_truth(coeffs))

    def errors(terms):
        return {q: (v if t is None else np.abs(v - t)) for q, (v, t) in terms.items()}

    for li, l1 in enumerate(levels):
        by_rings, by_vals, first_eta = {}, {}, None
        for nv in valences:
            rings = regular_rings(coeffs, nv, l1, cubic=cubic)
            eta = np.linalg.norm(rings[:, 0], axis=-1)
            first_eta = eta if first_eta is None else first_eta
            vals = evaluate_on_patches(
                rings, list(schemes), lambda k, nv=nv, l1=l1: regular_patch(coeffs, nv, l1, rings=k, cubic=cubic,
                                                                            separate=True),
                patch_rings, n_threads=n_threads)
            terms = {s: (vals[s], truth[s]) for s in names}
            if extra is not None:
                terms.update(extra(rings, vals))
            yield li, l1, nv, errors(terms), eta
            if combine is not None:
                by_rings[nv], by_vals[nv] = rings, vals
        if combine is not None:
            yield li, l1, 0, errors(combine(by_rings, by_vals)), first_eta


def sweep_regular(valences, levels, schemes, draw: dict, *, extra: Callable | None = None,
                  combine: Callable | None = None, n_threads: int = 1,
                  patch_rings: int = DEFAULT_PATCH_RINGS) -> pd.DataFrame:
    """Sums of ``|scheme - truth|`` over random patches at regular vertices, per valence, level and scheme.

    Parameters
    ----------
    valences : sequence of int
        Valences ``n >= 3``, in the order of the output.
    levels : sequence of float
        ``l_1`` values (the projected length of the first edge), in the order of the output.
    schemes : sequence of str
        Config strings (names or ``package.module:function``); the output names
        the registered schemes.
    draw : dict
        The patches: ``"coeffs"`` ``(M, 3)`` ``(a20, a11, a02)`` and optionally
        ``"cubic"`` ``(M, 4)`` ``(a30, a21, a12, a03)`` (None: pure quadratic).
    extra : callable, optional
        ``extra(rings, vals) -> {name: (values, truth)}`` for more per-ring
        quantities (``rings`` ``(M, n, 3)``, ``vals`` the schemes' values, a
        dict keyed by registered name; ``values``, ``truth`` ``(M,)``; ``truth``
        None sums the values themselves, else ``|values - truth|``).
    combine : callable, optional
        ``combine(rings, vals) -> {name: (values, truth)}`` once per level with
        every valence's rings and values (dicts keyed by valence), for
        quantities built from several valences (twomesh); their rows have
        ``valence`` 0 and the first valence's ``eta_sum``.
    n_threads : int
        Threads of :func:`curvature.ring_curvature`.
    patch_rings : int
        ``k``: mesh-level schemes run on :func:`curvature.sampling.regular_patch`
        of ``k`` rings (translated apart), the centres' values taken.

    Returns
    -------
    DataFrame
        One row per valence, level and quantity (the schemes, then the extra
        ones): ``valence``, ``level`` (index into `levels`), ``l1``,
        ``quantity``, ``sum`` (of the finite terms), ``count`` (finite terms),
        ``eta_sum`` (sum over the patches of ``eta = |p_1|``) and ``n`` (patches).

    See Also
    --------
    sweep_samples : the same sweep, every patch's error kept (Table 1's medians and maxima).
    """
    m = np.asarray(draw["coeffs"]).shape[0]
    rows = []
    for li, l1, nv, errs, eta in _sweep(valences, levels, schemes, draw, extra, combine, n_threads, patch_rings):
        eta_sum = float(eta.sum())
        for q, err in errs.items():
            ok = np.isfinite(err)
            rows.append({"valence": nv, "level": li, "l1": l1, "quantity": q, "sum": err[ok].sum(),
                         "count": int(ok.sum()), "eta_sum": eta_sum, "n": m})
    return pd.DataFrame(rows, columns=COLUMNS)


def sweep_samples(valences, levels, schemes, draw: dict, *, n_threads: int = 1,
                  patch_rings: int = DEFAULT_PATCH_RINGS) -> dict:
    """Every patch's ``|scheme - truth|`` at regular vertices: :func:`sweep_regular` without the sums.

    Parameters
    ----------
    valences, levels, schemes, draw, n_threads, patch_rings
        As in :func:`sweep_regular`.

    Returns
    -------
    dict
        ``"errors"`` ``(V, L, S, M)`` float ndarray (valence, level, scheme in
        the order of `schemes`, patch; NaN where a scheme gives NaN),
        ``"eta"`` ``(L, M)`` (``|p_1|`` of the first valence's rings) and
        ``"schemes"`` (the registered names).
    """
    names = spec_names(schemes)
    m = np.asarray(draw["coeffs"]).shape[0]
    vi = {nv: i for i, nv in enumerate(valences)}
    errors = np.empty((len(valences), len(levels), len(names), m))
    eta = np.empty((len(levels), m))
    for li, _, nv, errs, e in _sweep(valences, levels, schemes, draw, None, None, n_threads, patch_rings):
        if vi[nv] == 0:
            eta[li] = e
        for k, s in enumerate(names):
            errors[vi[nv], li, k] = errs[s]
    return {"errors": errors, "eta": eta, "schemes": names}


def sweep_means(parts, valence: int, quantities=None) -> tuple[np.ndarray, dict]:
    """Mean ``eta`` and mean value per level of one valence, over the chunks `parts` (added in order).

    Parameters
    ----------
    parts : list of DataFrame
        :func:`sweep_regular` tables of the chunks of one run.
    valence : int
    quantities : list of str, optional
        Default: every quantity of the first chunk, in its order.

    Returns
    -------
    eta : (L,) float ndarray
        ``sum of eta_sum / sum of n``.
    means : dict of str to (L,) float ndarray
        ``sum / count`` over the chunks, NaN where no term was finite.
    """
    sel = [p[p["valence"] == valence] for p in parts]
    if quantities is None:
        quantities = list(dict.fromkeys(sel[0]["quantity"]))
    # per chunk and quantity, the rows by level (a chunk's rows come in level order)
    by = [{q: g for q, g in p.groupby("quantity", sort=False)} for p in sel]
    q0 = quantities[0]
    eta = sum(b[q0]["eta_sum"].to_numpy() for b in by)  # Python's sum, in chunk order, as the loops it replaces
    n = sum(int(b[q0]["n"].iloc[0]) for b in by)
    means = {}
    for q in quantities:
        tot = sum(b[q]["sum"].to_numpy() for b in by)
        cnt = sum(b[q]["count"].to_numpy() for b in by)
        means[q] = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
    return eta / n, means


def sweep_levels(cfg: Model) -> list:
    """A study's levels ``l1``, distinct and coarsest first; at least two, and ``fit.n_finest >= 2``."""
    levels = sorted(set(level_values(cfg.levels).tolist()), reverse=True)
    if len(levels) < 2 or cfg.fit.n_finest < 2:
        raise ValueError("levels/fit.n_finest: a power-law fit needs at least 2 levels")
    return levels


def run_study_sweep(cfg: Model, chunk_errors: Callable, specs, guard_valences, levels, kinds, *, where: str,
                    **fields) -> tuple[list, dict, int]:
    """The chunked regular-vertex sweep of a study (cubic, valence3, twomesh), and its k vs 2k guard.

    One task per :func:`experiments.core.runner.chunk_sizes` chunk of ``cfg.M``, calling
    ``chunk_errors(n=size, kinds, levels, schemes=specs, qscale, cscale, patch_rings, **fields, seed)``
    (``qscale``/``cscale``: the config's coefficient scales); :func:`experiments.core.patch_eval.study_guard`
    on `guard_valences` (the valences the study evaluates).

    Returns
    -------
    parts : list
        The tasks' results, in task order.
    moved : dict
        The guard's schemes that depend on more than ``patch_rings`` rings.
    n_tasks : int
        The number of tasks (task ``i`` ran with ``derive_seeds(cfg.seed, n_tasks)[i]``).
    """
    co = cfg.coefficients
    tasks = [dict(n=size, kinds=kinds, **fields, levels=levels, schemes=specs, qscale=co.scale,
                  cscale=co.cubic_scale, patch_rings=cfg.patch_rings)
             for size in chunk_sizes(cfg.M, cfg.chunk)]
    moved = study_guard(cfg, specs, guard_valences, levels, kinds, where=where)
    parts = run_tasks(chunk_errors, tasks, seed=cfg.seed, n_jobs=cfg.n_jobs, backend=cfg.backend,
                      scheduler=cfg.scheduler, desc=where)
    return parts, moved, len(tasks)
