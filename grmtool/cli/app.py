"""grmtool's commands. Each opens its input, calls one API function, renders.

Library errors (:class:`grmtool.errors.GrmError`) become one line on stderr and exit code
2, in one place (:func:`main`); ``--debug`` shows the traceback instead.
"""
from __future__ import annotations

import json
from contextlib import contextmanager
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
        # click's usage errors, by typer's public names only (typer >= 0.2x ships its own
        # click, older ones use the click package): the ClickException base of
        # typer.BadParameter; "no arguments, so help" is the click error of that name.
        ClickException = next(c for c in typer.BadParameter.__mro__
                              if c.__name__ == "ClickException")
        Abort = typer.Abort
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except ClickException as exc:
            if any(c.__name__ == "NoArgsIsHelpError" for c in type(exc).__mro__):
                exc.show()
                sys.exit(exc.exit_code)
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
from .common import _state, _user_errors  # noqa: E402  (shared with the other command modules)


class MethodChoice(str, Enum):
    two_step = "two-step"
    simultaneous = "simultaneous"


from .common import EngineChoice  # noqa: E402  (the one list of engines)
_ENGINE_HELP = ("Engine of the two-step method: auto (the numpy reference for short runs, the"
                " mechanism's compiled kernel once it pays back or is cached), generated,"
                " compiled or numpy.")


from .common import AngleUnit  # noqa: E402


class Space(str, Enum):
    joints = "joints"
    actuators = "actuators"


class TableFormat(str, Enum):
    csv = "csv"
    parquet = "parquet"


class Profile(str, Enum):
    quintic = "quintic"
    trapezoid = "trapezoid"


