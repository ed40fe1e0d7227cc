"""The Python API of an analysis: arrays in, :class:`~grmtool.results.Results` out."""
from __future__ import annotations

import time
from typing import Literal

import numpy as np

from .dynamics import ENGINES, checks
from .dynamics.kinematics import inertia_wrenches, link_motion
from .dynamics.loads import mesh_force_local
from .dynamics.simultaneous import simultaneous
from .dynamics.two_step import two_step
from .errors import TrajectoryError
from .model.mechanism import Mechanism
from .results import Named, Results

Method = Literal["two-step", "simultaneous"]
Engine = Literal["auto", "generated", "compiled", "numpy"]
METHODS: tuple[str, ...] = ("two-step", "simultaneous")
# the engines each method runs on (the simultaneous solve exists as numpy only)
METHOD_ENGINES: dict[str, tuple[str, ...]] = {"two-step": ENGINES,
                                              "simultaneous": ("auto", "numpy")}

# "auto" (see pick_engine): a compile is worth it when the numpy reference would take
# longer than it. Measured on this 2-core machine under load: the reference ~40 µs per
# sample of paper-3dof (bendix-wrist ~60), the generated kernel's compile ~4-5 s, its run
# ~2 µs per sample. So a run of fewer samples than this takes the reference, unless the
# generated kernel is already compiled (in this process or in the cache).
GENERATED_MIN_SAMPLES = 100_000


def check_engine(method: str, engine: str) -> None:
    """ValueError listing the valid choices for an unknown method, an unknown engine or an
    engine the method does not run on."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; use one of: {', '.join(METHODS)}")
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; use one of: {', '.join(ENGINES)}")
    valid = METHOD_ENGINES[method]
    if engine not in valid:
        raise ValueError(f"engine {engine!r} does not run method {method!r};"
                         f" its engines: {', '.join(valid)}")


def pick_engine(mech: Mechanism, samples: int, has_load_force: bool = False,
                has_load_moment: bool = False, engine: str = "auto",
                method: str = "two-step") -> str:
    """The engine that runs: ``engine`` itself unless it is "auto"; "auto" is "generated"
    when that kernel costs no compile (loaded here, or whole in the cache) or when
    ``samples`` (of the whole run) pay its compile back, else "numpy" (no numba imported).
    """
    check_engine(method, engine)
    if engine != "auto":
        return engine
    from .dynamics import generated
    from .dynamics.fast import HAVE_NUMBA
    if method != "two-step" or not HAVE_NUMBA:
        return "numpy"
    if samples >= GENERATED_MIN_SAMPLES or generated.available(mech, has_load_force,
                                                               has_load_moment):
        return "generated"
    return "numpy"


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
                     rates_derived: bool = False, engine: Engine = "auto",
                     run_samples: int | None = None, buffers=None) -> Results:
    """Motor torques, mesh forces and joint reactions over N samples.

    theta, theta_d, theta_dd: (N, n) primary joint variables (rad, rad/s, rad/s²), chain
    order, without the D-H offsets. load_force/load_moment: optional (N, 3) time-varying
    end-effector load (end-effector frame), added to the file's constant load.
    engine: for the two-step method, "generated" (numba: a kernel generated for this
    mechanism, see :mod:`grmtool.dynamics.generated`), "compiled" (numba: the topology
    kernel, one compile for every mechanism of the topology, see
    :mod:`grmtool.dynamics.fast`) or "numpy" (the reference implementation); "auto" takes
    the reference for short runs and the generated kernel once it pays back or is already
    compiled (see :func:`pick_engine`; ``run_samples``: the samples of the whole run this
    call is a part of, default N). The simultaneous method runs on numpy ("auto" or
    "numpy"). Unknown or invalid choices raise a ValueError listing the valid ones.
    buffers: a :class:`grmtool.parallel.BufferRing` whose output arrays the generated
    kernel may reuse (streaming: the Results then live only until the ring comes round).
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
                               rates_derived, "auto" if engine == "auto" else chosen, buffers)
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
    else:
        sol = simultaneous(mech, motion, f_star, n_star, load_force, load_moment)
        tangential, xi = sol.tangential, sol.motor_torque
        mesh_local = mesh_force_local(mech, tangential)
        jf, jm = sol.joint_force, sol.joint_moment
        axial_res = np.zeros_like(jm[:, :, 2])      # the axial balance is one of its equations
        inconsistent = sol.inconsistent
    timings["dynamics"] = time.perf_counter() - tic
    speed = motion.joint_rate[:, mech.actuator_joint]
    power = xi * speed
    p_load = checks.load_power(mech, motion, load_force, load_moment)
    residual = checks.power_residual(power, p_load, checks.energy_rate(motion, f_star, n_star))
    return build_results(
        mech, t, method, xi, speed, power, tangential, mesh_local[:, :, 0], mesh_local[:, :, 2],
        jf, jm[:, :, :2], checks.kinetic_energy(mech, motion),
        checks.potential_energy(mech, motion), residual,
        np.abs(axial_res).max(axis=1) if axial_res.size else np.zeros(N),
        theta @ mech.G.T, motion.joint_rate, rates_derived, timings, inconsistent)


