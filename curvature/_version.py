"""The package version: its one source (pyproject.toml reads it, so do the CLI, CITATION.cff's test and the docs)."""

__version__ = "0.2.0"
#: The distribution name on the package index (``pip install discrete-curvature``); the import name is ``curvature``.
DISTRIBUTION = "discrete-curvature"
