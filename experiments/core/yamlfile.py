"""A config file: read safely (a regular UTF-8 text file of at most 4 MiB, strict YAML, not empty), its
top-level keys replaced by the command line (:func:`config_overrides`, ``--schemes``), paths and numbers inside
it, and the one-line text of a validation error (:func:`validation_message`).

Every problem is one :class:`ConfigError` line naming the file: a missing,
unreadable, binary (NUL bytes, not UTF-8), huge or special file (a folder, a FIFO, ``/dev/zero``),
malformed YAML (with its line and column), a key given twice in one mapping, an empty document.
"""

from __future__ import annotations

import contextlib
import re
from pathlib import Path
from typing import Any

import yaml

#: Largest config file read (a config is a few hundred bytes).
MAX_CONFIG_BYTES = 4 * 2**20
#: The repository root: relative paths inside configs are resolved against it.
REPO_ROOT = Path(__file__).resolve().parents[2]


class ConfigError(ValueError):
    """A config problem; the message names the file (and the key)."""


def show(value) -> str:
    """A short repr of a config value for messages: at most a few entries per level and 3 levels.

    A YAML alias "bomb" (nested lists of aliases) is tiny in memory but its full
    ``repr`` is exponentially long: printing it in an error would never end.
    """
    import reprlib

    r = reprlib.Repr()
    r.maxlevel, r.maxlist, r.maxtuple, r.maxdict, r.maxset = 2, 4, 4, 4, 4
    r.maxstring, r.maxother, r.maxlong = 60, 60, 40
    text = r.repr(value)
    return text if len(text) <= 120 else text[:117] + "..."


class _StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value if isinstance(node, yaml.MappingNode) else ():
            if key_node.tag == "tag:yaml.org,2002:merge":  # ``<<: *defaults``: merged keys may be overridden
                continue
            key = self.construct_object(key_node, deep=deep)
            try:
                again = key in seen
            except TypeError:  # an unhashable key: the base class names it with its line
                continue
            if again:
                m = key_node.start_mark
                raise ConfigError(f"key {show(key)} is given twice (line {m.line + 1}, column {m.column + 1})")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


# --- YAML 1.2 (core schema) scalars, not PyYAML's YAML 1.1 ones ----------------------------------------------------
# YAML 1.1 reads `M: 1:20` as the sexagesimal 80, `M: 024` as the octal 20, `0b11` and `1_000` as numbers and
# yes/no/on/off as booleans.  Configs are read with the YAML 1.2 core schema instead: `1:20` and `yes` are
# strings (refused by the strict types), `024` is 24, `1e-4` is a float, `2026-01-01` a string, not a date.
_CORE_TAGS = ("tag:yaml.org,2002:bool", "tag:yaml.org,2002:int", "tag:yaml.org,2002:float",
              "tag:yaml.org,2002:timestamp")
_StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in _CORE_TAGS]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                                    list("tTfF"))
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$"),
                                    list("-+0123456789"))
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
               r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
    list("-+0123456789."))


def _construct_int12(loader, node):
    """A YAML 1.2 core int: decimal (``024`` is 24), ``0o`` octal or ``0x`` hexadecimal."""
    text = loader.construct_scalar(node)
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text, 10)


_StrictLoader.add_constructor("tag:yaml.org,2002:int", _construct_int12)


def read_yaml(path: Path, keys: str = "") -> Any:
    """The YAML data of the file `path` (not empty); :class:`ConfigError` for a missing, binary, huge or bad file."""
    try:
        if path.is_dir() or (path.exists() and not path.is_file()):  # a FIFO or /dev/zero could block or never end
            raise ConfigError(
                f"{path}: " + ("is a folder" if path.is_dir() else "not a regular file") + ", not a config file"
            )
        with open(path, "rb") as fh:
            raw = fh.read(MAX_CONFIG_BYTES + 1)
        if len(raw) > MAX_CONFIG_BYTES:
            raise ConfigError(f"{path}: larger than {MAX_CONFIG_BYTES // 2**20} MiB, not a config file")
        text = raw.decode("utf-8")
        if "\0" in text:
            raise ConfigError(f"{path}: not a YAML text file (it holds NUL bytes)")
        data = yaml.load(text, Loader=_StrictLoader)
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a YAML text file (byte {exc.start} is not UTF-8 text)") from None
    except ConfigError as exc:
        raise ConfigError(str(exc) if str(exc).startswith(f"{path}: ") else f"{path}: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        loc = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(
            f"{path}: malformed YAML{loc}: {getattr(exc, 'problem', None) or str(exc).splitlines()[0]}"
        ) from None
    except RecursionError:
        raise ConfigError(f"{path}: malformed YAML: nested too deeply") from None
    if data is None:
        raise ConfigError(
            f"{path}: empty config (no keys); expected a YAML mapping of keys ({keys}); write {{}} to use every default"
        )
    return data


def resolve_path(path: str | Path) -> Path:
    """A path named in a config: absolute, or relative to the repository root."""
    p = Path(path)
    return p if p.is_absolute() else REPO_ROOT / p


def missing_file(path: str) -> str | None:
    """Why the file a config names (:func:`resolve_path`) cannot be read as one, or None if it is a file."""
    p = resolve_path(path)
    return None if p.is_file() else f"no such file {p}" if not p.exists() else f"{p} is not a file"


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def yaml_number(value):
    """`value`, or the float it spells if it is a string like ``1e-4`` (YAML 1.1 reads a number without a dot as a
    string)."""
    return float(value) if isinstance(value, str) and _NUMBER.fullmatch(value) else value


