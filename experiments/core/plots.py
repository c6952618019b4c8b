"""Lazy matplotlib (Agg backend) and one way to save a figure."""

from __future__ import annotations

__all__ = ["mpl", "save_figure"]


def mpl():
    """matplotlib.pyplot with the Agg backend (imported lazily)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, *, tight_layout: bool | dict = True, dpi: float | None = 120, **savefig) -> None:
    """``fig.tight_layout()`` (False: skip; a dict: its arguments), ``fig.savefig(path, dpi=dpi, **savefig)``
    (``dpi=None``: matplotlib's ``savefig.dpi``), then close `fig`."""
    if tight_layout is not False:
        fig.tight_layout(**(tight_layout if isinstance(tight_layout, dict) else {}))
    if dpi is not None:
        savefig["dpi"] = dpi
    fig.savefig(path, **savefig)
    mpl().close(fig)
