"""Strict YAML configs checked by pydantic v2 models (``extra="forbid"``, strict types).

:func:`load_config` reads a file safely (size cap, UTF-8 text, no duplicate key, not empty), applies
the ``--schemes`` override (:func:`config_overrides`) and validates it against an experiment's
:class:`Model`; any problem is one :class:`ConfigError` line naming the file and the dotted key
(``configs/x.yaml: levels.n_levels: must be >= 2 (got 1)``).  The shared field types below bound
the sizes (:data:`MAX_SAMPLES`, ...) so that every experiment refuses the same sizes, and give one
vocabulary: ``fit: {n_finest, min_order}``, ``levels: {coarsest, n_levels, ratio}``, ``M`` samples,
``coefficients: {scale, cubic_scale}``, the runner keys ``seed, n_jobs, backend, scheduler``.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated, Any, Literal, Optional

import numpy as np
import yaml
from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, model_validator

MAX_VALENCE = 64  #: largest valence
MAX_VERTICES = 2_000_000  #: largest mesh (about 2 GB of working memory)
MAX_SAMPLES = 1_000_000  #: largest number of random samples (``M``)
MAX_TOTAL_VERTICES = 50_000_000  #: largest number of mesh vertices of one run (sizes x trials)
MAX_TRIALS = 10_000  #: largest number of trials per size
MAX_LEVELS = 64  #: largest number of refinement levels
MAX_LIST = 10_000  #: longest list in a config
MAX_CONFIG_BYTES = 4 * 2**20  #: largest config file read
MAX_CHUNK = 100_000  #: largest chunk (samples per task)
MIN_L1 = 1e-30  #: smallest level a config may reach (errors are pure rounding long before)
REPO_ROOT = Path(__file__).resolve().parents[2]  #: relative paths in configs are resolved against it
BACKENDS = ("loky", "threading", "sequential", "dask")


class ConfigError(ValueError):
    """A config problem; the message names the file and the key."""


class Model(BaseModel):
    """Base of every config model: unknown keys are errors, no silent type conversion."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, validate_default=True)


def _distinct(xs):
    seen = set()
    for x in xs:
        key = repr(x)
        if key in seen:
            raise ValueError(f"{x!r} is listed twice")
        seen.add(key)
    return xs


def _schemes(xs):
    from .schemes import schemes_check

    msg = schemes_check()(xs)
    if msg:
        raise ValueError(msg)
    return xs


def _existing(x):
    p = resolve_path(x)
    if not p.is_file():
        raise ValueError(f"no such file {p}" if not p.exists() else f"{p} is not a file")
    return x


Float = Annotated[float, BeforeValidator(lambda v: float(v) if isinstance(v, str) and _is_float(v) else v)]
Positive = Annotated[Float, Field(gt=0)]
NonNegative = Annotated[Float, Field(ge=0)]
Unit = Annotated[Float, Field(gt=0, lt=1)]
Seed = Annotated[int, Field(ge=0)]
Samples = Annotated[int, Field(gt=0, le=MAX_SAMPLES)]
Chunk = Annotated[int, Field(gt=0, le=MAX_CHUNK)]
Trials = Annotated[int, Field(gt=0, le=MAX_TRIALS)]
Distinct = AfterValidator(_distinct)
Valences = Annotated[list[Annotated[int, Field(ge=3, le=MAX_VALENCE)]], Field(min_length=1, max_length=MAX_LIST), Distinct]
Sizes = Annotated[list[Annotated[int, Field(ge=4, le=MAX_VERTICES)]], Field(min_length=1, max_length=MAX_LIST), Distinct]
Schemes = Annotated[list[str], Field(min_length=1, max_length=MAX_LIST), Distinct, AfterValidator(_schemes)]
ExistingFile = Annotated[str, AfterValidator(_existing)]


def _is_float(text: str) -> bool:  # YAML 1.1 reads 1e-4 (no dot) as a string
    try:
        return np.isfinite(float(text))
    except ValueError:
        return False


def check(fn):
    """An ``Annotated`` validator from ``fn(value) -> None | str`` (the one-line problem)."""

    def run(x):
        msg = fn(x)
        if msg:
            raise ValueError(msg)
        return x

    return AfterValidator(run)


def nonempty(item):
    """A list of `item`: non-empty, at most :data:`MAX_LIST` entries."""
    return Annotated[list[item], Field(min_length=1, max_length=MAX_LIST)]


class Runner(Model):
    """The keys every parallel experiment shares; ``scheduler`` only with ``backend: dask``."""

    seed: Seed = 20260101
    n_jobs: Annotated[int, Field(gt=0)] = 2
    backend: Literal[BACKENDS] = "loky"
    scheduler: Optional[str] = None

    @model_validator(mode="after")
    def _dask(self):
        if self.scheduler is not None and self.backend != "dask":
            raise ValueError(f"scheduler: only used with backend: dask (backend is {self.backend!r})")
        return self


class Fit(Model):
    """The power-law fit over the ``n_finest`` finest levels; ``order >= min_order`` converges."""

    n_finest: Annotated[int, Field(ge=2, le=MAX_LEVELS)] = 4
    min_order: Float = 0.5


class Levels(Model):
    """Refinement levels ``coarsest * ratio^k``, ``k = 0 .. n_levels - 1`` (ring sizes ``l1``, radii)."""

    coarsest: Positive = 0.125
    n_levels: Annotated[int, Field(ge=2, le=MAX_LEVELS)] = 8
    ratio: Unit = 0.5

    @model_validator(mode="after")
    def _finest(self):
        finest = self.coarsest * self.ratio ** (self.n_levels - 1)
        if finest < MIN_L1:
            raise ValueError(f"the finest level coarsest x ratio^(n_levels - 1) = {finest:.3g} is below {MIN_L1:g} "
                             "(far below rounding); use fewer n_levels or a ratio closer to 1")
        return self


