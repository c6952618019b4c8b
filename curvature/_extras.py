"""Optional dependencies: which extra brings what, and the one-line message when one is missing.

The library needs numpy, scipy, meshio and trimesh only.  Features that need more say which extra of the
distribution (:data:`curvature._version.DISTRIBUTION`) to install, in one line and before any work: the
``curvature`` command checks ``--plot`` and ``--out FILE.vtp`` before it reads the mesh.
"""

from __future__ import annotations

import importlib.util

from ._version import DISTRIBUTION

__all__ = ["EXTRA_MODULES", "MissingExtra", "install_hint", "missing_extra", "require_extra"]

#: The modules each extra of pyproject.toml provides that the library imports (import names, not distributions).
EXTRA_MODULES = {
    "plot": ("matplotlib",),
    "vtk": ("pyvista",),
    "peers": ("igl", "pyvista", "pymeshlab"),
    "progress": ("tqdm",),
}


class MissingExtra(ImportError):
    """A feature needs an extra that is not installed; the message is one line naming the extra."""


def install_hint(extra: str) -> str:
    """``pip install 'discrete-curvature[extra]'``."""
    return f"pip install '{DISTRIBUTION}[{extra}]'"


def _absent(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is None
    except (ImportError, ValueError):  # a parent package that cannot be imported, or a broken __spec__
        return True


def missing_extra(extra: str, what: str, modules=None) -> str | None:
    """``None`` if every module of `extra` can be imported (found, not imported), else the one-line message.

    Parameters
    ----------
    extra : str
        A key of :data:`EXTRA_MODULES`.
    what : str
        The feature, e.g. ``"--plot"``; the message starts with it.
    modules : sequence of str, optional
        Only these modules of the extra (default: all of them).
    """
    absent = [m for m in (modules or EXTRA_MODULES[extra]) if _absent(m)]
    if not absent:
        return None
    return f"{what} needs {', '.join(absent)}, from the {extra!r} extra: {install_hint(extra)}"


def require_extra(extra: str, what: str, modules=None) -> None:
    """Raise :class:`MissingExtra` with :func:`missing_extra`'s message if the extra is missing."""
    msg = missing_extra(extra, what, modules)
    if msg:
        raise MissingExtra(msg)
