"""The experiment harness: one protocol, laid out by role.

    configs/<name>.yaml --load_config(Config)--> config dict --compute(config)--> Outcome --write_outcome--> results/<name>/

* ``core/``: what every experiment shares: ``config`` (pydantic models and shared field types; the file
  itself in ``yamlfile``), ``runner`` (seeded parallel tasks, atomic output folders, provenance),
  ``outcome`` (:class:`~experiments.core.outcome.Outcome`, ``write_outcome``, the command line ``cli``),
  ``sweep`` (the regular-vertex sweep), ``fitting`` (power-law fits, the one convergence verdict),
  ``report``, ``plots``, ``patches``, ``schemes``, ``meshes``;
* ``paper/``: the paper's tables (``table1``, ``table2`` and their theory/report/plot modules);
* ``studies/``: the experiments beyond the paper (``counterexample``, ``theorem41``, ``cubic``, ...).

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

# --- the old flat layout's module names -------------------------------------------------------
# ``experiments.runner``, ``python -m experiments.table1``, ... keep working: each old name is an
# alias of the module's new place (the same module object, so module state is not duplicated).
_MOVED = {
    "config": "core._legacy_schema", "runner": "core.runner", "analysis": "core.fitting", "_schemes": "core.schemes",
    "sweep": "core.sweep", "_meshgen": "core.meshes", "readme": "tools.readme",
    **{k: f"paper.{k}" for k in ("table1", "table1_theory", "table2", "table2_report", "table2_plots")},
    **{k: f"studies.{k}" for k in ("counterexample", "theorem41", "cubic", "surfaces", "noise", "valence3",
                                   "twomesh", "leaderboard")},
}
#: ``experiments._common`` was split into these modules.
_COMMON = ("core.outcome", "core.patches", "core.fitting", "core.report", "core.plots")


class _OldNames:
    """Meta-path finder mapping ``experiments.<old name>`` to its new module."""

    @staticmethod
    def _target(old: str) -> str:
        new = _MOVED[old]
        return new if new.startswith("tools.") else f"{__name__}.{new}"

    def find_spec(self, fullname, path=None, target=None):
        import importlib.machinery
        import importlib.util

        pkg, _, old = fullname.rpartition(".")
        if pkg != __name__ or (old not in _MOVED and old != "_common"):
            return None
        if old in _MOVED and _sys.argv[:1] == ["-m"]:  # runpy finding the module to run: the real one
            real = importlib.util.find_spec(self._target(old))
            real.loader = _RunAs(real.loader, real.name)
            return real
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec):
        import importlib
        import types

        old = spec.name.rpartition(".")[2]
        if old in _MOVED:
            module = importlib.import_module(self._target(old))
            spec.loader_state = module.__spec__  # module_from_spec replaces __spec__; exec_module puts it back
            return module
        shim = types.ModuleType(spec.name, "The pieces of the old experiments._common (aliases).")
        for m in _COMMON:
            mod = importlib.import_module(f"{__name__}.{m}")
            shim.__dict__.update({k: getattr(mod, k) for k in getattr(mod, "__all__", ())})
        return shim

    def exec_module(self, module):
        if module.__spec__.loader_state is not None:
            module.__spec__ = module.__spec__.loader_state


class _RunAs:
    """Loader for ``python -m experiments.<old name>``: runpy asks for the old name's code."""

    def __init__(self, loader, name):
        self.loader, self.name = loader, name

    def get_code(self, fullname):
        return self.loader.get_code(self.name)

    def __getattr__(self, attr):
        return getattr(self.loader, attr)


if not any(isinstance(f, _OldNames) for f in _sys.meta_path):
    _sys.meta_path.insert(0, _OldNames())  # before the editable-install finder, which knows the old files
