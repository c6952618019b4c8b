"""Whole-mesh benchmark: the default schemes in one ``vertex_curvature`` call vs libigl.

On a random sphere triangulation (``curvature.generate.random_sphere``, default
10^6 vertices) it times, in the same process and interleaved (best of
``--repeat``):

* ours: ``vertex_curvature(V, F, DEFAULT_SCHEMES)`` (curvature.schemes)
  (validation, orientation check, one-ring building and all schemes), with
  the default threads (``min(2, cpu_count)``) and, for reference, with
  ``n_threads=1`` (libigl's functions are single-threaded);
* libigl: ``igl.gaussian_curvature`` + ``igl.massmatrix(VORONOI)`` +
  ``igl.cotmatrix`` with the mean curvature ``|L V| / (2 mass)`` and the
  pointwise Gaussian curvature ``K / mass``: three quantities.

It prints the times, the ratio ours/libigl (default threads; must be <= 1.0; goal 0.5),
the peak memory traced by ``tracemalloc`` during one extra call of ours
(numpy allocations), the process's peak RSS, and a consistency check
(G4_mixed against libigl's ``K / mass``).

Usage: ``python -m bench.bench_mesh [--n N] [--repeat R] [--seed S]``; run by
``make bench`` through ``bench/run_bench.py``.  Returns 1 if the ratio
exceeds 1.0 on a mesh of at least 10^5 vertices.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc

import numpy as np

from curvature.schemes import DEFAULT_SCHEMES

DEFAULTS = list(DEFAULT_SCHEMES)  # what the command evaluates by default: the paper's schemes, G4_mixed and H1_signed


def _libigl(igl, v, f):
    k = igl.gaussian_curvature(v, f)
    mass = igl.massmatrix(v, f, igl.MASSMATRIX_TYPE_VORONOI).diagonal()
    lap = igl.cotmatrix(v, f)
    h = np.linalg.norm(lap @ v, axis=1) / (2.0 * mass)
    return k / mass, h


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench_mesh", description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1_000_000, help="vertices of the random sphere (default 10^6)")
    p.add_argument("--repeat", type=int, default=3, help="timed runs of each side, best taken (default 3)")
    p.add_argument("--seed", type=int, default=2024)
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
    t_ours, t_igl, t_rings = min(ours_t), min(igl_t), min(rings_t)
    ratio = t_ours / t_igl

    tracemalloc.start()
    vertex_curvature(v, f, DEFAULTS)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux

    dk = np.nanmax(np.abs(ours["G4_mixed"] - k_igl))  # values ~1 (unit sphere)
    print(f"ours   vertex_curvature, {len(DEFAULTS)} schemes ({' '.join(DEFAULTS)}): {t_ours:7.3f} s wall, "
          f"{min(ours_c):.3f} s CPU (one-ring building alone ~{t_rings:.3f} s wall); "
          f"n_threads=1: {min(one_t):.3f} s wall (ratio {min(one_t) / t_igl:.2f})")
    print(f"libigl gaussian_curvature + massmatrix(VORONOI) + cotmatrix |LV|/2M: {t_igl:7.3f} s wall, "
          f"{min(igl_c):.3f} s CPU")
    print(f"ratio ours/libigl (wall): {ratio:.2f}  (must be <= 1.0, goal 0.5); CPU-time ratio "
          f"{min(ours_c) / min(igl_c):.2f}; best of {len(ours_t)} interleaved runs")
    print(f"peak memory: ours {peak / 2**20:.0f} MiB traced (tracemalloc, one call); "
          f"process peak RSS {rss:.0f} MiB")
    print(f"check: max |G4_mixed - K_igl/M_igl| = {dk:.1e} (exact curvature 1)")
    if ratio > 1.0:
        if v.shape[0] < 100_000:
            print("note: ratio > 1 at this small size (fixed per-call overheads dominate); enforced from 10^5 vertices")
            return 0
        print("FAIL: vertex_curvature is slower than libigl")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
