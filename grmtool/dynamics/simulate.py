"""Forward dynamics over time: integrate the motion from motor torques, or track a
trajectory with a computed-torque controller inside the motors' limits.

State ``x = (θ, θ̇)`` (primary joints); ``θ̈ = M(θ)⁻¹ (A ξ − h(θ, θ̇))`` with the exact
reduced mass matrix and bias of :mod:`grmtool.dynamics.mass_matrix` (gravity and the
file's constant end-effector load included). Integrated by ``scipy.integrate.solve_ivp``
(default ``RK45``, Dormand–Prince 5(4), ``rtol = 1e-8``, ``atol = 1e-9``; the torque
input and the reference are only C¹ at their samples, where a low order pays off), output at the given sample times. The
accelerations written are the dynamics' own at each output state, so the result is a
trajectory file with exact rates that ``analyze`` takes as it is.

Torque input (:func:`simulate_torques`): ξ(t) is the shape-preserving cubic (PCHIP)
through the samples of the file (exact at the samples, no overshoot, C¹ so the
integrator needs no tiny steps at every sample), no limits applied (exceeded ``peak_torque`` / ``max_speed`` are reported).

Tracking (:func:`simulate_tracking`): reference θ_r, θ̇_r, θ̈_r from the trajectory
(cubic Hermite through the samples and their rates), computed-torque law in primary
coordinates ``τ = M (θ̈_r + K_d ė + K_p e) + h`` (e = θ_r − θ), ``ξ_cmd = A⁻¹ τ``, then each motor's
limits: ``|ξ| ≤ peak_torque``; at speed, the torque that drives the motor faster (same
sign as its speed) fades linearly to zero over the last 5 % below ``max_speed``
(braking torque stays available), so the motor cannot be driven past its speed limit
and the right-hand side stays continuous.
"""
from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .fast import HAVE_NUMBA
from .mass_matrix import bias_forces, mass_matrix

# the integrator evaluates one state thousands of times: the compiled M and h pay back
# their one compile per machine (the numpy reference when numba is absent)
STATE_ENGINE = "compiled" if HAVE_NUMBA else "numpy"
from ..errors import TrajectoryError
from ..model.mechanism import Mechanism
from ..trajectory import Trajectory, trajectory_from_arrays

DEFAULT_METHOD = "RK45"
DEFAULT_RTOL = 1e-8
DEFAULT_ATOL = 1e-9
SPEED_BAND = 0.05          # motoring torque fades to zero over the last 5 % below max_speed
METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")


@dataclass(frozen=True, eq=False)
class Simulation:
    """A simulated motion.

    trajectory: the motion (t, θ, θ̇, θ̈ with θ̈ from the dynamics at each sample).
    motor_torque: (N, n_act) N m, the torques applied (after the limits when tracking).
    commanded: (N, n_act) the controller's torques before the limits (tracking), or None.
    torque_limited, speed_limited: (N, n_act) bool, where a limit cut the torque
    (tracking) or was exceeded (torque input).
    error: (N, n) rad, θ_r − θ (tracking), or None.
    info: method, tolerances, function evaluations, wall time, solver message.
    """

    trajectory: Trajectory
    motor_torque: np.ndarray
    commanded: np.ndarray | None
    torque_limited: np.ndarray
    speed_limited: np.ndarray
    error: np.ndarray | None
    info: dict = field(default_factory=dict)


def _limits(mech: Mechanism) -> tuple[np.ndarray, np.ndarray]:
    """(peak torque, max speed) per actuator, inf where the file gives none."""
    peak = np.full(mech.n_actuators, np.inf)
    speed = np.full(mech.n_actuators, np.inf)
    sizing = mech.sizing
    for a, name in enumerate(mech.actuator_names):
        act = sizing.actuator(name) if sizing is not None else None
        if act is None:
            continue
        if act.peak_torque is not None:
            peak[a] = act.peak_torque
        if act.max_speed is not None:
            speed[a] = act.max_speed
    return peak, speed


