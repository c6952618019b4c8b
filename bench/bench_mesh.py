"""Whole-mesh benchmark: the default schemes in one ``vertex_curvature`` call vs libigl.

On a random sphere triangulation (``curvature.generate.random_sphere``, default
10^6 vertices) it times, in the same process and interleaved (best of
``--repeat``, default 5):

* ours: ``vertex_curvature(V, F, DEFAULT_SCHEMES)`` (curvature.schemes)
  (validation, orientation check, one-ring building and all schemes), with
  the default threads (``min(2, cpu_count)``) and with ``n_threads=1``
  (libigl's functions are single-threaded);
* libigl: ``igl.gaussian_curvature`` + ``igl.massmatrix(VORONOI)`` +
  ``igl.cotmatrix`` with the mean curvature ``|L V| / (2 mass)`` and the
  pointwise Gaussian curvature ``K / mass``: three quantities.

It prints the times, the ratios ours/libigl against their targets (issue 24:
at most :data:`TARGET_RATIO` with the default threads, :data:`TARGET_RATIO_1`
with one thread), the peak memory traced by ``tracemalloc`` during one extra
call of ours (numpy allocations; target :data:`TARGET_TRACED_MIB`), the
process's peak RSS, a consistency check (G4_mixed against libigl's
``K / mass``), which path ran (``compiled (numba)`` from
:data:`curvature._jit.MIN_SIZE` vertices if numba is installed, else ``numpy``), the first call's time in a fresh
process (compiling with an empty numba cache, then with the cache; the timed runs above exclude it) with that
process's peak RSS, and the linear cost: the time per 10^6 vertices of our call at
10^5, 10^6 and 4·10^6 vertices (``--n`` / 10, ``--n`` and the ``--n`` sphere
subdivided once, see :func:`subdivide`), with the peak RSS of a fresh process making that call
(target :data:`TARGET_RSS_MIB`).  The machine's load average is printed with
the figures: on a shared machine only the ratios of one run mean much.

Usage: ``python -m bench.bench_mesh [--n N] [--repeat R] [--seed S] [--no-linear]``;
run by ``make bench`` through ``bench/run_bench.py``.  Returns 1 if the ratio
exceeds 1.0 on a mesh of at least 10^5 vertices (the targets are reported, not
enforced: timings of a shared machine are too noisy for that).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np

from curvature.schemes import DEFAULT_SCHEMES

DEFAULTS = list(DEFAULT_SCHEMES)  # what the command evaluates by default: the paper's schemes, G4_mixed and H1_signed
TARGET_RATIO = 0.15  # ours / libigl, default threads
TARGET_RATIO_1 = 0.25  # ours / libigl, n_threads=1
TARGET_TRACED_MIB = 150.0
TARGET_RSS_MIB = 1024.0  # peak RSS of a process making our call at 4e6 vertices


def _libigl(igl, v, f):
    k = igl.gaussian_curvature(v, f)
    mass = igl.massmatrix(v, f, igl.MASSMATRIX_TYPE_VORONOI).diagonal()
    lap = igl.cotmatrix(v, f)
    h = np.linalg.norm(lap @ v, axis=1) / (2.0 * mass)
    return k / mass, h


def subdivide(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One midpoint subdivision of a unit-sphere mesh, the new vertices projected onto the sphere.

    Parameters
    ----------
    v : (V, 3) float ndarray
    f : (F, 3) int ndarray
        Consistently oriented triangles.

    Returns
    -------
    v : (V + E, 3) float64 ndarray
        The old vertices, then one per edge (its midpoint, normalised).
    f : (4 F, 3) int64 ndarray
        Each face ``(a, b, c)`` split into ``(a, ab, ca)``, ``(ab, b, bc)``,
        ``(ca, bc, c)``, ``(ab, bc, ca)``: the same orientation.
    """
    n = v.shape[0]
    a, b = f, np.roll(f, -1, axis=1)  # half-edge k of face i: f[i, k] -> f[i, k + 1]
    keys, edge = np.unique((np.minimum(a, b) * n + np.maximum(a, b)).ravel(), return_inverse=True)
    mid = v[keys // n] + v[keys % n]
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    m = (edge.reshape(f.shape) + n).astype(np.int64)  # m[:, 0] = ab, m[:, 1] = bc, m[:, 2] = ca
    f = f.astype(np.int64)
    out = np.concatenate([
        np.stack([f[:, 0], m[:, 0], m[:, 2]], axis=1),
        np.stack([m[:, 0], f[:, 1], m[:, 1]], axis=1),
        np.stack([m[:, 2], m[:, 1], f[:, 2]], axis=1),
        m,
    ])
    return np.concatenate([v, mid]), out


_CHILD = """
import sys
import time
import numpy as np
from curvature._topology import _compiled
from curvature.mesh import vertex_curvature


def hwm():  # peak RSS of this process image, KiB (ru_maxrss would include the parent's, kept across exec)
    with open("/proc/self/status") as fh:
        return next(int(line.split()[1]) for line in fh if line.startswith("VmHWM:"))


d = np.load(sys.argv[1])
v, f = d["v"], d["f"]
base = hwm()
t0 = time.perf_counter()
vertex_curvature(v, f, sys.argv[2].split())
t1 = time.perf_counter()
peak = hwm()
vertex_curvature(v, f, sys.argv[2].split())
print(base, peak, t1 - t0, time.perf_counter() - t1, int(_compiled(v.shape[0])))
"""


def _child(v: np.ndarray, f: np.ndarray, cold_cache: bool = False) -> tuple[float, float, float, float, bool]:
    """A fresh process with the mesh loaded making our call twice on ``(v, f)``.

    Returns its peak RSS (MiB) before and after the first call, the first and second calls' times (s), and
    whether the compiled path ran.  With `cold_cache`, numba's cache is an empty folder, so that the first call
    compiles the compiled path's functions.
    """
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "mesh.npz")
        np.savez(path, v=v, f=f)
        if cold_cache:
            env["NUMBA_CACHE_DIR"] = os.path.join(tmp, "numba-cache")
        out = subprocess.run([sys.executable, "-c", _CHILD, path, " ".join(DEFAULTS)], capture_output=True,
                             text=True, check=True, env=env)
    base, peak, first, second, compiled = out.stdout.split()
    return int(base) / 1024.0, int(peak) / 1024.0, float(first), float(second), compiled == "1"


