"""The topology kernel (``engine="compiled"``): the two-step method compiled once for
every mechanism of one topology.

It is the kernel that :mod:`.emit` writes with the model's constants as an argument
(``mode="argument"``), so its source, and so its machine code in the cache
(:mod:`.kernelcache`), depends only on the links, joints, meshes and step-1 block
structure, not on the numbers: all variants of a sweep that change dimensions, masses or
ratios share one compile. The mechanism's own generated kernel (:mod:`.generated`) is
the same source with the constants written in as literals. This module also re-exports
the helpers that other modules take from here (:data:`HAVE_NUMBA`, :func:`as_input`,
:func:`check_shapes`, :func:`prefaulted`, :func:`get_fast_model`).
"""
from __future__ import annotations

from . import kernels
from .fastmodel import _CACHE, FastModel, fast_model, get_fast_model  # noqa: F401
from .kernels import (HAVE_NUMBA, as_input, check_shapes, first_touch,  # noqa: F401
                      new_outputs, prefaulted)

MODE = "argument"


def topology_source(mech, has_lf: bool = False, has_lm: bool = False) -> str:
    """The source of ``mech``'s topology kernel (the same for every mechanism of its
    topology)."""
    return kernels.source_of(mech, MODE, has_lf, has_lm).source


def available(mech, has_lf: bool = False, has_lm: bool = False) -> bool:
    """Whether the topology kernel of ``mech`` costs no compile (loaded, or cached)."""
    return kernels.available(mech, MODE, has_lf, has_lm)


def two_step_fast(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                  stop: int = 3, out: dict | None = None) -> dict:
    """Full two-step analysis by the topology kernel. Returns a dict of output arrays
    (N, ...): motor_torque, motor_speed, tangential, radial, axial, joint_force,
    joint_moment (x, y), kinetic_energy, potential_energy, power_residual,
    axial_residual (and ``"_O"``, the (K, N) array they are views of).
    ``stop`` (profiling only): the kernel that stops after the kinematics (1) or after
    step 1 (2). ``out``: the dict of an earlier call with the same N, overwritten.
    Angles of any size (beyond the kernel's own sine and cosine range, the C library's)."""
    return kernels.run(mech, MODE, theta, theta_d, theta_dd, load_force, load_moment,
                       stop=stop, out=out)
