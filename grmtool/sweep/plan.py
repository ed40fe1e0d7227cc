"""A sweep's plan: the sweep file read and checked, the base mechanism compiled, the
trajectories read, the variants generated and the table's columns fixed — everything
the client knows before any work is sent out. Every check that can fail does so here,
before the first variant runs."""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from ..errors import SweepError
from ..model.compile import compile_mechanism
from ..model.mechanism import Mechanism
from ..schema import MechanismSpec, parse_spec
from ..schema.yamlio import LineMap, key_path, load_yaml
from ..trajectory import Trajectory, read_trajectory_csv
from .expr import Expr, ExprError
from .metrics import DEFAULT_METRICS, resolve_metric
from .spec import RESERVED_COLUMNS, SweepSpec, load_sweep_spec
from .table import Columns, column_kind
from .variants import Variant, apply_values, check_path, generate


@dataclass(frozen=True)
class Context:
    """What every variant needs, sent to the workers once: the base mechanism's data and
    line map, where each parameter column goes, the trajectories, the metric names."""

    base: dict
    lines: LineMap
    mech_file: str
    paths: dict[str, tuple]
    trajectories: tuple[tuple[str, Trajectory], ...]
    metrics: tuple[str, ...]
    metric_columns: tuple[str, ...]
    method: str = "two-step"
    engine: str = "auto"       # inverse_dynamics engine; "auto" is what grmtool.analyze uses


@dataclass(frozen=True)
class MixtureInput:
    """A sweep trajectory that is a duty-cycle file (:mod:`grmtool.trajectory.mixture`): its motions
    (name, share, ...) with their trajectories, read once by the client."""

    motions: tuple                       # of grmtool.trajectory.mixture.Motion
    trajectories: tuple[Trajectory, ...]

    @property
    def samples(self) -> int:
        return sum(int(t.t.shape[0]) for t in self.trajectories)

    @property
    def warnings(self) -> tuple[str, ...]:
        return tuple(w for t in self.trajectories for w in t.warnings)

    @property
    def t(self) -> np.ndarray:
        """The motions' sample times one after the other (each motion's own clock): its
        length is the samples a variant runs, as a trajectory's ``t``."""
        return np.concatenate([t.t for t in self.trajectories])


def read_whole_trajectory(path, mech: Mechanism, angle_unit: str = "rad",
                          space: str = "joints") -> Trajectory:
    """A trajectory file (CSV or Parquet) read whole (its chunks joined)."""
    from ..trajectory.stream import read_trajectory
    return read_trajectory(path, mech.primary_joint_names, angle_unit=angle_unit, space=space,
                           actuator_names=mech.actuator_names, structure_matrix=mech.A)


def _read_mixture_input(path: Path, mech: Mechanism) -> MixtureInput:
    from ..trajectory.mixture import read_mixture
    motions = read_mixture(path)
    return MixtureInput(tuple(motions), tuple(
        read_whole_trajectory(m.trajectory, mech, m.angle_unit, m.space) for m in motions))


def motion_column(column: str, motion: str) -> str:
    """The column of a metric over one motion of a mixture: ``<column>.<motion>``."""
    return f"{column}.{motion}"


@dataclass(frozen=True)
class SweepPlan:
    spec: SweepSpec
    file: str
    mechanism: Mechanism
    context: Context
    variants: list[Variant]
    param_columns: tuple[str, ...]
    metric_columns: tuple[str, ...]
    columns: Columns
    fingerprint: str
    info: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return len(self.variants)


def _trajectory_digest(traj: Trajectory) -> str:
    h = hashlib.sha256()
    for a in (traj.t, traj.theta, traj.theta_d, traj.theta_dd, traj.load_force,
              traj.load_moment):
        h.update(b"-" if a is None else np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()


def _mixture_digest(mix: MixtureInput) -> str:
    h = hashlib.sha256()
    for m, t in zip(mix.motions, mix.trajectories):
        h.update(f"{m.name}|{m.share!r}|".encode())
        h.update(_trajectory_digest(t).encode())
    return h.hexdigest()


def _check_new_keys(base: dict, paths: dict[str, tuple], variants: list[Variant],
                    spec: SweepSpec, lines: LineMap, file: str) -> None:
    """A path that creates keys must create keys the mechanism schema knows."""
    if not variants:
        return
    data = apply_values(base, paths, variants[0].values)
    try:
        MechanismSpec.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors(include_url=False):
            if err["type"] != "extra_forbidden":
                continue
            loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and "[" in p))
            for i, p in enumerate(spec.parameters):
                path = paths[p.column]
                if loc[:len(path)] == path or path[:len(loc)] == loc:
                    raise SweepError(f"{key_path(loc)} is no key of a mechanism file (see"
                                     " `grmtool schema`)", file=file,
                                     key=f"parameters[{i}].path",
                                     line=lines.line_of(("parameters", i, "path"))) from None


def _fingerprint(spec: SweepSpec, base: dict, digests: list[str], metric_names) -> str:
    payload = {
        "mechanism": base,
        "trajectories": [[t.model_dump(), d] for t, d in zip(spec.trajectory_specs(), digests)],
        "method": spec.method,
        "parameters": [p.model_dump() for p in spec.parameters],
        "samples": spec.samples.model_dump(),
        "metrics": list(metric_names),
    }
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def check_expression(text: str, known, *, file: str, key: str, line: int | None) -> Expr:
    try:
        expr = Expr(text)
        expr.check_names(known)
    except ExprError as exc:
        raise SweepError(str(exc), file=file, key=key, line=line) from None
    return expr


