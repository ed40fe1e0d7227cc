"""``grmtool report`` as one library call: read the inputs, analyse (or read an analysis
folder back), size, write the report folder."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import GrmError
from ..model.fingerprint import analysis_fingerprint, check_fresh
from . import config
from .report import Report, build_report
from .write import write_report


@dataclass
class ReportRun:
    report: Report
    folder: Path
    warnings: tuple[str, ...] = ()     # doubts about the trajectory (angles like degrees)


def _default_runner(fn, total, label):
    return fn(None)


def run_report(mechanism: Path, trajectory: Path | None = None, *, results: Path | None = None,
               out: Path | None = None, force: bool = False, plots: bool = True,
               angle_unit: str = "rad", space: str = "joints", runner=_default_runner,
               engine: str = "auto", no_friction: bool = False) -> ReportRun:
    """Size the mechanism's parts over a trajectory (analysed now, and written with the
    report into ``out``) or over an analysis folder ``results`` (the report goes into
    ``out``, or into the analysis folder itself). ``runner(fn, total, label)`` runs the
    analysis (a progress bar in the CLI); ``engine``: see :func:`grmtool.inverse_dynamics`."""
    from .. import load_mechanism
    from ..output.tables import check_target, read_analysis
    if (trajectory is None) == (results is None):
        raise GrmError("give either a trajectory file (TRAJ.csv, analysed now) or --results DIR"
                       " (an analysis folder), not both" if trajectory is not None else
                       "give a trajectory file (TRAJ.csv) or --results DIR (an analysis folder)")
    if trajectory is not None and out is None:
        raise GrmError("--out DIR is required with a trajectory file: the analysis and the"
                       " report are written there", key="--out")
    target = Path(out) if out is not None else Path(results)
    in_place = results is not None and (out is None or Path(out).resolve() == Path(results).resolve())
    if not in_place:
        check_target(target, force=force)       # before a long run, not after it
    mech = load_mechanism(mechanism)
    if no_friction:                               # --no-friction: the frictionless model
        mech = mech.without_friction()
    inputs = {"mechanism": str(mechanism)}
    config.check(mech.sizing)                     # before a long run, not after it
    config.check_gears(mech)
    from ..trajectory.mixture import is_mixture_file
    if trajectory is not None and is_mixture_file(trajectory):
        rep = _mixture_report(mech, trajectory, target, inputs, plots, force, runner)
        return ReportRun(rep, target)
    if trajectory is not None:
        notes: list[str] = []
        res = runner(lambda cb: _analyze(mech, trajectory, angle_unit, space, cb, notes, engine), 0,
                     "analysing")
        inputs.update({"trajectory": str(trajectory), "space": space, "angle_unit": angle_unit})
        rep = build_report(res, inputs=inputs)
        write_report(rep, target, plots=plots, force=force, analysis=res,
                     analysis_extra={"inputs": dict(inputs),
                                     "fingerprint": analysis_fingerprint(mech.fingerprint, trajectory),
                                     "warnings": list(mech.warnings) + notes})
        return ReportRun(rep, target, tuple(notes))
    else:
        summary = _summary(Path(results))
        stale = (check_fresh(Path(results), summary, mech.fingerprint, str(mechanism))
                 if "grmtool" in summary else [])           # else read_analysis says why
        res = read_analysis(Path(results), mech)
        inputs["results"] = str(results)
        rep = build_report(res, inputs=inputs)
        rep.data["warnings"].extend(stale)
        if in_place:
            write_report(rep, target, plots=plots, force=True, keep_from=Path(results),
                         results=res)
        else:
            write_report(rep, target, plots=plots, force=force, results=res)
    return ReportRun(rep, target)


def _summary(folder: Path) -> dict:
    """summary.json of an analysis folder ({} when unreadable: read_analysis says why)."""
    import json
    try:
        data = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _mixture_report(mech, path, target, inputs, plots, force, runner):
    """Size over a duty-cycle file's mixture of motions by Miner's rule
    (:func:`grmtool.trajectory.mixture.mixture_results`); the report folder holds the report only
    (each motion's analysis: ``grmtool analyze`` with the duty-cycle file)."""
    from ..trajectory.mixture import mixture_results, read_mixture
    motions = read_mixture(path)
    res, info = runner(lambda cb: mixture_results(
        mech, motions, lambda m: _analyze(mech, m.trajectory, m.angle_unit, m.space)), 0,
        "analysing")
    inputs.update({"duty_cycle_file": str(path), "mixture": info})
    rep = build_report(res, inputs=inputs)
    rep.data["warnings"].append(
        "a mixture of motions: lives and equivalent loads by Miner's rule over the shares of"
        " operating time; peak times (peak_at) and bearing oscillation amplitudes are those of"
        " the equivalent cycle, each motion's time and rotation scaled by its share"
        " (docs/sizing.md)")
    write_report(rep, target, plots=plots, force=force)
    return rep


def _analyze(mech, trajectory: Path, angle_unit: str, space: str, progress=None,
             notes: list | None = None, engine: str = "auto"):
    """The two-step analysis of a whole trajectory file (CSV or Parquet), read and solved
    chunk by chunk by the analysis pipeline and joined (the sizing needs every sample at
    once)."""
    from ..analysis.pipeline import collect, file_chunks
    res, run = collect(mech, file_chunks(mech, trajectory, angle_unit=angle_unit, space=space),
                       engine=engine, progress=progress, overlap=True)
    if notes is not None and run.warnings:      # the last chunk holds the file's
        notes[:] = list(run.warnings)
    return res