def level_values(levels: dict) -> np.ndarray:
    """The levels of a :class:`Levels` block, coarsest first: (n_levels,) float ndarray."""
    return levels["coarsest"] * levels["ratio"] ** np.arange(levels["n_levels"])


class Coefficients(Model):
    """Random patch coefficients: the quadratic ones ~ U(-scale, scale)."""

    scale: Positive = 1.0


class CubicCoefficients(Coefficients):
    """... and the cubic ones ~ U(-cubic_scale, cubic_scale)."""

    cubic_scale: NonNegative = 1.0


def resolve_path(path: str | Path) -> Path:
    """A path named in a config: absolute, or relative to the repository root."""
    p = Path(path)
    return p if p.is_absolute() else REPO_ROOT / p


_OVERRIDES: list = []  # active config_overrides: {"path", "values", "used"}


@contextlib.contextmanager
def config_overrides(path: str | Path, values: dict):
    """Within the block, :func:`load_config` of the file `path` (only that file) replaces the top-level keys
    of `values` before validation (``--schemes``); yields a dict whose ``"used"`` tells whether it was loaded."""
    state = {"path": _same_file(path), "values": dict(values), "used": False}
    _OVERRIDES.append(state)
    try:
        yield state
    finally:
        _OVERRIDES.remove(state)


def overridden(path: str | Path) -> frozenset:
    """The top-level keys that an active :func:`config_overrides` replaces in the config file `path`."""
    return frozenset(k for s in _OVERRIDES if s["path"] == _same_file(path) for k in s["values"])


def _same_file(path) -> str:
    try:
        return str(Path(path).resolve())
    except (OSError, RuntimeError, ValueError):
        return str(path)


class _StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                m = key_node.start_mark
                raise ConfigError(f"key {key!r} is given twice (line {m.line + 1}, column {m.column + 1})")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def read_yaml(path: Path, keys: str = "") -> Any:
    """The YAML data of the file `path` (not empty); :class:`ConfigError` for a missing, binary, huge or bad file."""
    try:
        if path.is_dir() or (path.exists() and not path.is_file()):  # a FIFO or /dev/zero could block or never end
            raise ConfigError(f"{path}: " + ("is a folder" if path.is_dir() else "not a regular file") + ", not a config file")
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
        raise ConfigError(f"{path}: malformed YAML{loc}: {getattr(exc, 'problem', None) or str(exc).splitlines()[0]}") from None
    except RecursionError:
        raise ConfigError(f"{path}: malformed YAML: nested too deeply") from None
    if data is None:
        raise ConfigError(f"{path}: empty config (no keys); expected a YAML mapping of keys ({keys}); write {{}} to use every default")
    return data


def load_config(path: str | Path, model: type[Model]) -> dict:
    """Read the YAML file `path`, apply :func:`config_overrides`, validate against `model`; a plain dict."""
    path = Path(path)
    keys = list(model.model_fields)
    data = read_yaml(path, ", ".join(keys[:8]) + (", ..." if len(keys) > 8 else ""))
    for state in _OVERRIDES:
        if state["values"] and state["path"] == _same_file(path) and isinstance(data, dict):
            state["used"] = True
            for key, value in state["values"].items():
                if key not in keys:
                    raise ConfigError(f"{path}: --{key.replace('_', '-')}: this experiment has no {key!r} key "
                                      f"(its keys: {', '.join(keys)})")
            data = {**data, **state["values"]}
    return validate(data, model, str(path))


def validate(data: Any, model: type[Model], source: str = "<config>") -> dict:
    """`data` checked against `model`, defaults filled in, as a plain dict; :class:`ConfigError` naming `source` and the key."""
    try:
        return model.model_validate({} if data is None else data).model_dump()
    except ValidationError as exc:
        raise ConfigError(f"{source}: {_message(exc.errors()[0], model)}") from None


_PHRASES = {"greater_than": "must be > {gt}", "greater_than_equal": "must be >= {ge}", "less_than": "must be < {lt}",
            "less_than_equal": "must be <= {le} (a bound on run time and memory)", "missing": "required key is missing",
            "too_short": "must not be empty", "too_long": "at most {max_length} entries (a bound on run time)"}


def _message(err: dict, model: type[Model]) -> str:
    loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in err["loc"]).lstrip(".")
    if err["type"] == "extra_forbidden":
        for p in err["loc"][:-1]:  # the nested model holding the unknown key
            ann = model.model_fields[p].annotation if isinstance(p, str) and p in model.model_fields else None
            model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else model
        prefix = loc.rpartition(".")[0]
        return f"unknown key {loc}; valid keys: {', '.join((prefix + '.' if prefix else '') + k for k in model.model_fields)}"
    if err["type"] in ("model_type", "dict_type"):
        return f"{loc or 'top level'}: expected a mapping, got {type(err['input']).__name__}"
    if err["type"] == "value_error":
        text = str(err["ctx"]["error"])
    else:
        text = _PHRASES.get(err["type"], err["msg"]).format(**err.get("ctx", {}))
    got = "" if err["type"] in ("missing", "value_error", "too_long") else f" (got {err['input']!r})"
    return f"{loc}: {text}{got}" if loc else f"{text}{got}"
