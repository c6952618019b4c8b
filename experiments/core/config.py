"""Config models (pydantic v2, ``extra="forbid"``, strict types); :func:`load_model` and :func:`validate_model`
(re-exported from :mod:`.yamlfile`) check a file or a mapping against one.

A problem is one :class:`ConfigError` line naming the file and the dotted key (``x.yaml: levels.n_levels: must
be >= 2 (got 1)``).  The shared types bound sizes alike everywhere and give one vocabulary: ``fit: {n_finest,
min_order}``, ``levels: {coarsest, n_levels, ratio}``, ``M``, ``chunk``, ``coefficients: {scale, cubic_scale}``.
"""

from __future__ import annotations

from typing import Annotated, Literal, Optional

import numpy as np
from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator

from curvature.sampling import DEFAULT_PATCH_RINGS, MAX_PATCH_RINGS, MAX_VALENCE  # noqa: F401 (re-exported bounds)

from . import yamlfile as _yaml
from .runner import BACKENDS  # one list of backends: the runner's
from .schemes import schemes_check
from .yamlfile import load_model, missing_file, validate_model, yaml_number  # noqa: F401 (re-exported)

REPO_ROOT, ConfigError, config_overrides, overridden, resolve_path = (  # re-exported: the harness imports them here
    _yaml.REPO_ROOT, _yaml.ConfigError, _yaml.config_overrides, _yaml.overridden, _yaml.resolve_path)

MAX_VERTICES, MAX_SAMPLES, MAX_CHUNK = 2_000_000, 1_000_000, 100_000  # bounds on time and memory
MAX_TOTAL_VERTICES, MAX_TRIALS, MAX_LEVELS, MAX_LIST = 50_000_000, 10_000, 64, 10_000
MIN_LEVEL, MAX_LEVEL, MIN_SCALE, MAX_SCALE = 1e-8, 100.0, 1e-3, 1e3  #: ranges: :class:`Levels`, :class:`Coefficients`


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


Float = Annotated[float, BeforeValidator(yaml_number)]  # YAML 1.1 reads 1e-4 (no dot) as a string
Positive, NonNegative = Annotated[Float, Field(gt=0)], Annotated[Float, Field(ge=0)]
Samples, Chunk, Trials = (Annotated[int, Field(gt=0, le=m)] for m in (MAX_SAMPLES, MAX_CHUNK, MAX_TRIALS))
Unit, Distinct = Annotated[Float, Field(gt=0, lt=1)], check(_twice)
Valences = Annotated[nonempty(Annotated[int, Field(ge=3, le=MAX_VALENCE)]), Distinct]
Sizes = Annotated[nonempty(Annotated[int, Field(ge=4, le=MAX_VERTICES)]), Distinct]
Schemes = Annotated[nonempty(str), Distinct, check(schemes_check())]  #: registered names or package.module:function
ExistingFile, PatchRings = Annotated[str, check(missing_file)], Annotated[int, Field(ge=2, le=MAX_PATCH_RINGS // 2)]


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


def _level_range(x):
    if not MIN_LEVEL <= x <= MAX_LEVEL:
        return (f"{x:.3g} is outside [{MIN_LEVEL:g}, {MAX_LEVEL:g}], where the schemes keep no correct digit "
                "(see Levels)")


Level = Annotated[Positive, check(_level_range)]  #: a length of the unit-scale patches: a ring size, a radius


class Levels(Model):
    """Refinement levels ``coarsest * ratio^k``, ``k = 0 .. n_levels - 1`` (ring sizes ``l1``, radii), all in
    [:data:`MIN_LEVEL`, :data:`MAX_LEVEL`] = [1e-8, 100].

    Measured: G2 on 4000 :func:`curvature.sampling.regular_rings` with coefficients ~ U(-1, 1) (valences 4, 6, 8, cubic
    terms or not) has a median relative error < 0.5 for 6e-8 <= l1 <= 0.5 and > 0.9 (no digit) for l1 <= 3e-8 (the
    defect K l1^2 is below the rounding of 2 pi: G2 ~ 0) or l1 >= 32; NaN from l1 ~ 7e7 and below ~1e-280.
    ``(l1, a) -> (s l1, a / s)`` keeps relative errors: [1e-8, 100] is those no-digit points x 1/3 and x 3.
    """

    coarsest: Level = 0.125
    n_levels: Annotated[int, Field(ge=2, le=MAX_LEVELS)] = 8
    ratio: Unit = 0.5

    @model_validator(mode="after")
    def _finest(self):
        if (finest := self.coarsest * self.ratio ** (self.n_levels - 1)) < MIN_LEVEL:
            raise ValueError(f"the finest level coarsest x ratio^(n_levels - 1) = {finest:.3g} is below {MIN_LEVEL:g}, "
                             "where the schemes keep no correct digit (see Levels); use fewer n_levels or a ratio "
                             "closer to 1")
        return self


def level_values(levels: Levels) -> np.ndarray:
    """The levels of a :class:`Levels` block, coarsest first: (n_levels,) float ndarray."""
    return levels.coarsest * levels.ratio ** np.arange(levels.n_levels)


class Coefficients(Model):
    """``scale`` (a subclass's ``cubic_scale``, ``quartic_scale`` too, if > 0) in [1e-3, 1e3]: with any :class:`Levels`,
    ``l1 x scale`` is in [1e-11, 1e5], where every scheme is finite (1e200 gave NaN rows, 1e-300 K = 0: underflow)."""

    scale: Positive = 1.0  #: the quadratic coefficients of a random patch ~ U(-scale, scale)

    @field_validator("scale", "cubic_scale", "quartic_scale", check_fields=False)  # also a subclass's redefinitions
    @classmethod
    def check_scale(cls, x):  # also AfterValidator(Coefficients.check_scale) for a scale outside a coefficients block
        if x and not MIN_SCALE <= x <= MAX_SCALE:
            raise ValueError(f"{x:.3g} is outside [{MIN_SCALE:g}, {MAX_SCALE:g}] (see Coefficients)")
        return x


class CubicCoefficients(Coefficients):
    cubic_scale: NonNegative = 1.0  #: the cubic ones ~ U(-cubic_scale, cubic_scale)


