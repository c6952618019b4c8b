"""Compile the optional numba path once and leave it in numba's on-disk cache: ``python -m curvature._jit_warm``.

Without this, the first call that takes the compiled path (a mesh of at least :data:`curvature._jit.MIN_SIZE`
vertices, or as many rings) compiles every kernel it meets, about 17 s on the 2-core machine of the README's speed
section; every later process loads them from the cache (about 1 s).  ``make install`` runs this module, so a
clone set up by ``make`` never pays the compilation inside a user's call; with pip, run it once after installing
the ``fast`` extra.

It calls the public functions on a small closed mesh and on ring batches in both layouts the library hands the
compiled kernels (C-ordered rings, and the mesh path's corner-major view), with ``CURVATURE_NUMBA=1`` so that the
small sizes take the compiled path: the kernels' argument types do not depend on the size, so these are the
signatures a large call uses.  Prints one line; exits 0 without numba (nothing to compile) and 1 if a compilation
fails.
"""

from __future__ import annotations

import os
import sys
import time


def warm() -> int:
    """Compile every compiled-path kernel the public functions reach; the number of schemes evaluated."""
    from . import SCHEMES, gather_rings, one_rings, ring_curvature, vertex_curvature, vertex_status
    from ._registry import get_scheme
    from .generate import icosphere

    names = [name for name in SCHEMES if get_scheme(name).level == "ring"]
    v, f = icosphere(3)
    before = os.environ.get("CURVATURE_NUMBA")
    os.environ["CURVATURE_NUMBA"] = "1"  # the compiled path at this small size
    try:
        vertex_curvature(v, f, names, return_status=True, return_bound=True)  # the mesh path's corner-major rings
        vertex_status(v, f)
        for vids, ring in one_rings(v, f).values():  # valences 5 and 6: C-ordered ring batches
            ring_curvature(gather_rings(v, vids, ring), names, return_status=True, return_bound=True)
    finally:
        if before is None:
            del os.environ["CURVATURE_NUMBA"]
        else:
            os.environ["CURVATURE_NUMBA"] = before
    return len(names)


def main() -> int:
    from . import _jit

    if not _jit.enabled(_jit.MIN_SIZE):
        print("curvature._jit_warm: numba is not installed (or CURVATURE_NUMBA=0): the numpy path needs no compiling")
        return 0
    t0 = time.perf_counter()
    try:
        n = warm()
    except Exception as exc:  # one line: the compiled path is optional, the numpy path still works
        print(f"curvature._jit_warm: compiling failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    print(f"curvature._jit_warm: compiled path ready for {n} ring-level schemes in {time.perf_counter() - t0:.1f} s "
          "(numba's cache)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
