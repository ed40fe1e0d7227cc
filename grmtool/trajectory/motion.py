"""Motion files: a duty cycle written down (YAML) for ``grmtool trajectory --motion``.

    angle_unit: deg            # deg (default) or rad: angles, speeds, accelerations
    rate: 1000                 # Hz (default 1000)
    profile: quintic           # default profile of the moves: quintic or trapezoid
    limits:                    # optional; one number for every joint, a list, or a map
      speed: 90                #   deg/s (or rad/s)
      acceleration: {waist: 180, shoulder: 360, elbow: 360}
    start: [0, 0, 0]           # optional, default all 0; a list or a map by joint name
    segments:
      - move: [90, 30, 0]      # a list (chain order) or a map (other joints stay put)
        duration: 1.2          # optional: without it, the shortest within the limits
        profile: trapezoid     # optional
      - dwell: 0.5             # s
      - move: {waist: 45}
    return: true               # optional: a last move back to start (default false)
    repeat: 3                  # optional: the whole cycle this many times (default 1)

Every error names the file and the key (``segments[2].move``) and says what to do.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from grmtool.errors import TrajectoryError
from grmtool.trajectory.cycle import Dwell, Move, duty_cycle
from grmtool.trajectory.trajectory import Trajectory

_TOP = {"angle_unit", "rate", "profile", "limits", "start", "segments", "return", "repeat",
        "return_duration", "dwell_before_return"}


@dataclass
class MotionSpec:
    start: np.ndarray
    segments: list
    options: dict
    joint_names: list | None = None
    unit: str = "rad"


def _err(file: str, key: str, text: str) -> TrajectoryError:
    return TrajectoryError(text, file=file, key=key)


def _number(v: Any, file: str, key: str, positive: bool = True) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _err(file, key, f"expected a number, got {v!r}")
    x = float(v)
    if not np.isfinite(x) or (positive and x <= 0):
        raise _err(file, key, f"expected a finite number{' > 0' if positive else ''}, got {v!r}")
    return x


def _angles(v: Any, names: Sequence[str], base: np.ndarray, scale: float, file: str,
            key: str, positive: bool = False) -> np.ndarray:
    """A list (chain order), a map by joint name (others from ``base``) or, for limits, one
    number; times ``scale`` (deg -> rad)."""
    n = len(names)
    if isinstance(v, (int, float)) and not isinstance(v, bool) and positive:
        return np.full(n, _number(v, file, key) * scale)
    if isinstance(v, list):
        if len(v) != n:
            raise _err(file, key, f"expected {n} values (for {', '.join(names)}), got {len(v)}")
        return np.array([_number(x, file, f"{key}[{i}]", positive) for i, x in enumerate(v)]) * scale
    if isinstance(v, dict):
        out = base.copy()
        for name, x in v.items():
            if name not in names:
                raise _err(file, f"{key}.{name}", f"unknown joint '{name}'; the primary joints "
                                                  f"are {', '.join(names)}")
            out[list(names).index(name)] = _number(x, file, f"{key}.{name}", positive) * scale
        return out
    raise _err(file, key, f"expected a list of {n} numbers or a map joint: value, got {v!r}")


def read_motion_file(path, joint_names: Sequence[str]) -> MotionSpec:
    """Parse and check a motion file (see the module docstring)."""
    import yaml
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise TrajectoryError(f"cannot read the motion file: {exc.strerror or exc}",
                              file=file) from None
    except UnicodeDecodeError:
        raise TrajectoryError("the motion file is not UTF-8 text", file=file) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise TrajectoryError(f"not valid YAML ({getattr(exc, 'problem', None) or exc})",
                              file=file, line=mark.line + 1 if mark else None) from None
    if not isinstance(data, dict):
        raise _err(file, "segments", "a motion file is a YAML map with a 'segments' list")
    for k in data:
        if k not in _TOP:
            raise _err(file, str(k), f"unknown key '{k}'; valid keys: {', '.join(sorted(_TOP))}")
    names = list(joint_names)
    n = len(names)
    unit = data.get("angle_unit", "deg")
    if unit not in ("deg", "rad"):
        raise _err(file, "angle_unit", f"expected deg or rad, got {unit!r}")
    scale = np.pi / 180.0 if unit == "deg" else 1.0
    profile = data.get("profile", "quintic")
    if profile not in ("quintic", "trapezoid"):
        raise _err(file, "profile", f"expected quintic or trapezoid, got {profile!r}")
    opts: dict[str, Any] = {"rate_hz": _number(data.get("rate", 1000.0), file, "rate"),
                            "profile": profile}
    limits = data.get("limits") or {}
    if not isinstance(limits, dict) or set(limits) - {"speed", "acceleration"}:
        raise _err(file, "limits", "expected a map with 'speed' and/or 'acceleration'")
    inf = np.full(n, np.inf)
    opts["speed_limit"] = (_angles(limits["speed"], names, inf, scale, file, "limits.speed", True)
                           if "speed" in limits else None)
    opts["accel_limit"] = (_angles(limits["acceleration"], names, inf, scale, file,
                                   "limits.acceleration", True)
                           if "acceleration" in limits else None)
    start = _angles(data.get("start", [0.0] * n), names, np.zeros(n), scale, file, "start")
    segs_in = data.get("segments")
    if not isinstance(segs_in, list) or not segs_in:
        raise _err(file, "segments", "expected a list of moves ('move: [...]') and dwells "
                                     "('dwell: SECONDS')")
    segments: list = []
    here = start
    for i, s in enumerate(segs_in):
        key = f"segments[{i}]"
        if isinstance(s, dict) and "dwell" in s:
            if set(s) != {"dwell"}:
                raise _err(file, key, "a dwell has only 'dwell: SECONDS'")
            segments.append(Dwell(_number(s["dwell"], file, f"{key}.dwell")))
            continue
        if not isinstance(s, dict) or "move" not in s:
            raise _err(file, key, "expected 'move: [...]' or 'dwell: SECONDS'")
        extra = set(s) - {"move", "duration", "profile"}
        if extra:
            raise _err(file, f"{key}.{sorted(extra)[0]}", "a move has 'move', 'duration' and "
                                                         "'profile'")
        target = _angles(s["move"], names, here, scale, file, f"{key}.move")
        dur = _number(s["duration"], file, f"{key}.duration") if "duration" in s else None
        prof = s.get("profile", profile)
        if prof not in ("quintic", "trapezoid"):
            raise _err(file, f"{key}.profile", f"expected quintic or trapezoid, got {prof!r}")
        segments.append(Move(target, dur, prof))
        here = target
    ret = data.get("return", False)
    if not isinstance(ret, bool):
        raise _err(file, "return", f"expected true or false, got {ret!r}")
    opts["return_to_start"] = ret
    if "return_duration" in data:
        opts["return_duration"] = _number(data["return_duration"], file, "return_duration")
    if "dwell_before_return" in data:
        opts["dwell_before_return"] = _number(data["dwell_before_return"], file,
                                              "dwell_before_return")
    rep = data.get("repeat", 1)
    if isinstance(rep, bool) or not isinstance(rep, int) or rep < 1:
        raise _err(file, "repeat", f"expected a whole number >= 1, got {rep!r}")
    opts["repeat"] = rep
    return MotionSpec(start, segments, opts, names, unit)


def motion_trajectory(spec: MotionSpec, file: str | None = None) -> Trajectory:
    """The duty cycle a motion file describes."""
    o = dict(spec.options)
    profile = o.pop("profile")
    try:
        return duty_cycle(spec.start, spec.segments, return_profile=profile,
                          joint_names=spec.joint_names, unit=spec.unit, **o)
    except TrajectoryError as exc:
        if file is None or exc.file:
            raise
        raise TrajectoryError(exc.message, file=file, key=exc.key) from None


def write_trajectory(traj: Trajectory, path, joint_names: Sequence[str]) -> str:
    """Write ``traj`` as CSV, or as Parquet when ``path`` ends in .parquet/.pq (the same
    columns as :func:`~grmtool.trajectory.csvio.write_trajectory_csv`, float64); returns
    the format written."""
    from grmtool.errors import OutputError
    from grmtool.trajectory.csvio import LOAD_COLUMNS, write_trajectory_csv
    from grmtool.trajectory.stream import trajectory_format
    if trajectory_format(path) == "csv":
        write_trajectory_csv(traj, path, joint_names)
        return "csv"
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise OutputError("writing Parquet needs pyarrow: pip install 'grmtool[parquet]'",
                          file=str(path)) from None
    cols = {"t": traj.t}
    for j, name in enumerate(joint_names):
        cols[name] = traj.theta[:, j]
        cols[f"{name}_d"] = traj.theta_d[:, j]
        cols[f"{name}_dd"] = traj.theta_dd[:, j]
    for arr, names in ((traj.load_force, LOAD_COLUMNS[:3]), (traj.load_moment, LOAD_COLUMNS[3:])):
        if arr is not None:
            for k, c in enumerate(names):
                cols[c] = arr[:, k]
    try:
        pq.write_table(pa.table({k: np.ascontiguousarray(v) for k, v in cols.items()}), path,
                       use_dictionary=False)
    except OSError as exc:
        raise OutputError(f"cannot write the trajectory file: {exc.strerror or exc}",
                          file=str(path)) from None
    return "parquet"
