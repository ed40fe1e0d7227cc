"""Profiling a run: where the time of each stage goes (``analyze --profile``)."""
from __future__ import annotations

import time

from ..model.mechanism import Mechanism
from .engine import Engine, compiled_kernel, run_compiled

#: the stages of a run, in the order ``analyze --profile`` prints them
STAGES = ("load", "compile/cache load", "kinematics", "step 1", "step 2", "write")


def new_profile() -> dict[str, float]:
    """Zero seconds for every stage."""
    return {k: 0.0 for k in STAGES}


#: samples of a chunk that :func:`add_chunk_profile` splits into stages (the stages'
#: shares are those of the whole chunk to a few per cent; running the kernel three more
#: times on all of a 200 000-sample chunk made a profiled run ~2.5 times as long)
PROFILE_SAMPLES = 20_000


def profile_chunk(mech: Mechanism, traj, engine: Engine = "auto",
                  samples: int | None = None) -> dict[str, float]:
    """Where the time of the compiled two-step method goes on one chunk (s): the kernel
    that analyses it is run three times, stopping after the kinematics, after step 1,
    and complete (on its first ``samples`` samples when given)."""
    lf, lm = traj.load_force, traj.load_moment
    kernel = compiled_kernel(mech, len(traj.theta), lf is not None, lm is not None, engine)
    fixed = "generated" if kernel == "generated" else "compiled"
    k = slice(None) if samples is None else slice(0, max(1, samples))
    args = (mech, traj.theta[k], traj.theta_d[k], traj.theta_dd[k],
            None if lf is None else lf[k], None if lm is None else lm[k])
    head = (mech, traj.theta[:1], traj.theta_d[:1], traj.theta_dd[:1],
            None if lf is None else lf[:1], None if lm is None else lm[:1])
    times = []
    for stop in (1, 2, 3):
        run_compiled(*head, engine=fixed, stop=stop)   # (a stopped generated kernel compiles once)
        tic = time.thread_time()       # this thread's CPU: a busy machine's other
        run_compiled(*args, engine=fixed, stop=stop)   # work does not count
        times.append(time.thread_time() - tic)
    return {"kinematics": times[0], "step 1": max(times[1] - times[0], 0.0),
            "step 2": max(times[2] - times[1], 0.0)}


def add_chunk_profile(prof: dict, mech: Mechanism, traj, r, elapsed: float, method: str,
                      engine: str) -> None:
    """Add one chunk's kinematics / step 1 / step 2 to ``prof``: a compiled run is split
    in proportion to :func:`profile_chunk` on the chunk's first :data:`PROFILE_SAMPLES`
    samples; the numpy reference times its own parts."""
    if method == "two-step" and r.timings.keys() == {"dynamics"}:
        parts = profile_chunk(mech, traj, engine=engine, samples=PROFILE_SAMPLES)
        scale = elapsed / max(sum(parts.values()), 1e-12)
        for k, v in parts.items():
            prof[k] += v * scale
    else:
        prof["kinematics"] += r.timings.get("kinematics", 0.0)
        prof["step 1"] += r.timings.get("dynamics", 0.0)
