"""The scheme registry's implementation: :class:`Scheme`, registration, look-up and the plugin loader.

Its public face is :mod:`curvature.schemes` (which also imports :mod:`curvature.evaluate`, where the built-ins
are registered); everything here is re-exported there.  See that module for the protocol.
"""

from __future__ import annotations

import importlib
import re
import threading
import types
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = [
    "Scheme",
    "SchemeError",
    "register_scheme",
    "scheme",
    "get_scheme",
    "list_schemes",
    "resolve_schemes",
    "ESTIMATES",
    "LEVELS",
    "ENTRY_POINT_GROUP",
    "scheme_spec_problem",
    "register_builtin",
]

#: What a scheme may estimate (None: an auxiliary quantity, never compared with a truth).
ESTIMATES = ("K", "H", "k_min", "k_max", None)
LEVELS = ("ring", "mesh")
ENTRY_POINT_GROUP = "curvature.schemes"
_DEFAULT_POWER = {"K": -2, "H": -1, "k_min": -1, "k_max": -1}
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.+-]*$")
#: ``package.module:function`` (dotted identifiers on both sides).
_SPEC = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$", re.ASCII)


def scheme_spec_problem(text) -> str | None:
    """Why `text` cannot name a scheme (None if it can): a registered-style name or ``package.module:function``.

    Only the syntax is checked (no import), so that a command line can refuse ``G*``, ``a'b`` or ``x;y``
    in one line before any work.
    """
    if not isinstance(text, str) or not (_NAME.match(text) or _SPEC.match(text)):
        return (f"{text!r} is not a scheme name (letters, digits, _ . + -) or package.module:function")
    return None


class SchemeError(ValueError):
    """A scheme that cannot be used: unknown, not importable, badly registered, or misbehaving.

    The message is one line naming the scheme (and its module where known).
    """


@dataclass(frozen=True)
class Scheme:
    """One registered scheme.

    Attributes
    ----------
    name : str
        The registered name; outputs use it.
    func : callable
        ``f(rings) -> (M,)`` (ring level) or ``f(V, F) -> (nV,)`` (mesh level).
    level : {"ring", "mesh"}
    estimates : {"K", "H", "k_min", "k_max"} or None
        What the values approximate; None for auxiliary quantities.
    signed : bool
        For ``"H"``, ``"k_min"``, ``"k_max"``: signed in the library's
        convention (:mod:`curvature.schemes`).  False (the paper's H1 and its
        ``k_min``/``k_max``) means compared with ``|H|`` and the principal
        pair oriented so that ``H >= 0``.  For an auxiliary quantity: False
        where its sign is not what a plot should centre on (the areas, the
        discriminant): the command plots it with a sequential colour map
        unless its values change sign.
    scale_power : int
        ``value(s * ring) = s**scale_power * value(ring)``.
    start_dependent : bool
        The value depends on which neighbour is ``rings[:, 0]`` (G5).
    label, latex, reference : str
        Short human label, LaTeX symbol (math mode, no ``$``), citation.
    slow : bool
        Costly: experiments run it only on small meshes (the leaderboard's
        default ``slow:`` list is every registered scheme with ``slow=True``).
        Informational; the library itself runs it like any other scheme.
    builtin : bool
        One of the library's own schemes.
    default : bool
        Evaluated when no scheme is named (the ``curvature`` command, the
        benchmarks): :data:`DEFAULT_SCHEMES`.  Built-ins only.
    module : str
        Where the function comes from.
    requires : tuple of str
        Import names of the packages the function needs beyond the library
        (a peer's library, e.g. ``("igl",)``); empty for the built-ins.
        Informational: the function itself says what is missing when called.
    """

    name: str
    func: Callable
    level: str = "ring"
    estimates: str | None = "K"
    signed: bool = True
    scale_power: int = -2
    start_dependent: bool = False
    label: str = ""
    latex: str = ""
    reference: str = ""
    slow: bool = False
    builtin: bool = False
    default: bool = False
    module: str = ""
    requires: tuple[str, ...] = ()
    #: Built-ins only: ``kernel(geometry, cache) -> (M,)`` over the shared RingGeometry.
    kernel: Callable | None = field(default=None, repr=False, compare=False)
    #: Built-ins only: RingStatus bits (non-positive denominators) that make this scheme NaN.
    denominators: int = field(default=0, repr=False, compare=False)

    @property
    def where(self) -> str:
        """``"scheme 'name' (module m)"``, the prefix of every message about this scheme."""
        return f"scheme {self.name!r}" + (f" (module {self.module})" if self.module and not self.builtin else "")

    def truth(self, exact) -> np.ndarray:
        """The exact value this scheme is compared with.

        Parameters
        ----------
        exact : mapping of str to (M,) float ndarray
            ``"K"`` and ``"H"`` (signed, library convention, about the ring's or
            mesh's orientation); ``"k_min"``/``"k_max"`` are derived from them
            when absent.

        Returns
        -------
        (M,) float ndarray
            ``K``; ``H`` or ``|H|``; the principal curvatures (signed
            ``k_min <= k_max`` or, unsigned, ``|H| -/+ sqrt(H^2 - K)``).

        Raises
        ------
        SchemeError
            For an auxiliary quantity (``estimates=None``).
        """
        if self.estimates is None:
            raise SchemeError(f"{self.where}: an auxiliary quantity estimates nothing; it has no truth")
        k = np.asarray(exact["K"], dtype=float)
        if self.estimates == "K":
            return k
        h = np.asarray(exact["H"], dtype=float)
        if self.estimates == "H":
            return h if self.signed else np.abs(h)
        if self.signed and self.estimates in exact:
            return np.asarray(exact[self.estimates], dtype=float)
        if not self.signed and "k_min" in exact and "k_max" in exact:  # the pair of |H|: no cancellation in H^2 - K
            lo, hi = (np.asarray(exact[x], dtype=float) for x in ("k_min", "k_max"))
            return np.where(h < 0, -hi, lo) if self.estimates == "k_min" else np.where(h < 0, -lo, hi)
        r = np.sqrt(np.maximum(h * h - k, 0.0))
        c = h if self.signed else np.abs(h)
        return c - r if self.estimates == "k_min" else c + r


