"""Engine policy: which engine runs a method (numpy reference, generated or topology
compiled kernel), and the compiled two-step method's output arrays, in threads.

The policy is one small function, :func:`pick_engine`; the compiled runs are
:func:`run_compiled` (one thread) and :func:`run_compiled_threads` (the compiled kernel
over parts of the samples, :mod:`grmtool.dynamics.parallel`).
"""
from __future__ import annotations

from typing import Literal

import numpy as np

from ..dynamics import ENGINES
from ..model.mechanism import Mechanism
from ..dynamics.parallel import MIN_PART, BufferRing, run_split, threads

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
# a compile of the topology kernel or of a kernel's C-library variant pays back from here:
# it costs what the generated kernel's does (the same operations)
GENERIC_MIN_SAMPLES = GENERATED_MIN_SAMPLES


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


def kernels_model(mech: Mechanism) -> bool:
    """Whether the compiled kernels model everything ``mech`` has (all but a reducer's
    efficiency, which only the numpy reference and the simultaneous method have so far)."""
    return not (mech.friction is not None and mech.friction.has_reducer_loss)


def pick_engine(mech: Mechanism, samples: int, has_load_force: bool = False,
                has_load_moment: bool = False, engine: str = "auto",
                method: str = "two-step") -> str:
    """The engine that runs: ``engine`` itself unless it is "auto"; "auto" is "generated"
    when that kernel costs no compile (loaded here, or whole in the cache) or when
    ``samples`` (of the whole run) pay its compile back, else "numpy" (no numba imported).
    """
    check_engine(method, engine)
    if not kernels_model(mech):      # a reducer efficiency: the numpy engine only, this round
        if engine in ("generated", "compiled"):
            from ..errors import GrmError
            raise GrmError(f"engine '{engine}' has no reducer efficiency yet: a mechanism whose"
                           " reducers have an efficiency runs on the numpy engine (use --engine"
                           " auto or numpy, or --no-friction)", key="--engine")
        return "numpy"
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
    """Which compiled kernel a compiled run takes: "generated" (the mechanism's constants
    as literals) or "topology" (``engine="compiled"``: the constants as an argument, one
    compile per topology); see :mod:`grmtool.dynamics.emit`."""
    check_engine("two-step", engine)
    if engine == "numpy":
        raise ValueError("engine 'numpy' runs no compiled kernel")
    return "topology" if engine == "compiled" else "generated"


# both compiled kernels come from one generator (dynamics/emit.py): the kernel's mode, and
# for angles beyond its sine and cosine range, the same kernel with the C library's
KERNEL_MODE = {"generated": "literal", "topology": "argument"}


def generic_worth_it(samples: int, mech: Mechanism | None = None) -> bool:
    """Whether a compile of the topology kernel (or of a kernel's C-library variant, for
    angles beyond the kernels' sine and cosine range) pays back, or ``mech``'s costs none."""
    from ..dynamics import fast
    return samples >= GENERIC_MIN_SAMPLES or (mech is not None and fast.available(mech))


_generic_worth_it = generic_worth_it        # the name its callers knew


def run_compiled(mech: Mechanism, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                 engine: Engine = "auto", stop: int = 3) -> dict:
    """The compiled two-step method's output arrays, by the kernel :func:`compiled_kernel`
    picks; samples whose angles are beyond the kernel's range of sine and cosine run
    again through its C-library variant (for "auto", only when that pays: else None,
    and the reference takes them)."""
    from ..dynamics import kernels
    mode = KERNEL_MODE[compiled_kernel(mech, len(theta), load_force is not None,
                                       load_moment is not None, engine)]
    args = (mech, mode, theta, theta_d, theta_dd, load_force, load_moment)
    o = kernels.run(*args, stop=stop, libm_fallback=False)
    if o is None:
        if engine == "auto" and not generic_worth_it(len(theta)):
            return None                  # "auto": the reference takes these samples
        o = kernels.run(*args, stop=stop, trig="libm")
    return o


def run_compiled_threads(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                         engine="auto", stop: int = 3, n_threads: int | None = None,
                         buffers: BufferRing | None = None) -> dict:
    """:func:`run_compiled` with the compiled kernel in threads (and its outputs in a
    buffer of ``buffers`` when given)."""
    n = n_threads or threads()
    N = len(theta)
    if buffers is not None and stop == 3 and N >= 2 * MIN_PART:
        n = max(n, 1)
    elif n <= 1 or N < 2 * MIN_PART or stop != 3:
        return run_compiled(mech, theta, theta_d, theta_dd, load_force, load_moment, engine,
                            stop=stop)
    # the kernel runs over the samples lo:hi of whole C-contiguous arrays (one machine
    # code for every part); each thread first-touches its part of the output
    from ..dynamics import kernels
    mode = KERNEL_MODE[compiled_kernel(mech, N, load_force is not None,
                                       load_moment is not None, engine)]
    prep = kernels.prepare(mech, mode, theta, theta_d, theta_dd, load_force, load_moment)
    out = (buffers.get(mech, N) if buffers is not None
           else kernels.new_outputs(mech, N, prefault=False))
    O = out["_O"]

    def part(sl):
        kernels.first_touch(O, sl.start, sl.stop)
        return prep(O, sl.start, sl.stop)
    # the first call compiles (or loads) the kernel, announced and under the kernel
    # cache's lock: here, on one sample into a scratch array of the same type (not into
    # O, whose first touch, a page of every row, would cost ~30 ms per 4e5 samples here)
    prep(np.empty((O.shape[0], 1)), 0, 1)
    over = sum(run_split(part, N, n))
    if over:        # an angle beyond the kernel's range of sine and cosine
        if engine == "auto" and not generic_worth_it(N):
            return None                  # "auto": the reference takes these samples
        libm = kernels.prepare(mech, mode, theta, theta_d, theta_dd, load_force, load_moment,
                               trig="libm")
        libm(np.empty((O.shape[0], 1)), 0, 1)
        run_split(lambda sl: libm(O, sl.start, sl.stop), N, n)
    return out
