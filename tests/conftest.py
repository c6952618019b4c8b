"""Shared fixtures."""

from __future__ import annotations

import contextlib
import io
import shutil
import signal
import sys
import textwrap

import pytest
from hypothesis import Phase, settings

# Hypothesis without its explain phase: after a failure it would run every shrinking example under sys.settrace
# (Python 3.11) to say which lines the failure covers.  On the first `make test` of 2026-12-22 a failing property
# test sat 15 minutes in that traced phase inside an xdist worker (py-spy: execute_once, explain on) instead of
# failing; alone the same failure shrinks in under a second.  The minimal failing example is still reported.
settings.register_profile("curvature", phases=[phase for phase in Phase if phase is not Phase.explain])
settings.load_profile("curvature")

# Started in the background (nohup, `cmd &` from a script, some CI runners), this process and every child
# it starts would ignore SIGINT, and the Ctrl-C tests would test nothing. Take Ctrl-C back, as a terminal
# would give it: children then start with the default disposition (Python's KeyboardInterrupt).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

#: Prefix of the hand-written plugin schemes (tests/plugins/handwritten.py): ``PLUGIN + "G1_copy"``.
PLUGIN = "tests.plugins.handwritten:"


@pytest.fixture
def handwritten():
    """The hand-written plugin schemes' prefix; they are unregistered afterwards."""
    yield PLUGIN
    mod = sys.modules.get("tests.plugins.handwritten")
    if mod is not None:
        mod.unregister()


@pytest.fixture
def plugin_dir(tmp_path, monkeypatch):
    """A folder on sys.path; ``write(name, source)`` puts a module there (unloaded and unregistered afterwards)."""
    from curvature import schemes as registry

    monkeypatch.syspath_prepend(str(tmp_path))
    written = []

    def write(name: str, source: str) -> str:
        (tmp_path / f"{name}.py").write_text(textwrap.dedent(source))
        written.append(name)
        return name

    yield write
    for name in written:
        sys.modules.pop(name, None)
        for key in [k for k, r in registry._REGISTRY.items() if r.module == name]:
            del registry._REGISTRY[key]


@pytest.fixture
def run_main(capsys):
    """``run_main(main, *argv) -> (exit status, stdout, stderr)``: an experiment's command line, in this process.

    The same ``main(argv)`` as ``python -m experiments...`` (exceptions become its one line and exit status
    there, not here), without the second of start-up a subprocess costs; the end-to-end runs stay in
    tests/harness/test_make_targets.py and tests/harness/test_harness_safety.py.
    """

    def run(main, *argv):
        capsys.readouterr()
        rc = main([str(a) for a in argv])
        cap = capsys.readouterr()
        return rc, cap.out, cap.err

    return run


@pytest.fixture(scope="session")
def run_quiet():
    """``run_quiet(main, *argv) -> (exit status, stdout, stderr)``: :func:`run_main` for module-scoped fixtures
    (capsys is per test), e.g. one good run whose output several tests read, or copy (``shutil.copytree``)
    as the previous results a refused run must keep."""

    def run(main, *argv):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main([str(a) for a in argv])
        return rc, out.getvalue(), err.getvalue()

    return run


def snapshot(folder) -> dict:
    """``{name: bytes}`` of the files in `folder`: what a refused run must leave as it was."""
    return {p.name: p.read_bytes() for p in folder.iterdir()}


@pytest.fixture
def assert_refused(tmp_path, run_main):
    """``assert_refused(module, previous, text, msg)``: the config `text` (written to ``<tmp>/bad.yaml``) is refused
    by ``module.main`` with exit status 2 and one line ``<module>: error: <bad.yaml>: <msg>...``, and a copy of the
    output folder `previous` (a good run's, given as ``--out``) is left byte for byte as it was."""

    def check(module, previous, text: str, msg: str) -> None:
        out = tmp_path / "res"
        shutil.copytree(previous, out)  # a previous output of the same experiment
        before = snapshot(out)
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        rc, _, err = run_main(module.main, "--config", bad, "--out", out)
        lines = err.splitlines()
        assert rc == 2 and len(lines) == 1 and lines[0].startswith(f"{module.__name__}: error: {bad}: {msg}"), err
        assert snapshot(out) == before

    return check


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist's ``--dist loadgroup`` (``make test``), the tests of one module that share a
    module- or session-scoped fixture run in one worker, so that fixture (a smoke run of every make
    target, a 5000-vertex sphere through every peer) is built once, not once per worker."""
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None or item.get_closest_marker("xdist_group") is not None:  # a module's own group
            continue
        if any(fd.scope in ("module", "session") and fd.baseid.startswith(item.nodeid.split("::")[0])
               for defs in info.name2fixturedefs.values() for fd in defs):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
    # Longest first, so that no long group is the last thing running: the make-target smoke run (every target
    # once), then the other groups (each a costly module fixture), then the single tests.
    items.sort(key=lambda item: (not item.nodeid.startswith("tests/harness/test_make_targets.py"),
                                 item.get_closest_marker("xdist_group") is None))


@pytest.fixture(scope="session")
def smoke_runs(tmp_path_factory):
    """``smoke_runs(target, figures=False) -> Run``: ``make <target>`` on its smoke config (tests/smoke/), run once
    per session in this process and shared by every xdist worker (tests/harness/smokeruns.py); ``.out`` is its output
    folder.  Without `figures` the run renders no figure; ``figures=True`` is a complete run (for tests marked slow).

    Read it, never write into it: a test that changes an output copies it first (``shutil.copytree``)."""
    from tests.harness import smokeruns

    folder = smokeruns.shared_folder(tmp_path_factory)
    return lambda target, figures=False: smokeruns.smoke_run(target, folder, figures)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """Every test and fixture is done: freeze the heap (:func:`gc.freeze`), so that the interpreter's exit does not
    walk it again.  The atexit handlers and the modules' teardown run as always; only reference cycles still alive
    at exit are not collected, which Python does not promise either.  A worker holds every library and fixture of
    its share of the suite, and walking its heap at exit was most of the 1-2 s the session waited for the workers to
    end (docs/architecture.md, "Two tiers")."""
    import gc

    gc.freeze()
