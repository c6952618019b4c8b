"""The experiment harness: one protocol, laid out by role.

    configs/<name>.yaml --load_config--> Config --compute(config)--> Outcome --write_outcome-->
    results/<name>/

* ``core/``: what every experiment shares: ``config`` (pydantic models and shared field types; the file
  itself, the typed loaders and the one loading convention ``experiment_loader`` in ``yamlfile``), ``runner``
  (seeded parallel tasks, atomic output folders, provenance), ``outcome``
  (:class:`~experiments.core.outcome.Outcome`, ``write_outcome``, the command line ``cli``), ``sweep`` (the one
  regular-vertex sweep), ``random_spheres`` (the one random-sphere protocol of Table 2), ``fitting`` (power-law
  fits, the one convergence verdict and "exact to rounding"), ``verdict`` (the one verdict of a scheme against the
  published or reference schemes), ``report`` (the one set of number formatters), ``plots``, ``patches``,
  ``schemes`` (the surfaces and their exact curvature are the library's :mod:`curvature.generate`);
* ``paper/``: the paper's tables: ``published`` (the one shape and loader of the published tables), ``table1``
  (config, compute) with ``table1_sampling``, ``table1_analysis`` (statistics), ``table1_report`` (rendering),
  ``table1_theory``; ``table2`` (config, trials, compute) with ``table2_analysis`` (statistics),
  ``table2_tails``, ``table2_tables`` (the printed tables), ``table2_report`` (the comparison), ``table2_plots``;
* ``studies/``: the experiments beyond the paper (``counterexample``, ``theorem41``, ``cubic``, ...; the
  leaderboard with ``leaderboard_tasks``, ``leaderboard_tuning``, ``leaderboard_report``; valence3 with
  ``valence3_sphere``, ``valence3_report``; noise with ``noise_sampling``) and ``compare`` (``make compare``: the
  scorecard of new schemes).

Every experiment module exposes ``Config`` (its model, cross-key checks as ``model_validator`` s),
``load_config = experiment_loader(Config[, derive])`` (a path or a mapping -> the checked
``Config`` instance, which ``compute`` receives; its ``model_dump()`` goes to the provenance),
``compute(config) -> Outcome`` and ``main = cli(name, Config, compute)``; run it through make (``make table1``,
``make experiments``) or ``python -m experiments.paper.table1`` / ``python -m experiments.studies.<name>``.  A
new experiment is a module in ``studies/`` with those names, a ``configs/<name>.yaml`` and a make target; a new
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
