"""experiments.core.config: strict schemas, messages naming file and key."""

import pytest

from experiments.core.config import ConfigError, Field, all_at_least, list_of, load_config, one_of, positive, validate

SCHEMA = {
    "n": Field(int, default=3, check=positive),
    "xs": Field(list_of(int), default=[3], check=all_at_least(3)),
    "name": Field(str, default="a", check=one_of("a", "b")),
    "tol": Field(float, default=1e-3),
    "sub": Field(dict, default={}, schema={"k": Field(int, default=1)}),
    "req": Field(str),
}


def test_defaults_filled_and_nested():
    out = validate({"req": "x"}, SCHEMA, "f.yaml")
    assert out == {"n": 3, "xs": [3], "name": "a", "tol": 1e-3, "sub": {"k": 1}, "req": "x"}


def test_int_accepts_integral_float_and_float_accepts_yaml_string(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("req: x\nn: 4.0\ntol: 1e-4\n")  # YAML 1.1 reads 1e-4 as a string
    out = load_config(p, SCHEMA)
    assert out["n"] == 4 and isinstance(out["n"], int) and out["tol"] == 1e-4


@pytest.mark.parametrize(
    "data, msg",
    [
        ({"req": "x", "zz": 1}, "f.yaml: unknown key zz"),
        ({"req": "x", "sub": {"q": 1}}, "f.yaml: unknown key sub.q"),
        ({}, "f.yaml: req: required key is missing"),
        ({"req": "x", "n": 2.5}, "f.yaml: n: expected int"),
        ({"req": "x", "n": True}, "f.yaml: n: expected int"),
        ({"req": "x", "n": 0}, "f.yaml: n: must be > 0"),
        ({"req": "x", "xs": [3, 2]}, "f.yaml: xs: every entry must be >= 3"),
        ({"req": "x", "xs": []}, "f.yaml: xs: must not be empty"),
        ({"req": "x", "xs": [3, "a"]}, "f.yaml: xs[1]: expected int"),
        ({"req": "x", "name": "c"}, "f.yaml: name: 'c' is not one of a, b"),
        ({"req": "x", "tol": float("inf")}, "f.yaml: tol: expected a finite number"),
        ([1, 2], "f.yaml: top level: expected a mapping"),
    ],
)
def test_errors(data, msg):
    with pytest.raises(ConfigError) as exc:
        validate(data, SCHEMA, "f.yaml")
    assert msg in str(exc.value)


def test_malformed_yaml_and_missing_file(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("req: [x\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: malformed YAML at line \d+"):
        load_config(p, SCHEMA)
    with pytest.raises(ConfigError, match="config file not found"):
        load_config(tmp_path / "none.yaml", SCHEMA)
    assert issubclass(ConfigError, ValueError)


def test_duplicate_key_is_an_error_naming_key_line_and_file(tmp_path):
    from experiments.core.config import ConfigError, Field, load_config

    p = tmp_path / "dup.yaml"
    p.write_text("seed: 1\nM: 3\nseed: 2\n")
    with pytest.raises(ConfigError, match=r"dup\.yaml: key 'seed' is given twice \(line 3"):
        load_config(p, {"seed": Field(int), "M": Field(int)})


def test_resolve_path_is_relative_to_the_repository(tmp_path, monkeypatch):
    from experiments.core.config import REPO_ROOT, resolve_path

    monkeypatch.chdir(tmp_path)
    assert resolve_path("configs/table1.yaml") == REPO_ROOT / "configs/table1.yaml"
    assert resolve_path("configs/table1.yaml").is_file()
    assert resolve_path(tmp_path / "x.yaml") == tmp_path / "x.yaml"


def test_shared_list_checks():
    from experiments.core.config import all_at_least, all_of, no_duplicates

    check = all_of(all_at_least(3), no_duplicates)
    assert check([3, 4]) is None
    assert "listed twice" in check([3, 4, 3])
    assert ">= 3" in check([2])


def test_overrides_apply_to_one_file_and_are_reported(tmp_path):
    from experiments.core.config import config_overrides, overridden

    schema = {"schemes": Field(list_of(str), default=["G1"]), "m": Field(int, default=1)}
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text("schemes: [G1]\nm: 2\n")
    b.write_text("schemes: [G1]\n")
    with config_overrides(a, {"schemes": ["G5"]}) as state:
        assert load_config(a, schema) == {"schemes": ["G5"], "m": 2} and state["used"]
        assert load_config(b, schema)["schemes"] == ["G1"]  # another file: as written
        assert overridden(a) == {"schemes"} and overridden(b) == frozenset()
    assert load_config(a, schema)["schemes"] == ["G1"] and overridden(a) == frozenset()


def test_long_lists_are_refused_and_duplicate_checks_are_linear(tmp_path):
    import time

    from experiments.core.config import MAX_LIST, no_duplicates

    p = tmp_path / "c.yaml"
    p.write_text("req: x\nxs: [" + ", ".join(["3"] * (MAX_LIST + 1)) + "]\n")
    with pytest.raises(ConfigError, match=f"xs: {MAX_LIST + 1} entries; at most {MAX_LIST}"):
        load_config(p, SCHEMA)
    t = time.perf_counter()
    assert no_duplicates(list(range(200_000))) is None  # quadratic: minutes
    assert time.perf_counter() - t < 2.0
    assert no_duplicates([3, 4, 3]) == "3 is listed twice"
    assert no_duplicates([[3, 5], [5, 3], [3, 5]]) == "[3, 5] is listed twice"
