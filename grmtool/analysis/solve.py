"""One chunk of samples through an engine into :class:`~grmtool.analysis.results.Results`:
:func:`inverse_dynamics` (any method, any engine) and :func:`build_results`, the one
place Results are made from an engine's arrays."""
from __future__ import annotations

import time

import numpy as np

from ..dynamics import checks
from ..dynamics.kinematics import inertia_wrenches, link_motion
from ..dynamics.loads import mesh_force_local
from ..dynamics.simultaneous import simultaneous
from ..dynamics.two_step import two_step
from ..errors import TrajectoryError
from ..model.mechanism import Mechanism
from .results import Named, Results
from .engine import Engine, Method, check_engine, pick_engine, run_compiled_threads


def _as_samples(name: str, x, n: int) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 1 and n == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[1] != n:
        raise TrajectoryError(f"{name} must have shape (N, {n}) (one column per primary joint),"
                              f" got {a.shape}")
    # the largest and the smallest value are finite when every value is (NaN propagates
    # into both): two passes, no temporary array
    if a.size and not (np.isfinite(a.max()) and np.isfinite(a.min())):
        raise TrajectoryError(f"{name} contains NaN or infinity")
    return a


def inverse_dynamics(mech: Mechanism, theta, theta_d, theta_dd, *, t=None,
                     load_force=None, load_moment=None, method: Method = "two-step",
                     rates_derived: bool = False, engine: Engine = "auto",
                     run_samples: int | None = None, buffers=None,
                     kernel_threads: int | None = None) -> Results:
    """Motor torques, mesh forces and joint reactions over N samples.

    theta, theta_d, theta_dd: (N, n) primary joint variables (rad, rad/s, rad/s²), chain
    order, without the D-H offsets. load_force/load_moment: optional (N, 3) time-varying
    end-effector load (end-effector frame), added to the file's constant load.
    engine: for the two-step method, "generated" (numba: a kernel generated for this
    mechanism, see :mod:`grmtool.dynamics.generated`), "compiled" (numba: one generic
    kernel for every mechanism) or "numpy" (the reference implementation); "auto" takes
    the reference for short runs and the generated kernel once it pays back or is already
    compiled (see :func:`pick_engine`; ``run_samples``: the samples of the whole run this
    call is a part of, default N). The simultaneous method runs on numpy ("auto" or
    "numpy"). Unknown or invalid choices raise a ValueError listing the valid ones.
    buffers: a :class:`grmtool.dynamics.parallel.BufferRing` whose output arrays the generated
    kernel may reuse (streaming: the Results then live only until the ring comes round).
    kernel_threads: the threads of a compiled kernel (default: :func:`grmtool.dynamics.parallel.threads`);
    the numbers are the same for any count.
    """
    check_engine(method, engine)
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
    chosen = pick_engine(mech, max(N, run_samples or 0), load_force is not None,
                         load_moment is not None, engine, method)
    if chosen != "numpy":
        r = _two_step_compiled(mech, t, theta, theta_d, theta_dd, load_force, load_moment,
                               rates_derived, "auto" if engine == "auto" else chosen, buffers,
                               kernel_threads)
        if r is not None:
            return r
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
        reducer_torque = sol.reducer_torque
        friction = sol.friction
    else:
        sol = simultaneous(mech, motion, f_star, n_star, load_force, load_moment)
        tangential, xi = sol.tangential, sol.motor_torque
        mesh_local = mesh_force_local(mech, tangential)
        jf, jm = sol.joint_force, sol.joint_moment
        axial_res = np.zeros_like(jm[:, :, 2])      # the axial balance is one of its equations
        inconsistent = sol.inconsistent
        reducer_torque = sol.reducer_torque
        friction = sol.friction
    timings["dynamics"] = time.perf_counter() - tic
    speed = motion.joint_rate[:, mech.actuator_joint]
    power = xi * speed
    p_load = checks.load_power(mech, motion, load_force, load_moment)
    residual = checks.power_residual(power, p_load, checks.energy_rate(motion, f_star, n_star))
    if friction is not None:           # P_in - dE/dt - P_loss
        residual = residual - friction.power_loss
    return build_results(
        mech, t, method, xi, speed, power, tangential, mesh_local[:, :, 0], mesh_local[:, :, 2],
        jf, jm[:, :, :2], checks.kinetic_energy(mech, motion),
        checks.potential_energy(mech, motion), residual,
        np.abs(axial_res).max(axis=1) if axial_res.size else np.zeros(N),
        theta @ mech.G.T, motion.joint_rate, rates_derived, timings, inconsistent,
        reducer_torque=reducer_torque, friction=friction)


