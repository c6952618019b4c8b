"""The experiment harness: one protocol, laid out by role.

    configs/<name>.yaml --load_config(Config)--> config dict --compute(config)--> Outcome --write_outcome-->
    results/<name>/

* ``core/``: what every experiment shares: ``config`` (pydantic models and shared field types; the file
  itself in ``yamlfile``), ``runner`` (seeded parallel tasks, atomic output folders, provenance),
  ``outcome`` (:class:`~experiments.core.outcome.Outcome`, ``write_outcome``, the command line ``cli``),
  ``sweep`` (the one regular-vertex sweep), ``fitting`` (power-law fits, the one convergence verdict and
  "exact to rounding"), ``verdict`` (the one verdict of a scheme against the published or reference schemes),
  ``report``, ``plots``, ``patches``, ``schemes`` (the surfaces and their exact curvature are the
  library's :mod:`curvature.generate`);
* ``paper/``: the paper's tables (``table1``, ``table2`` and their theory/report/plot modules);
* ``studies/``: the experiments beyond the paper (``counterexample``, ``theorem41``, ``cubic``, ...) and
  ``compare`` (``make compare``: the scorecard of new schemes).

Every experiment module exposes ``Config`` (its model), ``compute(config) -> Outcome`` and
``main = cli(name, Config, compute)``; run it through make (``make table1``, ``make experiments``) or
``python -m experiments.paper.table1`` / ``python -m experiments.studies.<name>``.  A new experiment
is a module in ``studies/`` with those three names, a ``configs/<name>.yaml`` and a make target; a new
scheme is registered in :mod:`curvature.schemes` (or given as ``package.module:function``).
"""

import sys as _sys

if _sys.argv[:1] == ["-m"]:  # `python -m experiments.<name>`: Ctrl-C while the modules load is one line too
    import os as _os
    import signal as _signal

    def _interrupted_while_loading(signum, frame):
        _os.write(2, b"experiments: interrupted\n")
        _os._exit(130)

    if _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:
        _signal.signal(_signal.SIGINT, _interrupted_while_loading)