def accelerations(mech: Mechanism, theta: np.ndarray, theta_d: np.ndarray,
                  motor_torque: np.ndarray, M: np.ndarray | None = None,
                  h: np.ndarray | None = None) -> np.ndarray:
    """θ̈ (N, n) = M⁻¹ (A ξ − h) (M, h computed unless given)."""
    M = mass_matrix(mech, theta, engine=STATE_ENGINE) if M is None else M
    h = bias_forces(mech, theta, theta_d, engine=STATE_ENGINE) if h is None else h
    rhs = motor_torque @ mech.A.T - h
    try:
        return np.linalg.solve(M, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise TrajectoryError("the mass matrix is singular: some motion of the primary joints"
                              " moves no inertia; give the links their mass and inertia",
                              file=mech.source) from None


def _check_method(method: str, rtol: float, atol: float) -> None:
    if method not in METHODS:
        raise TrajectoryError(f"unknown integration method {method!r}; use one of "
                              f"{', '.join(METHODS)}", key="--method")
    for key, val in (("--rtol", rtol), ("--atol", atol)):
        if not (math.isfinite(val) and val > 0):
            raise TrajectoryError(f"must be a positive number, got {val!r}", key=key)


def _integrate(mech, t, x0, rhs, method, rtol, atol, progress):
    from scipy.integrate import solve_ivp
    n = mech.n_primary
    t0, t1 = float(t[0]), float(t[-1])
    span = max(t1 - t0, 1e-300)
    last = [time.monotonic()]
    count = [0]

    def f(tt, x):
        count[0] += 1
        if progress is not None and time.monotonic() - last[0] > 0.1:
            last[0] = time.monotonic()
            progress(min(max((tt - t0) / span, 0.0), 1.0))
        return rhs(tt, x)

    start = time.perf_counter()
    if t.shape[0] == 1:
        X = x0[None, :]
        sol_msg, status = "one sample: nothing to integrate", 0
    else:
        sol = solve_ivp(f, (t0, t1), x0, method=method, t_eval=t, rtol=rtol, atol=atol)
        if sol.status != 0 or sol.y.shape[1] != t.shape[0]:
            raise TrajectoryError(f"the integration stopped at t = {sol.t[-1]:.6g} s: "
                                  f"{sol.message}; try another --method or looser --rtol",
                                  key="--method")
        X = sol.y.T
        sol_msg, status = sol.message, sol.status
    if progress is not None:
        progress(1.0)
    info = {"method": method, "rtol": rtol, "atol": atol, "function_evaluations": count[0],
            "seconds": time.perf_counter() - start, "solver_message": sol_msg,
            "status": status}
    return X[:, :n], X[:, n:], info


def simulate_torques(mech: Mechanism, t, motor_torque, theta0=None, theta_d0=None, *,
                     method: str = DEFAULT_METHOD, rtol: float = DEFAULT_RTOL,
                     atol: float = DEFAULT_ATOL,
                     progress: Callable[[float], None] | None = None) -> Simulation:
    """Integrate from motor torques ξ (N, n_act) given at times t (N,) (PCHIP between
    samples), from θ0, θ̇0 ((n,), default zero). Output at the times t."""
    _check_method(method, rtol, atol)
    t = np.asarray(t, dtype=float)
    xi = np.asarray(motor_torque, dtype=float).reshape(t.shape[0], mech.n_actuators)
    n = mech.n_primary
    th0 = np.zeros(n) if theta0 is None else np.asarray(theta0, dtype=float)
    thd0 = np.zeros(n) if theta_d0 is None else np.asarray(theta_d0, dtype=float)

    if t.shape[0] > 1:
        from scipy.interpolate import PchipInterpolator
        torque_at = PchipInterpolator(t, xi, axis=0)
    else:
        def torque_at(tt):
            return xi[0]

    def rhs(tt, x):
        acc = accelerations(mech, x[None, :n], x[None, n:], torque_at(tt)[None, :])[0]
        return np.concatenate([x[n:], acc])

    theta, theta_d, info = _integrate(mech, t, np.concatenate([th0, thd0]), rhs, method,
                                      rtol, atol, progress)
    theta_dd = accelerations(mech, theta, theta_d, xi)
    peak, vmax = _limits(mech)
    speed = theta_d @ mech.A
    traj = trajectory_from_arrays(t, theta, theta_d, theta_dd, source="simulate")
    info["mode"] = "torques"
    return Simulation(traj, xi, None, np.abs(xi) > peak, np.abs(speed) > vmax, None, info)


def _gains(value, n: int, key: str) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy() if np.ndim(value) == 0 \
        else np.asarray(value, dtype=float)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise TrajectoryError(f"expected one non-negative number or {n} (one per primary joint),"
                              f" got {value!r}", key=key)
    return arr


def apply_limits(xi_cmd: np.ndarray, speed: np.ndarray, peak: np.ndarray,
                 vmax: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(applied torque, torque-limited, speed-limited), each like xi_cmd (..., n_act)."""
    xi = np.clip(xi_cmd, -peak, peak)
    torque_cut = np.abs(xi_cmd) > peak
    with np.errstate(invalid="ignore", divide="ignore"):
        fade = np.clip((vmax - np.abs(speed)) / (SPEED_BAND * vmax), 0.0, 1.0)
    fade = np.where(np.isfinite(vmax), fade, 1.0)
    motoring = xi * speed > 0
    scaled = np.where(motoring, xi * fade, xi)
    speed_cut = motoring & (fade < 1.0)
    return scaled, torque_cut, speed_cut


def simulate_tracking(mech: Mechanism, reference: Trajectory, *, kp=400.0, kd=40.0,
                      theta0=None, theta_d0=None, limits: bool = True,
                      method: str = DEFAULT_METHOD, rtol: float = DEFAULT_RTOL,
                      atol: float = DEFAULT_ATOL,
                      progress: Callable[[float], None] | None = None) -> Simulation:
    """Track ``reference`` with the computed-torque law (gains kp (1/s²), kd (1/s): one
    number or one per primary joint) inside each motor's peak torque and speed (``limits``),
    from θ0, θ̇0 (default: the reference's first sample). Output at the reference's times."""
    from scipy.interpolate import CubicHermiteSpline
    _check_method(method, rtol, atol)
    n = mech.n_primary
    Kp, Kd = _gains(kp, n, "--kp"), _gains(kd, n, "--kd")
    t = reference.t
    peak, vmax = _limits(mech)
    if not limits:
        peak, vmax = np.full_like(peak, np.inf), np.full_like(vmax, np.inf)
    if t.shape[0] > 1:
        pos = CubicHermiteSpline(t, reference.theta, reference.theta_d, axis=0)
        vel = CubicHermiteSpline(t, reference.theta_d, reference.theta_dd, axis=0)
        acc = vel.derivative()
    else:
        pos = vel = acc = None
    A_inv = np.linalg.inv(mech.A)

    def control(tt, theta, theta_d, exact_rows=None):
        if exact_rows is not None:
            r, rd, rdd = (reference.theta[exact_rows], reference.theta_d[exact_rows],
                          reference.theta_dd[exact_rows])
        else:
            r, rd, rdd = pos(tt)[None], vel(tt)[None], acc(tt)[None]
        M = mass_matrix(mech, theta, engine=STATE_ENGINE)
        h = bias_forces(mech, theta, theta_d, engine=STATE_ENGINE)
        a_cmd = rdd + Kd * (rd - theta_d) + Kp * (r - theta)
        tau = np.einsum("nij,nj->ni", M, a_cmd) + h
        xi_cmd = tau @ A_inv.T
        xi, tcut, scut = apply_limits(xi_cmd, theta_d @ mech.A, peak, vmax)
        return xi_cmd, xi, tcut, scut, r, M, h

    def rhs(tt, x):
        th, thd = x[None, :n], x[None, n:]
        _, xi, _, _, _, M, h = control(tt, th, thd)
        return np.concatenate([x[n:], accelerations(mech, th, thd, xi, M, h)[0]])

    th0 = reference.theta[0] if theta0 is None else np.asarray(theta0, dtype=float)
    thd0 = reference.theta_d[0] if theta_d0 is None else np.asarray(theta_d0, dtype=float)
    theta, theta_d, info = _integrate(mech, t, np.concatenate([th0, thd0]), rhs, method,
                                      rtol, atol, progress)
    xi_cmd, xi, tcut, scut, r, M, h = control(None, theta, theta_d, exact_rows=slice(None))
    theta_dd = accelerations(mech, theta, theta_d, xi, M, h)
    traj = trajectory_from_arrays(t, theta, theta_d, theta_dd, source="simulate")
    info.update(mode="track", kp=Kp.tolist(), kd=Kd.tolist(), limits=limits)
    return Simulation(traj, xi, xi_cmd, tcut, scut, r - theta, info)


# ------------------------------------------------------------------------- files

def read_torque_csv(path, actuator_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """A motor-torque file: header ``t, <actuator>...`` (every actuator, any order), then
    one row per sample (s, N m). Returns (t (N,), torque (N, n_act) in actuator order)."""
    file = str(path)
    names = list(actuator_names)
    try:
        with open(path, encoding="utf-8-sig", newline="") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise TrajectoryError("no such file", file=file) from None
    except UnicodeDecodeError:
        raise TrajectoryError("not a UTF-8 text file", file=file) from None
    rows = [(i + 1, r) for i, r in enumerate(rows) if any(c.strip() for c in r)]
    if not rows:
        raise TrajectoryError("the file is empty; expected a header row t,"
                              f" {', '.join(names)}", file=file)
    line, header = rows[0]
    header = [c.strip() for c in header]
    valid = ["t"] + names
    for c in header:
        if c not in valid:
            raise TrajectoryError(f"unknown column {c!r}; the columns are t and the actuators "
                                  f"({', '.join(names)})", file=file, key=c, line=line)
    if len(set(header)) != len(header):
        raise TrajectoryError("a column appears twice", file=file, line=line)
    for c in valid:
        if c not in header:
            raise TrajectoryError(f"missing column {c!r} (the columns are t, "
                                  f"{', '.join(names)})", file=file, key=c, line=line)
    data = np.empty((len(rows) - 1, len(header)))
    for k, (line, row) in enumerate(rows[1:]):
        if len(row) != len(header):
            raise TrajectoryError(f"{len(row)} cells, expected {len(header)}", file=file,
                                  line=line)
        for c, cell in enumerate(row):
            try:
                v = float(cell)
            except ValueError:
                raise TrajectoryError(f"not a number: {cell.strip()!r}", file=file,
                                      key=header[c], line=line) from None
            if not math.isfinite(v):
                raise TrajectoryError(f"not a finite number: {cell.strip()!r}", file=file,
                                      key=header[c], line=line)
            data[k, c] = v
    if data.shape[0] < 1:
        raise TrajectoryError("no samples after the header", file=file)
    t = data[:, header.index("t")]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if bad.size:
        raise TrajectoryError("t must be strictly increasing", file=file, key="t",
                              line=rows[bad[0] + 2][0])
    torque = np.column_stack([data[:, header.index(a)] for a in names])
    return t, torque
