"""`grmtool sweep`: a design sweep on Dask (registered on the app by :func:`register`).

Dask, pyarrow and matplotlib are imported only when the command runs, so ``grmtool
--help`` stays fast.
"""
from __future__ import annotations

import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import _console, _user_errors


from .common import EngineChoice as Engine  # noqa: E402  (the one list of engines)


class TableFormat(str, Enum):
    parquet = "parquet"
    csv = "csv"


def sweep(
    sweep_file: Annotated[Path, typer.Argument(metavar="SWEEP", help="Sweep file (YAML).")],
    out: Annotated[Path, typer.Option("--out", help="Output folder: parts, results table, picture.")],
    scheduler: Annotated[Optional[str], typer.Option(
        "--scheduler", help="Address of a running Dask scheduler (tcp://host:port); default:"
                            " a local cluster on this machine.")] = None,
    workers: Annotated[Optional[int], typer.Option(
        "--workers", min=0, help="Worker processes of the local cluster (default: one per"
                                 " CPU); 0 runs in this process without Dask.")] = None,
    batch_size: Annotated[Optional[int], typer.Option(
        "--batch-size", min=1, help="Variants per task (default: about 8 tasks per worker,"
                                    " at most 50 variants each).")] = None,
    table_format: Annotated[Optional[TableFormat], typer.Option(
        "--format", help="Table format (default: parquet if pyarrow is installed, else csv).")] = None,
    resume: Annotated[bool, typer.Option(
        "--resume", help="Continue the sweep in --out: skip the variants already written.")] = False,
    force: Annotated[bool, typer.Option(
        "--force", help="Start over: replace the sweep in --out.")] = False,
    x: Annotated[Optional[str], typer.Option(
        "--x", help="Horizontal axis of the picture (a column or expression).")] = None,
    y: Annotated[Optional[str], typer.Option(
        "--y", help="Vertical axis of the picture (a column or expression).")] = None,
    objective: Annotated[Optional[str], typer.Option(
        "--objective", help="Rank the feasible variants by this expression (smallest first).")] = None,
    maximize: Annotated[Optional[bool], typer.Option(
        "--maximize/--minimize", help="Rank by the largest objective instead (default: the"
                                      " sweep file's, else minimize).")] = None,
    top: Annotated[Optional[int], typer.Option(
        "--top", min=1, help="How many of the best variants to print (default 10).")] = None,
    no_plot: Annotated[bool, typer.Option("--no-plot", help="Skip the picture.")] = False,
    engine: Annotated[Engine, typer.Option(
        "--engine", metavar="ENGINE", help="Engine of the inverse dynamics of the variants: auto (= compiled),"
                         " compiled (the topology kernel: one compile serves every variant of the"
                         " mechanism's topology; loaded or compiled once per worker process), generated (a kernel generated and compiled for each"
                         " variant, seconds each: for long trajectories only) or numpy (no"
                         " compile time; slower per variant).")] = Engine.auto,
    max_variants: Annotated[int, typer.Option(
        "--max-variants", metavar="N", help="Refuse a sweep of more variants than this (a typo"
                                            " in a range's num would ask for billions).")] = 100_000,
    no_friction: Annotated[bool, typer.Option(
        "--no-friction", help="Leave out the mechanism file's friction in every variant (the"
                              " frictionless model, for comparison).")] = False,
):
    """Run a design sweep: every variant of a mechanism over the same trajectories, on a
    Dask cluster; write one table row per variant, a Pareto picture, and print the best."""
    from ..errors import SweepError
    from ..sweep.finish import choose_view, finish_sweep
    from ..sweep.plan import plan_sweep
    from ..sweep.run import run_sweep
    if scheduler is not None and workers is not None:
        raise SweepError("--workers sizes the local cluster; a cluster at --scheduler has the"
                         " workers its owner started", key="--workers")
    con = _console()
    plan = plan_sweep(sweep_file, max_variants=max_variants)
    if no_friction:
        from ..sweep.run import without_friction
        plan = without_friction(plan)
    view = choose_view(plan, x=x, y=y, objective=objective, maximize=maximize, top=top)
    n_traj = len(plan.context.trajectories)
    con.print(f"{plan.spec.name or sweep_file.stem}: {plan.n} variants"
              f" ({plan.spec.samples.method}) of {plan.context.mech_file} over {n_traj}"
              f" trajector{'y' if n_traj == 1 else 'ies'} ({plan.info['samples']} samples)",
              markup=False)
    for w in plan.info.get("warnings", []):        # a trajectory that looks like degrees
        _console(stderr=True).print(f"warning: {w}", markup=False, soft_wrap=True)
    where = (scheduler if scheduler else "this process" if workers == 0
             else "a local Dask cluster")
    with _progress() as bar, _sigterm_as_interrupt() as term:
        try:
            outcome = run_sweep(plan, out, scheduler=scheduler, workers=workers,
                                batch_size=batch_size,
                                fmt=table_format.value if table_format else None,
                                resume=resume, force=force, progress=bar, engine=engine.value)
        except KeyboardInterrupt:
            _console(stderr=True).print(f"interrupted; the completed batches are in {out}/parts:"
                                        " rerun with --resume to continue", markup=False,
                                        soft_wrap=True)
            raise typer.Exit(143 if term.received else 130) from None
    done = _render(plan, outcome, view, finish_sweep(plan, outcome, view, plot=not no_plot),
                   con, where)
    if not done:
        raise typer.Exit(1)


