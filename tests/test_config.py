"""experiments.core.config: strict pydantic models, messages naming file and key."""

from typing import Annotated, Literal

import pytest
from pydantic import Field

from experiments.core.config import (
    MAX_LIST, ConfigError, Fit, Float, Levels, Model, Runner, Schemes, Valences, level_values, load_config, nonempty,
    validate,
)


class Sub(Model):
    k: int = 1


class Demo(Model):
    n: Annotated[int, Field(gt=0)] = 3
    xs: nonempty(Annotated[int, Field(ge=3)]) = [3]
    name: Literal["a", "b"] = "a"
    tol: Float = 1e-3
    sub: Sub = Sub()
    req: str


def test_defaults_filled_and_nested():
    out = validate({"req": "x"}, Demo, "f.yaml")
    assert out == {"n": 3, "xs": [3], "name": "a", "tol": 1e-3, "sub": {"k": 1}, "req": "x"}


def test_strict_int_and_float_accepts_yaml_string(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("req: x\nn: 4\ntol: 1e-4\n")  # YAML 1.1 reads 1e-4 as a string
    out = load_config(p, Demo)
    assert out["n"] == 4 and isinstance(out["n"], int) and out["tol"] == 1e-4
    p.write_text("req: x\nn: 4.0\n")  # strict: no silent float -> int
    with pytest.raises(ConfigError, match=r"c\.yaml: n: .*integer"):
        load_config(p, Demo)


@pytest.mark.parametrize(
    "data, msg",
    [
        ({"req": "x", "zz": 1}, "f.yaml: unknown key zz; valid keys: n, xs, name, tol, sub, req"),
        ({"req": "x", "sub": {"q": 1}}, "f.yaml: unknown key sub.q; valid keys: sub.k"),
        ({}, "f.yaml: req: required key is missing"),
        ({"req": "x", "n": 2.5}, "f.yaml: n: Input should be a valid integer (got 2.5)"),
        ({"req": "x", "n": True}, "f.yaml: n: Input should be a valid integer (got True)"),
        ({"req": "x", "n": 0}, "f.yaml: n: must be > 0 (got 0)"),
        ({"req": "x", "xs": [3, 2]}, "f.yaml: xs[1]: must be >= 3 (got 2)"),
        ({"req": "x", "xs": []}, "f.yaml: xs: must not be empty"),
        ({"req": "x", "xs": [3, "a"]}, "f.yaml: xs[1]: Input should be a valid integer"),
        ({"req": "x", "name": "c"}, "f.yaml: name: Input should be 'a' or 'b' (got 'c')"),
        ({"req": "x", "tol": float("inf")}, "f.yaml: tol: Input should be a finite number"),
        ({"req": "x", "tol": "1e999"}, "f.yaml: tol: Input should be a finite number"),
        ({"req": "x", "tol": "1e-3x"}, "f.yaml: tol: Input should be a valid number"),
        ([1, 2], "f.yaml: top level: expected a mapping, got list"),
    ],
)
def test_errors(data, msg):
    with pytest.raises(ConfigError) as exc:
        validate(data, Demo, "f.yaml")
    assert msg in str(exc.value) and "\n" not in str(exc.value)


class Shared(Runner):
    valences: Valences = [3, 4]
    levels: Levels = Levels()
    fit: Fit = Fit()


@pytest.mark.parametrize(
    "data, msg",
    [
        ({"valences": [3, 4, 3]}, "f.yaml: valences: 3 is listed twice"),
        ({"valences": [2]}, "f.yaml: valences[0]: must be >= 3 (got 2)"),
        ({"valences": [65]}, "f.yaml: valences[0]: must be <= 64 (a bound on run time and memory) (got 65)"),
        ({"levels": {"n_levels": 1}}, "f.yaml: levels.n_levels: must be >= 2 (got 1)"),
        ({"levels": {"ratio": 1.0}}, "f.yaml: levels.ratio: must be < 1 (got 1.0)"),
        ({"levels": {"coarsest": 1e-20, "n_levels": 60, "ratio": 0.1}}, "f.yaml: levels: the finest level"),
        ({"fit": {"n_finest": 1}}, "f.yaml: fit.n_finest: must be >= 2 (got 1)"),
        ({"scheduler": "tcp://x:1"}, "f.yaml: scheduler: only used with backend: dask (backend is 'loky')"),
        ({"backend": "mpi"}, "f.yaml: backend: Input should be 'loky', 'threading', 'sequential' or 'dask'"),
        ({"n_jobs": 0}, "f.yaml: n_jobs: must be > 0 (got 0)"),
    ],
)
def test_shared_field_types(data, msg):
    with pytest.raises(ConfigError) as exc:
        validate(data, Shared, "f.yaml")
    assert msg in str(exc.value)


def test_levels_are_coarsest_times_ratio_powers():
    lv = validate({}, Shared)["levels"]
    assert lv == {"coarsest": 0.125, "n_levels": 8, "ratio": 0.5}
    assert level_values(lv).tolist() == [2.0**-k for k in range(3, 11)]  # exactly the old level lists


def test_schemes_are_checked_by_the_registry():
    class S(Model):
        schemes: Schemes = ["G1"]

    assert validate({"schemes": ["G2", "H1"]}, S)["schemes"] == ["G2", "H1"]
    with pytest.raises(ConfigError, match=r"f\.yaml: schemes: .*'nope'"):
        validate({"schemes": ["G1", "nope"]}, S, "f.yaml")


def test_malformed_yaml_and_missing_file(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("req: [x\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: malformed YAML at line \d+"):
        load_config(p, Demo)
    with pytest.raises(ConfigError, match="config file not found"):
        load_config(tmp_path / "none.yaml", Demo)
    assert issubclass(ConfigError, ValueError)


def test_duplicate_key_is_an_error_naming_key_line_and_file(tmp_path):
    class C(Model):
        seed: int
        M: int

    p = tmp_path / "dup.yaml"
    p.write_text("seed: 1\nM: 3\nseed: 2\n")
    with pytest.raises(ConfigError, match=r"dup\.yaml: key 'seed' is given twice \(line 3"):
        load_config(p, C)


def test_resolve_path_is_relative_to_the_repository(tmp_path, monkeypatch):
    from experiments.core.config import REPO_ROOT, resolve_path

    monkeypatch.chdir(tmp_path)
    assert resolve_path("configs/table1.yaml") == REPO_ROOT / "configs/table1.yaml"
    assert resolve_path("configs/table1.yaml").is_file()
    assert resolve_path(tmp_path / "x.yaml") == tmp_path / "x.yaml"


def test_overrides_apply_to_one_file_and_are_reported(tmp_path):
    from experiments.core.config import config_overrides, overridden

    class C(Model):
        schemes: list[str] = ["G1"]
        m: int = 1

    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text("schemes: [G1]\nm: 2\n")
    b.write_text("schemes: [G1]\n")
    with config_overrides(a, {"schemes": ["G5"]}) as state:
        assert load_config(a, C) == {"schemes": ["G5"], "m": 2} and state["used"]
        assert load_config(b, C)["schemes"] == ["G1"]  # another file: as written
        assert overridden(a) == {"schemes"} and overridden(b) == frozenset()
    assert load_config(a, C)["schemes"] == ["G1"] and overridden(a) == frozenset()
    with config_overrides(a, {"n_jobs": 3}), pytest.raises(ConfigError, match="--n-jobs: this experiment has no 'n_jobs' key"):
        load_config(a, C)


def test_long_lists_are_refused_and_duplicate_checks_are_linear(tmp_path):
    import time

    p = tmp_path / "c.yaml"
    p.write_text("req: x\nxs: [" + ", ".join(["3"] * (MAX_LIST + 1)) + "]\n")
    with pytest.raises(ConfigError, match=f"xs: at most {MAX_LIST} entries"):
        load_config(p, Demo)
    t = time.perf_counter()
    validate({"valences": list(range(3, 65))}, Shared)
    big = list(range(200_000))
    from experiments.core.config import _twice

    assert _twice(big) is None  # quadratic: minutes
    assert time.perf_counter() - t < 2.0
    assert _twice([3, 4, 3]) == "3 is listed twice"
    assert _twice([[3, 5], [5, 3], [3, 5]]) == "[3, 5] is listed twice"
