"""The :class:`Trajectory` (a motion of the primary joints) and spline-derived rates.

Decisions
---------
- **Shapes never squeeze.** ``t`` is ``(N,)`` and every joint array is ``(N, n)``, also
  for one sample (N = 1) or one joint (n = 1). A 1-D ``theta`` is rejected with a
  message that says how to reshape it: ``(N,)`` could mean N samples of one joint or one
  sample of N joints, and guessing is the kind of silent default grmtool avoids.
- **Immutable.** The arrays of a :class:`Trajectory` are float64 and read-only.
  :func:`trajectory_from_arrays` copies its inputs, so later changes to the caller's
  arrays cannot alter a trajectory; constructing :class:`Trajectory` directly only makes
  read-only *views* (no copy) and checks shapes, not values.
- **Units.** SI inside: s, rad, rad/s, rad/s², N, N m. ``theta`` is the joint variable
  *without* the D–H offset of the mechanism file (D–H angle = offset + theta).
- **Missing rates** are derived by an interpolating, smoothing-free cubic spline
  (:class:`scipy.interpolate.CubicSpline`, not-a-knot end conditions) evaluated at the
  samples. It needs at least 4 samples: with 4 points the not-a-knot spline is the single
  cubic through them, with fewer SciPy would quietly fall back to a parabola or a line
  (constant or zero acceleration), which is not an estimate worth reporting.
  Rates are filled per joint and only where missing:

  * velocity and acceleration missing: first and second derivative of the position spline;
  * velocity given, acceleration missing: derivative of the spline through the *given*
    velocity (the given data is never overridden, and the acceleration is consistent
    with the velocity the user trusts);
  * acceleration given, velocity missing: derivative of the position spline.

  For a smooth motion sampled at spacing h the error is O(h³) in velocity and O(h²) in
  acceleration (somewhat larger at the two ends, where not-a-knot has no data beyond).
  Because nothing is smoothed, noise in measured positions is amplified (by ~1/h in
  velocity, ~1/h² in acceleration): give measured rates, or filter first.
- ``rates_derived`` is True when any rate was derived; ``derived`` names what was
  derived (file column names such as ``"waist_dd"`` for CSV input, ``"theta_d"`` /
  ``"theta_dd"`` for arrays), so the output can say so.
- Errors are :class:`~grmtool.errors.TrajectoryError` with ``key`` = the argument name
  (``"t"``, ``"theta"``, ...). Array input has no file lines, so ``line`` is None and the
  message gives the sample index instead.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from grmtool.errors import TrajectoryError

__all__ = ["Trajectory", "trajectory_from_arrays", "derive_rates", "MIN_SPLINE_SAMPLES"]

#: Fewest samples from which rates are derived (not-a-knot cubic spline).
MIN_SPLINE_SAMPLES = 4


def _readonly(a: Any) -> np.ndarray:
    """A read-only float64 view of ``a`` (no copy if it already is float64)."""
    v = np.asarray(a, dtype=np.float64).view()
    v.flags.writeable = False
    return v


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A motion of the primary joints, sampled at times ``t``.

    Shapes: ``t`` (N,), ``theta``/``theta_d``/``theta_dd`` (N, n), loads (N, 3).

    Attributes
    ----------
    t : (N,) s, strictly increasing.
    theta : (N, n) rad, joint variables of the primary joints in chain order, without
        the D–H offset.
    theta_d : (N, n) rad/s.
    theta_dd : (N, n) rad/s².
    load_force : (N, 3) N, force on the end effector in its frame (acting at
        ``load.point``), or None (no time-varying load force).
    load_moment : (N, 3) N m, free couple on the end effector in its frame, or None.
    rates_derived : True if any velocity or acceleration was derived by spline.
    source : where the motion came from (a file path, a generator), for messages.
    derived : names of the derived rates (see the module docstring).
    """

    t: np.ndarray
    theta: np.ndarray
    theta_d: np.ndarray
    theta_dd: np.ndarray
    load_force: np.ndarray | None
    load_moment: np.ndarray | None
    rates_derived: bool
    source: str | None = None
    derived: tuple[str, ...] = ()
    #: doubts about the file (angles that look like degrees read in radians); a streamed
    #: file's last chunk holds those of the whole file
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("t", "theta", "theta_d", "theta_dd", "load_force", "load_moment"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _readonly(value))
        object.__setattr__(self, "derived", tuple(self.derived))
        object.__setattr__(self, "warnings", tuple(self.warnings))
        t, theta = self.t, self.theta
        if t.ndim != 1 or t.shape[0] < 1:
            raise TrajectoryError(f"t must have shape (N,) with N >= 1, got {t.shape}",
                                  file=self.source, key="t")
        n_samples = t.shape[0]
        if theta.ndim != 2 or theta.shape[0] != n_samples or theta.shape[1] < 1:
            raise TrajectoryError(f"theta must have shape (N, n) = ({n_samples}, n), got "
                                  f"{theta.shape}", file=self.source, key="theta")
        for name in ("theta_d", "theta_dd"):
            if getattr(self, name).shape != theta.shape:
                raise TrajectoryError(f"{name} must have shape {theta.shape} like theta, got "
                                      f"{getattr(self, name).shape}", file=self.source, key=name)
        for name in ("load_force", "load_moment"):
            value = getattr(self, name)
            if value is not None and value.shape != (n_samples, 3):
                raise TrajectoryError(f"{name} must have shape ({n_samples}, 3), got "
                                      f"{value.shape}", file=self.source, key=name)

    @property
    def n_samples(self) -> int:
        """N, the number of samples."""
        return int(self.t.shape[0])

    @property
    def n_joints(self) -> int:
        """n, the number of primary joints."""
        return int(self.theta.shape[1])

    @property
    def duration(self) -> float:
        """t[-1] - t[0], s."""
        return float(self.t[-1] - self.t[0])


