"""grmtool's commands. Each opens its input, calls one API function, renders.

Library errors (:class:`grmtool.errors.GrmError`) become one line on stderr and exit code
2, in one place (:func:`main`); ``--debug`` shows the traceback instead.
"""
from __future__ import annotations

import json
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

def _flags_without_type() -> None:
    """Show a boolean flag in --help as the flag it is (``--force``, ``--maximize /
    --minimize``), not followed by ``<bool>`` as typer 0.2x prints it: the flag takes no
    value."""
    option = getattr(typer.core, "TyperOption", None)
    shown = getattr(option, "display_type_rich", None)
    if shown is None or getattr(shown, "_grmtool", False):
        return

    def display_type_rich(self, ctx):
        if getattr(self, "is_flag", False) and not getattr(self, "count", False):
            return None
        return shown(self, ctx)
    display_type_rich._grmtool = True
    option.display_type_rich = display_type_rich


_flags_without_type()


class _OneLineErrors(typer.core.TyperGroup):
    """Usage errors (a bad option, a missing argument) as one line on stderr, exit 2."""

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        try:
            from typer._click.exceptions import ClickException, NoArgsIsHelpError
            from typer.exceptions import Abort
        except ImportError:                      # typer with a separate click
            from click.exceptions import Abort, ClickException, NoArgsIsHelpError
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except NoArgsIsHelpError as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except ClickException as exc:
            ctx = getattr(exc, "ctx", None)
            hint = f" (see: {ctx.command_path} --help)" if ctx is not None else ""
            print(f"error: {exc.format_message()}{hint}", file=sys.stderr)
            sys.exit(exc.exit_code)
        except Abort:
            print("interrupted; no results were written", file=sys.stderr)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(cls=_OneLineErrors, add_completion=False, no_args_is_help=True,
                  pretty_exceptions_enable=False, help="Design analysis of geared robotic mechanisms: structure, two-step"
                       " inverse dynamics, gear, bearing and motor loads.")
_state = {"debug": False}


