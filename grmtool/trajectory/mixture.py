"""Mixtures of motions: a duty-cycle file lists several trajectories with their shares of
the operating time (docs/formats.md, docs/sizing.md).

    # duty-cycle file (YAML)
    mixture:
      - name: pick               # a folder name: letters, digits, - and _
        trajectory: pick.csv     # CSV or Parquet, relative to this file
        share: 0.7               # of the operating time; the shares add up to 1
      - name: toolchange
        trajectory: toolchange.parquet
        share: 0.3
        angle_unit: deg          # optional per motion: rad (default) / deg
        space: joints            # optional per motion: joints (default) / actuators

- ``analyze`` writes one analysis folder per motion (``<out>/<name>/``) and a top-level
  summary.json (kind ``mixture``) with the peaks over all motions (and which motion has
  each) and the RMS over the operating time, √(Σ_m s_m · rms_m²).
- ``report`` sizes the parts over the mixture by Miner's rule: :func:`mixture_results`
  joins the motions into one equivalent duty cycle in which motion m's time *and*
  rotation are scaled by k_m = s_m · ΣT / T_m (T_m its duration, ΣT the sum of them).
  Loads, speeds and peaks are unchanged; a motion's share of the time, and of the
  revolutions of every gear and bearing, is then exactly its share of the operating
  time, so revolution-weighted equivalent loads, cycle counts over the life, lives and
  time-weighted RMS are those of Miner's rule over the mixture. Each motion's angles are
  shifted to start where the previous one ended, at the time it ended (the joint between
  two motions is an interval of zero length and rotation: it counts nothing). Times in
  the report (``peak_at``) are of this scaled cycle.
  Oscillation amplitudes of bearings (swings) are those of the scaled motions: the
  report says so.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GrmError, TrajectoryError

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$")
SHARE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Motion:
    name: str
    trajectory: Path
    share: float
    angle_unit: str = "rad"
    space: str = "joints"


def is_mixture_file(path) -> bool:
    """A duty-cycle file (YAML) rather than a trajectory (CSV/Parquet)."""
    return str(path).lower().endswith((".yaml", ".yml"))


def read_mixture(path) -> list[Motion]:
    """Parse and check a duty-cycle file; every error names the file and the key."""
    import yaml
    file = str(path)

    def err(key, text):
        return TrajectoryError(text, file=file, key=key)
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise TrajectoryError(f"cannot read the duty-cycle file: {exc.strerror or exc}",
                              file=file) from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise TrajectoryError(f"not a valid YAML duty-cycle file ({exc.__class__.__name__})",
                              file=file) from None
    if not isinstance(data, dict) or set(data) != {"mixture"}:
        raise err("mixture", "a duty-cycle file is a map with one key, 'mixture': a list of"
                             " motions (name, trajectory, share)")
    items = data["mixture"]
    if not isinstance(items, list) or not items:
        raise err("mixture", "expected a list of motions (name, trajectory, share)")
    motions, seen = [], set()
    for i, it in enumerate(items):
        key = f"mixture[{i}]"
        if not isinstance(it, dict):
            raise err(key, "expected a map with name, trajectory and share")
        extra = set(it) - {"name", "trajectory", "share", "angle_unit", "space"}
        if extra:
            raise err(f"{key}.{sorted(extra)[0]}", "unknown key; a motion has name, trajectory,"
                                                  " share, angle_unit, space")
        for k in ("name", "trajectory", "share"):
            if k not in it:
                raise err(f"{key}.{k}", f"missing; a motion has name, trajectory and share")
        name = it["name"]
        if not isinstance(name, str) or not _NAME.match(name):
            raise err(f"{key}.name", f"expected a folder name (letters, digits, - and _), got"
                                     f" {name!r}")
        if name in seen:
            raise err(f"{key}.name", f"'{name}' is listed twice")
        seen.add(name)
        share = it["share"]
        if isinstance(share, bool) or not isinstance(share, (int, float)) or \
                not np.isfinite(share) or share <= 0:
            raise err(f"{key}.share", f"expected a number > 0, got {share!r}")
        traj = Path(str(it["trajectory"]))
        if not traj.is_absolute():
            traj = Path(path).parent / traj
        if not traj.is_file():
            raise err(f"{key}.trajectory", f"no such trajectory file: {traj}")
        unit = it.get("angle_unit", "rad")
        if unit not in ("rad", "deg"):
            raise err(f"{key}.angle_unit", f"expected rad or deg, got {unit!r}")
        space = it.get("space", "joints")
        if space not in ("joints", "actuators"):
            raise err(f"{key}.space", f"expected joints or actuators, got {space!r}")
        motions.append(Motion(name, traj, float(share), unit, space))
    total = sum(m.share for m in motions)
    if abs(total - 1.0) > SHARE_TOLERANCE:
        raise err("mixture", f"the shares add up to {total:g}; they are fractions of the"
                             f" operating time and must add up to 1")
    return motions


def analyze_mixture(mech, path, out, *, force: bool = False, plots: bool = True,
                    out_format: str | None = None, method="two-step", tables=None,
                    spectra: bool = True, progress=None) -> dict:
    """One analysis folder per motion in ``out`` and the mixture's summary.json."""
    from ..analysis import analyze_file
    from ..output.tables import MARKER, staged_folder
    from .stream import trajectory_format
    motions = read_mixture(path)
    per = {}
    done = [0]
    with staged_folder(Path(out), force=force) as tmp:
        for m in motions:
            sub = tmp / m.name
            sub.mkdir()
            fmt = out_format or trajectory_format(m.trajectory)
            base = done[0]

            def cb(n, base=base):
                done[0] = base + n
                if progress is not None:
                    progress(done[0])
            s = analyze_file(mech, m.trajectory, sub, out_format=fmt, method=method,
                             plots=plots, angle_unit=m.angle_unit, space=m.space, progress=cb,
                             extra_summary={"inputs": {"trajectory": str(m.trajectory),
                                                       "angle_unit": m.angle_unit,
                                                       "space": m.space},
                                            "mixture": {"name": m.name, "share": m.share}},
                             tables=tables, spectra=spectra, stage=False)
            per[m.name] = s
            done[0] = base + s["samples"]
        summary = mixture_summary(mech, motions, per, str(path))
        (tmp / MARKER).write_text(json.dumps(summary, indent=2))
    return summary