# --------------------------------------------------------------------------- helpers

def _as_float(value: Any, key: str, source: str | None) -> np.ndarray:
    try:
        return np.array(value, dtype=np.float64)  # a copy
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"{key} must be an array of numbers ({exc})", file=source,
                              key=key) from None


def _check_finite(arr: np.ndarray, key: str, t: np.ndarray, source: str | None) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = np.unravel_index(int(np.argmax(bad)), arr.shape)
        i = int(idx[0])
        where = f"{key}[{', '.join(str(int(k)) for k in idx)}]"
        at = f" (t = {float(t[i])!r})" if key != "t" and np.isfinite(t[i]) else ""
        raise TrajectoryError(f"{where} = {float(arr[idx])!r} is not finite at sample {i}{at}",
                              file=source, key=key)


def _check_increasing(t: np.ndarray, source: str | None) -> None:
    if t.shape[0] < 2:
        return
    bad = np.diff(t) <= 0.0
    if bad.any():
        i = int(np.argmax(bad)) + 1
        what = "repeats" if t[i] == t[i - 1] else "is not greater than"
        raise TrajectoryError(f"t must be strictly increasing: t[{i}] = {float(t[i])!r} {what} "
                              f"t[{i - 1}] = {float(t[i - 1])!r}", file=source, key="t")


