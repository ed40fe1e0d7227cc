"""Pydantic models of the sweep file and its loading with line marks.

A sweep file names a base mechanism and one or more trajectories (paths relative to the
sweep file), the parameters to vary (addressed by key path into the mechanism file), how
to sample them, the metrics to collect and, for the picture and the ranking, the
constraints, the objective and the plot axes. Like the mechanism file, every model is
frozen, forbids unknown keys and has strict numbers; an error names the file, the key
path and the line.

Only ``mechanism``, ``trajectories``, ``method``, ``parameters``, ``samples`` and
``metrics`` decide the rows of the table (they make the sweep's fingerprint, checked on
``--resume``); ``constraints``, ``objective``, ``plot`` and ``best`` only rank and draw
the rows, so they can be changed and the folder re-read with ``--resume``.
"""
from __future__ import annotations

import keyword
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (AfterValidator, BaseModel, ConfigDict, Field, ValidationError,
                      model_validator)

from ..errors import GrmError, SweepError
from ..schema.yamlio import LineMap, key_path, load_yaml
from .expr import RESERVED, Expr, ExprError
from .keypath import parse_path

def _parsed(text: str) -> str:
    Expr(text)                                   # ExprError is a ValueError: a key's error
    return text


Finite = Annotated[float, Field(allow_inf_nan=False)]
#: An expression (see :mod:`grmtool.sweep.expr`), checked for syntax on loading.
ExprText = Annotated[str, Field(min_length=1), AfterValidator(_parsed)]
Number = Annotated[int, Field()] | Finite
#: ``gears.g41.teeth``, ``gears.g41.teeth[0]``, ``links.hand.mass``, ``payload.mass``
PATH_PATTERN = r"^[^.\[\]\s]+(\.[^.\[\]\s]+|\[[0-9]+\])*$"
NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"
#: Columns every sweep table has (a parameter may not use these names).
RESERVED_COLUMNS = frozenset({"variant", "status", "error", "seconds", "feasible",
                              "objective", "pareto"})


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class RangeSpec(_Strict):
    """``num`` evenly spaced values from ``start`` to ``stop``, both included (integers
    when ``start`` and ``stop`` are integers and the step is whole)."""

    start: Number
    stop: Number
    num: Annotated[int, Field(ge=1, le=1_000_000)]

    @model_validator(mode="after")
    def _one_value(self) -> "RangeSpec":
        if self.num == 1 and self.start != self.stop:
            raise ValueError("num: 1 gives one value; make start equal to stop, or num >= 2")
        return self


class UniformSpec(_Strict):
    """Uniform on [low, high)."""

    low: Number
    high: Number

    @model_validator(mode="after")
    def _ordered(self) -> "UniformSpec":
        if not self.high > self.low:
            raise ValueError(f"high must be greater than low, got low {self.low}, high {self.high}")
        return self


class NormalSpec(_Strict):
    """Normal with ``mean`` and standard deviation ``std`` (> 0)."""

    mean: Number
    std: Annotated[float, Field(allow_inf_nan=False, gt=0)] | Annotated[int, Field(gt=0)]


class IntegerSpec(_Strict):
    """Uniform over the integers ``low`` .. ``high``, both included."""

    low: int
    high: int

    @model_validator(mode="after")
    def _ordered(self) -> "IntegerSpec":
        if self.high < self.low:
            raise ValueError(f"high must be at least low, got low {self.low}, high {self.high}")
        return self


KINDS = ("values", "range", "uniform", "normal", "integer", "expr")
RANDOM = ("uniform", "normal", "integer")


class ParameterSpec(_Strict):
    """One varied value of the mechanism file, at ``path``, given by exactly one of
    ``values``, ``range``, ``uniform``, ``normal``, ``integer`` or ``expr`` (computed from
    the parameters before it). ``name`` (an identifier) is its column in the table and its
    name in expressions; without it the column is the path itself."""

    path: Annotated[str, Field(pattern=PATH_PATTERN)]
    name: Annotated[str, Field(pattern=NAME_PATTERN)] | None = None
    values: Annotated[list[Any], Field(min_length=1)] | None = None
    range: RangeSpec | None = None
    uniform: UniformSpec | None = None
    normal: NormalSpec | None = None
    integer: IntegerSpec | None = None
    expr: ExprText | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> "ParameterSpec":
        given = [k for k in KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            have = f"; it has {', '.join(given)}" if given else ""
            raise ValueError(f"give exactly one of {', '.join(KINDS)}{have}")
        if self.name is not None and (keyword.iskeyword(self.name) or self.name in RESERVED
                                      or self.name in RESERVED_COLUMNS):
            raise ValueError(f"name {self.name!r} is reserved; choose another")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in KINDS if getattr(self, k) is not None)

    @property
    def column(self) -> str:
        return self.name or self.path


