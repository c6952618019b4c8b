"""The ``curvature`` command: per-vertex curvature of a mesh file.

Usage::

    curvature MESH [--scheme NAME ...] [--out FILE.ply|FILE.vtp|FILE.vtu|FILE.csv|-] [--plot FILE.png]
                   [--plot-scheme NAME] [--fix-orientation] [--merge-duplicates [TOL]]
                   [--n-threads N] [--version]

Prints, per scheme, the minimum, median and maximum over the vertices where
the scheme is defined and the number of NaN vertices, then the number of
vertices per status flag with its reason (:meth:`VertexStatus.describe`).

Exit status: 0 success; 1 an unreadable or invalid mesh, or a failure while
computing or writing; 2 bad arguments (unknown scheme, unwritable or
unsupported ``--out``/``--plot``: all checked before the mesh is read) or a
plugin scheme that misbehaves (raises, exits, returns the wrong shape or dtype);
130 interrupted (Ctrl-C); 141 the reader of standard output went away (e.g.
``curvature m.obj | head -1``), silently; standard output that cannot be written
(``curvature m.obj > /dev/full``) is exit status 1, "cannot write to standard output".
Every error is one line on stderr.

G5 depends on the vertex numbering: each one-ring starts at its smallest-index neighbour.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import sys
import warnings

import numpy as np

from ._stdout import StdoutError, print_parser_message, quiet_stdout, require_stdout, writing_stdout
from .schemes import DEFAULT_SCHEMES, PREFERRED

__all__ = ["main", "summarize", "plot_mesh_values"]

#: Colours the ``--plot`` by default: the preferred K scheme, which converges on irregular meshes.
DEFAULT_PLOT_SCHEME = PREFERRED["K"]
#: Printed by --help and under a summary that shows G5.
G5_NOTE = "G5 depends on the vertex numbering: each one-ring starts at its smallest-index neighbour."
EXIT_USAGE, EXIT_ERROR, EXIT_INTERRUPT, EXIT_PIPE = 2, 1, 130, 141


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block), exit status 2; --help / --version output that cannot be
    written is an error too (argparse ignores it)."""

    def error(self, message):  # noqa: D102 - argparse API
        self.exit(EXIT_USAGE, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")

    def _print_message(self, message, file=None):  # argparse API: --help, --version, usage errors
        print_parser_message(message, file)


def _output_path(text: str) -> str:
    """argparse type of ``--out``: ``-`` or a writable .ply/.vtp/.vtu/.csv whose extra is installed, checked
    before any work is done."""
    from ._extras import missing_extra
    from ._vtk_out import VTK_FORMATS
    from .writers import output_path_problem

    if text == "-":
        return text
    text = os.path.expanduser(text)  # paths one way everywhere: `~` is the home folder for every writer
    msg = output_path_problem(text)
    extra = VTK_FORMATS.get(os.path.splitext(text)[1].lower())
    if not msg and extra:
        msg = missing_extra(extra, f"{text}: writing {os.path.splitext(text)[1].lower()}")
    if msg:
        raise argparse.ArgumentTypeError(msg)
    return text


def _plot_path(text: str) -> str:
    """argparse type of ``--plot``: a .png in a writable folder, with matplotlib installed, checked before any work."""
    from ._extras import missing_extra
    from .writers import folder_problem

    if not text:
        raise argparse.ArgumentTypeError("empty file name")
    text = os.path.expanduser(text)
    if not text.lower().endswith(".png") or os.path.isdir(text):
        raise argparse.ArgumentTypeError(f"{text}: the plot is written as PNG; give a file name ending in .png")
    msg = folder_problem(text) or missing_extra("plot", f"{text}: the plot")
    if msg:
        raise argparse.ArgumentTypeError(msg)
    return text


def _tolerance(text: str) -> float:
    try:
        tol = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a distance >= 0, got {text!r}") from None
    if not math.isfinite(tol) or tol < 0:
        raise argparse.ArgumentTypeError(f"expected a finite distance >= 0, got {text!r}")
    return tol


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return n


def _cli_message(message: str) -> str:
    """Library wording turned into the command's: option names, 0-based face numbers."""
    message = message.replace("fix_orientation=True", "--fix-orientation")
    if re.search(r"\bfaces? \d", message):
        message += " (faces numbered from 0, after polygons are split into triangles)"
    return message


def _named(mesh: str, message: str) -> str:
    """`message` prefixed with ``"<mesh>: "`` unless it already starts with the file name."""
    return message if message.startswith(f"{mesh}:") else f"{mesh}: {message}"


def _version() -> str:
    from ._version import __version__

    return __version__


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="curvature",
        description="Per-vertex discrete Gaussian / mean curvature of a triangle mesh "
        "(OBJ, PLY, OFF, STL, GLB, VTK, VTU, ...), by the schemes of Xu & Xu and others.",
        epilog=f"{G5_NOTE} Exit status: 0 ok, 1 unreadable/invalid mesh or failed write, 2 bad arguments "
        "(checked before the mesh is read) or a misbehaving plugin scheme, 130 interrupted, 141 standard output "
        "closed early (silent).",
    )
    p.add_argument("mesh", type=os.path.expanduser,
                   help="mesh file (OBJ/OFF: own readers; PLY/STL/GLB: trimesh; others: meshio)")
    p.add_argument(
        "--scheme",
        nargs="+",
        action="extend",  # --scheme A --scheme B runs both (the default "store" kept only B)
        default=None,
        metavar="NAME",
        help=f"schemes to evaluate (default: {' '.join(DEFAULT_SCHEMES)}): any registered name "
        "(curvature.list_schemes()) or package.module:function; may be repeated",
    )
    p.add_argument(
        "--out", metavar="FILE", type=_output_path,
        help="write per-vertex values: .ply (vertex properties), .vtp / .vtu (VTK point arrays, for ParaView; "
        ".vtp needs the vtk extra), .csv, or - (CSV on standard output; "
        "the summary then goes to standard error); checked before the mesh is read",
    )
    p.add_argument("--plot", metavar="PNG", type=_plot_path,
                   help="render the mesh coloured by --plot-scheme (.png)")
    p.add_argument("--plot-scheme", metavar="NAME", default=DEFAULT_PLOT_SCHEME,
                   help=f"scheme that colours --plot (default: {DEFAULT_PLOT_SCHEME}, computed even if not in "
                   "--scheme); signed quantities get a diverging colour map centred at 0")
    p.add_argument("--fix-orientation", action="store_true",
                   help="re-orient inconsistently oriented faces instead of failing")
    p.add_argument("--merge-duplicates", metavar="TOL", nargs="?", const=0.0, default=None, type=_tolerance,
                   help="merge vertices within distance TOL, in any format (bare flag: identical coordinates "
                   "only); STL files are merged exactly by default. TOL must be small against the edges")
    p.add_argument("--n-threads", metavar="N", type=_positive_int, default=None,
                   help="threads for ring building and evaluation (default: min(2, CPUs)); results do not "
                   "depend on it")
    p.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    return p


