"""The sweep's picture: a scatter of two axes over the variants that ran, feasible
variants marked, the Pareto front of the feasible ones highlighted."""
from __future__ import annotations

import ast
from pathlib import Path

from ..view.plots import _pyplot
from .select import Ranking


def column_unit(column: str) -> str | None:
    """The unit of a metric column ``<metric>.<item>`` (None when unknown: a parameter,
    or a metric without a unit)."""
    from .metrics import METRICS
    metric = METRICS.get(column.split(".", 1)[0]) if "." in column else None
    return (metric.unit or None) if metric is not None else None


def expression_unit(text: str, unit_of=column_unit) -> str | None:
    """The unit of an axis expression when it follows from its columns: a column; a sum,
    difference, max/min/abs of terms of one unit; a term times or over a number. None
    when it does not (e.g. a product of two columns)."""
    from .expr import Expr, _column_name
    try:
        tree = Expr(text)._tree
    except Exception:
        return None
    NUMBER = ""

    def unit(node):
        name = _column_name(node)
        if name is not None:
            return unit_of(name)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            if node.func.id == "col" and node.args and isinstance(node.args[0], ast.Constant):
                return unit_of(str(node.args[0].value))
            if node.func.id in ("max", "min", "abs"):
                units = {unit(a) for a in node.args}
                return units.pop() if len(units) == 1 else None
            return None
        if isinstance(node, ast.Constant):
            return NUMBER
        if isinstance(node, ast.UnaryOp):
            return unit(node.operand)
        if isinstance(node, ast.BinOp):
            a, b = unit(node.left), unit(node.right)
            if isinstance(node.op, (ast.Add, ast.Sub)):
                return a if a == b else None
            if isinstance(node.op, (ast.Mult, ast.Div)):
                if b == NUMBER:
                    return a
                if a == NUMBER and isinstance(node.op, ast.Mult):
                    return b
            return None
        return None
    u = unit(tree)
    return u or None


def axis_label(text: str) -> str:
    """An axis expression with its unit, e.g. ``rms_torque.M1 + rms_torque.M2 [N m]``."""
    u = expression_unit(text)
    return f"{text} [{u}]" if u else text


def plot_pareto(rows: list[dict], ranking: Ranking, x_label: str, y_label: str,
                title: str = "", ax=None):
    """Axes with: infeasible variants (grey x), feasible ones (blue dots), the Pareto
    front (red, joined in order), the best by the objective (star)."""
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 5))
    pts = [(i, ranking.x[i], ranking.y[i]) for i in range(len(rows))
           if ranking.x[i] is not None and ranking.y[i] is not None]
    infeasible = [(a, b) for i, a, b in pts if not ranking.feasible[i]]
    feasible = [(a, b) for i, a, b in pts if ranking.feasible[i]]
    front = sorted((a, b) for i, a, b in pts if ranking.pareto[i])
    if infeasible:
        ax.scatter(*zip(*infeasible), marker="x", color="0.6", s=18, linewidths=0.8,
                   label=f"infeasible ({len(infeasible)})")
    if feasible:
        ax.scatter(*zip(*feasible), color="tab:blue", s=16, label=f"feasible ({len(feasible)})")
    if front:
        ax.plot(*zip(*front), color="tab:red", lw=1.2, marker="o", ms=5,
                label=f"Pareto front ({len(front)})")
    if ranking.best:
        b = ranking.best[0]
        if ranking.x[b] is not None and ranking.y[b] is not None:
            ax.scatter([ranking.x[b]], [ranking.y[b]], marker="*", s=180, color="gold",
                       edgecolors="black", zorder=5,
                       label=f"best objective (variant {rows[b]['variant']})")
    others = sum(1 for r in rows if r.get("status") != "ok")
    if others:
        ax.plot([], [], " ", label=f"not plotted: {others} invalid/error")
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def save_pareto(rows, ranking, x_label, y_label, path: Path, title: str = "") -> Path:
    from ..view.plots import save
    save(plot_pareto(rows, ranking, x_label, y_label, title), path)
    return Path(path)