def plan_sweep(path: str | Path, max_variants: int | None = None) -> SweepPlan:
    """Read a sweep file and everything it names; raises :class:`GrmError` subclasses
    (the sweep file's, the base mechanism's or a trajectory's error). A sweep of more
    than ``max_variants`` (default :data:`~grmtool.sweep.variants.MAX_VARIANTS`) variants
    is refused at once, before any is generated."""
    from .variants import MAX_VARIANTS, variant_count
    path = Path(path)
    spec, lines = load_sweep_spec(path)
    file = str(path)
    limit = MAX_VARIANTS if max_variants is None else max_variants
    count = variant_count(spec)
    if count > limit:
        raise SweepError(f"the sweep has {count:,} variants, more than the limit of {limit:,};"
                         " check the ranges' num and samples.n (a typo?), or raise the limit"
                         " with --max-variants", file=file, key="samples",
                         line=lines.line_of(("samples",)))
    folder = path.parent
    mech_path = folder / spec.mechanism
    mech_file = str(mech_path)
    base, mech_lines = load_yaml(mech_path)
    mech = compile_mechanism(parse_spec(base, mech_lines, mech_file), mech_lines, mech_file)
    paths = {p.column: check_path(base, p, i, lines, file, mech_file)
             for i, p in enumerate(spec.parameters)}

    from ..trajectory.mixture import is_mixture_file
    trajectories = []
    for t in spec.trajectory_specs():
        if is_mixture_file(t.path):          # a duty-cycle file: a mixture of motions
            traj = _read_mixture_input(folder / t.path, mech)
        else:
            traj = read_trajectory_csv(folder / t.path, mech.primary_joint_names,
                                       angle_unit=t.angle_unit)
        trajectories.append((t.path, traj))

    names = list(spec.metrics) if spec.metrics is not None else list(DEFAULT_METRICS)
    metric_columns: list[str] = []
    for i, name in enumerate(names):
        try:
            metric = resolve_metric(name)
        except KeyError as exc:
            raise SweepError(exc.args[0], file=file, key=f"metrics[{i}]",
                             line=lines.line_of(("metrics", i))) from None
        metric_columns += metric.columns(mech)
    motion_names = list(dict.fromkeys(m.name for _, tr in trajectories
                                      if isinstance(tr, MixtureInput) for m in tr.motions))
    overall = list(metric_columns)
    for motion in motion_names:
        for col in overall:
            name = motion_column(col, motion)
            if name in metric_columns:
                raise SweepError(f"the column {name!r} of motion '{motion}' is also another"
                                 " metric's column; rename the motion", file=file,
                                 key="trajectories")
            metric_columns.append(name)
    param_columns = [p.column for p in spec.parameters]
    for i, col in enumerate(param_columns):
        if col in metric_columns or col in RESERVED_COLUMNS:
            raise SweepError(f"the column {col!r} is also a metric or a reserved column;"
                             " give the parameter another name", file=file,
                             key=f"parameters[{i}]", line=lines.line_of(("parameters", i)))

    variants = generate(spec, base, paths)
    _check_new_keys(base, paths, variants, spec, lines, file)
    known = param_columns + metric_columns
    for i, text in enumerate(spec.constraints):
        check_expression(text, known, file=file, key=f"constraints[{i}]",
                         line=lines.line_of(("constraints", i)))
    if spec.objective is not None:
        check_expression(spec.objective.text, known, file=file, key="objective",
                         line=lines.line_of(("objective",)))
    if spec.plot is not None:
        for axis in ("x", "y"):
            check_expression(getattr(spec.plot, axis), known, file=file, key=f"plot.{axis}",
                             line=lines.line_of(("plot", axis)))

    kinds = [column_kind([v.values[c] for v in variants]) for c in param_columns]
    columns = Columns(
        ("variant",) + tuple(param_columns) + tuple(metric_columns) + ("status", "error", "seconds"),
        ("int",) + tuple(kinds) + ("float",) * len(metric_columns) + ("str", "str", "float"))
    digests = [_trajectory_digest(t) if not isinstance(t, MixtureInput) else
               _mixture_digest(t) for _, t in trajectories]
    context = Context(base=base, lines=mech_lines, mech_file=mech_file, paths=paths,
                      trajectories=tuple(trajectories), metrics=tuple(names),
                      metric_columns=tuple(metric_columns), method=spec.method)
    info = {"sweep_file": file, "mechanism": mech_file, "variants": len(variants),
            "trajectories": [t for t, _ in trajectories],
            "samples": sum(t.samples if isinstance(t, MixtureInput) else int(t.t.shape[0])
                           for _, t in trajectories),
            "warnings": [w for _, t in trajectories for w in t.warnings]}
    return SweepPlan(spec=spec, file=file, mechanism=mech, context=context, variants=variants,
                     param_columns=tuple(param_columns), metric_columns=tuple(metric_columns),
                     columns=columns, fingerprint=_fingerprint(spec, base, digests, names),
                     info=info)


__all__ = ["Context", "MixtureInput", "SweepPlan", "motion_column", "plan_sweep", "check_expression"]
