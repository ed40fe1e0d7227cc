"""Duty cycles: moves through waypoints, dwells, a return to the start, repeats.

A duty cycle is a list of segments, each a synchronised move of every primary joint to a
waypoint (quintic or trapezoidal, :mod:`grmtool.trajectory.generate`) or a dwell (the
joints hold still). The segments are joined end to start into one :class:`Trajectory`
with exact analytic rates: a segment's first sample is its predecessor's last (kept
once), times are shifted so the cycle runs from 0 without a gap.

Decisions
---------
- **Durations.** A move has a given duration, or (``duration=None``) the shortest one
  within the joint speed and acceleration limits (rad/s, rad/s², one per joint; a joint
  without a limit is ``inf``), with every joint starting and stopping together:

  * quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ has peak speed 15/8 |Δ|/T and peak acceleration
    10/√3 |Δ|/T², so T = max_j max(15/8 |Δ_j| / v_j, √(10/√3 |Δ_j| / a_j));
  * trapezoid with acceleration phases f·T: cruise speed |Δ|/((1 − f) T), acceleration
    |Δ|/(f (1 − f) T²). With A = max_j |Δ_j|/v_j and B = max_j √(|Δ_j|/a_j), the time
    T(f) = max(A/(1 − f), B/√(f(1 − f))) is least where the two meet,
    f = B²/(A² + B²) (capped at 0.5, the triangular profile, where T = 2B); for one
    joint this is the classic T = Δ/v + v/a. The move then has that f.

  A given duration that breaks a limit is an error naming the segment; a move that
  goes nowhere takes no time when its duration is left to the limits (it is dropped).
- **Sampling.** Every segment is sampled by :func:`~grmtool.trajectory.generate.sample_times`
  (spacing at most 1/rate, its last sample exactly at its end), so the sample spacing may
  differ slightly from segment to segment; each segment's end time is exact up to the
  rounding of the running sum of durations.
- **Repeats** copy the whole cycle (moves, dwells and the return), shifted in time.
- Bad arguments raise :class:`~grmtool.errors.TrajectoryError` naming the segment
  (1-based) and the key.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from grmtool.errors import TrajectoryError
from grmtool.trajectory.generate import quintic, sample_times, trapezoid
from grmtool.trajectory.trajectory import Trajectory, trajectory_from_arrays

__all__ = ["Move", "Dwell", "duty_cycle", "shortest_duration", "QUINTIC_PEAK_SPEED",
           "QUINTIC_PEAK_ACCEL"]

QUINTIC_PEAK_SPEED = 15.0 / 8.0              # max ds/dτ of the minimum-jerk quintic
QUINTIC_PEAK_ACCEL = 10.0 / np.sqrt(3.0)     # max |d²s/dτ²|


@dataclass(frozen=True)
class Move:
    """A move to ``target`` (n,) rad; ``duration`` s or None (shortest within limits)."""
    target: Sequence[float]
    duration: float | None = None
    profile: str = "quintic"


@dataclass(frozen=True)
class Dwell:
    """Hold still for ``duration`` s."""
    duration: float


def _limits(value, n: int, key: str) -> np.ndarray:
    if value is None:
        return np.full(n, np.inf)
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.size != n:
        raise TrajectoryError(f"{key} needs 1 or {n} values (one per joint), got {arr.size}",
                              key=key)
    if np.any(np.isnan(arr)) or np.any(arr <= 0):
        raise TrajectoryError(f"{key} must be > 0, got {arr.tolist()}", key=key)
    return arr


def shortest_duration(delta: np.ndarray, profile: str, speed: np.ndarray,
                      accel: np.ndarray) -> tuple[float, float]:
    """(T, accel_fraction) of the shortest synchronised move by ``delta`` (n,) rad within
    the limits (see the module docstring); accel_fraction is 0.5 for quintic (unused)."""
    d = np.abs(np.asarray(delta, dtype=float))
    if profile == "quintic":
        t = np.maximum(QUINTIC_PEAK_SPEED * d / speed, np.sqrt(QUINTIC_PEAK_ACCEL * d / accel))
        return float(t.max(initial=0.0)), 0.5
    a_term = float((d / speed).max(initial=0.0))
    b_term = float(np.sqrt(d / accel).max(initial=0.0))
    if a_term == 0.0 and b_term == 0.0:
        return 0.0, 0.5
    f = min(0.5, b_term ** 2 / (a_term ** 2 + b_term ** 2))
    if f >= 0.5:
        return 2.0 * max(a_term, b_term), 0.5
    return max(a_term / (1.0 - f), b_term / np.sqrt(f * (1.0 - f))), f


def _peaks(delta: np.ndarray, profile: str, t_total: float, f: float) -> tuple[np.ndarray, np.ndarray]:
    d = np.abs(delta)
    if profile == "quintic":
        return QUINTIC_PEAK_SPEED * d / t_total, QUINTIC_PEAK_ACCEL * d / t_total ** 2
    return d / ((1.0 - f) * t_total), d / (f * (1.0 - f) * t_total ** 2)


def _dwell(t_total: float, at: np.ndarray, rate_hz: float) -> Trajectory:
    t = sample_times(t_total, rate_hz)
    theta = np.broadcast_to(at, (t.size, at.size)).copy()
    zeros = np.zeros_like(theta)
    return trajectory_from_arrays(t, theta, zeros, zeros.copy(), source="dwell")


def duty_cycle(start: Sequence[float], segments: Sequence[Move | Dwell], *,
               return_to_start: bool = False, return_duration: float | None = None,
               dwell_before_return: float = 0.0, repeat: int = 1, rate_hz: float = 1000.0,
               speed_limit=None, accel_limit=None, accel_fraction: float = 0.25,
               return_profile: str = "quintic", joint_names: Sequence[str] | None = None,
               unit: str = "rad") -> Trajectory:
    """One trajectory through ``segments`` from ``start`` (n,) rad (joint variables
    without the D–H offset).

    Parameters
    ----------
    segments : :class:`Move` and :class:`Dwell` in order.
    return_to_start : append a move back to ``start`` (after ``dwell_before_return`` s),
        of ``return_duration`` s or the shortest within the limits, ``return_profile``.
    repeat : number of times the whole cycle runs (>= 1).
    speed_limit, accel_limit : per-joint limits (rad/s, rad/s²; one value for all, or n),
        used for moves without a duration and checked on moves with one.
    accel_fraction : the trapezoid's acceleration fraction for moves with a duration.
    joint_names, unit : only for messages (the joints' names; "deg" states speeds in deg).
    """
    a = np.array(start, dtype=float).reshape(-1)
    n = a.size
    if n < 1 or not np.all(np.isfinite(a)):
        raise TrajectoryError("start must be n >= 1 finite joint values (rad)", key="start")
    speed = _limits(speed_limit, n, "speed_limit")
    accel = _limits(accel_limit, n, "accel_limit")
    if isinstance(repeat, bool) or int(repeat) != repeat or repeat < 1:
        raise TrajectoryError(f"repeat must be a whole number >= 1, got {repeat!r}", key="repeat")
    segs = list(segments)
    if return_to_start:
        if dwell_before_return > 0:
            segs.append(Dwell(dwell_before_return))
        segs.append(Move(a, return_duration, return_profile))
    if not segs:
        raise TrajectoryError("a duty cycle needs at least one move or dwell", key="segments")
    pieces: list[Trajectory] = []
    here = a
    for k, seg in enumerate(segs, 1):
        where = f"segment {k}"
        if isinstance(seg, Dwell):
            try:
                dur = float(seg.duration)
            except (TypeError, ValueError):
                dur = float("nan")
            if not np.isfinite(dur) or dur <= 0:
                raise TrajectoryError(f"{where}: a dwell needs a duration > 0 s, got "
                                      f"{seg.duration!r}", key="dwell")
            pieces.append(_dwell(dur, here, rate_hz))
            continue
        target = np.array(seg.target, dtype=float).reshape(-1)
        if target.size != n or not np.all(np.isfinite(target)):
            raise TrajectoryError(f"{where}: a move needs {n} finite joint values, got "
                                  f"{np.asarray(seg.target).tolist()}", key="move")
        if seg.profile not in ("quintic", "trapezoid"):
            raise TrajectoryError(f"{where}: unknown profile '{seg.profile}'; use quintic or "
                                  f"trapezoid", key="profile")
        delta = target - here
        if seg.duration is None:
            moving = delta != 0
            if np.any(moving & ~np.isfinite(speed) & ~np.isfinite(accel)):
                raise TrajectoryError(f"{where}: a move without a duration needs a speed or "
                                      f"acceleration limit for every joint that moves",
                                      key="duration")
            if seg.profile == "trapezoid" and np.any(moving & ~np.isfinite(accel)):
                raise TrajectoryError(f"{where}: the shortest trapezoid needs an acceleration "
                                      f"limit for every joint that moves", key="duration")
            dur, f = shortest_duration(delta, seg.profile, speed, accel)
            if dur == 0.0:
                continue                     # nowhere to go
            if seg.profile == "trapezoid":
                # the limits hold with equality; a tiny rounding of T must not break them
                dur *= 1.0 + 1e-12
        else:
            try:
                dur = float(seg.duration)
            except (TypeError, ValueError):
                dur = float("nan")
            if not np.isfinite(dur) or dur <= 0:
                raise TrajectoryError(f"{where}: duration must be > 0 s, got {seg.duration!r}",
                                      key="duration")
            f = accel_fraction
            v_peak, a_peak = _peaks(delta, seg.profile, dur, f)
            over_v = v_peak > speed * (1 + 1e-9)
            over_a = a_peak > accel * (1 + 1e-9)
            if np.any(over_v) or np.any(over_a):
                j = int(np.argmax(over_v | over_a))
                deg = unit == "deg"
                k = 180.0 / np.pi if deg else 1.0
                what = ("speed", k * v_peak[j], k * speed[j], "deg/s" if deg else "rad/s") \
                    if over_v[j] else ("acceleration", k * a_peak[j], k * accel[j],
                                       "deg/s²" if deg else "rad/s²")
                who = joint_names[j] if joint_names is not None else f"joint {j + 1}"
                shortest, _ = shortest_duration(delta, seg.profile, speed, accel)
                raise TrajectoryError(f"{where}: in {dur:g} s {who} needs a peak "
                                      f"{what[0]} of {what[1]:.4g} {what[3]}, over its limit "
                                      f"{what[2]:.4g} {what[3]}; give at least {shortest:.4g} s or no "
                                      f"duration", key="duration")
        if seg.profile == "quintic":
            pieces.append(quintic(dur, here, target, rate_hz=rate_hz))
        else:
            pieces.append(trapezoid(dur, here, target, rate_hz=rate_hz, accel_fraction=f))
        here = target
    if not pieces:
        raise TrajectoryError("the duty cycle goes nowhere: every move has zero length and "
                              "there is no dwell", key="segments")
    return join(pieces, repeat=int(repeat))


def join(pieces: Sequence[Trajectory], repeat: int = 1) -> Trajectory:
    """Segments end to start (each segment's first sample dropped but the very first),
    times shifted, the whole repeated ``repeat`` times."""
    ts, th, thd, thdd = [], [], [], []
    offset = 0.0
    first = True
    for _ in range(repeat):
        for p in pieces:
            sl = slice(0 if first else 1, None)
            ts.append(p.t[sl] - p.t[0] + offset)
            th.append(p.theta[sl])
            thd.append(p.theta_d[sl])
            thdd.append(p.theta_dd[sl])
            offset = offset + float(p.t[-1] - p.t[0])
            first = False
    t = np.concatenate(ts)
    total = t.size
    from grmtool.trajectory.generate import _MAX_SAMPLES
    if total > _MAX_SAMPLES:
        raise TrajectoryError(f"the duty cycle would be {total} samples; at most {_MAX_SAMPLES}"
                              f" are allowed", key="repeat")
    return trajectory_from_arrays(t, np.concatenate(th), np.concatenate(thd),
                                  np.concatenate(thdd), source="duty cycle")