_OVERRIDES: list = []  # active config_overrides: {"path", "values", "used"}


@contextlib.contextmanager
def config_overrides(path: str | Path, values: dict):
    """Within the block, :func:`load_model` of the file `path` (only that file) replaces the top-level keys
    of `values` before validation (``--schemes``); yields a dict whose ``"used"`` tells whether it was loaded."""
    _OVERRIDES.append(state := {"path": _same_file(path), "values": dict(values), "used": False})
    try:
        yield state
    finally:
        _OVERRIDES.remove(state)


def overridden(path: str | Path) -> frozenset:
    """The top-level keys that an active :func:`config_overrides` replaces in the config file `path`."""
    return frozenset(k for s in _OVERRIDES if s["path"] == _same_file(path) for k in s["values"])


def _same_file(path) -> str:
    with contextlib.suppress(OSError, RuntimeError, ValueError):
        return str(Path(path).resolve())
    return str(path)


def read_config_file(path: Path, keys: list) -> Any:
    """:func:`read_yaml`, then the active :func:`config_overrides` of this file; `keys`: the valid top-level keys."""
    data = read_yaml(path, ", ".join(keys[:8]) + (", ..." if len(keys) > 8 else ""))
    for state in _OVERRIDES:
        if state["values"] and state["path"] == _same_file(path) and isinstance(data, dict):
            state["used"] = True
            for key in state["values"]:
                if key not in keys:
                    raise ConfigError(f"{path}: --{key.replace('_', '-')}: this experiment has no {key!r} key "
                                      f"(its keys: {', '.join(keys)})")
            data = {**data, **state["values"]}
    return data


_PHRASES = {"greater_than": "must be > {gt}", "greater_than_equal": "must be >= {ge}", "less_than": "must be < {lt}",
            "less_than_equal": "must be <= {le} (a bound on run time and memory)", "missing": "required key is missing",
            "too_short": "must not be empty", "too_long": "at most {max_length} entries (a bound on run time)"}


def validation_message(err: dict, model) -> str:
    """The one-line text of the pydantic error `err` (of ``ValidationError.errors()``) of the config model `model`:
    ``<dotted key>: <problem> (got <value>)``; an unknown key lists the valid keys beside it."""
    from pydantic import BaseModel

    loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in err["loc"]).lstrip(".")
    if err["type"] == "extra_forbidden":
        for p in err["loc"][:-1]:  # the nested model holding the unknown key
            ann = model.model_fields[p].annotation if isinstance(p, str) and p in model.model_fields else None
            model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else model
        prefix = loc.rpartition(".")[0]
        valid = ", ".join((prefix + "." if prefix else "") + k for k in model.model_fields)
        return f"unknown key {loc}; valid keys: {valid}"
    if err["type"] in ("model_type", "dict_type"):
        return f"{loc or 'top level'}: expected a mapping, got {type(err['input']).__name__}"
    text = (
        str(err["ctx"]["error"])
        if err["type"] == "value_error"
        else _PHRASES.get(err["type"], err["msg"]).format(**err.get("ctx", {}))
    )
    got = "" if err["type"] in ("missing", "value_error", "too_long") else f" (got {show(err['input'])})"
    return f"{loc}: {text}{got}" if loc else f"{text}{got}"


def load_model(path: str | Path, model):
    """Read the YAML file `path` (:func:`read_config_file`: overrides applied), validated: the `model` instance."""
    return validate_model(read_config_file(Path(path), list(model.model_fields)), model, str(path))


def validate_model(data: Any, model, source: str = "<config>"):
    """`data` checked against the pydantic `model`, defaults filled in: the instance; :class:`ConfigError` naming
    `source` and the key (:func:`validation_message`).  A cross-key ``model_validator`` finds
    ``{"source": source, "overridden": overridden(source)}`` in its ``info.context``."""
    from pydantic import ValidationError

    try:
        return model.model_validate({} if data is None else data,
                                    context={"source": source, "overridden": overridden(source)})
    except ValidationError as exc:
        raise ConfigError(f"{source}: {validation_message(exc.errors()[0], model)}") from None


def experiment_loader(model, derive=None):
    """The one loading convention of the experiments: ``load_config = experiment_loader(Config[, derive])``.

    Returns ``load_config(source, name=None)``: `source` a YAML file (:func:`load_model`: overrides applied) or
    a mapping (tests, notebooks; `name` names it in messages), validated against `model` (its cross-key
    ``model_validator`` s included): the `model` instance, or ``derive(cfg)`` when given (the same config with the
    keys an experiment derives from the checked ones, such as registered scheme names:
    :func:`derived`).  What ``compute`` receives; its ``model_dump()`` is the config the
    provenance records.
    """

    def load_config(source, name: str | None = None):
        if isinstance(source, dict):
            cfg = validate_model(source, model, name or "<dict>")
        else:
            cfg = load_model(source, model)
        return derive(cfg) if derive is not None else cfg

    load_config.model = model
    return load_config


def derived(cfg, model: type, **values):
    """`cfg` as an instance of `model` (a subclass of its class that adds the keys an experiment derives from the
    checked ones, such as the registered scheme names), the fields of `values` replaced or added.

    Not validated again (`cfg` is checked, `values` come from it); ``model_dump()`` gives `cfg`'s keys in their
    order, replaced values in place, then the added keys in the order `model` declares them.
    """
    fields = {k: getattr(cfg, k) for k in type(cfg).model_fields}
    return model.model_construct(_fields_set=cfg.model_fields_set | set(values), **{**fields, **values})
