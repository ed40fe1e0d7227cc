"""The variants of a sweep: their parameter values (grid, random, Latin hypercube) and
how a parameter path is applied to the mechanism's data.

A variant is its id (0, 1, ... in generation order, the same on every run of the same
sweep file) and the value of every parameter column. Generation is deterministic: a
grid is the Cartesian product in file order (the first parameter varies slowest);
``random`` draws variant by variant, parameter by parameter, from
``numpy.random.default_rng(seed)``; ``lhs`` stratifies each sampled parameter into ``n``
equal-probability bins, one sample per bin, bins paired by independent permutations.
List and range parameters take part in random and LHS sampling as uniform choices
among their values. ``expr`` parameters are computed last, in file order.

Paths: ``gears.g41.teeth[0]`` is ``("gears", "g41", "teeth", 0)``. A path must lead
through keys and list items that exist in the base mechanism, except that its last keys
may be new where the schema allows them (``payload.mass`` in a mechanism without a
payload); new names in the named collections (links, joints, gears, actuators) are
refused, since they are a typo far more often than an intent.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from statistics import NormalDist
from typing import Any

import numpy as np

from ..errors import SweepError
from ..schema.yamlio import LineMap, key_path
from .expr import Expr, ExprError
from .keypath import get_path, parse_path, set_path  # noqa: F401 (also from here)
from .spec import ParameterSpec, SweepSpec

COLLECTIONS = ("links", "joints", "gears", "actuators")


@dataclass(frozen=True)
class Variant:
    """One design: ``values`` per parameter column (Python numbers, lists, ...);
    ``error`` when a derived value could not be computed (the variant is invalid)."""

    id: int
    values: dict
    error: str | None = None


def apply_values(base: dict, paths: dict[str, tuple], values: dict) -> dict:
    """The mechanism data of a variant: ``base`` with each column's value at its path."""
    data = base
    for column, path in paths.items():
        data = set_path(data, path, values[column])
    return data


def check_path(base: dict, param: ParameterSpec, index: int, lines: LineMap, file: str,
               mech_file: str) -> tuple:
    """Parse ``param.path`` and check it against the base mechanism's data."""
    where = dict(file=file, key=f"parameters[{index}].path",
                 line=lines.line_of(("parameters", index, "path")))
    path = parse_path(param.path)
    node: Any = base
    for depth, part in enumerate(path):
        here = key_path(path[:depth + 1])
        if isinstance(part, int):
            if not isinstance(node, list):
                raise SweepError(f"{key_path(path[:depth]) or 'the file'} is not a list in"
                                 f" {mech_file}; {here} cannot be indexed", **where)
            if part >= len(node):
                raise SweepError(f"{key_path(path[:depth])} has {len(node)} items in"
                                 f" {mech_file}; {here} does not exist", **where)
            node = node[part]
            continue
        if not isinstance(node, dict):
            raise SweepError(f"{key_path(path[:depth])} is not a mapping in {mech_file};"
                             f" {here} does not exist", **where)
        if part not in node:
            if depth == 1 and path[0] in COLLECTIONS:
                names = ", ".join(node) or "none"
                raise SweepError(f"{mech_file} has no {path[0][:-1]} named {part!r} (there"
                                 f" are: {names})", **where)
            first_index = next((i for i in range(depth, len(path))
                                if isinstance(path[i], int)), None)
            if first_index is not None:
                raise SweepError(f"{here} is not in {mech_file}, so it has no items; vary"
                                 f" the whole list {key_path(path[:first_index])} instead",
                                 **where)
            return path                          # new keys from here on; the schema checks them
        node = node[part]
    return path


def _natural(x: Any) -> Any:
    """numpy scalars and arrays -> Python numbers and lists (the schema is strict)."""
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, list):
        return [_natural(v) for v in x]
    return x


def _as_base_type(value: Any, base_value: Any) -> Any:
    """A whole float where the base mechanism has an int (teeth) becomes that int."""
    if (type(base_value) is int and isinstance(value, float) and value.is_integer()):
        return int(value)
    return value


