"""experiments.core.config: strict pydantic models, messages naming file and key."""

import re
import textwrap
import time
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import pytest
from pydantic import Field

from experiments.core.config import (
    MAX_LEVEL,
    MAX_LIST,
    MIN_LEVEL,
    Coefficients,
    ConfigError,
    CubicCoefficients,
    Fit,
    Float,
    Levels,
    Model,
    Positive,
    Runner,
    Schemes,
    Valences,
    level_values,
    load_model,
    nonempty,
    validate_model,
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
    out = validate_model({"req": "x"}, Demo, "f.yaml")
    assert out.model_dump() == {"n": 3, "xs": [3], "name": "a", "tol": 1e-3, "sub": {"k": 1}, "req": "x"}


def test_strict_int_and_float_accepts_yaml_string(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("req: x\nn: 4\ntol: 1e-4\n")  # YAML 1.1 reads 1e-4 as a string
    out = load_model(p, Demo)
    assert out.n == 4 and isinstance(out.n, int) and out.tol == 1e-4
    p.write_text("req: x\nn: 4.0\n")  # strict: no silent float -> int
    with pytest.raises(ConfigError, match=r"c\.yaml: n: .*integer"):
        load_model(p, Demo)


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
        validate_model(data, Demo, "f.yaml")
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
        ({"levels": {"coarsest": 0.125, "n_levels": 30, "ratio": 0.5}}, "f.yaml: levels: the finest level"),
        ({"levels": {"coarsest": 0.125, "n_levels": 4, "ratio": 1e-300}}, "f.yaml: levels: the finest level"),
        ({"levels": {"coarsest": 1e300}}, "f.yaml: levels.coarsest: 1e+300 is outside [1e-08, 100]"),
        ({"levels": {"coarsest": 1e-300}}, "f.yaml: levels.coarsest: 1e-300 is outside [1e-08, 100]"),
        ({"levels": {"coarsest": 101.0}}, "f.yaml: levels.coarsest: 101 is outside [1e-08, 100]"),
        ({"levels": {"coarsest": 0.0}}, "f.yaml: levels.coarsest: must be > 0 (got 0.0)"),
        ({"fit": {"n_finest": 1}}, "f.yaml: fit.n_finest: must be >= 2 (got 1)"),
        ({"scheduler": "tcp://x:1"}, "f.yaml: scheduler: only used with backend: dask (backend is 'loky')"),
        ({"backend": "mpi"}, "f.yaml: backend: Input should be 'loky', 'threading', 'sequential' or 'dask'"),
        ({"n_jobs": 0}, "f.yaml: n_jobs: must be > 0 (got 0)"),
    ],
)
def test_shared_field_types(data, msg):
    with pytest.raises(ConfigError) as exc:
        validate_model(data, Shared, "f.yaml")
    assert msg in str(exc.value)


def test_levels_are_coarsest_times_ratio_powers():
    lv = validate_model({}, Shared).levels
    assert lv.model_dump() == {"coarsest": 0.125, "n_levels": 8, "ratio": 0.5}
    assert level_values(lv).tolist() == [2.0**-k for k in range(3, 11)]  # exactly the old level lists


def test_levels_at_the_bounds_are_accepted():
    # The bound is [MIN_LEVEL, MAX_LEVEL] on every level, both ends included; the finest level too.
    for lv in ({"coarsest": 100.0, "n_levels": 2, "ratio": 0.5}, {"coarsest": 2e-8, "n_levels": 2, "ratio": 0.5},
               {"coarsest": 0.125, "n_levels": 24, "ratio": 0.5}):  # finest 0.125 x 2^-23 = 1.49e-8
        assert validate_model({"levels": lv}, Shared).levels.model_dump() == lv
    with pytest.raises(ConfigError, match=r"levels: the finest level .* = 7.45e-09 is below 1e-08"):
        validate_model({"levels": {"coarsest": 0.125, "n_levels": 25, "ratio": 0.5}}, Shared)