_LOCK = threading.RLock()
_REGISTRY: dict[str, Scheme] = {}
_ENTRY_POINTS_LOADED = False


def _clean(func, name, estimates, level, scale_power, signed, start_dependent, label, latex, reference,
           slow=False, requires=()) -> Scheme:
    module = getattr(func, "__module__", "") or ""
    if name is None:
        name = getattr(func, "__name__", None)
    where = f"scheme {name!r}" + (f" (module {module})" if module else "")
    if not callable(func):
        raise SchemeError(f"{where}: {type(func).__name__} is not callable")
    if not isinstance(name, str) or not _NAME.match(name):
        raise SchemeError(f"{where}: a scheme name must be a word (letters, digits, _ . + -), got {name!r}; "
                          "give one with name=...")
    if estimates not in ESTIMATES:
        raise SchemeError(f"{where}: estimates must be one of K, H, k_min, k_max or None, got {estimates!r}")
    if level not in LEVELS:
        raise SchemeError(f"{where}: level must be 'ring' or 'mesh', got {level!r}")
    if scale_power is None:
        if estimates is None:
            raise SchemeError(f"{where}: an auxiliary quantity (estimates=None) needs scale_power=")
        scale_power = _DEFAULT_POWER[estimates]
    if isinstance(scale_power, bool) or not isinstance(scale_power, (int, np.integer)):
        raise SchemeError(f"{where}: scale_power must be an integer, got {scale_power!r}")
    if not isinstance(slow, (bool, np.bool_)):
        raise SchemeError(f"{where}: slow must be True or False, got {slow!r}")
    if isinstance(requires, str) or not all(isinstance(r, str) and r for r in requires):
        raise SchemeError(f"{where}: requires must be a sequence of package import names, got {requires!r}")
    return Scheme(
        name=name, func=func, level=level, estimates=estimates, signed=bool(signed),
        scale_power=int(scale_power), start_dependent=bool(start_dependent),
        label=label or name, latex=latex or r"\mathrm{" + name.replace("_", r"\_") + "}",
        reference=reference or module, module=module, slow=bool(slow), requires=tuple(requires),
    )


def _same_definition(a: Callable, b: Callable) -> bool:
    """The same function, or the same definition executed again (a reloaded module, a re-run cell)."""
    if a is b:
        return True
    return (getattr(a, "__module__", None), getattr(a, "__qualname__", None)) == (
        getattr(b, "__module__", None), getattr(b, "__qualname__", None))


