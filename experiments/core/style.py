"""One fixed colour, marker and line style per scheme, derived from the registry.

Every figure of the harness draws a scheme with :func:`scheme_style`, so a scheme
keeps its look whatever the scheme list of a run (G5 is the same colour in
Table 1's figure, the leaderboard and a user's ``make compare``).

* Built-ins take the colours of a fixed qualitative palette in registration
  order (:func:`curvature.list_schemes` with ``builtin=True``); schemes that the
  paper proves identical (G2, G3, G4) get distinct markers and dash patterns, so
  curves drawn on top of each other stay distinguishable.
* The peers shipped with the library (:mod:`curvature.peers`) take the colours
  of :data:`_OTHER_COLOURS` in their registration order among the peers
  estimating the same quantity, so the peers of one panel (K, H, principal
  curvatures) never share a colour; a dashed line tells them from the built-ins.
* Every other scheme (plugins, tuned variants) gets a colour and marker from a
  hash of its name (CRC-32, stable across runs and machines), and a dashed line.
"""

from __future__ import annotations

import zlib

import curvature

__all__ = ["scheme_style"]

#: Colour-blind-safe qualitative colours (Okabe-Ito, then Tableau's), used for the built-ins in order.
_BUILTIN_COLOURS = (
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
    "#8C564B", "#7F7F7F", "#BCBD22", "#17BECF", "#9467BD", "#F0E442", "#1F77B4", "#FF7F0E", "#2CA02C", "#D62728",
    "#AEC7E8", "#FFBB78", "#98DF8A", "#FF9896",
)
#: Colours for schemes outside the library (peers, plugins): Tableau 20's darker members and others.
_OTHER_COLOURS = (
    "#1F77B4", "#FF7F0E", "#2CA02C", "#D62728", "#9467BD", "#8C564B", "#E377C2", "#7F7F7F", "#BCBD22",
    "#17BECF", "#393B79", "#637939", "#8C6D31", "#843C39", "#7B4173", "#3182BD", "#E6550D", "#31A354",
)
_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "p", "h", "*")
_DASHES = ("-", "--", "-.", ":")


def scheme_style(name: str) -> dict:
    """The matplotlib style of a scheme: ``{"color", "marker", "linestyle"}``.

    Parameters
    ----------
    name : str
        A registered scheme name (a ``package.module:function`` spec is looked
        up first, so it gets its registered name's style).

    Returns
    -------
    dict
        ``color`` (hex string), ``marker`` and ``linestyle``; pass as keyword
        arguments to ``ax.plot``.  The same name always gets the same style.
    """
    try:
        name = curvature.get_scheme(name).name
    except ValueError:  # not registered (e.g. a derived quantity): styled from its name alone
        pass
    builtins = curvature.list_schemes(builtin=True)
    if name in builtins:
        i = builtins.index(name)
        return {"color": _BUILTIN_COLOURS[i % len(_BUILTIN_COLOURS)], "marker": _MARKERS[i % len(_MARKERS)],
                "linestyle": _DASHES[i % len(_DASHES)]}
    peers = _peers_like(name)
    if name in peers and peers.index(name) < len(_OTHER_COLOURS):
        i = peers.index(name)
        return {"color": _OTHER_COLOURS[i], "marker": _MARKERS[i % len(_MARKERS)], "linestyle": "--"}
    h = zlib.crc32(name.encode("utf-8"))
    return {"color": _OTHER_COLOURS[h % len(_OTHER_COLOURS)],
            "marker": _MARKERS[(h // len(_OTHER_COLOURS)) % len(_MARKERS)], "linestyle": "--"}


def _peers_like(name: str) -> tuple[str, ...]:
    """The library's peers (module ``curvature.peers...``) estimating what `name` estimates, in registration order;
    empty if `name` is not registered."""
    try:
        est = curvature.get_scheme(name).estimates
    except ValueError:
        return ()
    return tuple(n for n in curvature.list_schemes(estimates=est, builtin=False)
                 if curvature.get_scheme(n).module.partition(".")[0] == "curvature")
