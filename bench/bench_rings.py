"""Throughput of :func:`curvature.ring_curvature`: every curvature scheme at once.

``python -m bench.bench_rings [--rings 1000000] [--repeats 5] [--seed 0]``

Evaluates G1 G2 G3 G4 G4_mixed G5 H1 k_min k_max together on ``--rings``
random valence-6 rings (seeded), best of ``--repeats`` wall-clock runs, once
with ``n_threads=1`` and once with the default thread count, and prints
rings/second.  The target is >= 5e6 rings/s (default threads; issue 24); ``--strict``
makes a miss a non-zero exit status (timings are noisy on a shared machine, so
by default the run only reports).
"""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import sys
import time

import numpy as np

from curvature import SCHEMES, get_scheme, ring_curvature

NAMES = [s for s in SCHEMES if get_scheme(s).estimates is not None]  # every built-in pointwise scheme
TARGET = 5e6


def random_rings(m: int, n: int = 6, seed: int = 0) -> np.ndarray:
    """``(m, n, 3)`` star-shaped rings: jittered angles, radii in [0.5, 1.5], heights ~ N(0, 0.2^2)."""
    rng = np.random.default_rng(seed)
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.3, 0.3, (m, n))) / n
    r = rng.uniform(0.5, 1.5, (m, n))
    return np.stack([r * np.cos(t), r * np.sin(t), rng.normal(0.0, 0.2, (m, n))], axis=-1)


def best_time(rings: np.ndarray, n_threads: int | None, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        ring_curvature(rings, NAMES, n_threads=n_threads)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.bench_rings", description=__doc__.split("\n")[0])
    parser.add_argument("--rings", type=int, default=1_000_000, help="number of rings (default 1e6)")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs; the best is reported (default 5)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random rings (default 0)")
    parser.add_argument("--strict", action="store_true", help=f"exit 1 if below {TARGET:.0e} rings/s")
    args, _ = parser.parse_known_args(argv)  # bench.run_bench passes one argv to every module

    rings = random_rings(args.rings, 6, args.seed)
    ring_curvature(rings[:10_000], NAMES)  # warm-up
    cmd = "python -m bench.bench_rings " + shlex.join(
        [f"--rings={args.rings}", f"--repeats={args.repeats}", f"--seed={args.seed}"]
    )
    print(f"command: {cmd}")
    print(
        f"schemes: {' '.join(NAMES)}; valence 6; numpy {np.__version__}; python {platform.python_version()}; "
        f"cpu_count {os.cpu_count()}"
    )
    rate = {}
    for label, n_threads in (("n_threads=1", 1), ("n_threads=default", None)):
        t = best_time(rings, n_threads, args.repeats)
        rate[label] = args.rings / t
        print(f"{label:18s} best of {args.repeats}: {t:.3f} s  ->  {rate[label]:.3e} rings/s", flush=True)
    ok = rate["n_threads=default"] >= TARGET
    load = "load average {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())
    print(f"target >= {TARGET:.1e} rings/s (default threads): {'met' if ok else 'MISSED'}  ({load})")
    return 0 if ok or not args.strict else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
