"""Config models (pydantic v2, ``extra="forbid"``, strict types) and :func:`load_config` (file: :mod:`.yamlfile`).

A problem is one :class:`ConfigError` line naming the file and the dotted key (``x.yaml: levels.n_levels: must
be >= 2 (got 1)``).  The shared types bound sizes alike everywhere and give one vocabulary: ``fit: {n_finest,
min_order}``, ``levels: {coarsest, n_levels, ratio}``, ``M``, ``chunk``, ``coefficients: {scale, cubic_scale}``.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Any, Literal, Optional

import numpy as np
from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, model_validator

from .schemes import schemes_check
from .yamlfile import REPO_ROOT, ConfigError, config_overrides, overridden, read_config_file, resolve_path, show

MAX_VALENCE, MAX_VERTICES, MAX_SAMPLES, MAX_CHUNK = 64, 2_000_000, 1_000_000, 100_000  # bounds on time and memory
MAX_TOTAL_VERTICES, MAX_TRIALS, MAX_LEVELS, MAX_LIST = 50_000_000, 10_000, 64, 10_000
MIN_L1 = 1e-30  #: smallest level (errors are pure rounding long before)
BACKENDS = ("loky", "threading", "sequential", "dask")


class Model(BaseModel):
    """Base of every config model: unknown keys are errors, no silent type conversion."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, validate_default=True)


def check(fn):
    """An ``Annotated`` validator from ``fn(value) -> None | str`` (the one-line problem)."""

    def run(x):
        if msg := fn(x):
            raise ValueError(msg)
        return x

    return AfterValidator(run)


def _twice(xs):  # linear: a set of reprs
    seen = set()
    return next((f"{x!r} is listed twice" for x in xs if repr(x) in seen or seen.add(repr(x))), None)


def nonempty(item):
    """A list of `item`: non-empty, at most :data:`MAX_LIST` entries."""
    return Annotated[list[item], Field(min_length=1, max_length=MAX_LIST)]


def _missing(x):
    p = resolve_path(x)
    return None if p.is_file() else f"no such file {p}" if not p.exists() else f"{p} is not a file"


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")  # YAML 1.1 reads 1e-4 (no dot) as a string
Float = Annotated[float, BeforeValidator(lambda v: float(v) if isinstance(v, str) and _NUMBER.fullmatch(v) else v)]
Positive, NonNegative, Unit = Annotated[Float, Field(gt=0)], Annotated[Float, Field(ge=0)], Annotated[Float, Field(gt=0, lt=1)]
Samples, Chunk = Annotated[int, Field(gt=0, le=MAX_SAMPLES)], Annotated[int, Field(gt=0, le=MAX_CHUNK)]
Trials = Annotated[int, Field(gt=0, le=MAX_TRIALS)]
Distinct = check(_twice)
Valences = Annotated[nonempty(Annotated[int, Field(ge=3, le=MAX_VALENCE)]), Distinct]
Sizes = Annotated[nonempty(Annotated[int, Field(ge=4, le=MAX_VERTICES)]), Distinct]
Schemes = Annotated[nonempty(str), Distinct, check(schemes_check())]  #: registered names or package.module:function
ExistingFile = Annotated[str, check(_missing)]


class Runner(Model):
    """The keys every parallel experiment shares; ``scheduler`` only with ``backend: dask``."""

    seed: Annotated[int, Field(ge=0)] = 20260101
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
        if (finest := self.coarsest * self.ratio ** (self.n_levels - 1)) < MIN_L1:
            raise ValueError(f"the finest level coarsest x ratio^(n_levels - 1) = {finest:.3g} is below {MIN_L1:g} "
                             "(far below rounding); use fewer n_levels or a ratio closer to 1")
        return self


def level_values(levels: dict) -> np.ndarray:
    """The levels of a :class:`Levels` block, coarsest first: (n_levels,) float ndarray."""
    return levels["coarsest"] * levels["ratio"] ** np.arange(levels["n_levels"])


class Coefficients(Model):
    scale: Positive = 1.0  #: the quadratic coefficients of a random patch ~ U(-scale, scale)


class CubicCoefficients(Coefficients):
    cubic_scale: NonNegative = 1.0  #: the cubic ones ~ U(-cubic_scale, cubic_scale)


def load_config(path: str | Path, model: type[Model]) -> dict:
    """Read the YAML file `path`, apply :func:`config_overrides`, validate against `model`; a plain dict."""
    return validate(read_config_file(Path(path), list(model.model_fields)), model, str(path))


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
    text = str(err["ctx"]["error"]) if err["type"] == "value_error" else _PHRASES.get(err["type"], err["msg"]).format(**err.get("ctx", {}))
    got = "" if err["type"] in ("missing", "value_error", "too_long") else f" (got {show(err['input'])})"
    return f"{loc}: {text}{got}" if loc else f"{text}{got}"
