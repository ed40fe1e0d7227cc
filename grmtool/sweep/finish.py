"""After the runs: rank the rows, write the merged table and draw the picture.

:func:`choose_view` fixes (and checks, before anything runs) the constraints, the
objective and the plot axes, from the sweep file or the command line;
:func:`finish_sweep` applies them to the rows of a run.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from ..errors import SweepError
from .expr import Expr, ExprError
from .plan import SweepPlan
from .run import SweepOutcome
from .select import Ranking, rank

PLOT_FILE = "pareto.png"
#: The best feasible variants by the objective, best first (docs/sweep.md).
BEST_CSV = "best.csv"
BEST_JSON = "best.json"


@dataclass(frozen=True)
class View:
    constraints: list[Expr]
    objective: Expr | None
    sense: str
    x: Expr | None
    y: Expr | None
    goals: tuple[str, str]
    top: int


def _expr(text: str, known, what: str) -> Expr:
    try:
        e = Expr(text)
        e.check_names(known)
    except ExprError as exc:
        raise SweepError(str(exc), key=what) from None
    return e


def choose_view(plan: SweepPlan, *, x: str | None = None, y: str | None = None,
                objective: str | None = None, maximize: bool | None = None,
                top: int | None = None) -> View:
    """The sweep file's constraints/objective/plot, with command-line overrides
    (``--x``, ``--y``, ``--objective``, ``--maximize``, ``--top``) checked against the
    table's columns."""
    spec = plan.spec
    known = list(plan.param_columns) + list(plan.metric_columns)
    constraints = [Expr(c) for c in spec.constraints]     # checked by plan_sweep
    if objective is not None:
        obj = _expr(objective, known, "--objective")
        sense = "max" if maximize else "min"
    elif spec.objective is not None:
        obj = Expr(spec.objective.text)
        sense = spec.objective.sense if maximize is None else ("max" if maximize else "min")
    else:
        obj, sense = None, "min"
    px = spec.plot.x if spec.plot else None
    py = spec.plot.y if spec.plot else None
    goals = (spec.plot.x_goal, spec.plot.y_goal) if spec.plot else ("min", "min")
    ex = _expr(x, known, "--x") if x is not None else (Expr(px) if px else None)
    ey = _expr(y, known, "--y") if y is not None else (Expr(py) if py else None)
    if (ex is None) != (ey is None):
        raise SweepError("the plot needs both axes: give --x and --y (or plot: {x, y} in the"
                         " sweep file)", key="--x" if ex is None else "--y")
    return View(constraints, obj, sense, ex, ey, goals, top or spec.best)


@dataclass(frozen=True)
class Finished:
    rows: list[dict]
    ranking: Ranking
    table: Path
    plot: Path | None
    counts: Counter
    best: Path | None = None


def finish_sweep(plan: SweepPlan, outcome: SweepOutcome, view: View,
                 plot: bool = True) -> Finished:
    """Rank the rows, write ``results.<format>`` (with ``feasible``, ``objective`` and
    ``pareto`` columns) and ``pareto.png`` (when there are two axes)."""
    rows = outcome.rows
    r = rank(rows, constraints=view.constraints, objective=view.objective, sense=view.sense,
             x=view.x, y=view.y, goals=view.goals, top=view.top)
    table_rows = [dict(row, feasible=f, objective=o, pareto=p)
                  for row, f, o, p in zip(rows, r.feasible, r.objective, r.pareto)]
    folder = outcome.folder
    cols = plan.columns.extended([("feasible", "bool"), ("objective", "float"),
                                  ("pareto", "bool")])
    table = folder.write_table(table_rows, cols)
    best = write_best(folder.path, table_rows, r, view, cols)
    png = None
    if plot and view.x is not None and rows:
        from .plot import axis_label, save_pareto
        title = plan.spec.name or Path(plan.file).stem
        png = save_pareto(rows, r, axis_label(view.x.text), axis_label(view.y.text),
                          folder.path / PLOT_FILE, title)
    return Finished(table_rows, r, table, png, Counter(row["status"] for row in rows), best)


def write_best(folder: Path, table_rows: list[dict], r: Ranking, view: View, cols) -> Path:
    """``best.csv`` (the table's columns, with ``rank`` first) and ``best.json`` (the
    ranking: objective, sense, constraints, and the rows) of the best feasible variants,
    best first; empty (no rows) without an objective or a feasible variant. Both are
    written atomically and replaced on every run (also with --resume)."""
    import json
    import os
    import uuid
    from .table import write_rows
    best_rows = [{"rank": n + 1, **table_rows[i]} for n, i in enumerate(r.best)]
    write_rows(folder / BEST_CSV, best_rows, _with_rank(cols), "csv")
    data = {"objective": view.objective.text if view.objective is not None else None,
            "sense": view.sense if view.objective is not None else None,
            "constraints": [c.text for c in view.constraints],
            "feasible": sum(r.feasible), "variants": len(table_rows),
            "best": [_json_safe(row) for row in best_rows]}
    path = folder / BEST_JSON
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    tmp.write_text(json.dumps(data, indent=2, allow_nan=False))
    os.replace(tmp, path)
    return path


def _with_rank(cols):
    from .table import Columns
    return Columns(("rank",) + tuple(cols.names), ("int",) + tuple(cols.kinds))


def _json_safe(row: dict) -> dict:
    import math
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in row.items()}