def register_scheme(func, *, name=None, estimates="K", level="ring", scale_power=None, signed=True,
                    start_dependent=False, label=None, latex=None, reference=None, slow=False,
                    requires=()) -> Scheme:
    """Register a curvature scheme so that every function, the CLI and every experiment accept it.

    Parameters
    ----------
    func : callable
        ``level="ring"``: ``f(rings (M, n, 3) float64) -> (M,) float``;
        ``level="mesh"``: ``f(V (nV, 3) float64, F (nF, 3) int64) -> (nV,) float``.
        Values are pointwise (a curvature), unless ``estimates=None``.
    name : str, optional
        Registered name; default ``func.__name__``.  Must not clash with a
        built-in or with another registered function.
    estimates : {"K", "H", "k_min", "k_max"} or None
        What the scheme approximates: the harness compares it with that truth.
    level : {"ring", "mesh"}
    scale_power : int, optional
        ``value(s * ring) = s**p * value``; default -2 for ``"K"``, -1 for the
        others.  Required when ``estimates`` is None.  The library evaluates
        tiny and huge rings rescaled by an exact power of two and scales the
        values back with it, so it must be right (the contract tests check it).
    signed : bool
        For mean/principal curvatures: True (default) for the library's
        convention (positive on an outward-oriented sphere); False for an
        unsigned estimate such as the paper's H1, compared with ``|H|``.
    start_dependent : bool
        The value depends on which neighbour comes first (like G5).
    label, latex, reference : str, optional
        Human label, LaTeX symbol, citation.
    slow : bool
        Costly (e.g. a local fit per vertex): experiments run it only on
        small meshes (:attr:`Scheme.slow`).
    requires : sequence of str
        Import names of the packages `func` needs (:attr:`Scheme.requires`).

    Returns
    -------
    Scheme
        The record (registering the same definition again returns the
        existing record, updated).

    Raises
    ------
    SchemeError
        Bad metadata, or a name that clashes with a built-in or another function.
    """
    rec = _clean(func, name, estimates, level, scale_power, signed, start_dependent, label, latex, reference, slow,
                 requires)
    with _LOCK:
        old = _REGISTRY.get(rec.name)
        if old is not None:
            if old.builtin:
                raise SchemeError(f"{rec.where}: the name clashes with the built-in scheme {rec.name!r}; "
                                  "register it under another name (name=...)")
            if not _same_definition(old.func, func):
                raise SchemeError(f"{rec.where}: the name is already registered for {old.module}."
                                  f"{getattr(old.func, '__qualname__', old.func)}")
        _REGISTRY[rec.name] = rec
    try:
        func.__curvature_scheme__ = rec.name
    except (AttributeError, TypeError):  # builtins, bound methods: looked up by name instead
        pass
    return rec


def scheme(*, name=None, estimates="K", level="ring", scale_power=None, signed=True, start_dependent=False,
           label=None, latex=None, reference=None, slow=False, requires=()):
    """Decorator form of :func:`register_scheme` (same keywords); returns the function unchanged.

    Examples
    --------
    >>> import curvature
    >>> @curvature.scheme(name="G1_copy", estimates="K")
    ... def g1_copy(rings):
    ...     g = curvature.RingGeometry(rings)
    ...     return 3.0 * g.defect / g.area
    >>> curvature.get_scheme("G1_copy").scale_power
    -2
    """

    def wrap(func):
        register_scheme(func, name=name, estimates=estimates, level=level, scale_power=scale_power, signed=signed,
                        start_dependent=start_dependent, label=label, latex=latex, reference=reference, slow=slow,
                        requires=requires)
        return func

    return wrap


def register_builtin(func, *, name, kernel, estimates, signed, scale_power, start_dependent, label, latex, reference,
                     denominators, default) -> Scheme:
    """Register one of the library's own schemes (:data:`curvature.kernels.BUILTINS`; :mod:`curvature.evaluate`
    does it for each row).  `func` is its public ``f(rings)``; the other keywords as on :class:`Scheme`."""
    rec = _clean(func, name, estimates, "ring", scale_power, signed, start_dependent, label, latex, reference)
    rec = Scheme(**{**rec.__dict__, "builtin": True, "module": "curvature", "kernel": kernel,
                    "denominators": int(denominators), "default": bool(default)})
    with _LOCK:
        _REGISTRY[name] = rec
    return rec