class TrajectorySpec(_Strict):
    """A trajectory CSV file (path relative to the sweep file) in joint space."""

    path: Annotated[str, Field(min_length=1)]
    angle_unit: Literal["rad", "deg"] = "rad"


class SamplesSpec(_Strict):
    """``grid`` (every combination of the list and range parameters), or ``n`` samples
    drawn ``random``-ly or by ``lhs`` (Latin hypercube) with ``seed``."""

    method: Literal["grid", "random", "lhs"] = "grid"
    n: Annotated[int, Field(ge=1, le=10_000_000)] | None = None
    seed: Annotated[int, Field(ge=0)] | None = None

    @model_validator(mode="after")
    def _n_and_seed(self) -> "SamplesSpec":
        if self.method == "grid":
            if self.n is not None or self.seed is not None:
                raise ValueError("a grid takes every combination; n and seed belong to"
                                 " method random or lhs")
        elif self.n is None or self.seed is None:
            raise ValueError(f"method {self.method} needs n (how many variants) and seed (so"
                             " that the sweep can be repeated and resumed)")
        return self


class ObjectiveSpec(_Strict):
    """The expression to ``minimize`` or to ``maximize`` (exactly one)."""

    minimize: ExprText | None = None
    maximize: ExprText | None = None

    @model_validator(mode="after")
    def _one(self) -> "ObjectiveSpec":
        if (self.minimize is None) == (self.maximize is None):
            raise ValueError("give exactly one of minimize, maximize")
        return self

    @property
    def text(self) -> str:
        return self.minimize if self.minimize is not None else self.maximize

    @property
    def sense(self) -> str:
        return "min" if self.minimize is not None else "max"


class PlotSpec(_Strict):
    """The two axes of the scatter/Pareto picture (expressions over the columns) and
    whether smaller (``min``) or larger (``max``) is better on each."""

    x: ExprText
    y: ExprText
    x_goal: Literal["min", "max"] = "min"
    y_goal: Literal["min", "max"] = "min"


class SweepSpec(_Strict):
    """A design sweep over variants of one mechanism."""

    name: Annotated[str, Field(min_length=1)] | None = None
    description: str = ""
    mechanism: Annotated[str, Field(min_length=1)]
    trajectories: Annotated[list[Annotated[str, Field(min_length=1)] | TrajectorySpec],
                            Field(min_length=1)]
    method: Literal["two-step", "simultaneous"] = "two-step"
    parameters: Annotated[list[ParameterSpec], Field(min_length=1)]
    samples: SamplesSpec = SamplesSpec()
    metrics: Annotated[list[Annotated[str, Field(min_length=1)]], Field(min_length=1)] | None = None
    constraints: list[ExprText] = []
    objective: ObjectiveSpec | None = None
    plot: PlotSpec | None = None
    best: Annotated[int, Field(ge=1)] = 10

    def trajectory_specs(self) -> list[TrajectorySpec]:
        return [TrajectorySpec(path=t) if isinstance(t, str) else t for t in self.trajectories]


def _real_loc(loc: tuple, data: Any) -> tuple:
    """The key path of ``loc`` in ``data``: pydantic's union-branch and validator tags
    (``str``, ``TrajectorySpec``, ``function-after[...]``) are not keys and are dropped."""
    out = []
    node = data
    for part in loc:
        if isinstance(node, dict) and isinstance(part, str) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        elif isinstance(node, dict) and isinstance(part, str) and not any(
                c in part for c in "[]-") and part not in ("str", "int", "float", "bool") \
                and not part[:1].isupper():
            node = None                                    # a missing or unknown key
        else:
            continue
        out.append(part)
    return tuple(out)