def _bare_merge_flag(argv: list[str]) -> list[str]:
    """``--merge-duplicates`` followed by a non-number (e.g. the mesh) means "no TOL": make it explicit.

    Otherwise argparse would take ``curvature --merge-duplicates m.stl`` as TOL = ``m.stl``.
    """
    out = list(argv)
    for i, a in enumerate(out):
        if a == "--":
            break
        if a == "--merge-duplicates":
            nxt = out[i + 1] if i + 1 < len(out) else None
            try:
                float(nxt)
            except (TypeError, ValueError):
                out[i] = "--merge-duplicates=0"
    return out


def _scheme_names(names: list[str]) -> tuple[list[str], dict]:
    """Registered names of the requested schemes, and their records; ``ValueError`` (one line) if unknown."""
    from .schemes import get_scheme  # the registry's check: SchemeError (a ValueError), one line

    recs = {}
    for n in names:
        rec = get_scheme(n)
        recs.setdefault(rec.name, rec)
    return list(recs), recs


def _median(v: np.ndarray) -> float:
    """The median of finite values, without overflow: the two middle values of ``1e308``-sized data averaged
    as halves (numpy's mean of them is ``inf``)."""
    s = np.sort(v)
    n = s.shape[0]
    return float(s[n // 2]) if n % 2 else float(s[n // 2 - 1] / 2 + s[n // 2] / 2)


def _print_warnings(caught, mesh: str, seen: set) -> None:
    """Each warning as one line ``curvature: warning: <mesh>: <message>``, every distinct message once (a plugin's
    warning came once per valence group; numpy's and matplotlib's with their source lines)."""
    for w in caught:
        text = _named(mesh, " ".join(str(w.message).split()))
        if text not in seen:
            seen.add(text)
            print(f"curvature: warning: {text}", file=sys.stderr)


def summarize(values: dict, status: np.ndarray) -> str:
    """Text table: per scheme min / median / max over defined vertices, NaN count and reasons.

    Parameters
    ----------
    values : dict of str to (V,) float ndarray
    status : (V,) int ndarray
        :class:`VertexStatus` codes.

    Returns
    -------
    str
        One header line and one line per scheme, then the number of vertices
        with a status flag and one line per distinct non-zero status with its
        vertex count and :meth:`VertexStatus.describe` text (so flags added
        to the library show up without a change here); if G5 is shown, a
        last line noting that it depends on the vertex numbering.
    """
    from .mesh import VertexStatus

    nv = status.shape[0]
    lines = [f"{'scheme':<12} {'min':>14} {'median':>14} {'max':>14} {'NaN':>8}"]
    for name, val in values.items():
        ok = np.isfinite(val)
        if ok.any():
            lo, med, hi = np.min(val[ok]), _median(val[ok]), np.max(val[ok])
            row = f"{name:<12} {lo:>14.6g} {med:>14.6g} {hi:>14.6g}"
        else:
            row = f"{name:<12} {'-':>14} {'-':>14} {'-':>14}"
        n_nan = int((~ok).sum())
        extra = ""
        unexplained = int((~ok & (status == 0)).sum())
        if unexplained:
            extra = f"  ({unexplained} non-finite values at vertices with status ok)"
        lines.append(f"{row} {n_nan:>8}{extra}")
    codes, counts = np.unique(status[status != 0], return_counts=True)
    lines.append(f"vertices: {nv}, with a status flag: {int((status != 0).sum())} "
                 "(NaN in the schemes the flag concerns)" if len(codes) else f"vertices: {nv}, with a status flag: 0")
    for c, k in zip(codes, counts):
        lines.append(f"  {int(k):>8} {VertexStatus.describe(int(c))}")
    if "G5" in values:
        lines.append(f"note: {G5_NOTE}")
    return "\n".join(lines)


def _is_signed(name: str, rec, values: np.ndarray) -> bool:
    """Plot `values` with a diverging map centred at 0?  Yes if they change sign, else unless the scheme's record says
    its sign is not what to centre on (:attr:`Scheme.signed` False: an unsigned H or principal pair, an area)."""
    finite = values[np.isfinite(values)]
    if finite.size and finite.min() < 0 < finite.max():
        return True
    return rec is None or rec.estimates == "K" or rec.signed


def plot_mesh_values(path, vertices, faces, values: np.ndarray, label: str, *, signed: bool = False) -> None:
    """Render the mesh with faces coloured by the mean of their vertex values; save a PNG.

    Parameters
    ----------
    path : str or os.PathLike
        Output image (written atomically).
    vertices : (V, 3) float ndarray
    faces : (F, 3) int ndarray
    values : (V,) float ndarray
        Per-vertex values; faces touching a NaN vertex are grey.  The colour
        range is the 2nd-98th percentile of the finite face values, so a few
        outliers do not wash out the picture; values beyond it get the end
        colours, the colour bar then has an arrow at that end, and the title
        gives the percentiles and the full range.
    label : str
        Colour bar label.
    signed : bool
        Diverging colour map (``RdBu_r``) centred at 0, symmetric about it
        (``[-m, m]`` with ``m`` the larger of the percentiles' magnitudes);
        otherwise ``viridis`` over the percentile range.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from .atomic import atomic_write

    v = np.asarray(vertices, dtype=np.float64)
    mag = float(np.abs(v).max()) if v.size else 0.0
    if np.isfinite(mag) and mag > 0:  # exactly to [0.5, 1): the picture of a 1e308- or 1e-300-sized mesh
        v = np.ldexp(v, -np.frexp(mag)[1])
    f = np.asarray(faces, dtype=np.int64)
    fv = np.asarray(values, dtype=np.float64)[f].mean(axis=1)
    finite = np.isfinite(fv)
    if finite.any():
        lo, hi = np.percentile(fv[finite], [2.0, 98.0])
        vmin, vmax = float(fv[finite].min()), float(fv[finite].max())
    else:
        lo, hi = 0.0, 1.0
        vmin, vmax = np.nan, np.nan
    if signed:
        m = max(abs(lo), abs(hi)) or 1.0
        lo, hi = -m, m
    elif hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    norm = Normalize(vmin=lo, vmax=hi)
    cmap = plt.get_cmap("RdBu_r" if signed else "viridis")
    colors = np.where(finite[:, None], cmap(norm(np.where(finite, fv, lo))), (0.6, 0.6, 0.6, 1.0))
    fig = plt.figure(figsize=(7, 6))
    try:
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
        below, above = bool(vmin < norm.vmin), bool(vmax > norm.vmax)  # clipped ends: arrows on the colour bar
        extend = {(False, False): "neither", (True, False): "min", (False, True): "max", (True, True): "both"}
        fig.colorbar(sm, ax=ax, shrink=0.7, label=label, extend=extend[(below, above)])
        where = ("\u00b1 the larger magnitude of the 2nd and 98th percentiles" if signed
                 else "the 2nd-98th percentile")
        clip = (f"\ncolours clipped to [{norm.vmin:.3g}, {norm.vmax:.3g}] ({where}; arrows); "
                f"full range [{vmin:.3g}, {vmax:.3g}]" if below or above else
                (f"\nfull range [{vmin:.3g}, {vmax:.3g}]" if np.isfinite(vmin) else ""))
        ax.set_title(f"{label} (faces: mean of vertex values; grey: undefined){clip}", fontsize=10)
        with atomic_write(os.fspath(path), "wb") as (fh, _):
            fig.savefig(fh, format="png", dpi=120, bbox_inches="tight")
    finally:
        plt.close(fig)


#: Mesh files at least this large (bytes; about 3 * 10^5 vertices of binary PLY) report progress on stderr.
BIG_MESH_BYTES = 16 << 20


class _Stages:
    """Progress over the command's steps (read, compute, write, plot) for a big mesh file
    (:data:`BIG_MESH_BYTES`): a tqdm bar on a terminal, else a line per step or 10 s and a final line with the
    time (:mod:`curvature._progress`)."""

    def __init__(self, args):
        self.report = None
        try:
            big = os.path.getsize(args.mesh) >= BIG_MESH_BYTES
        except OSError:  # reading it will say why
            big = False
        if big:
            from ._progress import Progress

            steps = 2 + bool(args.out) + bool(args.plot)
            self.report = Progress(steps, f"curvature: {args.mesh}", unit="step").__enter__()

    def step(self) -> None:
        if self.report is not None:
            self.report.update()

    def close(self, ok: bool) -> None:
        report, self.report = self.report, None
        if report is not None:
            report.__exit__(None if ok else RuntimeError, None, None)


def _run(args, parser) -> int:
    stages = _Stages(args)
    try:
        code = _steps(args, parser, stages)
        stages.close(code == 0)
        return code
    finally:
        stages.close(False)  # an exception: no final line (the error is the last word)


def _steps(args, parser, stages) -> int:
    # With --out -, standard output is the CSV: whatever a plugin prints (at import too) goes to stderr instead.
    chatter = (lambda: contextlib.redirect_stdout(sys.stderr)) if args.out == "-" else contextlib.nullcontext
    try:
        with chatter():
            names, recs = _scheme_names(list(DEFAULT_SCHEMES) if args.scheme is None else args.scheme)
            pn, pr = _scheme_names([args.plot_scheme])  # checked even without --plot: a typo is not ignored
        plot_name, plot_rec = (pn[0], pr.get(pn[0])) if args.plot else (None, None)
    except ValueError as exc:
        parser.error(f"argument --scheme/--plot-scheme: {exc}")
    from .writers import RESERVED_KEYS

    clash = sorted(set(names) & set(RESERVED_KEYS))
    if args.out and clash:
        parser.error(f"argument --out: scheme {clash[0]!r} has the name of a column the file already has")
    if args.out and args.out != "-" and os.path.exists(args.out) and os.path.exists(args.mesh) \
            and os.path.samefile(args.out, args.mesh):
        parser.error(f"argument --out: {args.out} is the input mesh; refusing to replace it")
    from .mesh import vertex_curvature
    from .readers import read_mesh
    from .schemes import SchemeError

    report = sys.stderr if args.out == "-" else sys.stdout
    seen: set = set()
    try:
        with chatter(), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                vertices, faces = read_mesh(args.mesh, merge_duplicates=args.merge_duplicates)  # errors name the file
                stages.step()
                wanted = names + ([plot_name] if plot_name and plot_name not in names else [])
                try:
                    values, status = vertex_curvature(
                        vertices, faces, wanted, return_status=True, fix_orientation=args.fix_orientation,
                        n_threads=args.n_threads,
                    )
                except SchemeError:  # a plugin that raises or returns garbage: its one line, exit 2 (README)
                    raise
                except ValueError as exc:  # mesh validation: "faces: face 0 = ..." -> name the file
                    raise ValueError(_named(args.mesh, _cli_message(str(exc)))) from None
            finally:
                _print_warnings(caught, args.mesh, seen)
    except SchemeError as exc:
        print(f"curvature: error: {_named(args.mesh, str(exc))}", file=sys.stderr)
        return EXIT_USAGE
    except ValueError as exc:
        print(f"curvature: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    stages.step()
    shown = {n: values[n] for n in names}
    on_stdout = report is sys.stdout
    with writing_stdout(on_stdout):
        print(f"{args.mesh}: {vertices.shape[0]} vertices, {faces.shape[0]} faces", file=report)
        print(summarize(shown, status), file=report)
        report.flush()
    try:
        with warnings.catch_warnings(record=True) as caught:  # matplotlib's and numpy's too: one line, once
            warnings.simplefilter("always")
            try:
                return _write_outputs(args, vertices, faces, values, shown, status, plot_name, plot_rec, report,
                                      stages)
            finally:
                _print_warnings(caught, args.mesh, seen)
    except (ValueError, OSError) as exc:
        if isinstance(exc, BrokenPipeError):
            raise
        text = f"{exc.filename}: {exc.strerror}" if isinstance(exc, OSError) and exc.filename and exc.strerror else exc
        print(f"curvature: error: {text}", file=sys.stderr)
        return EXIT_ERROR


def _write_outputs(args, vertices, faces, values, shown, status, plot_name, plot_rec, report, stages) -> int:
    """``--out`` and ``--plot`` of :func:`_run` (each a step of `stages`); 0."""
    from .writers import write_vertex_values

    on_stdout = report is sys.stdout
    if args.out:
        with writing_stdout(args.out == "-"):
            write_vertex_values(sys.stdout if args.out == "-" else args.out, vertices, faces, shown, status)
            sys.stdout.flush()
        stages.step()
        if args.out != "-":
            with writing_stdout(on_stdout):
                print(f"wrote {args.out}", file=report)
    if args.plot:
        plot_mesh_values(args.plot, vertices, faces, values[plot_name], plot_name,
                         signed=_is_signed(plot_name, plot_rec, values[plot_name]))
        stages.step()
        with writing_stdout(on_stdout):
            print(f"wrote {args.plot}", file=report)
    with writing_stdout():
        sys.stdout.flush()
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``curvature`` command; returns the exit status.

    0 on success, 2 for bad arguments (checked before the mesh is read), 1
    for an unreadable / invalid mesh or an output that cannot be written
    (standard output included: "cannot write to standard output: <reason>"), 130
    on Ctrl-C, 141 (quietly) when standard output is closed early.  Every
    error is one line on stderr, never a traceback.
    """
    # `--scheme mymodule:fn` finds mymodule.py in the working folder, as `python -m` would
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
    parser = _parser()
    try:
        try:
            args = parser.parse_args(_bare_merge_flag(sys.argv[1:] if argv is None else argv))
        except SystemExit as exc:  # argparse already printed its message (or --help / --version)
            return int(exc.code or 0)
        require_stdout()  # `curvature m.obj 1>&-`: one line now, not an AttributeError after the work
        try:
            return _run(args, parser)
        except SystemExit as exc:  # parser.error() in _run
            return int(exc.code or 0)
    except KeyboardInterrupt:
        print("curvature: interrupted", file=sys.stderr)
        return EXIT_INTERRUPT
    except BrokenPipeError:
        quiet_stdout()
        return EXIT_PIPE
    except StdoutError as exc:
        quiet_stdout()  # what is still buffered cannot be written either: no second complaint at exit
        print(f"curvature: cannot write to standard output: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except Exception as exc:  # noqa: BLE001 - the last line of defence: one line, never a traceback
        text = " ".join(str(exc).split()) or "no message"
        print(f"curvature: error: {type(exc).__name__}: {text[:500]}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    from ._exit import leaving

    sys.exit(leaving(main()))
