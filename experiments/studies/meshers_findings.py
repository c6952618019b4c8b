"""findings.md of ``make meshers`` (:mod:`experiments.studies.meshers`): every sentence computed from the tables.

The verdict of a scheme on a family and surface is the :func:`experiments.core.fitting.fit_rows` verdict of its
median error (``fits.csv``, ``statistic == "median"``); "converges on a family" means on every surface of the run,
"on the non-umbilic surfaces" on every surface but the sphere (where every point is umbilic, the case of the
paper's Table 2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

import curvature

from ..core.report import fmt, fmt_order

if TYPE_CHECKING:  # that module imports this one
    from .meshers import Config

#: A family is a "lattice image" (near-parallelogram in the sense of Theorem 4.1) when its median parallelogram
#: deviation falls with eta at order >= LATTICE_ORDER on every non-umbilic surface (1 for the image of a parameter
#: lattice, 0 for an irregular mesh: experiments.studies.mesh_measures), and "valence-6 dominated" when at least
#: VALENCE6_DOMINATED of its finest mesh's vertices have valence 6.
LATTICE_ORDER, VALENCE6_DOMINATED = 0.8, 0.7


def findings(cfg: Config, surfaces, families, names, summary, fits, structure, meshes) -> str:
    conv = cfg.fit.min_order
    curved = [s for s in surfaces if s != "sphere"] or list(surfaces)
    est = {sc: curvature.get_scheme(sc).estimates for sc in names}
    k_names = [sc for sc in names if est[sc] == "K"]
    h_names = [sc for sc in names if est[sc] == "H"]
    f = fits[fits.statistic == "median"].set_index(["surface", "family", "scheme", "subset"])
    fm = fits[fits.statistic == "mean"].set_index(["surface", "family", "scheme", "subset"])
    st = structure.set_index(["surface", "family"])

    def row(s, fam, sc, sub="all", table=f):
        key = (s, fam, sc, sub)
        return table.loc[key] if key in table.index else None

    def ok(s, fam, sc, sub="all"):
        r = row(s, fam, sc, sub)
        return r is not None and bool(r["converges"])

    def order(s, fam, sc, sub="all", table=f):
        r = row(s, fam, sc, sub, table)
        return float(r["order"]) if r is not None else np.nan

    def finest(s, fam, sc, sub="all"):
        r = row(s, fam, sc, sub)
        return float(r["err_finest"]) if r is not None else np.nan

    def on_all(fam, sc, where, sub="all"):
        return all(ok(s, fam, sc, sub) for s in where)

    def orders(fam, sc, where, sub="all"):
        return ", ".join(f"{s} {fmt_order(order(s, fam, sc, sub))}" for s in where)

    n_meshes = len(meshes)
    lines = [
        "# The meshes users have: which scheme converges on which mesh",
        "",
        f"Surfaces: {', '.join(surfaces)}. Families: {', '.join(families)} ({n_meshes} meshes in all; the "
        "`_projected` families are the off-surface meshes with every vertex moved to its closest surface point). "
        f"{len(names)} schemes ({len(k_names)} for K, {len(h_names)} for H, the rest principal curvatures). "
        "Truth: the exact K and H (Goldman's formulas on the implicit surface) at each vertex's closest surface point "
        "(Newton projection, tolerance 1e-12 x the surface's size). Verdicts: the median error's order over the "
        f"{cfg.fit.n_finest} finest resolutions, converging when >= {fmt(conv)} (the verdict of every table).",
        "",
        "## Which schemes converge on which family",
        "",
    ]
    for fam in families:
        every = [sc for sc in names if on_all(fam, sc, surfaces)]
        nonumb = [sc for sc in names if on_all(fam, sc, curved) and sc not in every]
        sphere_only = [sc for sc in names
                       if "sphere" in surfaces and ok("sphere", fam, sc) and not on_all(fam, sc, curved)]
        text = (f"- **{fam}**: on every surface " + (", ".join(every) if every else "no scheme"))
        if nonumb:
            text += "; on the non-umbilic ones also " + ", ".join(nonumb)
        if sphere_only:
            text += "; on the sphere only: " + ", ".join(sphere_only)
        lines.append(text + ".")
    lines += [""]

    # --- the paper's predictions -------------------------------------------------------------------------
    lines += ["## The paper's predictions", ""]
    near = [fam for fam in families if all(st.loc[(s, fam), "delta_order"] >= LATTICE_ORDER for s in curved)]
    far = [fam for fam in families if fam not in near]
    if {"G1", "G3"} <= set(names):
        if near:
            held = [fam for fam in near if all(on_all(fam, sc, curved) for sc in ("G1", "G3"))]
            lines.append(
                f"**Theorem 4.1 (G1, G3 converge at near-parallelogram valence-6 rings).** The families that are "
                f"lattice images (median parallelogram deviation falling with order >= {fmt(LATTICE_ORDER)} in eta on "
                f"every non-umbilic surface): {', '.join(near)} (share of rings within delta <= "
                f"{fmt(cfg.parallelogram_tol)} at the finest resolution: "
                + "; ".join(f"{fam} " + "/".join(f"{100 * st.loc[(s, fam), 'share_parallelogram']:.0f} %"
                                                 for s in curved) for fam in near)
                + "). There G1 and G3 "
                + ("converge on every non-umbilic surface" if len(held) == len(near) else
                   f"converge on {', '.join(held) or 'none of them'}")
                + " (median orders: "
                + "; ".join(f"{fam}: G1 {orders(fam, 'G1', curved)}, G3 {orders(fam, 'G3', curved)}" for fam in near)
                + "). Restricted to the vertices that meet the criterion the orders are "
                + "; ".join(f"{fam}: G1 {orders(fam, 'G1', curved, 'parallelogram')}" for fam in near)
                + ". " + ("The prediction holds." if len(held) == len(near) else "The prediction holds only in part.")
            )
        else:
            lines.append("**Theorem 4.1.** No family is a lattice image here; the prediction is not tested.")
        if far:
            conv_far = [fam for fam in far if all(on_all(fam, sc, curved) for sc in ("G1", "G3"))]
            lines.append("")
            lines.append(
                "On the other families (delta order "
                + ", ".join(f"{fam} " + "/".join(fmt_order(st.loc[(s, fam), 'delta_order']) for s in curved)
                            for fam in far)
                + ") G1 and G3 converge on " + (", ".join(conv_far) if conv_far else "none")
                + " (G1 median orders " + "; ".join(f"{fam}: {orders(fam, 'G1', curved)}" for fam in far) + ")."
            )
        lines.append("")
    dom = [fam for fam in families if all(st.loc[(s, fam), "share_valence6"] >= VALENCE6_DOMINATED for s in curved)]
    g25 = [sc for sc in ("G2", "G5") if sc in names]
    if g25 and dom:
        held = {sc: [fam for fam in dom if on_all(fam, sc, curved, "valence6")] for sc in g25}
        lines.append(
            f"**G2 and G5 where valence-6 vertices dominate.** Families with >= {fmt(100 * VALENCE6_DOMINATED)} % "
            f"valence-6 vertices on every non-umbilic surface: {', '.join(dom)}. At their valence-6 vertices "
            + "; ".join(f"{sc} converges on {', '.join(held[sc]) or 'none'} (orders "
                        + "; ".join(f"{fam}: {orders(fam, sc, curved, 'valence6')}" for fam in dom) + ")" for sc in g25)
            + ". The paper proves G2 (like G1, G3, G4) and G5 convergent at *regular* vertices (equal edges and angles "
            "in a parameter domain) and G5 also at umbilics; a valence-6 vertex of a real mesh is regular only if its "
            "ring is a lattice image, and then Theorem 4.1 already applies. "
            + ("So valence 6 alone is not what matters: G2 converges where the rings are near-parallelogram "
               f"({', '.join(fam for fam in dom if fam in held.get('G2', []) and fam in near) or 'none'}) "
               if "G2" in held else "")
            + ("and G5, whose proof needs equal angles, "
               + ("converges on none of these non-umbilic meshes."
                  if "G5" in held and not held["G5"] else f"converges on {', '.join(held.get('G5', [])) or 'none'}.")
               if "G5" in held else "")
        )
        lines.append("")
    if "sphere" in surfaces and "random" in families:
        rs = [sc for sc in names if ok("sphere", "random", sc)]
        lines.append(
            "**Table 2 (random spheres).** On the sphere's random meshes (the paper's protocol) the median error "
            f"converges for {', '.join(rs) or 'no scheme'}"
            + (f" (G2 order {fmt_order(order('sphere', 'random', 'G2'))}, "
               f"G5 {fmt_order(order('sphere', 'random', 'G5'))})"
               if {"G2", "G5"} <= set(names) else "")
            + "; on the non-umbilic surfaces' random meshes for "
            + (", ".join(sc for sc in names if on_all("random", sc, curved)) or "no scheme") + ".")
        lines.append("")

    # --- practitioner's choice ---------------------------------------------------------------------------
    lines += ["## What to use on each kind of mesh", "",
              "Per family, among the schemes that converge on every non-umbilic surface, the one with the smallest "
              "median error at the finest resolution (geometric mean over those surfaces); when none converges, the "
              "smallest error is named instead.", ""]
    rows = []
    for fam in families:
        rec = {"family": fam}
        for label, pool in (("K", k_names), ("H", h_names)):
            if not pool:
                continue
            gm = {sc: float(np.exp(np.mean(np.log([max(finest(s, fam, sc), 1e-300) for s in curved])))) for sc in pool}
            good = [sc for sc in pool if on_all(fam, sc, curved) and np.isfinite(gm[sc])]
            pick = min(good or [sc for sc in pool if np.isfinite(gm[sc])] or pool, key=lambda sc: gm[sc])
            one_ring = [sc for sc in good if curvature.get_scheme(sc).level == "ring"]
            best_ring = min(one_ring, key=lambda sc: gm[sc]) if one_ring else None
            rec[f"{label}: use"] = f"{pick} ({fmt(gm[pick], 2)})" + ("" if good else ", converges nowhere")
            rec[f"{label}: best one-ring"] = f"{best_ring} ({fmt(gm[best_ring], 2)})" if best_ring else "none converges"
        rows.append(rec)
    from ..core.report import md_table

    lines += [md_table(pd.DataFrame(rows)), ""]

    # --- surprises and their second routes ---------------------------------------------------------------
    lines += ["## Surprises, checked by a second route", ""]
    for fam in families:
        if fam.endswith("_projected") or fam + "_projected" not in families:
            continue
        proj = fam + "_projected"
        raw_ok = [sc for sc in names if on_all(fam, sc, surfaces)]
        proj_ok = [sc for sc in names if on_all(proj, sc, surfaces)]
        d = structure[structure.family == fam]["dist_max_over_eta2"]
        ring_k = [sc for sc in k_names if curvature.get_scheme(sc).level == "ring"]
        raw_sphere = [sc for sc in ring_k if "sphere" in surfaces and ok("sphere", fam, sc)]
        proj_sphere = [sc for sc in ring_k if "sphere" in surfaces and ok("sphere", proj, sc)]
        proj_curved = [sc for sc in ring_k if on_all(proj, sc, curved)]
        like_random = "random" in families and proj_sphere == [sc for sc in ring_k if "sphere" in surfaces
                                                                 and ok("sphere", "random", sc)]
        lines.append(
            f"- **{fam}: positions first, then connectivity.** Its vertices lie off the surface by up to "
            f"{fmt(float(d.max()), 2)} eta^2: an O(h^2) error in position, which a one-ring curvature (a second "
            f"difference over a ring of size h) turns into an O(1) error. As meshed, the one-ring K schemes converging "
            f"on the sphere are {', '.join(raw_sphere) or 'none'}; with every vertex moved to its closest surface "
            "point "
            f"(same connectivity) {', '.join(proj_sphere) or 'none'}"
            + (", exactly those of the sphere's random meshes (Table 2)" if like_random and proj_sphere else "")
            + f"; on the non-umbilic surfaces {', '.join(proj_curved) or 'none'} even then, since its rings are "
            f"irregular (delta order " + "/".join(fmt_order(st.loc[(s, fam), 'delta_order']) for s in curved) + "). "
            f"The schemes converging as meshed on every surface ({', '.join(raw_ok) or 'none'}) fit a surface over a "
            f"wider stencil, where the O(h^2) displacement is small relative to the fit's size; projected, "
            f"{', '.join(sc for sc in proj_ok if sc not in raw_ok) or 'no other scheme'} join them.")
    if "gmsh" in families and "G1" in names:
        par = [order(s, "gmsh", "G1", "parallelogram") for s in curved]
        allo = [order(s, "gmsh", "G1") for s in curved]
        g = meshes[meshes.family == "gmsh"].groupby(["surface", "level"])["share_parallelogram"].mean()
        coarse = [float(g.loc[s].iloc[0]) for s in curved]
        fine = [float(g.loc[s].iloc[-1]) for s in curved]
        grows = all(b > a for a, b in zip(coarse, fine))
        lines.append(
            "- **gmsh: an order in between.** On the non-umbilic surfaces G1's median error falls with order "
            + ", ".join(fmt_order(x) for x in allo)
            + " (a random mesh gives ~0, a lattice image 2). Second route: at the gmsh vertices that meet the "
            "parallelogram criterion alone the order is " + ", ".join(fmt_order(x) for x in par)
            + ", and the share of such vertices " + ("grows" if grows else "changes")
            + " from the coarsest to the finest resolution ("
            + ", ".join(f"{s} {100 * a:.0f} % -> {100 * b:.0f} %" for s, a, b in zip(curved, coarse, fine)) + ")"
            + (": the frontal mesher's rings become more lattice-like as h falls, so the median vertex moves from the "
               "irregular to the near-parallelogram population, and the fitted order is that of a mixture, not the "
               "rate of one kind of ring." if grows else "."))
    if "cad" in families and "G5" in names:
        lines.append(
            "- **cad: long thin triangles do not hurt G1-G4.** The CAD-style grid (cells "
            f"{fmt(cfg.cad_aspect)} : 1, "
            f"{fmt(100 * float(structure[structure.family == 'cad'].share_obtuse.mean()))} % "
            f"obtuse triangles) is a lattice image, and G1 converges with order {orders('cad', 'G1', curved)}, "
            f"while G5 (order {orders('cad', 'G5', curved)}), built for equal angles, does not on the non-umbilic "
            "surfaces.")
    lines += [""]

    # --- mesh structure ---------------------------------------------------------------------------------
    lines += ["## Mesh structure and distances", ""]
    worst = structure.sort_values("dist_max_over_eta2", ascending=False).iloc[0]
    on = structure[structure.on_surface]
    lines.append(
        f"Vertices of the on-surface families lie within {fmt(float(on['dist_max'].max()), 2)} of the surface "
        "(the projection's tolerance); the off-surface ones up to "
        f"{fmt(float(worst['dist_max']), 2)} ({worst['family']}, {worst['surface']}; "
        f"{fmt(float(worst['dist_max_over_eta2']), 2)} "
        "eta^2). Median parallelogram deviation delta against eta (order 1 = a lattice image, 0 = irregular): "
        + "; ".join(f"{fam} " + "/".join(fmt_order(st.loc[(s, fam), 'delta_order']) for s in surfaces)
                    for fam in families)
        + f" ({' / '.join(surfaces)}). S_p <= 0 (G2-G4, H1 undefined) at the finest resolution at most "
        + f"{fmt(100 * float(structure['share_Sp_nonpositive'].max()), 2)} % of the vertices "
        f"({structure.loc[structure['share_Sp_nonpositive'].idxmax(), 'family']}); obtuse triangles from "
        f"{fmt(100 * float(structure['share_obtuse'].min()), 2)} % to "
        f"{fmt(100 * float(structure['share_obtuse'].max()), 2)} %.")
    mean_vs = [(fam, s, sc) for fam in families for s in curved for sc in k_names
               if ok(s, fam, sc) and not (order(s, fam, sc, table=fm) >= conv)]
    if mean_vs:
        lines += ["", f"The mean error does not converge in {len(mean_vs)} of the (family, surface, K scheme) cases "
                  "where "
                  "the median does (e.g. " + ", ".join(f"{sc} on {fam} {s}" for fam, s, sc in mean_vs[:4])
                  + "): there the mean is carried by a minority of bad rings; `fits.csv` has both orders."]
    return "\n".join(lines) + "\n"
