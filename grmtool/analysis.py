"""The Python API of an analysis: arrays in, :class:`~grmtool.results.Results` out."""
from __future__ import annotations

import time
from typing import Literal

import numpy as np

from .dynamics import checks
from .dynamics.kinematics import inertia_wrenches, link_motion
from .dynamics.simultaneous import simultaneous
from .dynamics.two_step import two_step
from .errors import TrajectoryError
from .model.mechanism import Mechanism
from .results import Named, Results

Method = Literal["two-step", "simultaneous"]
Engine = Literal["auto", "generated", "compiled", "numpy"]

# "auto" takes the mechanism's generated kernel from this many samples in one call (its
# first compilation, a few seconds once per machine, pays for itself), or whenever it
# has been compiled before; below, the generic compiled kernel
GENERATED_MIN_SAMPLES = 100_000


def _as_samples(name: str, x, n: int) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 1 and n == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[1] != n:
        raise TrajectoryError(f"{name} must have shape (N, {n}) (one column per primary joint),"
                              f" got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise TrajectoryError(f"{name} contains NaN or infinity")
    return a


def inverse_dynamics(mech: Mechanism, theta, theta_d, theta_dd, *, t=None,
                     load_force=None, load_moment=None, method: Method = "two-step",
                     rates_derived: bool = False, engine: Engine = "auto") -> Results:
    """Motor torques, mesh forces and joint reactions over N samples.

    theta, theta_d, theta_dd: (N, n) primary joint variables (rad, rad/s, rad/s²), chain
    order, without the D-H offsets. load_force/load_moment: optional (N, 3) time-varying
    end-effector load (end-effector frame), added to the file's constant load.
    engine: for the two-step method, "generated" (numba: a kernel generated for this
    mechanism, see :mod:`grmtool.dynamics.generated`), "compiled" (numba: one generic
    kernel for every mechanism) or "numpy" (the reference implementation); "auto" takes
    a compiled one when numba is installed (see :func:`compiled_kernel`).
    """
    n = mech.n_primary
    theta = _as_samples("theta", theta, n)
    theta_d = _as_samples("theta_d", theta_d, n)
    theta_dd = _as_samples("theta_dd", theta_dd, n)
    N = theta.shape[0]
    if theta_d.shape[0] != N or theta_dd.shape[0] != N:
        raise TrajectoryError("theta, theta_d and theta_dd must have the same number of samples")
    t = np.arange(N, dtype=float) if t is None else np.asarray(t, dtype=float)
    for name, arr in (("load_force", load_force), ("load_moment", load_moment)):
        if arr is not None and np.shape(arr) != (N, 3):
            raise TrajectoryError(f"{name} must have shape ({N}, 3), got {np.shape(arr)}")
    from .dynamics.fast import HAVE_NUMBA
    if method == "two-step" and engine != "numpy" and (HAVE_NUMBA or engine != "auto"):
        return _two_step_compiled(mech, t, theta, theta_d, theta_dd, load_force, load_moment,
                                  rates_derived, engine)
    timings = {}
    tic = time.perf_counter()
    motion = link_motion(mech, theta, theta_d, theta_dd)
    f_star, n_star = inertia_wrenches(mech, motion)
    timings["kinematics"] = time.perf_counter() - tic
    tic = time.perf_counter()
    inconsistent = None
    if method == "two-step":
        sol = two_step(mech, motion, f_star, n_star, load_force, load_moment)
        tangential, mesh_local, xi = sol.tangential, sol.mesh_force, sol.motor_torque
        jf, jm = sol.joint_force, sol.joint_moment
        axial_res = jm[:, :, 2].copy()
        axial_res[:, mech.actuator_joint] -= xi
    elif method == "simultaneous":
        sol = simultaneous(mech, motion, f_star, n_star, load_force, load_moment)
        tangential, xi = sol.tangential, sol.motor_torque
        gs = mech.gears
        mag = np.abs(tangential)
        mesh_local = np.stack([gs.radial_coef * mag, tangential, gs.axial_coef * mag], axis=-1)
        jf, jm = sol.joint_force, sol.joint_moment
        axial_res = np.zeros_like(jm[:, :, 2])      # the axial balance is one of its equations
        inconsistent = sol.inconsistent
    else:
        raise ValueError(f"unknown method {method!r}; use 'two-step' or 'simultaneous'")
    timings["dynamics"] = time.perf_counter() - tic
    speed = motion.joint_rate[:, mech.actuator_joint]
    power = xi * speed
    p_load = checks.load_power(mech, motion, load_force, load_moment)
    residual = checks.power_residual(power, p_load, checks.energy_rate(motion, f_star, n_star))
    acts, pairs = mech.actuator_names, mech.gears.names
    return Results(
        mechanism=mech, t=t, method=method,
        motor_torque=Named(acts, xi, "N m", "actuator"),
        motor_speed=Named(acts, speed, "rad/s", "actuator"),
        motor_power=Named(acts, power, "W", "actuator"),
        tangential=Named(pairs, tangential, "N", "gear pair"),
        radial=Named(pairs, mesh_local[:, :, 0], "N", "gear pair"),
        axial=Named(pairs, mesh_local[:, :, 2], "N", "gear pair"),
        joint_force=jf, joint_moment=jm[:, :, :2],
        kinetic_energy=checks.kinetic_energy(mech, motion),
        potential_energy=checks.potential_energy(mech, motion),
        power_residual=residual,
        axial_residual=np.abs(axial_res).max(axis=1) if axial_res.size else np.zeros(N),
        joint_angle=theta @ mech.G.T, joint_rate=motion.joint_rate,
        inconsistent=inconsistent, rates_derived=rates_derived, timings=timings)


def compiled_kernel(mech: Mechanism, samples: int, has_load_force: bool = False,
                    has_load_moment: bool = False, engine: Engine = "auto") -> str:
    """Which compiled kernel runs: "generated" or "generic"."""
    if engine in ("generated", "compiled"):
        return "generated" if engine == "generated" else "generic"
    from .dynamics import generated
    if samples >= GENERATED_MIN_SAMPLES or generated.available(mech, has_load_force,
                                                               has_load_moment):
        return "generated"
    return "generic"


def run_compiled(mech: Mechanism, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                 engine: Engine = "auto", stop: int = 3) -> dict:
    """The compiled two-step method's output arrays (see
    :func:`grmtool.dynamics.fast.two_step_fast`), by the kernel :func:`compiled_kernel`
    picks; the generic kernel also takes the samples whose angles are beyond the
    generated kernel's range of sine and cosine."""
    from .dynamics.fast import two_step_fast
    from .dynamics.generated import two_step_generated
    args = (mech, theta, theta_d, theta_dd, load_force, load_moment)
    o = None
    if compiled_kernel(mech, len(theta), load_force is not None, load_moment is not None,
                       engine) == "generated":
        o = two_step_generated(*args, stop=stop)
    return o if o is not None else two_step_fast(*args, stop=stop)


def _two_step_compiled(mech, t, theta, theta_d, theta_dd, load_force, load_moment,
                       rates_derived, engine: Engine) -> Results:
    tic = time.perf_counter()
    o = run_compiled(mech, theta, theta_d, theta_dd, load_force, load_moment, engine)
    elapsed = time.perf_counter() - tic
    acts, pairs = mech.actuator_names, mech.gears.names
    xi, speed = o["motor_torque"], o["motor_speed"]
    return Results(
        mechanism=mech, t=t, method="two-step",
        motor_torque=Named(acts, xi, "N m", "actuator"),
        motor_speed=Named(acts, speed, "rad/s", "actuator"),
        motor_power=Named(acts, xi * speed, "W", "actuator"),
        tangential=Named(pairs, o["tangential"], "N", "gear pair"),
        radial=Named(pairs, o["radial"], "N", "gear pair"),
        axial=Named(pairs, o["axial"], "N", "gear pair"),
        joint_force=o["joint_force"], joint_moment=o["joint_moment"],
        kinetic_energy=o["kinetic_energy"], potential_energy=o["potential_energy"],
        power_residual=o["power_residual"], axial_residual=o["axial_residual"],
        joint_angle=theta @ mech.G.T, joint_rate=theta_d @ mech.G.T,
        rates_derived=rates_derived, timings={"dynamics": elapsed})


CHUNK_SAMPLES = 100_000


def analyze(mech: Mechanism, traj, *, method: Method = "two-step",
            chunk: int = CHUNK_SAMPLES, progress=None, engine: Engine = "auto") -> Results:
    """Inverse dynamics over a :class:`~grmtool.trajectory.Trajectory`, in chunks of
    samples (bounded memory); ``progress(done, total)`` is called after each chunk."""
    from .results import concatenate
    N = traj.t.shape[0]
    parts = []
    for start in range(0, N, chunk):
        sl = slice(start, min(N, start + chunk))
        lf = traj.load_force[sl] if traj.load_force is not None else None
        lm = traj.load_moment[sl] if traj.load_moment is not None else None
        parts.append(inverse_dynamics(mech, traj.theta[sl], traj.theta_d[sl], traj.theta_dd[sl],
                                      t=traj.t[sl], load_force=lf, load_moment=lm, method=method,
                                      rates_derived=traj.rates_derived, engine=engine))
        if progress is not None:
            progress(sl.stop, N)
    return concatenate(parts)


def profile_chunk(mech: Mechanism, traj, engine: Engine = "auto") -> dict[str, float]:
    """Where the time of the compiled two-step method goes on one chunk (s): the kernel
    that analyses it is run three times, stopping after the kinematics, after step 1,
    and complete."""
    lf, lm = traj.load_force, traj.load_moment
    kernel = compiled_kernel(mech, len(traj.theta), lf is not None, lm is not None, engine)
    fixed = "generated" if kernel == "generated" else "compiled"
    args = (mech, traj.theta, traj.theta_d, traj.theta_dd, lf, lm)
    head = (mech, traj.theta[:1], traj.theta_d[:1], traj.theta_dd[:1],
            None if lf is None else lf[:1], None if lm is None else lm[:1])
    times = []
    for stop in (1, 2, 3):
        run_compiled(*head, engine=fixed, stop=stop)   # (a stopped generated kernel compiles once)
        tic = time.perf_counter()
        run_compiled(*args, engine=fixed, stop=stop)
        times.append(time.perf_counter() - tic)
    return {"kinematics": times[0], "step 1": max(times[1] - times[0], 0.0),
            "step 2": max(times[2] - times[1], 0.0)}


def analyze_file(mech: Mechanism, trajectory_path, out, *, fmt: str | None = None,
                 out_format: str = "csv", method: Method = "two-step", verify: bool = False,
                 plots: bool = True, force: bool = False, angle_unit: str = "rad",
                 space: str = "joints", chunk_rows: int | None = None, progress=None,
                 profile: bool = False, extra_summary: dict | None = None) -> dict:
    """Stream a trajectory file through the inverse dynamics into an analysis folder.

    Memory is bounded by the chunk size, whatever the trajectory's length. Returns the
    summary (also written as summary.json); with ``verify``, the other method runs on every
    chunk and the largest relative disagreement is recorded; with ``profile``, the time of
    each stage (load, kinematics, step 1, step 2, write) is recorded under "profile".
    """
    from .results import disagreement
    from .sink import AnalysisSink
    from .trajectory.stream import CHUNK_ROWS, iter_trajectory
    chunk_rows = chunk_rows or CHUNK_ROWS
    prof = {"load": 0.0, "kinematics": 0.0, "step 1": 0.0, "step 2": 0.0, "write": 0.0}
    worst: dict[str, float] = {}
    other = "simultaneous" if method == "two-step" else "two-step"
    done = 0
    traj_warnings: tuple[str, ...] = ()
    chunks = iter_trajectory(trajectory_path, mech.primary_joint_names, fmt=fmt,
                             angle_unit=angle_unit, space=space,
                             actuator_names=mech.actuator_names, structure_matrix=mech.A,
                             chunk_rows=chunk_rows)
    with AnalysisSink(out, fmt=out_format, plots=plots, force=force) as sink:
        while True:
            tic = time.perf_counter()
            traj = next(chunks, None)
            prof["load"] += time.perf_counter() - tic
            if traj is None:
                break
            traj_warnings = traj.warnings or traj_warnings   # the last chunk: the whole file's
            tic = time.perf_counter()
            r = inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, t=traj.t,
                                 load_force=traj.load_force, load_moment=traj.load_moment,
                                 method=method, rates_derived=traj.rates_derived)
            elapsed = time.perf_counter() - tic
            if profile:
                if method == "two-step" and r.timings.keys() == {"dynamics"}:
                    parts = profile_chunk(mech, traj)
                    scale = elapsed / max(sum(parts.values()), 1e-12)
                    for k, v in parts.items():
                        prof[k] += v * scale
                else:
                    prof["kinematics"] += r.timings.get("kinematics", 0.0)
                    prof["step 1"] += r.timings.get("dynamics", 0.0)
            if verify:
                r2 = inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, t=traj.t,
                                      load_force=traj.load_force, load_moment=traj.load_moment,
                                      method=other)
                for k, v in disagreement(r, r2).items():
                    worst[k] = max(worst.get(k, 0.0), v)
            tic = time.perf_counter()
            sink.add(r)
            prof["write"] += time.perf_counter() - tic
            done += r.samples
            if progress is not None:
                progress(done)
        extra = dict(extra_summary or {})
        extra["warnings"] = list(mech.warnings) + list(traj_warnings)
        if mech.spec is not None and "fingerprint" not in extra:   # report --results checks it
            from .fingerprint import analysis_fingerprint
            extra["fingerprint"] = analysis_fingerprint(mech.spec, trajectory_path)
        if verify:
            extra["verify"] = {"other_method": other, "disagreement": worst}
        tic = time.perf_counter()
        if profile:
            extra["profile"] = prof
        summary = sink.finish(extra)
        prof["write"] += time.perf_counter() - tic
        if profile:
            summary["profile"] = prof
            (sink.folder / "summary.json").write_text(__import__("json").dumps(summary, indent=2))
    return summary
