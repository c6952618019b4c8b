"""Repository tools that are not experiments (``python -m tools.readme``: splice results into README.md)."""
