"""The ``curvature`` command: per-vertex curvature of a mesh file.

Usage::

    curvature MESH [--scheme G2 G5 H1 ...] [--out FILE.ply|FILE.csv] [--plot FILE.png]
                   [--fix-orientation]

Prints, per scheme, the minimum, median and maximum over the vertices where
the scheme is defined and the number of NaN vertices with their reasons.

G5 depends on the vertex numbering: each one-ring starts at its smallest-index neighbour.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import warnings

import numpy as np

from .mesh import VertexStatus, vertex_curvature
from .schemes import SCHEMES

__all__ = ["main", "summarize", "plot_mesh_values"]

DEFAULT_SCHEMES = ("G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1")
#: Printed by --help and under a summary that shows G5.
G5_NOTE = "G5 depends on the vertex numbering: each one-ring starts at its smallest-index neighbour."


def _output_path(text: str) -> str:
    """argparse type of ``--out``: reject an unsupported extension before any work is done."""
    from .io import unsupported_output_message

    msg = unsupported_output_message(text)
    if msg:
        raise argparse.ArgumentTypeError(msg)
    _writable(text)
    return text


def _writable(text: str) -> None:
    parent = os.path.dirname(os.path.abspath(text))
    if not os.path.isdir(parent):
        raise argparse.ArgumentTypeError(f"{text}: the folder {parent} does not exist")


def _plot_path(text: str) -> str:
    """argparse type of ``--plot``: a .png in an existing folder, checked before any work."""
    if not text.lower().endswith(".png"):
        raise argparse.ArgumentTypeError(f"{text}: the plot is written as PNG; give a file name ending in .png")
    _writable(text)
    return text


def _cli_message(message: str) -> str:
    """Library wording turned into the command's: option names, 0-based face numbers."""
    message = message.replace("fix_orientation=True", "--fix-orientation")
    if re.search(r"\bfaces? \d", message):
        message += " (faces numbered from 0, after polygons are split into triangles)"
    return message


def _named(mesh: str, message: str) -> str:
    """`message` prefixed with ``"<mesh>: "`` unless it already starts with the file name."""
    return message if message.startswith(f"{mesh}:") else f"{mesh}: {message}"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="curvature",
        description="Per-vertex discrete Gaussian / mean curvature of a triangle mesh "
        "(OBJ, PLY, OFF, STL, ...), by the schemes of Xu & Xu.",
        epilog=G5_NOTE,
    )
    p.add_argument("mesh", help="mesh file read with meshio (STL duplicate vertices are merged)")
    p.add_argument(
        "--scheme",
        nargs="+",
        default=list(DEFAULT_SCHEMES),
        choices=SCHEMES,
        metavar="NAME",
        help=f"schemes to evaluate (default: {' '.join(DEFAULT_SCHEMES)}); any of {', '.join(SCHEMES)}",
    )
    p.add_argument(
        "--out", metavar="FILE", type=_output_path,
        help="write per-vertex values: .ply (vertex properties) or .csv (checked before the mesh is read)",
    )
    p.add_argument("--plot", metavar="PNG", type=_plot_path, help="render the mesh coloured by the first scheme (.png)")
    p.add_argument(
        "--fix-orientation",
        action="store_true",
        help="re-orient inconsistently oriented faces instead of failing",
    )
    return p