class _sigterm_as_interrupt:
    """SIGTERM (what ``timeout``, ``kill`` and batch schedulers send) ends the sweep as
    Ctrl-C does: the batches done are kept, the workers stopped, ``--resume`` continues.
    Exit code 143 (128 + 15) instead of Ctrl-C's 130. Only in the main thread (a signal
    handler can be set nowhere else)."""

    def __enter__(self):
        import signal
        import threading
        self.received = False
        self._old = None
        if threading.current_thread() is threading.main_thread():
            def handler(signum, frame):
                self.received = True
                raise KeyboardInterrupt
            self._old = signal.signal(signal.SIGTERM, handler)
        return self

    def __exit__(self, *exc):
        import signal
        if self._old is not None:
            signal.signal(signal.SIGTERM, self._old)
        return False


class _progress:
    """A rich progress bar over variants on a terminal (stderr); silent otherwise."""

    def __enter__(self):
        self.bar = None
        if sys.stderr.isatty():
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeRemainingColumn)
            self.bar = Progress(TextColumn("sweeping"), BarColumn(), MofNCompleteColumn(),
                                TimeRemainingColumn(), console=_console(stderr=True),
                                transient=True)
            self.bar.__enter__()
            self.task = None
        return self

    def __call__(self, done: int, total: int) -> None:
        if self.bar is None:
            return
        if self.task is None:
            self.task = self.bar.add_task("sweep", total=total)
        self.bar.update(self.task, completed=done)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


#: The unit of a parameter by the last key of its path (SI, as in the mechanism file);
#: angles follow the file's angle_unit.
PARAM_UNITS = {"mass": "kg", "com": "m", "contact": "m", "a": "m", "d": "m", "offset": "m",
               "at": "m", "module": "m", "face_width": "m", "pitch_diameter": "m",
               "teeth": "-", "C": "N", "C0": "N", "fw": "-", "peak_torque": "N m",
               "continuous_torque": "N m", "max_speed": "rad/s", "max_power": "W",
               "axial": "kg m²", "transverse": "kg m²", "xx": "kg m²", "yy": "kg m²",
               "zz": "kg m²", "xy": "kg m²", "xz": "kg m²", "yz": "kg m²",
               "life_hours": "h", "gravity": "m/s²", "force": "N", "moment": "N m"}