from .common import _console  # noqa: E402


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
    trajectory: Annotated[Path, typer.Argument(help="Trajectory file (CSV, or Parquet by its .parquet ending), or a duty-cycle file (YAML: several motions with shares).")],
    out: Annotated[Path, typer.Option("--out", help="Output folder (written whole or not at all).")],
    method: Annotated[MethodChoice, typer.Option(help="Inverse-dynamics method.")] = MethodChoice.two_step,
    verify: Annotated[bool, typer.Option("--verify", help="Run the other method too and print the largest disagreement.")] = False,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Skip the PNG plots.")] = False,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angle columns of the trajectory.")] = AngleUnit.rad,
    space: Annotated[Space, typer.Option(help="Columns are primary joints, or actuators (Θ = A⁻ᵀ Q).")] = Space.joints,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing result folder.")] = False,
    format: Annotated[TableFormat, typer.Option("--format", help="Format of the output tables (Parquet needs pyarrow).")] = None,
    profile: Annotated[bool, typer.Option("--profile", help="Print where the time goes (load, compile/cache load, kinematics, step 1, step 2, write).")] = False,
    engine: Annotated[EngineChoice, typer.Option("--engine", metavar="ENGINE", help=_ENGINE_HELP)] = EngineChoice.auto,
    tables: Annotated[Optional[str], typer.Option("--tables", help="Tables to write, comma separated: actuators, gears, bearings, checks, joints (default all).")] = None,
    every: Annotated[int, typer.Option("--every", help="Write every K-th sample to the tables (the summary, spectra and plots use every sample).")] = 1,
    precision: Annotated[str, typer.Option("--precision", help="double, or single: float32 tables.")] = "double",
    summary_only: Annotated[bool, typer.Option("--summary-only", help="Write no tables: only the summary, the load spectra and the plots.")] = False,
    no_spectra: Annotated[bool, typer.Option("--no-spectra", help="Leave out the load spectra (load duration distributions, rainflow counts).")] = False,
    threads: Annotated[Optional[int], typer.Option("--threads", help="Threads for the kernels (default: all cores, or GRMTOOL_THREADS).")] = None,
    no_friction: Annotated[bool, typer.Option("--no-friction", help="Leave out the file's friction (meshes, bearings, rotors): the frictionless model, for comparison.")] = False,
):
    """Run the inverse dynamics over a trajectory and write load histories, checks,
    a summary and plots. Long trajectories are streamed in chunks (bounded memory)."""
    import time
    from .. import load_mechanism
    from ..analysis import analyze_file
    from ..output import check_target
    from ..sink import TableOptions
    from ..trajectory.stream import trajectory_format
    from .render import analysis_summary, profile_table
    tic = time.perf_counter()
    table_opts = TableOptions(tables.split(",") if tables is not None else None, every,
                              precision, summary_only)
    with _threads(threads):              # --threads for this command only
        check_target(out, force=force)       # refuse before a long run, not after it
        mech = load_mechanism(mechanism)
        if no_friction:
            mech = mech.without_friction()
        from ..mixture import is_mixture_file
        if is_mixture_file(trajectory):      # a duty-cycle file: several motions with shares
            _analyze_mixture(mech, trajectory, out, force, not no_plots, format, method.value,
                             table_opts, not no_spectra)
            return
        in_format = trajectory_format(trajectory)
        out_format = (format.value if format is not None else in_format)
        load_time = time.perf_counter() - tic
        extra = {"inputs": {"mechanism": str(mechanism), "trajectory": str(trajectory),
                            "space": space.value, "angle_unit": angle_unit.value}}
        if no_friction:                      # the file's friction left out (recorded)
            extra["inputs"]["no_friction"] = True
        if method == MethodChoice.simultaneous and engine.value not in ("auto", "numpy"):
            from ..errors import GrmError
            raise GrmError(f"--engine {engine.value} runs only the two-step method; the simultaneous"
                           " method runs on numpy (use --engine auto or numpy)", key="--engine")
        rows = _estimate_rows(trajectory, in_format)
        summary = _with_progress(
            lambda cb: analyze_file(mech, trajectory, out, out_format=out_format,
                                    method=method.value, verify=verify, plots=not no_plots,
                                    force=force, angle_unit=angle_unit.value, space=space.value,
                                    progress=cb, profile=profile, extra_summary=extra,
                                    engine=engine.value, expected_samples=rows,
                                    tables=table_opts, spectra=not no_spectra),
            rows, "analysing")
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


def _analyze_mixture(mech, path, out, force, plots, fmt, method, table_opts, spectra) -> None:
    from ..mixture import analyze_mixture
    summary = _with_progress(
        lambda cb: analyze_mixture(mech, path, out, force=force, plots=plots,
                                   out_format=fmt.value if fmt is not None else None,
                                   method=method, tables=table_opts, spectra=spectra,
                                   progress=cb), 0, "analysing")
    con = _console()
    for w in mech.warnings:
        con.print(f"warning: {w}", markup=False)
    for m in summary["motions"]:
        con.print(f"{m['name']}: share {m['share']:g}, {m['samples']} samples,"
                  f" {m['duration']:g} s -> {out}/{m['folder']}/", markup=False)
    from .render import analysis_summary
    analysis_summary(summary, con, None)
    con.print(f"results written to {out}/ (one folder per motion; summary.json: peaks over"
              f" all motions)", markup=False)


