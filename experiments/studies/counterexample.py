"""Section 6: no one-ring scheme can converge at the regular valence-4 vertex.

For ``f = x^2 + c x y + y^2`` and the ring ``q = (r,0), (0,r), (-r,0), (0,-r)``
the term ``c x y`` vanishes at every ``q_k``, so the mesh (``p_k = (q_k, r^2)``)
is the same for every ``c`` -- bit for bit -- while the Gaussian curvature at
the origin is ``K = 4 - c^2``.  Any scheme's value is therefore independent of
``c`` and can be right for at most the ``c`` with ``4 - c^2`` equal to its limit.

Outputs (``results/counterexample``):

* ``summary.csv``: ``c``, ``K_exact``, one column per scheme of the config's
  ``schemes:`` (any registered scheme, ring- or mesh-level) at ``r``, its
  closed-form limit ``<scheme>_theory`` (:func:`theory_limits`, Borrelli et al.'s
  valence-4 result; NaN without one), and
  ``H_exact``, ``H1`` (the mean curvature, 2 for every ``c``, is not fooled);
* ``limit.csv``: each scheme against ``r`` (levels), evaluated at the smallest
  and the largest ``c``, with their bit-equality;
* ``counterexample.png``; ``findings.md``; ``provenance.json``.

Run ``python -m experiments.studies.counterexample --config configs/counterexample.yaml --out results/counterexample``.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
import pandas as pd

import curvature
from curvature.sampling import lattice_patch

from ..core.config import (
    DEFAULT_PATCH_RINGS,
    Float,
    Level,
    Levels,
    Model,
    PatchRings,
    Schemes,
    check,
    level_values,
    nonempty,
)
from ..core.fitting import fit_power_law
from ..core.outcome import Outcome, cli
from ..core.patch_eval import evaluate_on_patches, patch_section, ring_guard
from ..core.plots import mpl, save_figure
from ..core.report import fmt, md_table
from ..core.schemes import exact_truths, spec_names, styles
from ..core.yamlfile import experiment_loader

#: The bound on ``|c|``.  The mesh does not depend on ``c``; only the exact values do, and ``K = 4 - c^2`` keeps
#: the paraboloid's 4 to the spacing of doubles at ``c^2``: 1.2e-4 at ``|c| = 1e6`` (4 digits), 2 at 1e8 (none),
#: and from ``|c| = 1.9e8`` it is ``-c^2`` bit for bit (``K`` of ``z = c x y``); past 1.34e154 it is ``-inf``
#: (``c: [1e200]`` gave ``K_exact = -inf``, exit 0).  Within 1e6 the errors against ``K`` still tell the schemes'
#: values (4, 6, ...) apart.
MAX_C = 1e6


def _c_range(c):
    return (
        None
        if abs(c) <= MAX_C
        else f"{c:.3g} is outside [-{MAX_C:g}, {MAX_C:g}], where K = 4 - c^2 loses its 4 (see counterexample.MAX_C)"
    )


class Config(Model):
    """``configs/counterexample.yaml``; ``r`` and the levels in [1e-8, 100]
    (:class:`experiments.core.config.Levels`)."""

    c_values: nonempty(Annotated[Float, check(_c_range)]) = [
        float(c) for c in np.linspace(-3.0, 3.0, 25)
    ]  #: values of c
    r: Level = 1e-3  #: ring radius of summary.csv
    levels: Levels = Levels(coarsest=0.25, n_levels=11)  #: radii of the r -> 0 limit
    schemes: Schemes = ["G1", "G2", "G3", "G4", "G4_mixed", "G5"]
    patch_rings: PatchRings = DEFAULT_PATCH_RINGS  #: rings of the 4-8 lattice patches on which mesh-level schemes run


def valence4_rings(c: np.ndarray, r: float) -> np.ndarray:
    """The Section 6 ring on ``z = x^2 + c x y + y^2``, one per ``c``.

    Parameters
    ----------
    c : (C,) float ndarray
    r : float
        ``r_1`` of the paper.

    Returns
    -------
    rings : (C, 4, 3) float ndarray
        ``p_k - p_0`` with ``z`` evaluated from the full ``f`` (including ``c x y``).
    """
    q = np.array([[r, 0.0], [0.0, r], [-r, 0.0], [0.0, -r]])
    x = np.broadcast_to(q[:, 0], (c.size, 4))
    y = np.broadcast_to(q[:, 1], (c.size, 4))
    z = x * x + c[:, None] * x * y + y * y
    return np.stack([x, y, z], axis=-1)


#: How mesh-level schemes get their patches here (the report's words).
CONSTRUCTION = ("curvature.sampling.lattice_patch: the 4-8 lattice of basis (r, 0), (0, r), whose centre has "
                "exactly this valence-4 ring, lifted onto z = x^2 + c x y + y^2; unlike the one-ring, its outer "
                "vertices depend on c")


def patch_builder(c: np.ndarray, r: float):
    """``build(k) -> (V, F, centres)``: the 4-8 lattice of basis ``(r, 0), (0, r)`` on ``z = x^2 + c x y + y^2``."""
    basis = np.broadcast_to(r * np.eye(2), (c.size, 2, 2))
    rings = valence4_rings(c, r)
    return lambda k: lattice_patch(basis, lambda x, y: x * x + c[:, None] * x * y + y * y, valence=4, rings=k,
                                   one_ring=rings, separate=True)


def theory_limits(c: np.ndarray, schemes) -> dict:
    """Closed-form ``r -> 0`` limit of each scheme at the Section 6 ring, (C,) per scheme (NaN: no closed form).

    Borrelli et al.'s valence-4 result, ``defect / S_p -> K + (k_1 - k_2)^2 sin^2(2 psi) / 4``
    (:func:`curvature.sampling.borrelli_valence4`): on ``x^2 + c x y + y^2`` the principal
    directions are the diagonals (``psi = 45`` degrees) and ``(k_1 - k_2)^2 = 4 c^2``, so the
    limit is ``4 - c^2 + c^2 = 4`` for every ``c``.  Each scheme's limit is that ratio
    times its area's ratio to ``S_p`` (:func:`experiments.paper.table1_theory.theory_limits`:
    G1 -> 3/2 of it, G5 -> G2 at ``n = 4``); a scheme without a closed form gets NaN.
    """
    from ..paper import table1_theory

    coeffs = np.stack([np.ones_like(c), c, np.ones_like(c)], axis=1)
    lim = table1_theory.theory_limits(coeffs, 4)
    return {s: np.asarray(lim[s], dtype=float) if table1_theory.has_closed_form(s) else np.full(c.size, np.nan)
            for s in schemes}


def compute(cfg: Config) -> Outcome:
    """Scheme values at the valence-4 counterexample, for every c and every r."""
    c = np.asarray(cfg.c_values, dtype=float)
    if c.size < 2:
        raise ValueError("c_values: need at least two values of c to show c-independence")
    specs = list(dict.fromkeys(cfg.schemes))
    schemes = spec_names(specs)
    names = schemes + ([] if "H1" in schemes else ["H1"])
    specs_all = specs + ([] if "H1" in schemes else ["H1"])
    # Exact values at the origin, library sign: the rings run counter-clockwise about +z and the
    # surface bends towards +z, so H = -(f_xx + f_yy) / 2 = -2 (an unsigned scheme compares with 2).
    K = 4.0 - c * c
    truth = exact_truths(specs_all, {"K": K, "H": np.full(c.size, -2.0)})

    k = cfg.patch_rings
    r_levels = np.sort(level_values(cfg.levels))[::-1]
    c_ends = np.array([c.min(), c.max()])
    moved = ring_guard(specs_all, [patch_builder(c_ends, float(r)) for r in (r_levels[0], r_levels[-1])], k,
                       where="counterexample")
    rings = valence4_rings(c, cfg.r)
    vals = evaluate_on_patches(rings, specs_all, patch_builder(c, cfg.r), k)
    summary = pd.DataFrame({"c": c, "K_exact": K})
    for s in schemes:
        summary[s] = vals[s]
    theory = theory_limits(c, schemes)
    for s in schemes:
        summary[f"{s}_theory"] = theory[s]
    summary["H_exact"] = 2.0  # (f_xx + f_yy) / 2 at the origin, for every c
    if "H1" not in schemes:
        summary["H1"] = vals["H1"]

    # r -> 0: the two extreme c at every level.
    rows = []
    for r in r_levels:
        v = evaluate_on_patches(valence4_rings(c_ends, float(r)), specs_all, patch_builder(c_ends, float(r)), k)
        row = {"r": r}
        for s in names:
            row[f"{s}_cmin"] = v[s][0]
            row[f"{s}_cmax"] = v[s][1]
            row[f"{s}_bit_equal"] = bool(v[s][0] == v[s][1])
        rows.append(row)
    limit = pd.DataFrame(rows)

    # Findings, every number from the data.
    spread = {s: float(np.ptp(summary[s].to_numpy())) for s in names}
    bit_equal_all = all(bool((summary[s] == summary[s].iloc[0]).all()) for s in names) and all(
        bool(limit[f"{s}_bit_equal"].all()) for s in names
    )
    finest = limit.iloc[-1]
    lim = {s: float(finest[f"{s}_cmin"]) for s in names}
    # Richardson extrapolation of the limit from the two finest levels (value = L + a r^2 + ...).
    r2 = limit["r"].to_numpy()[-2:]
    q = (r2[0] / r2[1]) ** 2
    lim_x = {s: float((q * limit[f"{s}_cmin"].iloc[-1] - limit[f"{s}_cmin"].iloc[-2]) / (q - 1.0)) for s in names}
    # How fast each scheme approaches its limit: |value(r) - value(r_min)| over the other levels.
    approach = {}
    for s in names:
        d = np.abs(limit[f"{s}_cmin"].to_numpy()[:-1] - lim[s])
        approach[s] = fit_power_law(limit["r"].to_numpy()[:-1], d)
    kinds = {s: curvature.get_scheme(sp).estimates for s, sp in zip(names, specs_all)}
    lines = [
        "# Counterexample: the regular valence-4 vertex (Section 6)",
        "",
        f"Ring q = (r,0), (0,r), (-r,0), (0,-r) on z = x^2 + c x y + y^2, {c.size} values of c in "
        f"[{fmt(c.min())}, {fmt(c.max())}], r = {fmt(cfg.r)}; exact K = 4 - c^2 ranges over "
        f"[{fmt(K.min())}, {fmt(K.max())}].",
        "",
        "**Finding.** The rings are bit-identical for every c, so every scheme returns one value for all c: "
        + (
            "all scheme values are bit-equal across c at every r (spread 0)"
            if bit_equal_all
            else "NOT all values are bit-equal (check)"
        )
        + f". As r -> 0 (r down to {fmt(r_levels.min())}) the values tend to c-independent limits: "
        + ", ".join(f"{s} -> {fmt(lim[s], 6)}" for s in schemes)
        + " (Richardson-extrapolated: "
        + ", ".join(f"{s} {fmt(lim_x[s], 9)}" for s in schemes)
        + "). A limit L is correct only where its exact value (4 - c^2 for K) equals L, so "
        + "; ".join(_where_right(s, lim_x[s], truth[s], c, kinds[s]) for s in schemes)
        + f"; at every other c the error does not vanish (at r = {fmt(cfg.r)} the largest error over c is "
        + ", ".join(f"{s} {fmt(np.max(np.abs(summary[s].to_numpy() - truth[s])))}" for s in schemes)
        + ").",
        "",
        f"Mean curvature is not fooled: H = 2 for every c and H1 -> {fmt(lim['H1'], 6)}.",
        "",
        _theory_text(schemes, theory, lim_x),
        "",
        f"## Values at r = {fmt(cfg.r)} (spread over c, max |error| over c)",
        "",
        md_table(
            pd.DataFrame(
                {
                    "scheme": names,
                    "value": [float(summary[s].iloc[0]) for s in names],
                    "spread over c": [spread[s] for s in names],
                    "max abs error": [float(np.max(np.abs(summary[s].to_numpy() - truth[s]))) for s in names],
                    "limit (smallest r)": [lim[s] for s in names],
                    "order of approach to limit": [approach[s].order for s in names],
                }
            ),
            digits=6,
        ),
        "",
        "The values approach their limits at the rate in the last column (fit of |value(r) - value(r_min)| against r).",
    ]
    fig_data = (summary, limit, schemes)
    return Outcome(
        tables={"summary.csv": summary, "limit.csv": limit},
        figures={"counterexample.png": lambda p: _plot(p, *fig_data)},
        findings="\n".join(lines) + patch_section(specs_all, k, moved, CONSTRUCTION),
        seeds=None,
        extra={"experiment": "counterexample", "bit_equal_all": bit_equal_all},
    )


def _theory_text(schemes, theory: dict, lim_x: dict) -> str:
    """How the Richardson-extrapolated limits compare with Borrelli et al.'s valence-4 closed form."""
    have = [s for s in schemes if np.isfinite(theory[s]).all()]
    if not have:
        return "No scheme run has a closed-form valence-4 limit."
    rel = {s: abs(lim_x[s] - float(theory[s][0])) / abs(float(theory[s][0])) for s in have}
    return ("**Theory.** Borrelli et al.'s valence-4 result, defect / S_p -> K + (k_1 - k_2)^2 sin^2(2 psi) / 4 "
            "with psi the angle between the ring's axes and the principal directions, gives here psi = 45 degrees and "
            "(k_1 - k_2)^2 = 4 c^2, so defect / S_p -> 4 - c^2 + c^2 = 4 for every c: the c-independence is the "
            "closed form's, and it equals K only where (k_1 - k_2) sin 2 psi = 0: here only at the umbilic c = 0. "
            "Closed-form limits "
            "(column `<scheme>_theory` of summary.csv): "
            + ", ".join(f"{s} {fmt(float(theory[s][0]), 6)}" for s in have)
            + "; the extrapolated limits agree to " + ", ".join(f"{s} {rel[s]:.1e}" for s in have) + " (relative)"
            + (f"; no closed form for {', '.join(s for s in schemes if s not in have)}" if len(have) < len(schemes)
               else "") + ".")