def test_the_level_bound_is_where_g2_keeps_no_digit():
    # The documented measurement behind the bound (Levels' docstring): G2 on unit-coefficient regular rings
    # keeps digits at 6e-8 and at 0.5 (relative error < 0.5), none at 3e-8 and at 32 (> 0.9), so [1e-8, 100]
    # leaves a factor ~3 each way.
    import curvature
    from curvature.sampling import regular_rings, ring_truth

    a = np.random.default_rng(1).uniform(-1, 1, (2000, 3))
    K = ring_truth(a)["K"]

    def rel(l1):
        return float(np.median(np.abs(curvature.ring_curvature(regular_rings(a, 6, l1), "G2") - K) / np.abs(K)))

    assert rel(6e-8) < 0.5 and rel(0.5) < 0.5
    assert rel(2.0**-25) > 0.9 and rel(32.0) > 0.9  # 2^-25 = 2.98e-8
    assert 2.0**-25 / MIN_LEVEL > 2.9 and MAX_LEVEL / 32.0 > 2.9  # the factor ~3


class _Cubic(CubicCoefficients):  # like table1's: the fields redefined, the bound inherited
    scale: Positive = 10.0
    cubic_scale: Positive = 10.0


@pytest.mark.parametrize("model", [Coefficients, CubicCoefficients, _Cubic])
@pytest.mark.parametrize("key", ["scale", "cubic_scale"])
def test_coefficient_scales_are_bounded(model, key):
    if key not in model.model_fields:
        return
    for x in (1e-3, 1e3):
        assert getattr(validate_model({key: x}, model), key) == x
    for x in (1e200, 1e-300, 1001.0):
        with pytest.raises(ConfigError, match=re.escape(f"f.yaml: {key}: {x:.3g} is outside [0.001, 1000]")):
            validate_model({key: x}, model, "f.yaml")
    if key == "cubic_scale" and model is CubicCoefficients:
        assert getattr(validate_model({key: 0.0}, model), key) == 0.0  # no cubic terms


def test_every_shipped_config_is_valid():
    from importlib import import_module

    from experiments.core.outputs import experiment_module

    root = Path(__file__).resolve().parents[2]
    for folder in (root / "configs", root / "tests" / "smoke"):
        for p in sorted(folder.glob("*.yaml")):
            mod = import_module(experiment_module(p.stem.replace("table2_large", "table2")))
            cfg = mod.load_config(p)
            assert isinstance(cfg, mod.Config) and cfg.model_dump(), p


def test_schemes_are_checked_by_the_registry():
    class S(Model):
        schemes: Schemes = ["G1"]

    assert validate_model({"schemes": ["G2", "H1"]}, S).schemes == ["G2", "H1"]
    with pytest.raises(ConfigError, match=r"f\.yaml: schemes: .*'nope'"):
        validate_model({"schemes": ["G1", "nope"]}, S, "f.yaml")