def build_results(mech: Mechanism, t, method: str, motor_torque, motor_speed, motor_power,
                  tangential, radial, axial, joint_force, joint_moment, kinetic_energy,
                  potential_energy, power_residual, axial_residual, joint_angle, joint_rate,
                  rates_derived: bool, timings: dict, inconsistent=None) -> Results:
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
        inconsistent=inconsistent, rates_derived=rates_derived, timings=timings)


def compiled_kernel(mech: Mechanism, samples: int, has_load_force: bool = False,
                    has_load_moment: bool = False, engine: Engine = "auto") -> str:
    """Which compiled kernel a compiled run takes: "generated" (the mechanism's constants
    as literals) or "topology" (``engine="compiled"``: the constants as an argument, one
    compile per topology); see :mod:`grmtool.dynamics.emit`."""
    check_engine("two-step", engine)
    if engine == "numpy":
        raise ValueError("engine 'numpy' runs no compiled kernel")
    return "topology" if engine == "compiled" else "generated"


# [kernel branch] both compiled kernels come from one generator (dynamics/emit.py): the
# kernel's mode, and for angles beyond its sine and cosine range, the same kernel with
# the C library's sine and cosine
KERNEL_MODE = {"generated": "literal", "topology": "argument"}


def run_compiled(mech: Mechanism, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                 engine: Engine = "auto", stop: int = 3) -> dict:
    """The compiled two-step method's output arrays (see
    :func:`grmtool.dynamics.fast.two_step_fast`), by the kernel :func:`compiled_kernel`
    picks; samples whose angles are beyond the kernel's range of sine and cosine run
    again through its C-library variant (for "auto", only when that pays: else None,
    and the reference takes them)."""
    from .dynamics import kernels
    mode = KERNEL_MODE[compiled_kernel(mech, len(theta), load_force is not None,
                                       load_moment is not None, engine)]
    args = (mech, mode, theta, theta_d, theta_dd, load_force, load_moment)
    o = kernels.run(*args, stop=stop, libm_fallback=False)
    if o is None:
        if engine == "auto" and not _generic_worth_it(len(theta)):
            return None                  # "auto": the reference takes these samples
        o = kernels.run(*args, stop=stop, trig="libm")
    return o


# [kernel branch] a compile of the topology kernel or of a kernel's C-library variant
# pays back from here: it costs what the generated kernel's does (the same operations)
GENERIC_MIN_SAMPLES = GENERATED_MIN_SAMPLES


def _generic_worth_it(samples: int, mech: Mechanism | None = None) -> bool:
    """Whether a compile of the topology kernel pays back (or ``mech``'s costs none)."""
    from .dynamics import fast
    return samples >= GENERIC_MIN_SAMPLES or (mech is not None and fast.available(mech))