@contextmanager
def _threads(threads: Optional[int]):
    """--threads N for the kernels (grmtool.parallel) while the command runs, restored
    after it (an in-process caller keeps its own setting); None keeps the default."""
    if threads is None:
        yield
        return
    from ..errors import GrmError
    if threads < 1:
        raise GrmError(f"--threads takes a whole number >= 1, got {threads}", key="--threads")
    from .. import parallel
    previous = parallel._state["threads"]
    parallel.set_threads(threads)
    try:
        yield
    finally:
        parallel.set_threads(previous)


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
    engine: Annotated[EngineChoice, typer.Option("--engine", metavar="ENGINE", help=_ENGINE_HELP)] = EngineChoice.auto,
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
                     runner=_with_progress, engine=engine.value, no_friction=no_friction)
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
    out: Annotated[Path, typer.Option("--out", help="Trajectory file to write: CSV, or Parquet by its .parquet ending.")],
    end: Annotated[Optional[str], typer.Option(help="End angles, one per primary joint, comma separated (the last waypoint).")] = None,
    start: Annotated[Optional[str], typer.Option(help="Start angles (default all 0).")] = None,
    via: Annotated[Optional[list[str]], typer.Option("--via", help="A waypoint (angles, comma separated); repeat for several, in order, before --end.")] = None,
    motion: Annotated[Optional[Path], typer.Option("--motion", help="Motion file (YAML: waypoints, dwells, limits, return, repeat; docs/formats.md) instead of --start/--via/--end.")] = None,
    duration: Annotated[Optional[float], typer.Option(help="Duration of each move, in s (default 2 s, or the shortest within --max-speed/--max-accel).")] = None,
    dwell: Annotated[float, typer.Option(help="Dwell at each waypoint (also before the return), in s.")] = 0.0,
    return_: Annotated[bool, typer.Option("--return", help="End with a move back to the start.")] = False,
    repeat: Annotated[int, typer.Option(help="Run the whole cycle this many times.")] = 1,
    max_speed: Annotated[Optional[str], typer.Option("--max-speed", help="Joint speed limits (angle unit/s): one value or one per joint.")] = None,
    max_accel: Annotated[Optional[str], typer.Option("--max-accel", help="Joint acceleration limits (angle unit/s²): one value or one per joint.")] = None,
    rate: Annotated[float, typer.Option(help="Sample rate, in Hz.")] = 1000.0,
    profile: Annotated[Profile, typer.Option(help="Point-to-point profile of each move.")] = Profile.quintic,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angles and limits.")] = AngleUnit.deg,
):
    """Write a smooth trajectory (with exact rates): one move, or a duty cycle through
    waypoints with dwells, a return to the start and repeats."""
    import numpy as np
    from .. import load_mechanism
    from ..errors import TrajectoryError
    from ..trajectory.cycle import Dwell, Move, duty_cycle
    from ..trajectory.motion import motion_trajectory, read_motion_file, write_trajectory
    mech = load_mechanism(mechanism)
    n = mech.n_primary
    names = mech.primary_joint_names
    scale = np.pi / 180.0 if angle_unit == AngleUnit.deg else 1.0

    def parse(text, key, counts=(None,)):
        try:
            vals = [float(x) for x in text.split(",")] if text is not None else [0.0] * n
        except ValueError:
            raise TrajectoryError(f"expected {n} comma-separated numbers, got {text!r}",
                                  key=key) from None
        if not all(np.isfinite(vals)):
            raise TrajectoryError(f"expected finite numbers, got {text!r}", key=key)
        if len(vals) != n and len(vals) not in counts:
            raise TrajectoryError(f"expected {n} angles (for {', '.join(names)}), got {len(vals)}",
                                  key=key)
        return np.array(vals) * scale

    if motion is not None:
        if end is not None or via or start is not None:
            raise TrajectoryError("give either --motion FILE or --start/--via/--end, not both",
                                  key="--motion")
        traj = motion_trajectory(read_motion_file(motion, names), file=str(motion))
        what = f"duty cycle of {motion.name}"
    else:
        points = [parse(v, "--via") for v in (via or [])]
        if end is not None:
            points.append(parse(end, "--end"))
        if not points:
            raise TrajectoryError("give the end angles (--end), waypoints (--via) or a motion "
                                  "file (--motion)", key="--end")
        limits = {}
        for key, text, arg in (("--max-speed", max_speed, "speed_limit"),
                               ("--max-accel", max_accel, "accel_limit")):
            if text is not None:
                lim = parse(text, key, counts=(1,))
                if np.any(lim <= 0):
                    raise TrajectoryError(f"limits must be > 0, got {text!r}", key=key)
                limits[arg] = lim
        dur = duration if duration is not None else (None if limits else 2.0)
        a = parse(start, "--start")
        segs = []
        for k, p in enumerate(points):
            if k and dwell > 0:
                segs.append(Dwell(dwell))
            segs.append(Move(p, dur, profile.value))
        if dwell < 0:
            raise TrajectoryError(f"expected a dwell >= 0 s, got {dwell:g}", key="--dwell")
        try:
            traj = duty_cycle(a, segs, return_to_start=return_, return_duration=dur,
                              dwell_before_return=dwell, repeat=repeat, rate_hz=rate,
                              return_profile=profile.value, joint_names=names,
                              unit=angle_unit.value, **limits)
        except TrajectoryError as exc:      # name the option, not the API argument
            option = {"t_total": "--duration", "rate_hz": "--rate", "duration": "--duration",
                      "repeat": "--repeat", "dwell": "--dwell"}.get(exc.key)
            if option is None:
                raise
            raise TrajectoryError(exc.message.replace(exc.key, option), key=option) from None
        single = len(points) == 1 and not return_ and repeat == 1
        what = (f"{profile.value}, {traj.duration:g} s" if single else
                f"duty cycle of {len(segs) + bool(return_) * (1 + (dwell > 0))} segments"
                f" x {repeat}, {traj.duration:g} s")
    write_trajectory(traj, out, names)
    _console().print(f"{traj.t.shape[0]} samples ({what}) written to {out}", markup=False)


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
    """Run ``fn(callback)`` with a progress bar on long runs (``callback(done)``). A kernel
    compile is announced in one line, and shown as its own moving task on the bar."""
    from ..dynamics import kernelcache
    if total < 200_000 or not sys.stderr.isatty():
        return fn(None)
    from rich.progress import Progress
    with Progress(console=_console(stderr=True), transient=True) as bar:
        task = bar.add_task(label, total=total)
        state = {}

        def compiling(estimate_s):
            bar.console.print(kernelcache.compile_message(estimate_s), markup=False)
            state["c"] = bar.add_task("compiling", total=None)

        def cb(done):
            if "c" in state:
                bar.remove_task(state.pop("c"))
            bar.update(task, completed=min(done, total))
        with kernelcache.on_compile(compiling):
            return fn(cb)