def test_malformed_yaml_and_missing_file(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("req: [x\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: malformed YAML at line \d+"):
        load_model(p, Demo)
    with pytest.raises(ConfigError, match="config file not found"):
        load_model(tmp_path / "none.yaml", Demo)
    assert issubclass(ConfigError, ValueError)


def test_duplicate_key_is_an_error_naming_key_line_and_file(tmp_path):
    class C(Model):
        seed: int
        M: int

    p = tmp_path / "dup.yaml"
    p.write_text("seed: 1\nM: 3\nseed: 2\n")
    with pytest.raises(ConfigError, match=r"dup\.yaml: key 'seed' is given twice \(line 3"):
        load_model(p, C)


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
        assert load_model(a, C).model_dump() == {"schemes": ["G5"], "m": 2} and state["used"]
        assert load_model(b, C).schemes == ["G1"]  # another file: as written
        assert overridden(a) == {"schemes"} and overridden(b) == frozenset()
    assert load_model(a, C).schemes == ["G1"] and overridden(a) == frozenset()
    with config_overrides(a, {"n_jobs": 3}), pytest.raises(ConfigError,
                                                           match="--n-jobs: this experiment has no 'n_jobs' key"):
        load_model(a, C)


def test_long_lists_are_refused_and_duplicate_checks_are_linear(tmp_path):
    import time

    p = tmp_path / "c.yaml"
    p.write_text("req: x\nxs: [" + ", ".join(["3"] * (MAX_LIST + 1)) + "]\n")
    with pytest.raises(ConfigError, match=f"xs: at most {MAX_LIST} entries"):
        load_model(p, Demo)
    t = time.perf_counter()
    validate_model({"valences": list(range(3, 65))}, Shared)
    big = list(range(200_000))
    from experiments.core.config import _twice

    assert _twice(big) is None  # quadratic: minutes
    assert time.perf_counter() - t < 2.0
    assert _twice([3, 4, 3]) == "3 is listed twice"
    assert _twice([[3, 5], [5, 3], [3, 5]]) == "[3, 5] is listed twice"


def test_max_valence_is_the_librarys_one_constant():
    import curvature.sampling
    from experiments.core import config

    assert config.MAX_VALENCE is curvature.sampling.MAX_VALENCE
    src = Path(config.__file__).read_text()
    assert re.search(r"MAX_VALENCE\b[^\n]*=\s*\d", src) is None  # no second literal
    with pytest.raises(ConfigError, match=rf"valences\[0\]: must be <= {curvature.sampling.MAX_VALENCE}"):
        validate_model({"valences": [curvature.sampling.MAX_VALENCE + 1]}, Shared, "f.yaml")
    assert len(src.splitlines()) <= 150


class _Quartic(Coefficients):  # like theorem41's: a quartic scale gets the shared bound; 0 means no such terms
    scale: float = 1.0
    quartic_scale: float = 1.0


def test_quartic_scale_and_check_scale_share_the_coefficient_bound():
    from typing import Annotated

    from pydantic import AfterValidator

    for x in (0.0, 1e-3, 1e3):
        assert validate_model({"quartic_scale": x}, _Quartic).quartic_scale == x
    with pytest.raises(ConfigError, match=re.escape("f.yaml: quartic_scale: 1e+300 is outside [0.001, 1000]")):
        validate_model({"quartic_scale": 1e300}, _Quartic, "f.yaml")

    class Elsewhere(Model):  # a scale outside a coefficients block (table1's symmetry_check.cubic_scale)
        cubic_scale: Annotated[Positive, AfterValidator(Coefficients.check_scale)] = 10.0

    with pytest.raises(ConfigError, match=re.escape("f.yaml: cubic_scale: 1e-300 is outside [0.001, 1000]")):
        validate_model({"cubic_scale": 1e-300}, Elsewhere, "f.yaml")
    assert validate_model({"cubic_scale": 1e3}, Elsewhere).cubic_scale == 1e3


# --- YAML: aliases, keys, merges (from the second hostile-input audit, issue 11: each test failed without its fix) ---


class _Inner(Model):
    kind: str = "a"


class AuditSchema(Model):
    seed: int = 0
    names: list[str] = []
    inner: _Inner = _Inner()
    M: int = 1


def _bomb(levels: int = 9) -> str:
    parts = ["&l0 [3, 3, 3, 3, 3, 3, 3, 3, 3]"]
    parts += [f"&l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]" for k in range(1, levels)]
    return "[" + ", ".join(parts) + "]"


@pytest.mark.parametrize("text", [f"seed: {_bomb()}\n", f"inner: {{kind: {_bomb()}}}\n", f"names: [{_bomb()}]\n"])
def test_alias_bomb_in_a_value_is_a_quick_short_error(tmp_path, text):
    # Before: the message held repr(value), 9^9 entries long: the run never ended.
    p = tmp_path / "bomb.yaml"
    p.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(ConfigError) as info:
        load_model(p, AuditSchema)
    assert time.perf_counter() - t0 < 5
    msg = str(info.value)
    assert msg.startswith(f"{p}: ") and "Input should be" in msg and len(msg) < 400 and "\n" not in msg


@pytest.mark.parametrize("text", ["? [a, b]\n: 1\n", "{[a]: 1}\n"])
def test_unhashable_key_is_malformed_yaml_with_its_line(tmp_path, text):
    # Before: "internal error: TypeError: unhashable type: 'list'".
    p = tmp_path / "key.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=r"malformed YAML at line 1, column \d+: found unhashable key"):
        load_model(p, AuditSchema)


def test_yaml_merge_key_works_and_explicit_keys_win(tmp_path):
    # Before: "malformed YAML ... could not determine a constructor for the tag ...merge".
    p = tmp_path / "merge.yaml"
    p.write_text(textwrap.dedent("""\
        inner: &d {kind: b}
        <<: {seed: 5, M: 7}
        M: 9
        """))
    cfg = load_model(p, AuditSchema)
    assert (cfg.seed, cfg.M, cfg.inner.kind) == (5, 9, "b")


def test_duplicate_key_still_refused(tmp_path):
    p = tmp_path / "dup.yaml"
    p.write_text("seed: 1\nseed: 2\n")
    with pytest.raises(ConfigError, match=r"key 'seed' is given twice \(line 2"):
        load_model(p, AuditSchema)
