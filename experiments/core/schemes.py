"""Scheme lists of the studies (counterexample, theorem41, cubic, surfaces, noise, valence3, twomesh).

Every study takes its schemes from its config's ``schemes:`` key (or the
``--schemes`` override): built-in names, registered names or
``package.module:function`` (:func:`curvature.get_scheme`), ring- or
mesh-level.  This module holds what the studies share about them:

* :func:`schemes_check`, the config check (one line naming the scheme);
* :func:`study_schemes`, the records in config order;
* :func:`exact_truths`, each scheme's truth from exact ``K`` and signed ``H``
  (:meth:`curvature.Scheme.truth`; ``H`` in the library sign convention);
* :func:`styles`, each scheme's fixed colour and marker (:mod:`experiments.core.style`);
* :func:`default_schemes` (every registered pointwise scheme, the peers included) and
  :func:`peer_schemes_check`, the ``schemes:`` check of the studies that default to it (leaderboard, meshers);
* :func:`import_object`, the ``package.module:function`` import of a factory.

The workers of :func:`experiments.core.runner.run_tasks` get the config's *strings*
(a worker process imports a plugin's module itself) and key their results by
the registered names (:func:`spec_names`).
"""

from __future__ import annotations

import curvature

__all__ = ["schemes_check", "study_schemes", "spec_names", "exact_truths", "styles", "listed", "register_peers",
           "default_schemes", "peer_schemes_check", "import_object"]


def study_schemes(names, estimates=("K", "H", "k_min", "k_max")) -> list:
    """Registry records of a study's ``schemes:``, in order.

    Parameters
    ----------
    names : list of str
        Built-in or registered names, or ``package.module:function``.
    estimates : tuple of str
        What a scheme of this study may estimate.

    Returns
    -------
    list of curvature.Scheme

    Raises
    ------
    curvature.SchemeError
        One line naming the scheme: unknown or unimportable, an auxiliary
        quantity, an estimate the study cannot compare with, or two entries
        naming the same registered scheme.
    """
    recs, seen = [], {}
    for s in names:
        rec = curvature.get_scheme(s)
        if rec.estimates is None:
            raise curvature.SchemeError(
                f"{rec.where}: an auxiliary quantity (estimates nothing), so it has no error here; "
                "use a scheme that estimates " + ", ".join(estimates))
        if rec.estimates not in estimates:
            raise curvature.SchemeError(f"{rec.where}: estimates {rec.estimates}, which this study does not compare "
                                        f"(it compares {', '.join(estimates)})")
        if rec.name in seen:
            raise curvature.SchemeError(f"{rec.where}: listed twice (as {seen[rec.name]!r} and {s!r})")
        seen[rec.name] = s
        recs.append(rec)
    return recs


def schemes_check(estimates=("K", "H", "k_min", "k_max")):
    """A check of ``schemes:`` (:data:`experiments.core.config.Schemes`): None, or the one-line problem."""

    def check(names):
        if not names:
            return "must not be empty"
        try:
            study_schemes(names, estimates)
        except ValueError as exc:  # SchemeError
            return " ".join(str(exc).split())
        return None

    return check


def spec_names(specs) -> list:
    """The registered names of the config strings `specs` (imports plugin modules), in order."""
    return [curvature.get_scheme(s).name for s in specs]


def exact_truths(specs, exact: dict) -> dict:
    """Each scheme's truth: registered name -> :meth:`curvature.Scheme.truth` of `exact`.

    Parameters
    ----------
    specs : list of str
        Config strings (or names) of the schemes.
    exact : dict
        ``"K"`` and ``"H"`` (signed, library convention: positive where the
        surface bends away from the ring's oriented normal), each (M,).

    Returns
    -------
    dict of str to (M,) float ndarray
    """
    return {rec.name: rec.truth(exact) for rec in (curvature.get_scheme(s) for s in specs)}


def styles(names) -> dict:
    """Each scheme's fixed style (:func:`experiments.core.style.scheme_style`, derived from the registry):
    name -> ``{"color", "marker", "linestyle"}``, the same whatever else `names` holds."""
    from .style import scheme_style

    return {s: scheme_style(s) for s in names}


def listed(wanted, names) -> list:
    """The entries of `wanted` that are among `names`, in the order of `wanted`."""
    names = set(names)
    return [s for s in wanted if s in names]


def register_peers() -> None:
    """Register the peer adapters (:mod:`curvature.peers` registers them on import; the ``curvature.schemes`` entry
    points import it too).  Idempotent, and again after a registry was emptied of them (the module then imported
    already: it is reloaded, which the registry accepts as the same definitions)."""
    import importlib

    import curvature.peers as peers

    if not set(peers.PEERS) <= set(curvature.list_schemes(estimates=...)):
        importlib.reload(peers)


def default_schemes() -> list[str]:
    """Every registered pointwise scheme: the built-ins, then the peers (and whatever else is registered)."""
    register_peers()
    return [s for s in curvature.list_schemes() if curvature.get_scheme(s).estimates is not None]


def peer_schemes_check(names):
    """:func:`schemes_check` with the peers registered first: None, or the one-line problem."""
    register_peers()
    return schemes_check()(names)


def import_object(spec: str, what: str = "factory"):
    """The callable named by ``package.module:function`` (`what` names it in the message).

    The library resolves scheme specs itself (``curvature.schemes``, private, registering what it imports); this
    is the harness's one import walk for everything else (the leaderboard's tuning factories).

    Raises
    ------
    ValueError
        One line: not ``package.module:function``, not importable, or not callable.
    """
    import importlib

    mod, _, attr = spec.partition(":")
    if not mod or not attr:
        raise ValueError(f"{what} {spec!r}: expected package.module:function")
    try:
        obj = importlib.import_module(mod)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"{what} {spec!r}: cannot import it ({type(exc).__name__}: {exc})") from None
    if not callable(obj):
        raise ValueError(f"{what} {spec!r}: not callable")
    return obj
