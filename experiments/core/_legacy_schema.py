"""The home-made validator of the flat layout, kept only for ``experiments/leaderboard.py``'s ``SCHEMA``.

Delete this module once that config is a :class:`experiments.core.config.Model`; every other
experiment uses :mod:`experiments.core.config` (pydantic).  It shares its ``ConfigError``, the
``--schemes`` overrides and the repository root with that module.

A config is a flat-ish mapping checked against a schema: an unknown key, a
missing required key, a wrong type or a bad value is a :class:`ConfigError`
(a ``ValueError``) naming the key and the file.

A schema maps each key to a :class:`Field`::

    SCHEMA = {
        "valences": Field(list_of(int), default=[3, 4, 5], check=all_at_least(3)),
        "M": Field(int, default=10_000, check=positive),
        "surface": Field(dict, default={...}, schema={...}),   # nested, also strict
    }

Sizes that could run for hours or exhaust memory are bounded by the shared
limits below (:data:`MAX_VALENCE`, :data:`MAX_VERTICES`, :data:`MAX_SAMPLES`,
:data:`MAX_TOTAL_VERTICES`, :data:`MAX_TRIALS`, :data:`MAX_LEVELS`, :data:`MAX_CHUNK`) through the checks :func:`valences`,
:func:`count_at_most`, :func:`all_in_range`; an experiment's schema uses them so
that every experiment refuses the same sizes with a message naming the key.

An empty config file is an error (it would silently run every default); a
file that is not UTF-8 text (or holds NUL bytes) is reported as "not a YAML
text file".  :func:`config_overrides` replaces top-level keys of one config
file before validation (the ``--schemes`` option of every experiment).
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import yaml

__all__ = [
    "ConfigError",
    "Field",
    "load_config",
    "validate",
    "list_of",
    "one_of",
    "positive",
    "non_negative",
    "at_least",
    "all_at_least",
    "all_positive",
    "number",
    "no_duplicates",
    "all_of",
    "at_most",
    "in_range",
    "all_in_range",
    "count_at_most",
    "valences",
    "level_list",
    "existing_file",
    "config_overrides",
    "overridden",
    "resolve_path",
    "REPO_ROOT",
    "MAX_VALENCE",
    "MAX_VERTICES",
    "MAX_TOTAL_VERTICES",
    "MAX_SAMPLES",
    "MAX_TRIALS",
    "MAX_LEVELS",
    "MAX_CHUNK",
]

#: Largest valence a config may ask for (a ring of 64 neighbours is already far from any mesh).
MAX_VALENCE = 64
#: Largest number of mesh vertices (table2 ``N``, surfaces ``N``, ...): 2*10^6, about 2 GB of working memory.
MAX_VERTICES = 2_000_000
#: Largest number of random samples (coefficient vectors ``M``, patches ``n_surfaces``): 10^6.
MAX_SAMPLES = 1_000_000
#: Largest number of mesh vertices evaluated by one run in all (sizes x trials): 5*10^7, about an hour here.
MAX_TOTAL_VERTICES = 50_000_000
#: Largest number of trials per size.
MAX_TRIALS = 10_000
#: Largest number of refinement levels (``n_levels``; a ratio of 1/2 reaches 2^-64 l1, below rounding).
MAX_LEVELS = 64
#: Longest list in a config (valences, sizes, levels, ...).
MAX_LIST = 10_000
#: Largest config file read (a config is a few hundred bytes).
MAX_CONFIG_BYTES = 4 * 2**20
#: Largest chunk (samples per task): bounds a task's memory.
MAX_CHUNK = 100_000

from .yamlfile import _OVERRIDES, REPO_ROOT, ConfigError  # noqa: E402  (one error type, one set of overrides)


def _show(value) -> str:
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


_NO_DEFAULT = object()


@dataclass
class Field:
    """One key of a schema.

    Parameters
    ----------
    kind : type, tuple of types, or callable returning a converted value
        ``int``, ``float`` (ints accepted), ``str``, ``bool``, ``dict``
        (with `schema`), ``list_of(...)``, or ``(int, type(None))`` etc.
    default : optional
        Value when the key is absent; without it the key is required.
    check : callable, optional
        ``check(value) -> str | None``: an error description, or None if fine.
    schema : dict, optional
        For ``dict`` fields: the nested schema (strict as well).
    doc : str
        One line shown in error messages and docs.
    """

    kind: Any
    default: Any = _NO_DEFAULT
    check: Callable[[Any], str | None] | None = None
    schema: dict | None = None
    doc: str = ""
    choices: tuple = field(default=())


class _ListOf:
    def __init__(self, item):
        self.item = item

    def __repr__(self):
        return f"list of {_kind_name(self.item)}"


def list_of(item) -> _ListOf:
    """A list whose entries are all of type `item`."""
    return _ListOf(item)


def _kind_name(kind) -> str:
    if isinstance(kind, tuple):
        return " or ".join(_kind_name(k) for k in kind)
    if isinstance(kind, _ListOf):
        return repr(kind)
    if kind is type(None):
        return "null"
    return getattr(kind, "__name__", str(kind))


def _coerce(value, kind, where: str):
    """Return `value` as `kind`, or raise ConfigError."""
    if isinstance(kind, tuple):
        for k in kind:
            try:
                return _coerce(value, k, where)
            except ConfigError:
                continue
        raise ConfigError(f"{where}: expected {_kind_name(kind)}, got {type(value).__name__} {_show(value)}")
    if isinstance(kind, _ListOf):
        if not isinstance(value, list):
            raise ConfigError(f"{where}: expected {kind!r}, got {type(value).__name__} {_show(value)}")
        if len(value) > MAX_LIST:
            raise ConfigError(f"{where}: {len(value)} entries; at most {MAX_LIST} (a bound on run time)")
        return [_coerce(v, kind.item, f"{where}[{i}]") for i, v in enumerate(value)]
    if kind is type(None):
        if value is None:
            return None
    elif kind is bool:
        if isinstance(value, bool):
            return value
    elif kind is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float) and value.is_integer() and abs(value) < 2**53:
            return int(value)
    elif kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = float(value)
            if not math.isfinite(value):
                raise ConfigError(f"{where}: expected a finite number, got {_show(value)}")
            return value
        if isinstance(value, str):  # YAML 1.1 reads "1e-4" as a string
            try:
                v = float(value)
            except ValueError:
                pass
            else:
                if math.isfinite(v):
                    return v
    elif kind is str:
        if isinstance(value, str):
            return value
    elif kind is dict:
        if isinstance(value, dict):
            return value
    else:
        raise TypeError(f"unsupported schema kind {kind!r}")
    raise ConfigError(f"{where}: expected {_kind_name(kind)}, got {type(value).__name__} {_show(value)}")


def validate(data: Any, schema: dict, source: str = "<config>", prefix: str = "") -> dict:
    """Check `data` against `schema`; return a new dict with defaults filled in.

    Raises
    ------
    ConfigError
        Naming `source` (the file) and the dotted key.
    """
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: {prefix or 'top level'}: expected a mapping, got {type(data).__name__}")
    unknown = [k for k in data if k not in schema]
    if unknown:
        raise ConfigError(
            f"{source}: unknown key {prefix}{unknown[0]!s}; valid keys: {', '.join(prefix + k for k in schema)}"
        )
    out = {}
    for key, f in schema.items():
        where = f"{source}: {prefix}{key}"
        if key not in data:
            if f.default is _NO_DEFAULT:
                raise ConfigError(f"{where}: required key is missing{(' (' + f.doc + ')') if f.doc else ''}")
            value = f.default
            value = validate(value, f.schema, source, f"{prefix}{key}.") if f.schema is not None else value
            out[key] = value
            continue
        value = _coerce(data[key], f.kind, where)
        if f.schema is not None:
            value = validate(value, f.schema, source, f"{prefix}{key}.")
        if f.choices and value not in f.choices:
            raise ConfigError(f"{where}: {_show(value)} is not one of {', '.join(map(str, f.choices))}")
        if f.check is not None:
            msg = f.check(value)
            if msg:
                raise ConfigError(f"{where}: {msg} (got {_show(value)})")
        out[key] = value
    return out


class _DuplicateKey(Exception):
    pass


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
                raise _DuplicateKey(f"key {_show(key)} is given twice (line {m.line + 1}, column {m.column + 1})")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def resolve_path(path: str | Path) -> Path:
    """A path named in a config: absolute, or relative to the repository root.

    So ``published: configs/published/table1.yaml`` works whatever the
    current directory is.
    """
    p = Path(path)
    return p if p.is_absolute() else REPO_ROOT / p




@contextlib.contextmanager
def config_overrides(path: str | Path, values: dict):
    """Within the block, :func:`load_config` of the file `path` (and only that file) replaces the
    top-level keys of `values` before validation, so the schema's checks apply to them.

    A key that the schema does not know is a :class:`ConfigError` naming the file and the key
    (e.g. ``--schemes`` for an experiment without ``schemes``).  Yields a dict whose ``"used"``
    entry tells whether the file was loaded.
    """
    state = {"path": _same_file_key(path), "values": dict(values), "used": False}
    _OVERRIDES.append(state)
    try:
        yield state
    finally:
        _OVERRIDES.remove(state)


def overridden(path: str | Path) -> frozenset:
    """The top-level keys that an active :func:`config_overrides` replaces in the config file `path`.

    Cross-key checks use it to tell a value the user wrote in the file from one given on the
    command line (e.g. ``calibration_cells`` naming a scheme that ``--schemes`` left out).
    """
    key = _same_file_key(path)
    return frozenset(k for state in _OVERRIDES if state["path"] == key for k in state["values"])


def _same_file_key(path) -> str:
    try:
        return str(Path(path).resolve())
    except (OSError, RuntimeError, ValueError):
        return str(path)


def _apply_overrides(path: Path, data, schema: dict):
    for state in _OVERRIDES:
        if not state["values"] or state["path"] != _same_file_key(path):
            continue
        state["used"] = True
        data = dict(data)
        for key, value in state["values"].items():
            if key not in schema:
                raise ConfigError(
                    f"{path}: --{key.replace('_', '-')}: this experiment has no {key!r} key "
                    f"(its keys: {', '.join(schema)})"
                )
            data[key] = value
    return data


def _expected(schema: dict) -> str:
    keys = list(schema)
    shown = ", ".join(keys[:8]) + (", ..." if len(keys) > 8 else "")
    return f"a YAML mapping of keys ({shown})"


def load_config(path: str | Path, schema: dict) -> dict:
    """Read a YAML file and validate it against `schema`.

    Raises
    ------
    ConfigError
        Missing, unreadable, binary or empty file, malformed YAML, or any
        schema violation; the message names the file (and the key).
    """
    path = Path(path)
    try:
        if path.is_dir():
            raise ConfigError(f"{path}: is a folder, not a config file")
        if path.exists() and not path.is_file():  # a FIFO or a device (/dev/zero) could block or never end
            raise ConfigError(f"{path}: not a regular file, not a config file")
        with open(path, "rb") as fh:
            raw = fh.read(MAX_CONFIG_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config ({exc.strerror or exc})") from None
    if len(raw) > MAX_CONFIG_BYTES:
        raise ConfigError(f"{path}: larger than {MAX_CONFIG_BYTES // 2**20} MiB, not a config file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a YAML text file (byte {exc.start} is not UTF-8 text)") from None
    if "\0" in text:
        raise ConfigError(f"{path}: not a YAML text file (it holds NUL bytes)")
    try:
        data = yaml.load(text, Loader=_StrictLoader)
    except _DuplicateKey as exc:
        raise ConfigError(f"{path}: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        loc = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{path}: malformed YAML{loc}: {problem}") from None
    except RecursionError:
        raise ConfigError(f"{path}: malformed YAML: nested too deeply") from None
    if data is None:
        raise ConfigError(f"{path}: empty config (no keys); expected {_expected(schema)}; write {{}} to use every default")
    if isinstance(data, dict):
        data = _apply_overrides(path, data, schema)
    return validate(data, schema, str(path))


# --- checks -------------------------------------------------------------------


def number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def positive(x) -> str | None:
    """Value must be > 0."""
    return None if x > 0 else "must be > 0"


def non_negative(x) -> str | None:
    """Value must be >= 0."""
    return None if x >= 0 else "must be >= 0"


def all_positive(xs) -> str | None:
    """Every entry must be > 0 and the list non-empty."""
    if not xs:
        return "must not be empty"
    bad = [x for x in xs if not x > 0]
    return f"every entry must be > 0, {bad[0]!r} is not" if bad else None


def at_least(lo):
    """The value must be >= `lo`."""

    def check(x):
        return None if x >= lo else f"must be >= {lo}"

    return check


def all_at_least(lo):
    """Every entry must be >= `lo` and the list non-empty."""

    def check(xs):
        if not xs:
            return "must not be empty"
        bad = [x for x in xs if x < lo]
        return f"every entry must be >= {lo}, {bad[0]!r} is not" if bad else None

    return check


def no_duplicates(xs) -> str | None:
    """No entry of the list appears twice (linear time: entries compared by value, lists by their repr)."""
    seen = set()
    for x in xs:
        key = (type(x).__name__ == "list", repr(x) if isinstance(x, list) else x)
        if key in seen:
            return f"{x!r} is listed twice"
        seen.add(key)
    return None


def all_of(*checks):
    """Combine checks: the first failing one's message."""

    def check(x):
        for c in checks:
            msg = c(x)
            if msg:
                return msg
        return None

    return check