def _two_step_compiled(mech, t, theta, theta_d, theta_dd, load_force, load_moment,
                       rates_derived, engine: Engine, buffers=None) -> Results | None:
    from .parallel import run_compiled_threads
    tic = time.perf_counter()
    o = run_compiled_threads(mech, theta, theta_d, theta_dd, load_force, load_moment, engine,
                             buffers=buffers)
    elapsed = time.perf_counter() - tic
    if o is None:
        return None
    xi, speed = o["motor_torque"], o["motor_speed"]
    return build_results(
        mech, t, "two-step", xi, speed, xi * speed, o["tangential"], o["radial"], o["axial"],
        o["joint_force"], o["joint_moment"], o["kinetic_energy"], o["potential_energy"],
        o["power_residual"], o["axial_residual"],
        # (J, n) @ (n, N), transposed: ten times faster than (N, n) @ (n, J) for small n
        (mech.G @ theta.T).T, (mech.G @ theta_d.T).T, rates_derived, {"dynamics": elapsed})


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
                                      rates_derived=traj.rates_derived, engine=engine,
                                      run_samples=N))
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
                 profile: bool = False, extra_summary: dict | None = None,
                 engine: Engine = "auto", expected_samples: int = 0, tables=None,
                 spectra: bool = False, stage: bool = True) -> dict:
    """Stream a trajectory file through the inverse dynamics into an analysis folder.

    Memory is bounded by the chunk size, whatever the trajectory's length. Returns the
    summary (also written as summary.json); with ``verify``, the other method runs on every
    chunk and the largest relative disagreement is recorded; with ``profile``, the time of
    each stage (load, compile/cache load, kinematics, step 1, step 2, write) is recorded
    under "profile". ``engine``: see :func:`inverse_dynamics`; "auto" decides by
    ``expected_samples`` (the file's, estimated) and the samples read so far.
    ``tables``: a :class:`grmtool.sink.TableOptions` (which tables, thinned, precision,
    summary only); ``spectra``: write the load spectra (:mod:`grmtool.spectra`);
    ``stage=False``: write into ``out``, an existing (already staged) folder.
    """
    from .parallel import prefetch, threads
    from .results import disagreement
    from .sink import AnalysisSink
    from .trajectory.stream import CHUNK_ROWS, iter_trajectory
    chunk_rows = chunk_rows or CHUNK_ROWS
    check_engine(method, engine)
    prof = {"load": 0.0, "compile/cache load": 0.0, "kinematics": 0.0, "step 1": 0.0,
            "step 2": 0.0, "write": 0.0}
    warmed = False
    worst: dict[str, float] = {}
    other = "simultaneous" if method == "two-step" else "two-step"
    done = 0
    traj_warnings: tuple[str, ...] = ()
    chunks = iter_trajectory(trajectory_path, mech.primary_joint_names, fmt=fmt,
                             angle_unit=angle_unit, space=space,
                             actuator_names=mech.actuator_names, structure_matrix=mech.A,
                             chunk_rows=chunk_rows)
    if threads() > 1:
        chunks = prefetch(chunks)        # read the next chunk while this one is analysed
    # output arrays reused from chunk to chunk (no page faults for new memory): the sink
    # copies what it keeps, and the spectra thread holds at most SPECTRA_QUEUE chunks
    from .parallel import BufferRing
    from .sink import SPECTRA_QUEUE
    ring = BufferRing(SPECTRA_QUEUE + 2)
    from .spectra import SpectraCollector
    collector = SpectraCollector(mech) if spectra else None
    with AnalysisSink(out, fmt=out_format, plots=plots, force=force, tables=tables,
                      spectra=collector, stage=stage) as sink:
        while True:
            tic = time.perf_counter()
            traj = next(chunks, None)
            prof["load"] += time.perf_counter() - tic
            if traj is None:
                break
            traj_warnings = traj.warnings or traj_warnings   # the last chunk: the whole file's
            run_samples = max(expected_samples, done + traj.t.shape[0])
            lf, lm = traj.load_force, traj.load_moment
            chosen = pick_engine(mech, run_samples, lf is not None, lm is not None, engine,
                                 method)
            if chosen != "numpy" and not warmed:
                # compile (announced) or load the kernel on one sample: its own stage
                tic = time.perf_counter()
                run_compiled(mech, traj.theta[:1], traj.theta_d[:1], traj.theta_dd[:1],
                             None if lf is None else lf[:1], None if lm is None else lm[:1],
                             engine="auto" if engine == "auto" else chosen)
                prof["compile/cache load"] += time.perf_counter() - tic
                warmed = True
            tic = time.perf_counter()
            r = inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, t=traj.t,
                                 load_force=lf, load_moment=lm, method=method,
                                 rates_derived=traj.rates_derived, engine=engine,
                                 run_samples=run_samples, buffers=ring)
            elapsed = time.perf_counter() - tic
            if profile:
                if method == "two-step" and r.timings.keys() == {"dynamics"}:
                    parts = profile_chunk(mech, traj, engine=chosen)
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
