"""``grmtool report``: the sizing report of gears, bearings and motors (exit code by its
verdict)."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import ENGINE_HELP, AngleUnit, EngineChoice, Space, _console, _user_errors
from .progress import with_progress


def report(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML) with its sizing keys.")],
    trajectory: Annotated[Optional[Path], typer.Argument(help="Trajectory file (CSV or Parquet), analysed now; or use --results.")] = None,
    results: Annotated[Optional[Path], typer.Option("--results", help="Reuse this analysis folder instead of a trajectory.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="Report folder (written whole or not at all); default with --results: that folder.")] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG plots.")] = False,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angle columns of the trajectory.")] = AngleUnit.rad,
    space: Annotated[Space, typer.Option(help="Columns are primary joints, or actuators (Θ = A⁻ᵀ Q).")] = Space.joints,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing result folder.")] = False,
    engine: Annotated[EngineChoice, typer.Option("--engine", metavar="ENGINE", help=ENGINE_HELP)] = EngineChoice.auto,
    no_friction: Annotated[bool, typer.Option("--no-friction", help="Size from the frictionless model (the file's friction left out).")] = False,
):
    """Size gears, bearings and motors from the load histories of a duty cycle:
    pass/fail per part, the size that would pass, report.md, report.json and plots.
    Exit code 0: pass (every part checked and passes); 1: a part fails; 3: incomplete
    (a part lacks the data to be checked; the report says which); 2: bad input. The
    report is written in the first three cases."""
    from ..sizing import run_report
    from .report_render import report_tables
    run = run_report(mechanism, trajectory, results=results, out=out, force=force,
                     plots=not no_plots, angle_unit=angle_unit.value, space=space.value,
                     runner=with_progress, engine=engine.value, no_friction=no_friction)
    con = _console()
    for w in run.warnings:
        _console(stderr=True).print(f"warning: {w}", markup=False, soft_wrap=True)
    report_tables(run.report.data, con)
    con.print(f"report written to {run.folder}/", markup=False)
    from ..sizing.report import EXIT_CODES
    code = EXIT_CODES[run.report.data["status"]]
    if code:
        raise typer.Exit(code)


def register(app: typer.Typer) -> None:
    """Add the ``report`` command to ``app``."""
    app.command()(_user_errors(report))