def mixture_summary(mech, motions: list[Motion], per: dict, file: str) -> dict:
    """Peaks over all motions (and where), RMS over the operating time."""
    groups = {}
    for group in ("actuators", "gears", "bearings"):
        cols = {}
        for m in motions:
            for col, v in per[m.name][group].items():
                c = cols.setdefault(col, {"peak": -1.0, "ms": 0.0})
                if v["peak"] > c["peak"]:
                    c.update(peak=v["peak"], motion=m.name, at=v["at"])
                c["ms"] += m.share * v["rms"] ** 2
        groups[group] = {col: {"peak": c["peak"], "motion": c["motion"], "at": c["at"],
                               "rms": float(np.sqrt(c["ms"]))} for col, c in cols.items()}
    return {
        "grmtool": {"kind": "mixture", "version": 1},
        "mechanism": mech.name,
        "method": per[motions[0].name]["method"],
        "duty_cycle_file": file,
        "motions": [{"name": m.name, "share": m.share, "trajectory": str(m.trajectory),
                     "folder": m.name, "samples": per[m.name]["samples"],
                     "duration": per[m.name]["duration"]} for m in motions],
        "samples": int(sum(per[m.name]["samples"] for m in motions)),
        **groups,
        "residuals": {k: max(per[m.name]["residuals"][k] for m in motions)
                      for k in ("power_residual", "power_residual_relative", "axial_residual")},
        "units": per[motions[0].name]["units"],
        "warnings": list(mech.warnings),
    }


def mixture_results(mech, motions: list[Motion], analyse):
    """The equivalent duty cycle of the mixture (see the module docstring) from
    ``analyse(motion) -> Results`` of each motion; returns (Results, per-motion info)."""
    from dataclasses import replace
    from ..analysis.results import concatenate
    parts = [analyse(m) for m in motions]
    durations = np.array([float(r.t[-1] - r.t[0]) if r.samples > 1 else 0.0 for r in parts])
    if np.any(durations <= 0):
        bad = motions[int(np.argmax(durations <= 0))]
        raise GrmError("a motion of a mixture needs a duration > 0 (at least two samples)",
                       file=str(bad.trajectory))
    total = float(durations.sum())
    info = []
    scaled = []
    t_end = 0.0
    q_end = None
    for m, r, T in zip(motions, parts, durations):
        k = m.share * total / T
        # motion m+1 starts at the time and angles where motion m ended: the interval
        # between them is of zero length and zero rotation (it counts nothing)
        t = (r.t - r.t[0]) * k + t_end
        q = r.joint_angle
        q = (q - q[0]) * k + (q_end if q_end is not None else q[0])
        scaled.append(replace(r, t=t, joint_angle=q))
        t_end = float(t[-1])
        q_end = q[-1]
        info.append({"name": m.name, "share": m.share, "duration": float(T), "scale": k,
                     "samples": int(r.samples), "trajectory": str(m.trajectory)})
    return concatenate(scaled), info