def _import(spec: str) -> Scheme:
    mod_name, _, attr = spec.partition(":")
    where = f"scheme {spec!r}"
    if not mod_name or not attr:
        raise SchemeError(f"{where}: expected package.module:function")
    try:
        obj = importlib.import_module(mod_name)
    except SchemeError:
        raise
    except BaseException as exc:  # noqa: BLE001 - a plugin's import may fail in any way; one line
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise SchemeError(f"{where}: cannot import module {mod_name!r} ({type(exc).__name__}: {exc})") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise SchemeError(f"{where}: module {mod_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise SchemeError(f"{where}: {mod_name}.{attr} is a {type(obj).__name__}, not a function")
    registered = getattr(obj, "__curvature_scheme__", None)
    with _LOCK:
        rec = _REGISTRY.get(registered) if registered else None
        if rec is not None and _same_definition(rec.func, obj):
            return rec
    name = getattr(obj, "__name__", None)
    return register_scheme(obj, name=name if isinstance(name, str) and _NAME.match(name) else attr.split(".")[-1])


def _load_entry_points() -> None:
    """Load every entry point of :data:`ENTRY_POINT_GROUP` once: a module (``mypkg.schemes``), whose import registers
    the schemes it decorates, or a function (``mypkg.schemes:fn``), registered under the entry point's name unless
    its import registered it already."""
    global _ENTRY_POINTS_LOADED
    if _ENTRY_POINTS_LOADED:
        return
    _ENTRY_POINTS_LOADED = True
    import warnings
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):  # one by one: a broken one is a warning, the others still load
        where = f"entry point {ep.name!r} ({ep.value}) of group {ENTRY_POINT_GROUP}"
        try:
            obj = ep.load()
            if isinstance(obj, types.ModuleType):  # a module entry point: importing it registered its schemes
                continue
            if not callable(obj):
                raise SchemeError(f"{type(obj).__name__} is not callable")
            if not getattr(obj, "__curvature_scheme__", None):
                register_scheme(obj, name=ep.name)
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - an import may fail in any way (even sys.exit): one line
            text = " ".join(str(exc).split())
            warnings.warn(f"{where}: cannot load, skipped ({type(exc).__name__}: {text:.200})", stacklevel=2)


def get_scheme(name) -> Scheme:
    """The record of a scheme: a registered name, or ``package.module:function``.

    Parameters
    ----------
    name : str or Scheme

    Returns
    -------
    Scheme

    Raises
    ------
    SchemeError
        Unknown name (the message lists the registered ones), a module that
        cannot be imported, a missing or non-callable attribute, or bad
        metadata; one line naming the scheme and its module.
    """
    if isinstance(name, Scheme):
        return name
    if not isinstance(name, str):
        raise SchemeError(f"scheme: expected names (str), got {type(name).__name__} {name!r:.60}; "
                          f"valid names are {', '.join(list_schemes())}")
    with _LOCK:
        rec = _REGISTRY.get(name)
    if rec is not None:
        return rec
    if ":" in name:
        return _import(name)
    _load_entry_points()
    with _LOCK:
        rec = _REGISTRY.get(name)
    if rec is None:
        raise SchemeError(f"scheme: unknown name {name!r}; valid names are {', '.join(list_schemes())}, "
                          "or a function as package.module:function")
    return rec


def resolve_schemes(scheme) -> tuple[list[Scheme], bool]:
    """Records for a name or a sequence of names (duplicates dropped), and whether one name was given.

    Raises
    ------
    SchemeError
        For an empty sequence, a non-string entry or any name :func:`get_scheme` refuses.
    """
    if isinstance(scheme, (str, Scheme)):
        return [get_scheme(scheme)], True
    if isinstance(scheme, (list, tuple, set, frozenset, np.ndarray)):
        names = list(scheme)
        if not names:
            raise SchemeError(f"scheme: got an empty sequence; valid names are {', '.join(list_schemes())}")
        recs = {}
        for s in names:
            rec = get_scheme(s)
            recs.setdefault(rec.name, rec)
        return list(recs.values()), False
    raise SchemeError(f"scheme: expected a name or a sequence of names, got {type(scheme).__name__} {scheme!r:.60}; "
                      f"valid names are {', '.join(list_schemes())}")


def list_schemes(*, estimates=..., level=None, builtin=None) -> tuple[str, ...]:
    """Registered scheme names, in registration order (built-ins first).

    Parameters
    ----------
    estimates : {"K", "H", "k_min", "k_max"} or None, optional
        Keep only schemes estimating that (None: the auxiliary quantities).
    level : {"ring", "mesh"}, optional
    builtin : bool, optional
    """
    with _LOCK:
        recs = list(_REGISTRY.values())
    return tuple(r.name for r in recs
                 if (estimates is ... or r.estimates == estimates)
                 and (level is None or r.level == level)
                 and (builtin is None or r.builtin == builtin))
