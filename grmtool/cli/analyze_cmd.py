"""``grmtool analyze``: a trajectory (streamed in chunks) or a duty-cycle file through the
inverse dynamics into a result folder; prints the summary."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import (ENGINE_HELP, AngleUnit, EngineChoice, MethodChoice, Space, TableFormat,
                     _console, _user_errors)
from .progress import command_threads, estimate_rows, with_progress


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
    engine: Annotated[EngineChoice, typer.Option("--engine", metavar="ENGINE", help=ENGINE_HELP)] = EngineChoice.auto,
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
    from ..output.tables import check_target
    from ..output.sink import TableOptions
    from ..trajectory.stream import trajectory_format
    from .render import analysis_summary, profile_table
    tic = time.perf_counter()
    table_opts = TableOptions(tables.split(",") if tables is not None else None, every,
                              precision, summary_only)
    with command_threads(threads):              # --threads for this command only
        check_target(out, force=force)       # refuse before a long run, not after it
        mech = load_mechanism(mechanism)
        if no_friction:
            mech = mech.without_friction()
        from ..trajectory.mixture import is_mixture_file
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
        rows = estimate_rows(trajectory, in_format)
        summary = with_progress(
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
    from ..trajectory.mixture import analyze_mixture
    summary = with_progress(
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


def register(app: typer.Typer) -> None:
    """Add the ``analyze`` command to ``app``."""
    app.command()(_user_errors(analyze))
