"""The optional compiled path: numba, if installed and enabled, for large batches only.

The numpy code stays the reference; a compiled kernel is an optional speed-up of the same formulas (the ``fast``
extra installs numba).  Nothing here imports numba until :func:`enabled` is asked about a batch of at least
:data:`MIN_SIZE` items, so a small call (the CLI on a 10^4-vertex mesh, say) never pays numba's import or a
compilation.  Compiled functions are cached on disk (``cache=True``), so a later process loads them instead of
compiling them again.

``CURVATURE_NUMBA=0`` in the environment disables the compiled path (the tests use it to run both paths);
``CURVATURE_NUMBA=1`` uses it for every size.
"""

from __future__ import annotations

import os

__all__ = ["enabled", "jit", "MIN_SIZE"]

#: Smallest batch (vertices of a mesh, or rings) for which the compiled path is used by default.
MIN_SIZE = 200_000

_numba = None  # the module once imported; False if it is missing or disabled


def _load():
    global _numba
    if _numba is None:
        if os.environ.get("CURVATURE_NUMBA", "").strip() == "0":
            _numba = False
        else:
            try:
                import numba
            except Exception:  # missing, or broken against this numpy: the numpy path is used
                _numba = False
            else:
                _numba = numba
    return _numba


def enabled(size: int) -> bool:
    """Whether a batch of `size` items (vertices or rings) takes the compiled path.

    True if numba is importable, ``CURVATURE_NUMBA`` is not ``0``, and `size` is at least :data:`MIN_SIZE`
    (or ``CURVATURE_NUMBA=1``).  Below the threshold numba is not even imported.
    """
    flag = os.environ.get("CURVATURE_NUMBA", "").strip()
    if flag == "0":
        return False
    if flag != "1" and size < MIN_SIZE:
        return False
    return bool(_load())


def jit(**options):
    """Decorator: ``numba.njit(cache=True, nogil=True, **options)`` compiled lazily, at the first call.

    The function is compiled only when first called (so importing a module that defines kernels never imports
    numba); callers check :func:`enabled` first.  ``fastmath`` is never set: the compiled kernels must round
    like the numpy reference.
    """
    if "fastmath" in options:
        raise ValueError("curvature._jit.jit: fastmath would change the rounding of the reference formulas")

    def wrap(fn):
        compiled = None

        def call(*args):
            nonlocal compiled
            if compiled is None:
                numba = _load()
                if not numba:
                    raise RuntimeError(f"{fn.__name__}: numba is not available (check curvature._jit.enabled)")
                compiled = numba.njit(cache=True, nogil=True, **options)(fn)
            return compiled(*args)

        call.__name__ = fn.__name__
        call.__qualname__ = fn.__qualname__
        call.__doc__ = fn.__doc__
        call.py_func = fn
        return call

    return wrap