def summarize(values: dict, status: np.ndarray) -> str:
    """Text table: per scheme min / median / max over defined vertices, NaN count and reasons.

    Parameters
    ----------
    values : dict of str to (V,) float ndarray
    status : (V,) uint8 ndarray
        :class:`VertexStatus` codes.

    Returns
    -------
    str
        One header line and one line per scheme, then one line per distinct
        non-zero status with its vertex count; if G5 is shown, a last line
        noting that it depends on the vertex numbering.
    """
    nv = status.shape[0]
    lines = [f"{'scheme':<10} {'min':>14} {'median':>14} {'max':>14} {'NaN':>8}"]
    for name, val in values.items():
        ok = np.isfinite(val)
        if ok.any():
            lo, med, hi = np.min(val[ok]), np.median(val[ok]), np.max(val[ok])
            row = f"{name:<10} {lo:>14.6g} {med:>14.6g} {hi:>14.6g}"
        else:
            row = f"{name:<10} {'-':>14} {'-':>14} {'-':>14}"
        n_nan = int((~ok).sum())
        extra = ""
        unexplained = int((~ok & (status == 0)).sum())
        if unexplained:
            extra = f"  ({unexplained} non-finite values at vertices with status ok)"
        lines.append(f"{row} {n_nan:>8}{extra}")
    codes, counts = np.unique(status[status != 0], return_counts=True)
    lines.append(f"vertices: {nv}, undefined: {int((status != 0).sum())}")
    for c, k in zip(codes, counts):
        lines.append(f"  {int(k):>8} {VertexStatus.describe(c)}")
    if "G5" in values:
        lines.append(f"note: {G5_NOTE}")
    return "\n".join(lines)


def plot_mesh_values(path, vertices, faces, values: np.ndarray, label: str) -> None:
    """Render the mesh with faces coloured by the mean of their vertex values; save a PNG.

    Parameters
    ----------
    path : str or os.PathLike
        Output image.
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    values : (V,) float ndarray
        Per-vertex values; faces touching a NaN vertex are grey.  The colour
        range is the 2nd-98th percentile of the finite values, so a few
        outliers do not wash out the picture.
    label : str
        Colour bar label.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    fv = np.asarray(values, dtype=np.float64)[f].mean(axis=1)
    finite = np.isfinite(fv)
    if finite.any():
        lo, hi = np.percentile(fv[finite], [2.0, 98.0])
    else:
        lo, hi = 0.0, 1.0
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    norm = Normalize(vmin=lo, vmax=hi)
    cmap = plt.get_cmap("viridis")
    colors = np.where(finite[:, None], cmap(norm(np.where(finite, fv, lo))), (0.6, 0.6, 0.6, 1.0))
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(Poly3DCollection(v[f], facecolors=colors, edgecolors="none", linewidths=0))
    mins, maxs = v.min(axis=0), v.max(axis=0)
    ax.set_xlim(mins[0], maxs[0])
    ax.set_ylim(mins[1], maxs[1])
    ax.set_zlim(mins[2], maxs[2])
    ax.set_box_aspect(np.maximum(maxs - mins, 1e-12 * max(1.0, float(np.max(maxs - mins)))))
    ax.set_axis_off()
    sm = ScalarMappable(norm=norm, cmap=cmap)
    sm.set_array([])
    fig.colorbar(sm, ax=ax, shrink=0.7, label=label)
    ax.set_title(f"{label} (faces: mean of vertex values; grey: undefined)")
    fig.savefig(os.fspath(path), dpi=120, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``curvature`` command; returns the exit status.

    0 on success, 2 for bad arguments, 1 for an unreadable / invalid mesh or
    an output that cannot be written (one line on stderr, no traceback).
    """
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its message
        return int(exc.code or 0)
    from .io import read_mesh, write_vertex_values

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                vertices, faces = read_mesh(args.mesh)  # its errors and warnings name the file
                try:
                    values, status = vertex_curvature(
                        vertices, faces, args.scheme, return_status=True, fix_orientation=args.fix_orientation
                    )
                except ValueError as exc:  # mesh validation: "faces: face 0 = ..." -> name the file
                    raise ValueError(_named(args.mesh, _cli_message(str(exc)))) from None
            finally:
                for w in caught:
                    print(f"curvature: warning: {_named(args.mesh, str(w.message))}", file=sys.stderr)
    except ValueError as exc:
        print(f"curvature: error: {exc}", file=sys.stderr)
        return 1
    print(f"{args.mesh}: {vertices.shape[0]} vertices, {faces.shape[0]} faces")
    print(summarize(values, status))
    try:
        if args.out:
            write_vertex_values(args.out, vertices, faces, values, status)
            print(f"wrote {args.out}")
        if args.plot:
            plot_mesh_values(args.plot, vertices, faces, values[args.scheme[0]], args.scheme[0])
            print(f"wrote {args.plot}")
    except (ValueError, OSError) as exc:
        print(f"curvature: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