def _path(n_vertices: int) -> str:
    from curvature._topology import _compiled

    return "compiled (numba)" if _compiled(n_vertices) else "numpy"


def _best(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _load() -> str:
    return "load average {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def _verdict(ok: bool) -> str:
    return "met" if ok else "MISSED"


def linear_cost(v: np.ndarray, f: np.ndarray, seed: int, repeat: int) -> None:
    """Print the time per 10^6 vertices at N / 10, N (`v`, `f`) and 4 N vertices, and the RSS at 4 N.

    With the default ``N = 10^6``: 10^5, 10^6 and 4·10^6 vertices (the last `v`, `f` subdivided once).
    """
    from curvature.generate import random_sphere
    from curvature.mesh import vertex_curvature

    small = random_sphere(max(4, v.shape[0] // 10), seed)
    big = subdivide(v, f)
    parts = []
    for vv, ff in (small, (v, f), big):
        t = _best(lambda: vertex_curvature(vv, ff, DEFAULTS), repeat)  # noqa: B023 - called at once
        parts.append(f"{vv.shape[0]:.1e} vertices {t / vv.shape[0] * 1e6:.3f} s ({_path(vv.shape[0])})")
    print(f"linear cost (default threads, best of {repeat}), time per 10^6 vertices: " + "; ".join(parts)
          + f"  ({_load()})")
    if v.shape[0] < 100_000:  # a fresh interpreter costs more than such a call: not worth it
        print("peak RSS of a fresh process: measured from --n 100000 on")
        return
    base, peak, _, _, _ = _child(*big)
    print(f"peak RSS (VmHWM) of a fresh process calling ours at {big[0].shape[0]:.1e} vertices: {peak:.0f} MiB "
          f"({base:.0f} MiB with the mesh loaded, before the call; target < {TARGET_RSS_MIB:.0f} MiB: "
          f"{_verdict(peak < TARGET_RSS_MIB)})")


def first_calls(v: np.ndarray, f: np.ndarray) -> None:
    """Print the first call's time in a fresh process (compiling, then with the cache) and its peak RSS."""
    if not _path(v.shape[0]).startswith("compiled"):
        base, peak, first, second, _ = _child(v, f)
        print(f"fresh process, numpy path: first call {first:.3f} s, second {second:.3f} s; peak RSS {peak:.0f} MiB "
              f"({base:.0f} MiB before the call)")
        return
    _, _, cold, _, _ = _child(v, f, cold_cache=True)
    base, peak, warm, second, _ = _child(v, f)
    print(f"fresh process, compiled path: first call {cold:.3f} s compiling (empty numba cache; ~{cold - second:.1f} s "
          f"of compilation, which make install does beforehand: python -m curvature._jit_warm), {warm:.3f} s with "
          f"the cache, {second:.3f} s for the second call "
          f"(the timings above exclude the first call); peak RSS {peak:.0f} MiB ({base:.0f} MiB before the call: "
          f"the compiled path's arrays are allocated by numpy, so tracemalloc sees them)")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_mesh", description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1_000_000, help="vertices of the random sphere (default 10^6)")
    p.add_argument("--repeat", type=int, default=5, help="timed runs of each side, best taken (default 5)")
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--no-linear", action="store_true", help="skip the linear-cost runs (N/10 and 4N vertices)")
    args, _ = p.parse_known_args(argv)  # run_bench passes one argv to every bench module

    try:
        import igl
    except ImportError:
        print("bench_mesh: libigl (import igl) is not installed; skipped")
        return 0
    from curvature.generate import random_sphere
    from curvature.mesh import one_rings, vertex_curvature

    t0 = time.perf_counter()
    v, f = random_sphere(args.n, args.seed)
    print(f"random sphere: {v.shape[0]} vertices, {f.shape[0]} faces (generated in {time.perf_counter() - t0:.1f} s)")
    f = np.ascontiguousarray(f, dtype=np.int64)

    ours_t, igl_t, rings_t, ours_c, igl_c, one_t = [], [], [], [], [], []
    for _ in range(max(1, args.repeat)):
        t0, c0 = time.perf_counter(), time.process_time()
        ours = vertex_curvature(v, f, DEFAULTS)
        ours_t.append(time.perf_counter() - t0)
        ours_c.append(time.process_time() - c0)
        t0 = time.perf_counter()
        vertex_curvature(v, f, DEFAULTS, n_threads=1)
        one_t.append(time.perf_counter() - t0)
        t0, c0 = time.perf_counter(), time.process_time()
        k_igl, h_igl = _libigl(igl, v, f)
        igl_t.append(time.perf_counter() - t0)
        igl_c.append(time.process_time() - c0)
        t0 = time.perf_counter()
        one_rings(v, f)
        rings_t.append(time.perf_counter() - t0)
    t_ours, t_igl, t_rings, t_one = min(ours_t), min(igl_t), min(rings_t), min(one_t)
    ratio, ratio_1 = t_ours / t_igl, t_one / t_igl

    tracemalloc.start()
    vertex_curvature(v, f, DEFAULTS)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux

    dk = np.nanmax(np.abs(ours["G4_mixed"] - k_igl))  # values ~1 (unit sphere)
    print(f"ours   vertex_curvature, {len(DEFAULTS)} schemes ({' '.join(DEFAULTS)}), {_path(v.shape[0])} path: "
          f"{t_ours:7.3f} s wall, "
          f"{min(ours_c):.3f} s CPU (one-ring building alone ~{t_rings:.3f} s wall); "
          f"n_threads=1: {t_one:.3f} s wall")
    print(f"libigl gaussian_curvature + massmatrix(VORONOI) + cotmatrix |LV|/2M: {t_igl:7.3f} s wall, "
          f"{min(igl_c):.3f} s CPU")
    print(f"ratio ours/libigl (wall, best of {len(ours_t)} interleaved runs; {_load()}): "
          f"default threads {ratio:.3f} (target <= {TARGET_RATIO}: {_verdict(ratio <= TARGET_RATIO)}), "
          f"n_threads=1 {ratio_1:.3f} (target <= {TARGET_RATIO_1}: {_verdict(ratio_1 <= TARGET_RATIO_1)}); "
          f"CPU-time ratio {min(ours_c) / min(igl_c):.3f}; must be <= 1.0")
    print(f"peak memory: ours {peak / 2**20:.0f} MiB traced (tracemalloc, one call; target <= "
          f"{TARGET_TRACED_MIB:.0f} MiB: {_verdict(peak / 2**20 <= TARGET_TRACED_MIB)}); "
          f"process peak RSS {rss:.0f} MiB")
    print(f"check: max |G4_mixed - K_igl/M_igl| = {dk:.1e} (exact curvature 1)", flush=True)
    first_calls(v, f)
    if not args.no_linear:
        linear_cost(v, f, args.seed, max(1, min(args.repeat, 3)))
    if ratio > 1.0:
        if v.shape[0] < 100_000:
            print("note: ratio > 1 at this small size (fixed per-call overheads dominate); enforced from 10^5 vertices")
            return 0
        print("FAIL: vertex_curvature is slower than libigl")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
