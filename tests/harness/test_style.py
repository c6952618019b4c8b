"""Figures: one fixed style per scheme, derived from the registry."""

from pathlib import Path

import curvature
from experiments.core.style import scheme_style


def test_style_is_fixed_and_independent_of_other_schemes():
    assert scheme_style("G5") == scheme_style("G5")
    assert scheme_style("G5")["color"] != scheme_style("G2")["color"]
    assert scheme_style("examples.quadric_fit:quadric_K") == scheme_style("quadric_K")


def test_identical_builtins_are_distinguishable():
    styles = [scheme_style(n) for n in ("G2", "G3", "G4")]
    assert len({(s["marker"], s["linestyle"]) for s in styles}) == 3
    assert len({s["color"] for s in styles}) == 3


def test_every_builtin_has_its_own_colour():
    names = curvature.list_schemes(builtin=True)
    colours = [scheme_style(n)["color"] for n in names]
    assert len(set(colours)) == len(colours)


def test_the_library_peers_of_one_quantity_have_distinct_colours():
    """The leaderboard's peers, per quantity (tuned variants registered later by other tests do not shift them)."""
    import yaml

    from experiments.studies.leaderboard import _peers

    _peers()
    listed = yaml.safe_load((Path(__file__).parents[2] / "configs" / "leaderboard.yaml").read_text())["schemes"]
    for est in ("K", "H"):
        names = [n for n in listed if n in curvature.list_schemes(estimates=est, builtin=False)]
        assert len(names) >= 8
        colours = [scheme_style(n)["color"] for n in names]
        assert len(set(colours)) == len(colours), est
