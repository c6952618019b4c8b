"""Throughput of :func:`curvature.ring_curvature`: every pointwise scheme at once, and each alone, on both paths.

``python -m bench.bench_rings [--rings 1000000] [--repeats 5] [--seed 0] [--no-per-scheme] [--strict]``

Evaluates every built-in pointwise scheme (G1 ... G5_cyclic) on ``--rings`` random valence-6 rings (seeded),
best of ``--repeats`` wall-clock runs, with ``n_threads=1`` and the default thread count, on the compiled path
(numba, :mod:`curvature._jit`; the default for batches of ``curvature._jit.MIN_SIZE`` rings or more) and on the
numpy reference path (``jit_size=0``), and prints rings/second (with the CPU seconds of the best run: the machine
may be shared).  Then each scheme alone, with the default thread count, on both paths (``--no-per-scheme``
skips it).  The target is >= 5e6 rings/s for every scheme (compiled path, default threads; issue 24);
``--strict`` makes a miss a non-zero exit status (timings are noisy on a shared machine, so by default the run
only reports).
"""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import sys
import time

import numpy as np

from curvature import SCHEMES, _jit, get_scheme, ring_curvature

NAMES = [s for s in SCHEMES if get_scheme(s).estimates is not None]  # every built-in pointwise scheme
TARGET = 5e6
#: ``jit_size`` of each path: None is the batch's own size (compiled above MIN_SIZE), 0 keeps numpy.
PATHS = {"compiled": None, "numpy": 0}


def random_rings(m: int, n: int = 6, seed: int = 0) -> np.ndarray:
    """``(m, n, 3)`` star-shaped rings: jittered angles, radii in [0.5, 1.5], heights ~ N(0, 0.2^2)."""
    rng = np.random.default_rng(seed)
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.3, 0.3, (m, n))) / n
    r = rng.uniform(0.5, 1.5, (m, n))
    return np.stack([r * np.cos(t), r * np.sin(t), rng.normal(0.0, 0.2, (m, n))], axis=-1)


def best_time(rings: np.ndarray, names, n_threads: int | None, repeats: int, jit_size: int | None
              ) -> tuple[float, float]:
    """Best wall-clock seconds of `repeats` runs, and the CPU seconds (all threads) of that run."""
    best = (np.inf, np.inf)
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        ring_curvature(rings, names, n_threads=n_threads, jit_size=jit_size)
        best = min(best, (time.perf_counter() - t0, time.process_time() - c0))
    return best


def _load() -> str:
    return "load average {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.bench_rings", description=__doc__.split("\n")[0])
    parser.add_argument("--rings", type=int, default=1_000_000, help="number of rings (default 1e6)")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs; the best is reported (default 5)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random rings (default 0)")
    parser.add_argument("--no-per-scheme", action="store_true", help="skip the table of each scheme alone")
    parser.add_argument("--strict", action="store_true", help=f"exit 1 if a scheme is below {TARGET:.0e} rings/s")
    args, _ = parser.parse_known_args(argv)  # bench.run_bench passes one argv to every module

    rings = random_rings(args.rings, 6, args.seed)
    paths = {p: s for p, s in PATHS.items() if p == "numpy" or _jit.enabled(args.rings)}
    for jit_size in paths.values():  # warm-up (and the compiled path's loading from its cache)
        ring_curvature(rings[:10_000], NAMES, jit_size=args.rings if jit_size is None else jit_size)
    cmd = "python -m bench.bench_rings " + shlex.join(
        [f"--rings={args.rings}", f"--repeats={args.repeats}", f"--seed={args.seed}"]
        + (["--no-per-scheme"] if args.no_per_scheme else []))
    print(f"command: {cmd}")
    print(f"schemes: {' '.join(NAMES)}; valence 6; numpy {np.__version__}; python {platform.python_version()}; "
          f"cpu_count {os.cpu_count()}; {_load()}")
    if "compiled" not in paths:
        print("compiled path: off (numba not installed, CURVATURE_NUMBA=0, or fewer rings than "
              f"curvature._jit.MIN_SIZE = {_jit.MIN_SIZE})")
    rate = {}
    for path, jit_size in paths.items():
        for label, n_threads in (("n_threads=1", 1), ("n_threads=default", None)):
            t, cpu = best_time(rings, NAMES, n_threads, args.repeats, jit_size)
            rate[path, label] = args.rings / t
            print(f"all schemes, {path:8s} {label:18s} best of {args.repeats}: {t:.3f} s (cpu {cpu:.3f} s)  ->  "
                  f"{rate[path, label]:.3e} rings/s", flush=True)
    if "compiled" in paths:
        one = rate["compiled", "n_threads=1"] / rate["numpy", "n_threads=1"]
        print(f"compiled / numpy, all schemes, n_threads=1: {one:.1f}x")
    ok = rate[next(iter(paths)), "n_threads=default"] >= TARGET
    if not args.no_per_scheme:
        per = {}
        print(f"each scheme alone, n_threads=default, best of {args.repeats}: rings/s (wall; cpu seconds)")
        print(f"  {'scheme':14s} " + "  ".join(f"{p:>24s}" for p in paths))
        for name in NAMES:
            cells = []
            for path, jit_size in paths.items():
                t, cpu = best_time(rings, [name], None, args.repeats, jit_size)
                per[name, path] = args.rings / t
                cells.append(f"{per[name, path]:.3e} ({t:.3f}; {cpu:.3f})")
            print(f"  {name:14s} " + "  ".join(f"{c:>24s}" for c in cells), flush=True)
        slowest = min(NAMES, key=lambda s: per[s, next(iter(paths))])
        print(f"slowest scheme ({next(iter(paths))}): {slowest} at {per[slowest, next(iter(paths))]:.3e} rings/s")
        ok = ok and per[slowest, next(iter(paths))] >= TARGET
    print(f"target >= {TARGET:.1e} rings/s for every scheme (default threads): {'met' if ok else 'MISSED'}  "
          f"({_load()})")
    return 0 if ok or not args.strict else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