cache_app = typer.Typer(help="The compiled-kernel cache: where it is, its size; clear it.",
                        no_args_is_help=True)
app.add_typer(cache_app, name="cache")


@cache_app.command("info")
@_user_errors
def cache_info():
    """Print the kernel cache's folder, entries, size and cap."""
    from ..dynamics import kernelcache
    i = kernelcache.info()
    mb = 1024 * 1024
    con = _console()
    con.print(f"folder: {i['folder']}", markup=False)
    con.print(f"entries: {i['entries']} ({i['damaged']} damaged or incomplete)", markup=False)
    con.print(f"size: {i['bytes'] / mb:.1f} MB of {i['max_bytes'] / mb:.0f} MB"
              " (cap: $GRMTOOL_CACHE_MAX_MB; least recently used entries go first)",
              markup=False)


@cache_app.command("clear")
@_user_errors
def cache_clear():
    """Delete every compiled kernel of the cache (they are rebuilt when needed)."""
    from ..dynamics import kernelcache
    n = kernelcache.clear()
    _console().print(f"removed {n} kernel{'s' if n != 1 else ''} from"
                     f" {kernelcache.configured_dir()}", markup=False)


def main() -> None:
    """Console entry point."""
    app()
from .sweep_cmd import register as _register_sweep; _register_sweep(app)  # noqa: E402
from .simulate_cmd import register as _register_simulate; _register_simulate(app)  # noqa: E402
from .interop_cmd import register as _register_interop; _register_interop(app)  # noqa: E402