def _where_right(scheme: str, lim: float, truth=None, c=None, estimates: str = "K", tol: float = 1e-6) -> str:
    """Where a c-independent limit ``lim`` equals the scheme's exact value (``4 - c^2`` for K).

    For schemes of K the answer is analytic.  For the others, `truth` ``(C,)``
    over the values `c` ``(C,)``: a constant truth is not fooled; otherwise the
    sign changes of ``truth - lim`` between neighbouring ``c`` are reported.
    """
    if estimates != "K":
        truth = np.asarray(truth, dtype=float)
        if np.ptp(truth) <= tol * max(1.0, float(np.max(np.abs(truth)))):
            return (f"{scheme} (of {estimates}) is not fooled: its exact value {fmt(float(truth[0]), 6)} does not "
                    f"depend on c (limit error {fmt(abs(lim - float(truth[0])))})")
        order = np.argsort(c)
        cs, d = np.asarray(c, dtype=float)[order], truth[order] - lim
        at = [f"{fmt(cs[i], 3)}" for i in range(cs.size) if abs(d[i]) <= tol]
        at += [
            f"({fmt(cs[i], 3)}, {fmt(cs[i + 1], 3)})"
            for i in range(cs.size - 1)
            if d[i] * d[i + 1] < 0 and min(abs(d[i]), abs(d[i + 1])) > tol
        ]
        return (f"{scheme} (of {estimates}, exact value {fmt(float(truth.min()))}..{fmt(float(truth.max()))} over c) "
                + (f"is right only at c in {', '.join(at)}" if at else "is never right on the c grid"))
    if lim > 4.0 + tol:
        return f"{scheme} is never right ({fmt(lim, 6)} > max K = 4)"
    if abs(lim - 4.0) <= tol:
        return f"{scheme} is right only at c = 0 (|L - 4| = {fmt(abs(lim - 4.0))})"
    return f"{scheme} is right only at c = +-{fmt(np.sqrt(4.0 - lim), 6)}"


def _plot(path, summary, limit, schemes):
    plt = mpl()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    c = summary["c"].to_numpy()
    cc = np.linspace(c.min(), c.max(), 200)
    ax1.plot(cc, 4.0 - cc * cc, "k-", lw=2, label="exact K = 4 - c^2")
    sty = styles(schemes)
    for s in schemes:
        ax1.plot(c, summary[s], sty[s]["marker"] + "--", ms=4, label=s)
    ax1.set_xlabel("c")
    ax1.set_ylabel("Gaussian curvature at the origin")
    ax1.set_title("valence-4 ring: every scheme is flat in c")
    ax1.legend(fontsize=8)
    for s in schemes:
        ax2.semilogx(limit["r"], limit[f"{s}_cmin"], sty[s]["marker"] + "-", ms=4, label=s)
    ax2.set_xlabel("r")
    ax2.set_ylabel("scheme value (identical for every c)")
    ax2.set_title("r -> 0: c-independent limits")
    ax2.legend(fontsize=8)
    save_figure(fig, path)


#: ``load_config(path)`` (or a mapping): the checked :class:`Config` instance (the one loading convention).
load_config = experiment_loader(Config)


main = cli("counterexample", Config, compute)


if __name__ == "__main__":
    raise SystemExit(main())