def fill_rates(t: np.ndarray, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray,
               has_vel: np.ndarray, has_acc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fill the missing rate columns by spline (the rules of the module docstring).

    Parameters
    ----------
    t : (N,) s, strictly increasing, N >= MIN_SPLINE_SAMPLES if anything is missing.
    pos, vel, acc : (N, m) positions and rates; columns flagged missing are ignored.
    has_vel, has_acc : (m,) bool, which rate columns are given.

    Returns
    -------
    vel, acc : (N, m) new arrays with every column filled.
    """
    vel = np.array(vel, dtype=np.float64)
    acc = np.array(acc, dtype=np.float64)
    has_vel = np.asarray(has_vel, dtype=bool)
    has_acc = np.asarray(has_acc, dtype=bool)
    from_pos = ~has_vel
    # samples too close in time overflow to inf or NaN: the callers report those values
    # as errors, so numpy's warnings would only add lines to the output
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        if from_pos.any():
            spline = CubicSpline(t, pos[:, from_pos], axis=0, bc_type="not-a-knot")
            vel[:, from_pos] = spline(t, 1)
            acc_from_pos = ~has_vel & ~has_acc
            if acc_from_pos.any():
                acc[:, acc_from_pos] = spline(t, 2)[:, acc_from_pos[from_pos]]
        acc_from_vel = has_vel & ~has_acc
        if acc_from_vel.any():
            spline = CubicSpline(t, vel[:, acc_from_vel], axis=0, bc_type="not-a-knot")
            acc[:, acc_from_vel] = spline(t, 1)
    return vel, acc


# --------------------------------------------------------------------------- public API

def derive_rates(t: Any, theta: Any) -> tuple[np.ndarray, np.ndarray]:
    """Velocities and accelerations of positions by an interpolating cubic spline.

    Smoothing-free, not-a-knot (:class:`scipy.interpolate.CubicSpline`), evaluated at
    the samples.

    Parameters
    ----------
    t : (N,) s, strictly increasing, N >= 4.
    theta : (N, ...) rad (usually (N, n)).

    Returns
    -------
    theta_d : same shape as theta, rad/s.
    theta_dd : same shape as theta, rad/s².

    Raises
    ------
    TrajectoryError : fewer than 4 samples (saying how many are needed), bad shapes,
        non-finite values, or t not strictly increasing.
    """
    t = _as_float(t, "t", None)
    theta = _as_float(theta, "theta", None)
    if t.ndim != 1:
        raise TrajectoryError(f"t must have shape (N,), got {t.shape}", key="t")
    if theta.ndim < 1 or theta.shape[0] != t.shape[0]:
        raise TrajectoryError(f"theta must have shape (N, ...) with N = {t.shape[0]} "
                              f"samples like t, got {theta.shape}", key="theta")
    if t.shape[0] < MIN_SPLINE_SAMPLES:
        raise TrajectoryError(f"deriving rates by spline needs at least {MIN_SPLINE_SAMPLES} "
                              f"samples, got {t.shape[0]}", key="t")
    _check_finite(t, "t", t, None)
    _check_finite(theta, "theta", t, None)
    _check_increasing(t, None)
    spline = CubicSpline(t, theta, axis=0, bc_type="not-a-knot")
    return spline(t, 1), spline(t, 2)


def trajectory_from_arrays(t: Any, theta: Any, theta_d: Any = None, theta_dd: Any = None, *,
                           load_force: Any = None, load_moment: Any = None,
                           source: str | None = None) -> Trajectory:
    """Validate arrays and build a :class:`Trajectory`, deriving missing rates by spline.

    Parameters
    ----------
    t : (N,) s, strictly increasing, N >= 1.
    theta : (N, n) rad, primary joint variables (chain order, without D–H offset).
        Must be 2-D; for one joint pass ``theta.reshape(-1, 1)``.
    theta_d : (N, n) rad/s or None (derived from the position spline).
    theta_dd : (N, n) rad/s² or None (derived from the spline of ``theta_d`` if that is
        given, else from the position spline).
    load_force, load_moment : (N, 3) N and N m in the end-effector frame, or None.
    source : a label for messages.

    One sample (N = 1) is accepted only when both rates are given; deriving rates needs
    N >= 4. Inputs are copied.
    """
    t = _as_float(t, "t", source)
    if t.ndim != 1:
        raise TrajectoryError(f"t must have shape (N,), got {t.shape}", file=source, key="t")
    n_samples = t.shape[0]
    if n_samples < 1:
        raise TrajectoryError("the trajectory has no samples", file=source, key="t")
    theta = _as_float(theta, "theta", source)
    if theta.ndim != 2:
        hint = (" (for one joint use theta.reshape(-1, 1), for one sample "
                "theta.reshape(1, -1))" if theta.ndim == 1 else "")
        raise TrajectoryError(f"theta must be 2-D with shape (N, n): one row per sample and one "
                              f"column per primary joint; got shape {theta.shape}{hint}",
                              file=source, key="theta")
    if theta.shape[0] != n_samples or theta.shape[1] < 1:
        raise TrajectoryError(f"theta must have shape (N, n) = ({n_samples}, n) with n >= 1, "
                              f"got {theta.shape}", file=source, key="theta")
    rates: dict[str, np.ndarray | None] = {}
    for key, value in (("theta_d", theta_d), ("theta_dd", theta_dd)):
        if value is None:
            rates[key] = None
            continue
        arr = _as_float(value, key, source)
        if arr.shape != theta.shape:
            raise TrajectoryError(f"{key} must have shape {theta.shape} like theta, got "
                                  f"{arr.shape}", file=source, key=key)
        rates[key] = arr
    loads: dict[str, np.ndarray | None] = {}
    for key, value in (("load_force", load_force), ("load_moment", load_moment)):
        if value is None:
            loads[key] = None
            continue
        arr = _as_float(value, key, source)
        if arr.shape != (n_samples, 3):
            raise TrajectoryError(f"{key} must have shape ({n_samples}, 3), got {arr.shape}",
                                  file=source, key=key)
        loads[key] = arr
    _check_finite(t, "t", t, source)
    _check_finite(theta, "theta", t, source)
    for key, arr in (*rates.items(), *loads.items()):
        if arr is not None:
            _check_finite(arr, key, t, source)
    _check_increasing(t, source)

    missing = tuple(k for k, v in rates.items() if v is None)
    if missing and n_samples < MIN_SPLINE_SAMPLES:
        one = " (one sample is accepted only with both rates given)" if n_samples == 1 else ""
        raise TrajectoryError(f"{missing[0]} is missing, and deriving it by spline needs at least "
                              f"{MIN_SPLINE_SAMPLES} samples; got {n_samples}{one}",
                              file=source, key=missing[0])
    vel, acc = rates["theta_d"], rates["theta_dd"]
    if missing:
        n = theta.shape[1]
        has_vel = np.full(n, vel is not None)
        has_acc = np.full(n, acc is not None)
        vel, acc = fill_rates(t, theta, theta if vel is None else vel,
                              theta if acc is None else acc, has_vel, has_acc)
    return Trajectory(t=t, theta=theta, theta_d=vel, theta_dd=acc,
                      load_force=loads["load_force"], load_moment=loads["load_moment"],
                      rates_derived=bool(missing), source=source, derived=missing)