def at_most(hi):
    """The value must be <= `hi`."""

    def check(x):
        return None if x <= hi else f"must be <= {hi}"

    return check


def in_range(lo, hi):
    """The value must be in ``[lo, hi]``."""

    def check(x):
        return None if lo <= x <= hi else f"must be between {lo} and {hi}"

    return check


def count_at_most(hi, lo=1):
    """A size (count) in ``[lo, hi]``: ``must be >= lo`` (``> 0`` for ``lo = 1``) / ``must be <= hi (a bound on run time and memory)``."""

    def check(x):
        if x < lo:
            return "must be > 0" if lo == 1 else f"must be >= {lo}"
        if x > hi:
            return f"must be <= {hi} (a bound on run time and memory)"
        return None

    return check


def all_in_range(lo, hi, what: str = "run time and memory"):
    """Every entry must be in ``[lo, hi]`` and the list non-empty."""

    def check(xs):
        if not xs:
            return "must not be empty"
        low = [x for x in xs if x < lo]
        if low:
            return f"every entry must be >= {lo}, {low[0]!r} is not"
        high = [x for x in xs if x > hi]
        if high:
            return f"every entry must be <= {hi} (a bound on {what}), {high[0]!r} is not"
        return None

    return check


def level_list(xs) -> str | None:
    """Refinement levels (ring sizes ``l1``, radii): non-empty, every entry > 0, at most :data:`MAX_LEVELS` of them."""
    if len(xs) > MAX_LEVELS:
        return f"at most {MAX_LEVELS} levels (a bound on run time), got {len(xs)}"
    return all_positive(xs)


def valences(lo: int = 3):
    """Valences: a non-empty list of distinct integers in ``[lo, MAX_VALENCE]``."""
    return all_of(all_in_range(lo, MAX_VALENCE), no_duplicates)


def existing_file(x) -> str | None:
    """A file named in a config (:func:`resolve_path`) must exist; ``None`` passes (optional files)."""
    if x is None:
        return None
    p = resolve_path(x)
    if p.is_file():
        return None
    return f"no such file {p}" if not p.exists() else f"{p} is not a file"


def one_of(*choices):
    """Every entry (or the value) must be one of `choices`."""

    def check(x):
        xs = x if isinstance(x, list) else [x]
        if isinstance(x, list) and not x:
            return "must not be empty"
        bad = [v for v in xs if v not in choices]
        return f"{bad[0]!r} is not one of {', '.join(map(str, choices))}" if bad else None

    return check