def discrete_values(p: ParameterSpec) -> list:
    if p.values is not None:
        return [_natural(v) for v in p.values]
    r = p.range
    if r.num == 1:
        return [r.start]
    vals = np.linspace(r.start, r.stop, r.num)
    step = (r.stop - r.start) / (r.num - 1)
    if type(r.start) is int and type(r.stop) is int and float(step).is_integer():
        return [int(round(v)) for v in vals]
    return [float(v) for v in vals]


def _draw(p: ParameterSpec, rng: np.random.Generator, choices: list | None) -> Any:
    if choices is not None:
        return choices[int(rng.integers(len(choices)))]
    if p.uniform is not None:
        return float(rng.uniform(p.uniform.low, p.uniform.high))
    if p.normal is not None:
        return float(rng.normal(p.normal.mean, p.normal.std))
    return int(rng.integers(p.integer.low, p.integer.high + 1))


_STD_NORMAL = NormalDist()


def _from_unit(p: ParameterSpec, u: float, choices: list | None) -> Any:
    """Map u in [0, 1) through the parameter's inverse distribution."""
    if choices is not None:
        return choices[min(int(u * len(choices)), len(choices) - 1)]
    if p.uniform is not None:
        return float(p.uniform.low + u * (p.uniform.high - p.uniform.low))
    if p.normal is not None:
        z = _STD_NORMAL.inv_cdf(min(max(u, 1e-12), 1.0 - 1e-12))
        return float(p.normal.mean + p.normal.std * z)
    lo, hi = p.integer.low, p.integer.high
    return min(lo + int(u * (hi - lo + 1)), hi)


def latin_hypercube(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """(n, d) samples in [0, 1): in each column exactly one sample per bin [k/n, (k+1)/n)."""
    u = np.empty((n, d))
    for j in range(d):
        u[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return u


# a sweep with more variants than this is refused before any is generated (a typo such
# as ``num: 100000`` on two parameters would otherwise ask for 1e10); the CLI's
# --max-variants raises it
MAX_VARIANTS = 100_000          # (the plan holds every variant: ~1 KB each)


def variant_count(spec: SweepSpec) -> int:
    """How many variants the sweep has, counted without generating them."""
    s = spec.samples
    if s.method != "grid":
        return int(s.n)
    count = 1
    for p in spec.parameters:
        if p.expr is None:
            count *= len(p.values) if p.values is not None else int(p.range.num)
    return count


def generate(spec: SweepSpec, base: dict, paths: dict[str, tuple]) -> list[Variant]:
    """Every variant of the sweep, in id order."""
    sampled = [p for p in spec.parameters if p.expr is None]
    derived = [p for p in spec.parameters if p.expr is not None]
    choices = {p.column: (discrete_values(p) if p.kind in ("values", "range") else None)
               for p in sampled}
    rows: list[dict] = []
    s = spec.samples
    if s.method == "grid":
        for combo in itertools.product(*(choices[p.column] for p in sampled)):
            rows.append(dict(zip((p.column for p in sampled), combo)))
    elif s.method == "random":
        rng = np.random.default_rng(s.seed)
        for _ in range(s.n):
            rows.append({p.column: _draw(p, rng, choices[p.column]) for p in sampled})
    else:
        rng = np.random.default_rng(s.seed)
        u = latin_hypercube(s.n, len(sampled), rng)
        for i in range(s.n):
            rows.append({p.column: _from_unit(p, float(u[i, j]), choices[p.column])
                         for j, p in enumerate(sampled)})
    exprs = {p.column: Expr(p.expr) for p in derived}
    out = []
    for vid, row in enumerate(rows):
        error = None
        for p in derived:
            if error is None:
                try:
                    row[p.column] = _natural(exprs[p.column].evaluate(row))
                except ExprError as exc:
                    error = f"parameter {p.column}: {exc}"
                    row[p.column] = None
            else:
                row[p.column] = None
        for column, path in paths.items():
            row[column] = _as_base_type(_natural(row[column]), get_path(base, path, None))
        out.append(Variant(vid, {p.column: row[p.column] for p in spec.parameters}, error))
    return out

