"""The modules of curvature/ import each other without a cycle, and importing the package installs nothing.

Every ``import`` and ``from ... import`` of a module is read (ast), at module level and inside functions alike
(a function-level import is still a dependency: it only moves the cycle to run time), except those under
``if TYPE_CHECKING:`` (never executed).  Each is resolved to the curvature module it names (``from . import x``
names the submodule ``x``; ``from .a import b`` names ``a``, or ``a.b`` if that is a module).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import curvature

ROOT = Path(curvature.__file__).resolve().parent


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(name: str, path: Path, known: set) -> set:
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()

    def visit(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                for sub in child.orelse:
                    visit(sub)
                continue
            if isinstance(child, ast.Import):
                found.update(a.name for a in child.names if a.name in known)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.rsplit(".", child.level - 1)[0] if child.level > 1 else package
                    target = f"{base}.{child.module}" if child.module else base
                else:
                    target = child.module or ""
                for a in child.names:
                    if f"{target}.{a.name}" in known:
                        found.add(f"{target}.{a.name}")
                    elif target in known:
                        found.add(target)
            visit(child)

    visit(ast.parse(path.read_text(), str(path)))
    found.discard(name)
    return found


def _graph() -> dict[str, set]:
    mods = _modules()
    return {name: _imports(name, path, set(mods)) for name, path in mods.items()}


def _cycle(graph: dict[str, set]) -> list | None:
    """A cycle of `graph` (a list of module names, first == last), or None."""
    state, stack = {}, []

    def dfs(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(graph[u]):
            if v == "curvature":  # every submodule's import runs the package's __init__: not an edge of the graph
                continue
            if state.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if v not in state:
                c = dfs(v)
                if c:
                    return c
        stack.pop()
        state[u] = 2
        return None

    for u in sorted(graph):
        if u not in state:
            c = dfs(u)
            if c:
                return c
    return None


def test_no_import_cycle_between_the_modules_of_curvature():
    graph = _graph()
    assert {"curvature.schemes", "curvature.evaluate", "curvature.rings", "curvature.peers.libigl"} <= set(graph)
    assert "curvature._registry" in graph["curvature.evaluate"]  # the parser sees relative imports
    assert "curvature.mesh" in graph["curvature.peers.meshlab"]  # ... and function-level ones
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_importing_the_package_is_light_and_installs_no_signal_handler():
    code = ("import signal, sys; sys.argv[0] = '/x/bin/curvature'; import curvature; "
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler, 'numpy' in sys.modules, "
            "curvature.ring_curvature.__module__, curvature.schemes.DEFAULT_SCHEMES[0])")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.stdout.split() == ["True", "False", "curvature.evaluate", "G1"], r.stderr


def test_the_console_script_runs_through_the_entry_module():
    from importlib.metadata import entry_points

    (ep,) = [e for e in entry_points(group="console_scripts") if e.name == "curvature"]
    assert ep.value == "curvature.__main__:main"
    r = subprocess.run([sys.executable, "-m", "curvature", "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith("curvature ") and r.stderr == ""


def test_ctrl_c_while_the_console_script_loads_the_command_is_one_line_and_130():
    # the SIGINT arrives while the command (curvature.cli) imports numpy, after main() installed its handler
    code = ("import builtins, os, signal, sys\n"
            "real = builtins.__import__\n"
            "def spy(name, *a, **k):\n"
            "    if name == 'numpy':\n"
            "        os.kill(os.getpid(), signal.SIGINT)\n"
            "    return real(name, *a, **k)\n"
            "builtins.__import__ = spy\n"
            "from curvature.__main__ import main\n"
            "assert 'numpy' not in sys.modules\n"
            "sys.exit(main(['--version']))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert (r.returncode, r.stderr, r.stdout) == (130, "curvature: interrupted\n", "")