def build_results(mech: Mechanism, t, method: str, motor_torque, motor_speed, motor_power,
                  tangential, radial, axial, joint_force, joint_moment, kinetic_energy,
                  potential_energy, power_residual, axial_residual, joint_angle, joint_rate,
                  rates_derived: bool, timings: dict, inconsistent=None,
                  reducer_torque=None, friction=None) -> Results:
    """The one place Results are made from an engine's arrays (numpy reference,
    simultaneous method, compiled kernels): names and units attached, nothing computed."""
    acts, pairs = mech.actuator_names, mech.gears.names
    return Results(
        mechanism=mech, t=t, method=method,
        motor_torque=Named(acts, motor_torque, "N m", "actuator"),
        motor_speed=Named(acts, motor_speed, "rad/s", "actuator"),
        motor_power=Named(acts, motor_power, "W", "actuator"),
        tangential=Named(pairs, tangential, "N", "gear pair"),
        radial=Named(pairs, radial, "N", "gear pair"),
        axial=Named(pairs, axial, "N", "gear pair"),
        joint_force=joint_force, joint_moment=joint_moment,
        kinetic_energy=kinetic_energy, potential_energy=potential_energy,
        power_residual=power_residual, axial_residual=axial_residual,
        joint_angle=joint_angle, joint_rate=joint_rate,
        inconsistent=inconsistent, rates_derived=rates_derived, timings=timings,
        reducer_torque=(Named(mech.reducers.names, reducer_torque, "N m", "reducer")
                        if mech.reducers.count else None),
        friction=friction)


def _two_step_compiled(mech, t, theta, theta_d, theta_dd, load_force, load_moment,
                       rates_derived, engine: Engine, buffers=None,
                       kernel_threads: int | None = None) -> Results | None:
    tic = time.perf_counter()
    o = run_compiled_threads(mech, theta, theta_d, theta_dd, load_force, load_moment, engine,
                             buffers=buffers, n_threads=kernel_threads)
    elapsed = time.perf_counter() - tic
    if o is None:
        return None
    xi, speed = o["motor_torque"], o["motor_speed"]
    friction = _friction_loads(o) if mech.has_friction else None
    return build_results(
        mech, t, "two-step", xi, speed, xi * speed, o["tangential"], o["radial"], o["axial"],
        o["joint_force"], o["joint_moment"], o["kinetic_energy"], o["potential_energy"],
        o["power_residual"], o["axial_residual"],
        # (J, n) @ (n, N), transposed: ten times faster than (N, n) @ (n, J) for small n
        (mech.G @ theta.T).T, (mech.G @ theta_d.T).T, rates_derived, {"dynamics": elapsed},
        reducer_torque=o["reducer_torque"], friction=friction)


def _friction_loads(o: dict):
    """The compiled kernel's friction rows as the reference's FrictionLoads; its per-sample
    fixed point's largest round count and last relative change (each sample's change is
    relative to its own peak, see dynamics/emit_friction.py), and the reference's warning
    when a sample did not converge."""
    import warnings
    from ..dynamics.friction import MAX_ITERATIONS, TOLERANCE, FrictionLoads
    N = o["motor_torque"].shape[0]
    iterations = int(o["fr_iterations"].max()) if N else 0
    change = float(o["fr_change"].max()) if N else 0.0
    if not change <= TOLERANCE:
        bad = int(np.count_nonzero(~(o["fr_change"] <= TOLERANCE)))
        warnings.warn(f"friction: the two-step fixed point did not converge in {MAX_ITERATIONS}"
                      f" iterations at {bad} of {N} samples (last relative change {change:.3g},"
                      f" tolerance {TOLERANCE:g})", RuntimeWarning, stacklevel=3)
    return FrictionLoads(o["mesh_couple"], o["mesh_loss"], o["bearing_torque"],
                         o["bearing_loss"], o["rotor_torque"], o["rotor_loss"], iterations,
                         change, o["mesh_input"])
