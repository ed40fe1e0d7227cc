"""Engine policy: which engine runs a method (numpy reference, generated or generic
compiled kernel), and the compiled two-step method's output arrays, in threads.

The policy is one small function, :func:`pick_engine`; the compiled runs are
:func:`run_compiled` (one thread) and :func:`run_compiled_threads` (the generated kernel
over parts of the samples, :mod:`grmtool.parallel`).
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..dynamics import ENGINES
from ..model.mechanism import Mechanism
from ..parallel import MIN_PART, BufferRing, run_split, threads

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
GENERIC_MIN_SAMPLES = 500_000    # the generic kernel's ~20 s compile pays back from here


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
    if mech.has_friction:      # friction: the numpy engine only, this round (docs/performance.md)
        if engine in ("generated", "compiled"):
            from ..errors import GrmError
            raise GrmError(f"engine '{engine}' has no friction model yet: friction runs on the"
                           " numpy engine (use --engine auto or numpy, or --no-friction)",
                           key="--engine")
        return "numpy"
    if mech.reducers.count:         # reducers: the numpy engine only (dynamics/reducers.py)
        from ..dynamics.reducers import engine_for
        return engine_for(mech, engine)
    if engine != "auto":
        return engine
    from ..dynamics import generated
    from ..dynamics.fast import HAVE_NUMBA
    if method != "two-step" or not HAVE_NUMBA:
        return "numpy"
    if samples >= GENERATED_MIN_SAMPLES or generated.available(mech, has_load_force,
                                                               has_load_moment):
        return "generated"
    return "numpy"


def compiled_kernel(mech: Mechanism, samples: int, has_load_force: bool = False,
                    has_load_moment: bool = False, engine: Engine = "auto") -> str:
    """Which compiled kernel a compiled run takes: "generated" or "generic" ("auto": the
    generated one, which compiles in a fraction of the generic one's time)."""
    check_engine("two-step", engine)
    if engine == "numpy":
        raise ValueError("engine 'numpy' runs no compiled kernel")
    return "generic" if engine == "compiled" else "generated"


def generic_worth_it(samples: int) -> bool:
    """Whether "auto" takes the generic kernel for samples the generated one cannot run:
    it is compiled already (cached), or ``samples`` pay its compile back."""
    from ..dynamics import kernelcache
    from ..dynamics.fast import generic_source
    return samples >= GENERIC_MIN_SAMPLES or kernelcache.is_cached(generic_source())


_generic_worth_it = generic_worth_it        # the name its callers knew


def run_compiled(mech: Mechanism, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                 engine: Engine = "auto", stop: int = 3) -> dict:
    """The compiled two-step method's output arrays (see
    :func:`grmtool.dynamics.fast.two_step_fast`), by the kernel :func:`compiled_kernel`
    picks; the generic kernel also takes the samples whose angles are beyond the
    generated kernel's range of sine and cosine."""
    from ..dynamics.fast import two_step_fast
    from ..dynamics.generated import two_step_generated
    args = (mech, theta, theta_d, theta_dd, load_force, load_moment)
    o = None
    if compiled_kernel(mech, len(theta), load_force is not None, load_moment is not None,
                       engine) == "generated":
        o = two_step_generated(*args, stop=stop)
        if o is None and engine == "auto" and not generic_worth_it(len(theta)):
            return None                  # "auto": the reference takes these samples
    return o if o is not None else two_step_fast(*args, stop=stop)


def run_compiled_threads(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                         engine="auto", stop: int = 3, n_threads: int | None = None,
                         buffers: BufferRing | None = None) -> dict:
    """:func:`run_compiled` with the generated kernel in threads (and its outputs in a
    buffer of ``buffers`` when given)."""
    n = n_threads or threads()
    N = len(theta)
    has_lf, has_lm = load_force is not None, load_moment is not None
    generated_kernel = compiled_kernel(mech, N, has_lf, has_lm, engine) == "generated"
    if buffers is not None and generated_kernel and stop == 3 and N >= 2 * MIN_PART:
        n = max(n, 1)
    elif (n <= 1 or N < 2 * MIN_PART or stop != 3 or not generated_kernel):
        return run_compiled(mech, theta, theta_d, theta_dd, load_force, load_moment, engine,
                            stop=stop)
    from ..dynamics import generated
    kernel = generated._load(generated._source(mech, has_lf, has_lm, stop))
    out = buffers.get(mech, N) if buffers is not None else generated.new_outputs(mech, N)
    O = out["_O"]
    th = np.ascontiguousarray(theta, dtype=np.float64)
    thd = np.ascontiguousarray(theta_d, dtype=np.float64)
    thdd = np.ascontiguousarray(theta_dd, dtype=np.float64)
    dummy = np.zeros((1, 3))
    lf = np.ascontiguousarray(load_force, dtype=np.float64) if has_lf else dummy
    lm = np.ascontiguousarray(load_moment, dtype=np.float64) if has_lm else dummy

    def args(sl):
        return (th[sl], thd[sl], thdd[sl], lf[sl] if has_lf else lf, lm[sl] if has_lm else lm,
                O[:, sl])
    # the first call compiles (or loads) the kernel for column slices of O, announced and
    # under the kernel cache's lock: here, on one sample, before the threads start
    over = kernel(*args(slice(0, 1)))
    over += sum(run_split(lambda sl: kernel(*args(sl)), N, n))
    if over:        # an angle beyond the generated kernel's range of sine and cosine
        from ..dynamics.fast import two_step_fast
        if engine == "auto" and not generic_worth_it(N):
            return None                  # "auto": the reference takes these samples
        return two_step_fast(mech, theta, theta_d, theta_dd, load_force, load_moment,
                             stop=stop)
    return out
