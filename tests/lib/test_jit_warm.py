"""``python -m curvature._jit_warm`` (run by ``make install``) leaves every compiled kernel a call reaches in numba's
cache: a later process compiles nothing (issue 24: no first call pays the compilation)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from curvature import _jit_warm

CALL = """
import curvature
from curvature.generate import random_sphere
v, f = random_sphere(3000, 1)
curvature.vertex_curvature(v, f, ["G1", "G2", "G3", "G4", "G4_mixed", "G5", "H1", "H1_signed"])
curvature.vertex_curvature(v, f, "k_min", return_status=True, return_bound=True)
curvature.vertex_status(v, f)
for vids, ring in curvature.one_rings(v, f).values():
    curvature.ring_curvature(curvature.gather_rings(v, vids, ring), "G5")
"""


def test_without_the_compiled_path_there_is_nothing_to_do(monkeypatch, capsys):
    monkeypatch.setenv("CURVATURE_NUMBA", "0")
    assert _jit_warm.main() == 0
    assert "needs no compiling" in capsys.readouterr().out


@pytest.mark.slow
def test_a_later_process_compiles_nothing(tmp_path):
    pytest.importorskip("numba")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("CURVATURE_NUMBA", None)
    warm = subprocess.run([sys.executable, "-m", "curvature._jit_warm"], env=env, capture_output=True, text=True,
                          timeout=600)
    assert warm.returncode == 0 and "compiled path ready" in warm.stdout, warm.stderr
    before = sorted(p.relative_to(tmp_path) for p in (tmp_path / "cache").rglob("*") if p.is_file())
    assert any(p.suffix == ".nbi" for p in before)
    call = subprocess.run([sys.executable, "-c", CALL], env={**env, "CURVATURE_NUMBA": "1"}, capture_output=True,
                          text=True, timeout=600)
    assert call.returncode == 0, call.stderr
    after = sorted(p.relative_to(tmp_path) for p in (tmp_path / "cache").rglob("*") if p.is_file())
    assert after == before, f"compiled again: {sorted(set(after) - set(before))}"