def _first_error(exc: ValidationError, lines: LineMap, file: str, data: Any) -> SweepError:
    errors = exc.errors(include_url=False)
    located = [(_real_loc(tuple(e["loc"]), data), e) for e in errors]
    depth = max(len(loc) for loc, _ in located)
    loc, err = next((loc, e) for loc, e in located if len(loc) == depth)
    same = [e for l, e in located if l == loc]
    msg, kind = err["msg"], err["type"]
    if kind == "extra_forbidden":
        msg = f"unknown key '{loc[-1]}' (a typo?); see docs/sweep.md for the keys"
    elif kind == "missing":
        msg = f"required key '{loc[-1]}' is missing"
    elif loc[:1] == ("trajectories",) and len(loc) == 2 and len(same) > 1:
        msg = f"a trajectory is a file name or {{path: ..., angle_unit: rad|deg}}, got {err.get('input')!r}"
    elif {e["type"] for e in same} >= {"int_type", "float_type"}:
        msg = f"Input should be a number, got {err.get('input')!r}"
    elif kind.endswith("_type") or kind in ("greater_than", "greater_than_equal", "less_than",
                                            "less_than_equal", "too_short", "too_long"):
        msg = f"{msg}, got {err.get('input')!r}"
    elif kind == "string_pattern_mismatch":
        what = "a key path such as gears.g41.teeth[0]" if loc and loc[-1] == "path" else \
            "an identifier (letters, digits, _)"
        msg = f"must be {what}, got {err.get('input')!r}"
    elif kind == "finite_number":
        msg = "must be a finite number (no NaN or infinity)"
    elif kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif kind == "literal_error":
        msg = f"{msg}, got {err.get('input')!r}"
    return SweepError(msg, file=file, key=key_path(loc) or None, line=lines.line_of(loc))


def parse_sweep(data: Any, lines: LineMap | None = None, file: str = "<sweep>") -> SweepSpec:
    """Validate plain data against :class:`SweepSpec`; raises :class:`SweepError`."""
    lines = lines or LineMap()
    if not isinstance(data, dict):
        raise SweepError("a sweep file is a mapping of keys (mechanism, trajectories,"
                         " parameters, ...)", file=file, line=lines.line_of(()))
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        raise _first_error(exc, lines, file, data) from None
    except ExprError as exc:                          # pragma: no cover - wrapped by pydantic
        raise SweepError(str(exc), file=file) from None
    columns: dict[str, int] = {}
    paths: dict[tuple, int] = {}
    for i, p in enumerate(spec.parameters):
        where = dict(file=file, key=f"parameters[{i}]", line=lines.line_of(("parameters", i)))
        if p.column in columns:
            raise SweepError(f"column {p.column!r} is also parameters[{columns[p.column]}];"
                             " give each parameter its own name", **where)
        columns[p.column] = i
        path = parse_path(p.path)
        for other, j in paths.items():
            if path[:len(other)] == other or other[:len(path)] == path:
                raise SweepError(f"path {p.path} overlaps parameters[{j}]"
                                 f" ({key_path(other)}); vary each value once", **where)
        paths[path] = i
        if p.expr is not None:
            try:
                Expr(p.expr).check_names(list(columns)[:-1], "earlier parameter")
            except ExprError as exc:
                raise SweepError(str(exc), file=file, key=f"parameters[{i}].expr",
                                 line=lines.line_of(("parameters", i, "expr"))) from None
    if spec.samples.method == "grid":
        for i, p in enumerate(spec.parameters):
            if p.kind in RANDOM:
                raise SweepError(f"a {p.kind} parameter is drawn at random; use samples:"
                                 " {method: random or lhs, n: ..., seed: ...}, or give values"
                                 " or a range", file=file, key=f"parameters[{i}].{p.kind}",
                                 line=lines.line_of(("parameters", i, p.kind)))
    return spec


def load_sweep_spec(path: str | Path) -> tuple[SweepSpec, LineMap]:
    """Read and validate a sweep file: (spec, line map)."""
    try:
        data, lines = load_yaml(path)
    except GrmError as exc:
        raise SweepError(exc.message.replace("a mechanism file", "a sweep file"),
                         file=exc.file, key=exc.key, line=exc.line) from None
    return parse_sweep(data, lines, str(path)), lines