def _header(col: str, plan) -> str:
    """A column of the best table with its unit, where the column says it: a metric's
    unit, or a parameter's by its key path."""
    from ..sweep.metrics import resolve_metric
    if col in plan.metric_columns:
        try:
            unit = resolve_metric(col.split(".", 1)[0]).unit
        except KeyError:
            unit = ""
        return f"{col} [{unit or '-'}]"
    for p in plan.spec.parameters:
        if p.column == col:
            import re
            keys = [k for k in re.split(r"[.\[\]]", p.path) if k and not k.isdigit()]
            last = keys[-1] if keys else ""
            if last in ("theta", "alpha", "pressure_angle", "angle"):
                return f"{col} [{plan.mechanism.angle_unit}]"
            unit = PARAM_UNITS.get(last)
            return f"{col} [{unit}]" if unit else col
    return col


def _render(plan, outcome, view, fin, con, where) -> bool:
    from rich.markup import escape
    from rich.table import Table
    c = fin.counts
    rate = outcome.ran / outcome.seconds if outcome.seconds > 0 and outcome.ran else 0.0
    con.print(f"{len(fin.rows)} of {plan.n} variants: {c.get('ok', 0)} ok, {c.get('invalid', 0)}"
              f" invalid, {c.get('error', 0)} error"
              + (f"; {outcome.skipped} from earlier runs" if outcome.skipped else "")
              + (f"; ran {outcome.ran} in {outcome.seconds:.1f} s ({rate:.1f} variants/s,"
                 f" {outcome.workers or where})" if outcome.ran else ""), markup=False)
    invalid = [r for r in fin.rows if r["status"] != "ok"]
    if invalid:
        con.print(f"first {invalid[0]['status']} variant ({invalid[0]['variant']}):"
                  f" {invalid[0]['error']}", markup=False, soft_wrap=True)
    r = fin.ranking
    n_feasible = sum(r.feasible)
    if view.objective is not None:
        if r.best:
            word = "smallest" if view.sense == "min" else "largest"
            t = Table(title=f"best {len(r.best)} of {n_feasible} feasible ({word}"
                            f" {view.objective.text})", title_justify="left")
            cols = list(plan.param_columns)
            extra = [e.text for e in (view.x, view.y) if e is not None
                     and e.text != view.objective.text and e.text not in cols]
            obj = view.objective.text
            obj_head = ("objective" + _header(obj, plan)[len(obj):]
                        if _header(obj, plan) != obj else "objective")
            for h in ["variant", *(_header(c, plan) for c in cols), obj_head,
                      *(_header(e, plan) for e in extra)]:
                t.add_column(escape(h), justify="right")
            for i in r.best:
                row = fin.rows[i]
                cells = [str(row["variant"]), *(_fmt(row[k]) for k in cols), _fmt(r.objective[i])]
                if view.x is not None and view.x.text in extra:
                    cells.append(_fmt(r.x[i]))
                if view.y is not None and view.y.text in extra:
                    cells.append(_fmt(r.y[i]))
                t.add_row(*cells)
            con.print(t)
        else:
            con.print(f"no feasible variant ({len(view.constraints)} constraints)", markup=False)
    else:
        con.print(f"{n_feasible} feasible; give --objective (or objective: in the sweep file)"
                  " to rank them", markup=False)
    files = ([fin.table.name] + ([fin.best.name.replace(".json", ".csv/.json")] if fin.best else [])
             + ([fin.plot.name] if fin.plot else []))
    con.print(f"results written to {outcome.folder.path}/ ({', '.join(files)})", markup=False)
    if view.x is None and fin.rows:
        con.print("no picture: give --x and --y (or plot: in the sweep file)", markup=False)
    ok = outcome.complete and not outcome.failed
    if outcome.failed:
        ids, msg = outcome.failed[0]
        n = sum(len(i) for i, _ in outcome.failed)
        _console(stderr=True).print(
            f"{len(outcome.failed)} batches ({n} variants) failed, first (variants {ids[0]}-"
            f"{ids[-1]}): {msg}; rerun with --resume to retry them", markup=False,
            soft_wrap=True)
    elif not outcome.complete:
        _console(stderr=True).print(f"{plan.n - len(fin.rows)} variants are missing; rerun with"
                                    " --resume", markup=False)
    return ok


def register(app: typer.Typer) -> None:
    """Add the ``sweep`` command to ``app``."""
    app.command("sweep")(_user_errors(sweep))