def _user_errors(fn):
    """Map library errors to one line on stderr and exit code 2 (``--debug``: traceback)."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from ..errors import GrmError
        try:
            return fn(*args, **kwargs)
        except GrmError as exc:
            if _state["debug"]:
                raise
            _console(stderr=True).print(f"error: {exc}", soft_wrap=True, markup=False)
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            _console(stderr=True).print("interrupted; no results were written", markup=False)
            raise typer.Exit(130) from None
        except OSError as exc:                   # a full disk, a vanished folder, ...
            if _state["debug"]:
                raise
            where = f"{exc.filename}: " if exc.filename else ""
            _console(stderr=True).print(f"error: {where}{exc.strerror or exc}", soft_wrap=True,
                                        markup=False)
            raise typer.Exit(2) from None
    return wrapper


class MethodChoice(str, Enum):
    two_step = "two-step"
    simultaneous = "simultaneous"


class AngleUnit(str, Enum):
    rad = "rad"
    deg = "deg"


class Space(str, Enum):
    joints = "joints"
    actuators = "actuators"


class TableFormat(str, Enum):
    csv = "csv"
    parquet = "parquet"


class Profile(str, Enum):
    quintic = "quintic"
    trapezoid = "trapezoid"


def _console(stderr: bool = False):
    from rich.console import Console
    return Console(stderr=stderr, highlight=False)


def _print_version(value: bool) -> None:
    if value:
        from .. import __version__
        typer.echo(f"grmtool {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(debug: Annotated[bool, typer.Option("--debug", help="Show the traceback of an error.")] = False,
          version: Annotated[bool, typer.Option("--version", is_eager=True, callback=_print_version,
                                                help="Print grmtool's version and exit.")] = False):
    _state["debug"] = debug


@app.command()
@_user_errors
def graph(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML).")],
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables.")] = False,
    png: Annotated[Optional[Path], typer.Option("--png", help="Draw the canonical graph to this PNG file.")] = None,
):
    """Show the mechanism's structure: graph, canonical graph, roles, gear ratios,
    structure matrix, transmission lines and the two-step solve order."""
    from ..graphview import graph_data
    from .. import load_mechanism
    data = graph_data(load_mechanism(mechanism))
    if png is not None:
        from ..errors import OutputError
        from ..plots import plot_canonical_graph, save
        try:
            save(plot_canonical_graph(data), png)
        except OSError as exc:
            raise OutputError(f"cannot write the picture ({exc.strerror or exc})",
                              file=str(png)) from None
    if json_out:
        typer.echo(json.dumps(data, indent=2))
    else:
        from .render import graph_tables
        graph_tables(data, _console())
        if png is not None:
            _console().print(f"canonical graph drawn to {png}", markup=False)


@app.command()
@_user_errors
def schema():
    """Print the JSON Schema of the mechanism file format (for editors)."""
    from ..schema import mechanism_json_schema
    typer.echo(mechanism_json_schema())


@app.command()
@_user_errors
def analyze(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML).")],
    trajectory: Annotated[Path, typer.Argument(help="Trajectory file (CSV, or Parquet by its .parquet ending).")],
    out: Annotated[Path, typer.Option("--out", help="Output folder (written whole or not at all).")],
    method: Annotated[MethodChoice, typer.Option(help="Inverse-dynamics method.")] = MethodChoice.two_step,
    verify: Annotated[bool, typer.Option("--verify", help="Run the other method too and print the largest disagreement.")] = False,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG plots.")] = False,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angle columns of the trajectory.")] = AngleUnit.rad,
    space: Annotated[Space, typer.Option(help="Columns are primary joints, or actuators (Θ = A⁻ᵀ Q).")] = Space.joints,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing result folder.")] = False,
    format: Annotated[TableFormat, typer.Option("--format", help="Format of the output tables (Parquet needs pyarrow).")] = None,
    profile: Annotated[bool, typer.Option("--profile", help="Print where the time goes (load, kinematics, step 1, step 2, write).")] = False,
):
    """Run the inverse dynamics over a trajectory and write load histories, checks,
    a summary and plots. Long trajectories are streamed in chunks (bounded memory)."""
    import time
    from .. import load_mechanism
    from ..analysis import analyze_file
    from ..output import check_target
    from ..trajectory.stream import trajectory_format
    from .render import analysis_summary, profile_table
    tic = time.perf_counter()
    check_target(out, force=force)       # refuse before a long run, not after it
    mech = load_mechanism(mechanism)
    in_format = trajectory_format(trajectory)
    out_format = (format.value if format is not None else in_format)
    load_time = time.perf_counter() - tic
    extra = {"inputs": {"mechanism": str(mechanism), "trajectory": str(trajectory),
                        "space": space.value, "angle_unit": angle_unit.value}}
    summary = _with_progress(
        lambda cb: analyze_file(mech, trajectory, out, out_format=out_format,
                                method=method.value, verify=verify, plots=not no_plots,
                                force=force, angle_unit=angle_unit.value, space=space.value,
                                progress=cb, profile=profile, extra_summary=extra),
        _estimate_rows(trajectory, in_format), "analysing")
    con = _console()
    for w in mech.warnings:
        con.print(f"warning: {w}", markup=False)
    for w in summary.get("warnings", []):
        if w not in mech.warnings:           # about the trajectory: on stderr
            _console(stderr=True).print(f"warning: {w}", markup=False, soft_wrap=True)
    analysis_summary(summary, con, summary.get("verify"))
    if profile:
        prof = dict(summary["profile"])
        prof["load"] += load_time
        profile_table(prof, summary["samples"], time.perf_counter() - tic, con)
    con.print(f"results written to {out}/", markup=False)


def _estimate_rows(path: Path, fmt: str) -> int:
    """Number of samples, for the progress bar (Parquet metadata; CSV by its size)."""
    try:
        if fmt == "parquet":
            import pyarrow.parquet as pq
            return pq.ParquetFile(path).metadata.num_rows
        size = path.stat().st_size
        if size < 5_000_000:
            return 0
        with open(path, "rb") as fh:
            head = fh.read(1_000_000)
        return int(size / max(len(head) / max(head.count(b"\n"), 1), 1))
    except Exception:            # only a progress estimate; the reader reports real errors
        return 0


@app.command()
@_user_errors
def report(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML) with its sizing keys.")],
    trajectory: Annotated[Optional[Path], typer.Argument(help="Trajectory file (CSV or Parquet), analysed now; or use --results.")] = None,
    results: Annotated[Optional[Path], typer.Option("--results", help="Reuse this analysis folder instead of a trajectory.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="Report folder (written whole or not at all); default with --results: that folder.")] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG plots.")] = False,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angle columns of the trajectory.")] = AngleUnit.rad,
    space: Annotated[Space, typer.Option(help="Columns are primary joints, or actuators (Θ = A⁻ᵀ Q).")] = Space.joints,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing result folder.")] = False,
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
                     runner=_with_progress)
    con = _console()
    for w in run.warnings:
        _console(stderr=True).print(f"warning: {w}", markup=False, soft_wrap=True)
    report_tables(run.report.data, con)
    con.print(f"report written to {run.folder}/", markup=False)
    from ..sizing.report import EXIT_CODES
    code = EXIT_CODES[run.report.data["status"]]
    if code:
        raise typer.Exit(code)


@app.command("trajectory")
@_user_errors
def trajectory_cmd(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML); names the joints.")],
    out: Annotated[Path, typer.Option("--out", help="CSV file to write.")],
    end: Annotated[str, typer.Option(help="End angles, one per primary joint, comma separated.")],
    start: Annotated[Optional[str], typer.Option(help="Start angles (default all 0).")] = None,
    duration: Annotated[float, typer.Option(help="Duration of the move, in s.")] = 2.0,
    rate: Annotated[float, typer.Option(help="Sample rate, in Hz.")] = 1000.0,
    profile: Annotated[Profile, typer.Option(help="Point-to-point profile per joint.")] = Profile.quintic,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of --start and --end.")] = AngleUnit.deg,
):
    """Write a smooth point-to-point trajectory (with exact rates) for a mechanism."""
    import numpy as np
    from .. import load_mechanism
    from ..errors import TrajectoryError
    from ..trajectory import quintic, trapezoid, write_trajectory_csv
    mech = load_mechanism(mechanism)
    n = mech.n_primary
    names = mech.primary_joint_names

    def parse(text, key):
        try:
            vals = [float(x) for x in text.split(",")] if text is not None else [0.0] * n
        except ValueError:
            raise TrajectoryError(f"expected {n} comma-separated numbers, got {text!r}",
                                  key=key) from None
        if not all(np.isfinite(vals)):
            raise TrajectoryError(f"expected finite numbers, got {text!r}", key=key)
        if len(vals) != n:
            raise TrajectoryError(f"expected {n} angles (for {', '.join(names)}), got {len(vals)}",
                                  key=key)
        arr = np.array(vals)
        return np.deg2rad(arr) if angle_unit == AngleUnit.deg else arr

    a, b = parse(start, "--start"), parse(end, "--end")
    gen = quintic if profile == Profile.quintic else trapezoid
    try:
        traj = gen(duration, a, b, rate_hz=rate)
    except TrajectoryError as exc:      # name the option, not the API argument
        option = {"t_total": "--duration", "rate_hz": "--rate"}.get(exc.key)
        if option is None:
            raise
        raise TrajectoryError(exc.message.replace(exc.key, option), key=option) from None
    write_trajectory_csv(traj, out, names)
    _console().print(f"{traj.t.shape[0]} samples ({profile.value}, {duration:g} s) written to {out}",
                     markup=False)


@app.command()
@_user_errors
def view(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML).")],
    trajectory: Annotated[Optional[Path], typer.Argument(help="Trajectory file (CSV or Parquet): a time slider moves the mechanism.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="HTML page to write (self-contained, works offline).")] = None,
    png: Annotated[Optional[Path], typer.Option("--png", help="Draw the home pose to this PNG file.")] = None,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angle columns of the trajectory.")] = AngleUnit.rad,
    space: Annotated[Space, typer.Option(help="Columns are primary joints, or actuators (Θ = A⁻ᵀ Q).")] = Space.joints,
    frames: Annotated[int, typer.Option("--frames", min=2, max=1000, help="Poses shown on the slider (display only).")] = 120,
):
    """Show the mechanism in 3-D from its own kinematics: links, joint axes, gears at their
    pitch radii, pitch points, motors; with a trajectory, a time slider and play button."""
    from .view_cmd import run_view
    for line in run_view(mechanism, trajectory, out, png, angle_unit.value, space.value, frames):
        _console().print(line, markup=False, soft_wrap=True)


def _with_progress(fn, total: int, label: str):
    """Run ``fn(callback)`` with a progress bar on long runs (``callback(done)``)."""
    if total < 200_000 or not sys.stderr.isatty():
        return fn(None)
    from rich.progress import Progress
    with Progress(console=_console(stderr=True), transient=True) as bar:
        task = bar.add_task(label, total=total)
        return fn(lambda done: bar.update(task, completed=min(done, total)))


def main() -> None:
    """Console entry point."""
    app()
from .sweep_cmd import register as _register_sweep; _register_sweep(app)  # noqa: E402
