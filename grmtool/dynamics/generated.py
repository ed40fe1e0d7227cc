"""The mechanism's own generated kernel (``engine="generated"``): the two-step method
compiled for one mechanism, its constants written into the source as literals.

It is the kernel that :mod:`.emit` writes with ``mode="literal"``: the exact folds of
:mod:`.symbolic` leave out every product with a constant 0 (for paper-3dof, 540 products
and 494 sums per sample remain of 1,389 and 1,252), so it is the fastest kernel, at one
compile (~4 s) per mechanism, cached on disk by :mod:`.kernelcache` (keyed by the source,
the generator's version, the LLVM options, numba's version and the CPU). The topology
kernel (:mod:`.fast`) is the same source with the constants as an argument.
"""
from __future__ import annotations

from pathlib import Path

from . import kernelcache, kernels
from .emit import TRIG_LIMIT, output_rows, sincos_source  # noqa: F401
from .kernels import _SOURCES, compile_estimate_s, new_outputs  # noqa: F401

MODE = "literal"


def kernel_source(mech, has_lf: bool, has_lm: bool, stop: int = 3) -> str:
    """The source of ``mech``'s generated kernel (see :func:`.emit.kernel_source`)."""
    return kernels.source_of(mech, MODE, has_lf, has_lm, stop).source


def cache_dir() -> Path:
    """Where compiled kernels (source and machine code) are kept: see
    :func:`grmtool.dynamics.kernelcache.cache_dir`."""
    return kernelcache.cache_dir()


def _load(source: str) -> kernelcache.Kernel:
    """The kernel of ``source``, through the on-disk cache."""
    return kernelcache.load(source, "kernel", compile_estimate_s(source))


def _source(mech, has_lf: bool, has_lm: bool, stop: int) -> str:
    return kernel_source(mech, has_lf, has_lm, stop)


def available(mech, has_lf: bool = False, has_lm: bool = False) -> bool:
    """Whether the generated kernel of ``mech`` is loaded in this process or whole in the
    cache on this machine: then it costs no compilation to use. Imports no numba."""
    return kernels.available(mech, MODE, has_lf, has_lm)


def two_step_generated(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                       stop: int = 3, out: dict | None = None) -> dict | None:
    """As :func:`grmtool.dynamics.fast.two_step_fast` (same outputs, same ``stop`` and
    ``out``), by the mechanism's own generated kernel. Returns None, having computed
    nothing to keep, when an angle is beyond :data:`TRIG_LIMIT` (the caller then runs the
    same kernel with the C library's sine and cosine, see
    :func:`grmtool.dynamics.kernels.run`, or the reference)."""
    return kernels.run(mech, MODE, theta, theta_d, theta_dd, load_force, load_moment,
                       stop=stop, out=out, libm_fallback=False)
