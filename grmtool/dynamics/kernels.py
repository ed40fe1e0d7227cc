"""The compiled two-step kernels, Python-facing: the sources of :mod:`.emit` per
Mechanism, their compiled functions (through the on-disk cache of :mod:`.kernelcache`),
the (K, N) output array and the calls over a range of samples.

Two kinds of kernel come from the one generator (see :mod:`.emit`):

- ``"literal"``: the mechanism's own generated kernel (``engine="generated"``);
- ``"argument"``: the topology kernel (``engine="compiled"``), whose constants are an
  argument, so that one compile serves every mechanism of the same topology.

Every kernel is ``kernel(th, thd, thdd, lf, lm, C, O, lo, hi) -> count`` over the
samples ``lo:hi`` of whole, C-contiguous arrays: one machine code serves one call or
threads over parts of the samples (:mod:`grmtool.dynamics.parallel`), and every sample runs the
same instructions whatever the split, so the results do not depend on the thread count.
A sample whose angle is beyond :data:`TRIG_LIMIT` is counted; :func:`run` then computes
the call again with the C library's sine and cosine (the same source, ``trig="libm"``).
"""
from __future__ import annotations

import importlib.util
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .emit import TRIG_LIMIT, KernelSource, kernel_source, output_rows
from .fastmodel import TAG0, _per_mechanism, flat_constants, get_fast_model, tagged, topology_key

# numba is imported only when a compiled kernel runs (see .kernelcache)
HAVE_NUMBA = importlib.util.find_spec("numba") is not None
MODES = ("literal", "argument")
KIND = {"literal": "generated", "argument": "topology"}


def as_input(a) -> np.ndarray:
    """``a`` as a C-contiguous, writable float64 array (a copy only when it is not one):
    a read-only array would be another argument type to numba, and so another compile."""
    return np.require(a, dtype=np.float64, requirements=["C", "W"])


def check_shapes(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None) -> None:
    """ValueError naming the argument and both shapes unless theta, theta_d, theta_dd are
    (N, n) and the loads (N, 3)."""
    n = mech.n_primary
    shape = np.shape(theta)
    if len(shape) != 2 or shape[1] != n:
        raise ValueError(f"theta has shape {shape}, expected (N, {n}) (one column per primary joint)")
    N = shape[0]
    for name, a, want in (("theta_d", theta_d, (N, n)), ("theta_dd", theta_dd, (N, n)),
                          ("load_force", load_force, (N, 3)), ("load_moment", load_moment, (N, 3))):
        if a is not None and np.shape(a) != want:
            raise ValueError(f"{name} has shape {np.shape(a)}, expected {want} (as theta {shape})")


_PAGE_DOUBLES = max(1, __import__("mmap").PAGESIZE // 8)


def prefaulted(shape) -> np.ndarray:
    """``np.empty(shape)`` with each memory page written once, in order. A kernel that
    writes many output rows at once first-touches their pages in an interleaved order,
    which measured ~0.15 s per 1e6 samples slower on this (virtual) machine than this
    sequential pass (~0.05 s)."""
    a = np.empty(shape)
    a.reshape(-1)[::_PAGE_DOUBLES] = 0.0
    return a


def first_touch(O: np.ndarray, lo: int, hi: int) -> None:
    """Write each memory page of the columns ``lo:hi`` of ``O`` once, row by row (a thread
    faults in its own part of a new output array; on mapped memory it costs ~nothing)."""
    if hi > lo:
        O[:, lo:hi:_PAGE_DOUBLES] = 0.0
        O[:, hi - 1] = 0.0


def new_outputs(mech, N: int, prefault: bool = True) -> dict:
    """The kernel's (K, N) output array (key ``"_O"``) and the (N, ...) views of it that
    :func:`run` returns, laid out as :func:`.emit.output_rows` says. ``prefault=False``:
    its pages not yet written (the threads of a call first-touch their own parts)."""
    rows = output_rows(mech)
    J, m, na = mech.n_joints, mech.gears.count, mech.n_actuators
    shape = (rows["_count"], N)
    O = prefaulted(shape) if prefault else np.empty(shape)

    def part(name, k):
        return O[rows[name]:rows[name] + k]
    out = {name: part(name, k).T for name, k in (("motor_torque", na), ("motor_speed", na),
                                                  ("tangential", m), ("radial", m), ("axial", m))}
    out["joint_force"] = part("joint_force", 3 * J).reshape(J, 3, N).transpose(2, 0, 1)
    out["joint_moment"] = part("joint_moment", 2 * J).reshape(J, 2, N).transpose(2, 0, 1)
    for name in ("kinetic_energy", "potential_energy", "power_residual", "axial_residual"):
        out[name] = O[rows[name]]
    out["reducer_torque"] = part("reducer_torque", mech.reducers.count).T
    if mech.has_friction:           # the friction outputs (dynamics/emit_friction.py)
        for name, k in (("mesh_couple", m), ("mesh_loss", m), ("mesh_input", m),
                        ("bearing_torque", J), ("bearing_loss", J), ("rotor_torque", na),
                        ("rotor_loss", na)):
            out[name] = part(name, k).T
        out["fr_iterations"], out["fr_change"] = O[rows["fr_iterations"]], O[rows["fr_change"]]
    out["_O"] = O
    return out


# sources per Mechanism: held beside the Mechanism (a weak reference), so that this
# cache never keeps a Mechanism alive
_SOURCES: dict = {}
# the topology kernels' sources, by topology: (source, indices of its constants)
_TOPOLOGIES: OrderedDict = OrderedDict()
TOPOLOGIES_MAX = 64


def source_of(mech, mode: str, has_lf: bool, has_lm: bool, stop: int = 3,
              trig: str = "fdlibm") -> KernelSource:
    """The kernel source (and constants) of ``mech``, written once per Mechanism; a
    topology kernel's source once per topology (a mechanism of a topology seen before,
    e.g. a sweep's next variant, only gathers its constants)."""
    if mode not in MODES:
        raise ValueError(f"unknown kernel mode {mode!r}; use one of: {', '.join(MODES)}")
    per_mech = _per_mechanism(_SOURCES, mech)
    k = (mode, has_lf, has_lm, stop, trig)
    ks = per_mech.get(k)
    if ks is None:
        fm, rows = get_fast_model(mech), output_rows(mech)
        if mode == "literal":
            ks = kernel_source(fm, rows, has_lf, has_lm, stop, mode, trig)
        else:
            tk = (topology_key(fm),) + k
            hit = _TOPOLOGIES.get(tk)
            if hit is None:
                t = kernel_source(tagged(fm), rows, has_lf, has_lm, stop, mode, trig)
                hit = _TOPOLOGIES[tk] = (t.source, (t.constants - TAG0).astype(np.int64))
                while len(_TOPOLOGIES) > TOPOLOGIES_MAX:
                    _TOPOLOGIES.popitem(last=False)
            _TOPOLOGIES.move_to_end(tk)
            ks = KernelSource(hit[0], flat_constants(fm)[hit[1]])
        per_mech[k] = ks
    return ks


def compile_estimate_s(source: str) -> float:
    """About how long numba takes to compile ``source`` on this (2-core) machine: ~4 s
    for the 32 kB of paper-3dof's generated kernel, growing with the source."""
    return 1.0 + len(source) / 10_000


@dataclass(frozen=True)
class Prepared:
    """A kernel ready to call: its compiled function (:class:`.kernelcache.Kernel`) and
    constants, the inputs as the kernel takes them, and the output array."""

    kernel: object
    C: np.ndarray
    args: tuple                  # th, thd, thdd, lf, lm

    def __call__(self, O: np.ndarray, lo: int, hi: int) -> int:
        """Samples ``lo:hi`` into the columns ``lo:hi`` of ``O``; the count beyond the
        trigonometry range."""
        return self.kernel(*self.args, self.C, O, lo, hi)


def prepare(mech, mode: str, theta, theta_d, theta_dd, load_force=None, load_moment=None,
            stop: int = 3, trig: str = "fdlibm") -> Prepared:
    """The kernel of ``mech`` (``mode``: "literal" or "argument") and its inputs; the
    kernel is compiled, or loaded from the cache, on its first call."""
    from . import kernelcache
    if not HAVE_NUMBA:
        raise RuntimeError("the compiled kernels need numba")
    check_shapes(mech, theta, theta_d, theta_dd, load_force, load_moment)
    has_lf, has_lm = load_force is not None, load_moment is not None
    ks = source_of(mech, mode, has_lf, has_lm, stop, trig)
    kernel = kernelcache.load(ks.source, "kernel", compile_estimate_s(ks.source))
    dummy = np.zeros((1, 3))
    args = (as_input(theta), as_input(theta_d), as_input(theta_dd),
            as_input(load_force) if has_lf else dummy, as_input(load_moment) if has_lm else dummy)
    return Prepared(kernel, ks.constants, args)


def available(mech, mode: str, has_lf: bool = False, has_lm: bool = False) -> bool:
    """Whether the ``mode`` kernel of ``mech`` is loaded in this process or whole in the
    cache on this machine (machine code for this CPU, numba and generator): then it costs
    no compilation to use. Imports no numba."""
    from . import kernelcache
    if not HAVE_NUMBA:
        return False
    return kernelcache.is_cached(source_of(mech, mode, has_lf, has_lm).source)


def run(mech, mode: str, theta, theta_d, theta_dd, load_force=None, load_moment=None,
        stop: int = 3, out: dict | None = None, trig: str = "fdlibm",
        libm_fallback: bool = True) -> dict | None:
    """The two-step outputs of every sample by the ``mode`` kernel of ``mech``, into
    ``out`` (a dict of :func:`new_outputs` for the same N, overwritten) or new arrays.
    Samples with an angle beyond :data:`TRIG_LIMIT`: the whole call again with the C
    library's sine and cosine (``trig="libm"``: that kernel at once), or
    (``libm_fallback=False``) None."""
    prep = prepare(mech, mode, theta, theta_d, theta_dd, load_force, load_moment, stop, trig)
    N = prep.args[0].shape[0]
    if out is None or out.get("_O") is None or out["_O"].shape[1] != N:
        out = new_outputs(mech, N)
    if prep(out["_O"], 0, N) == 0:
        return out
    if not libm_fallback:
        return None
    prepare(mech, mode, theta, theta_d, theta_dd, load_force, load_moment, stop,
            trig="libm")(out["_O"], 0, N)
    return out


__all__ = ["HAVE_NUMBA", "KIND", "MODES", "Prepared", "TRIG_LIMIT", "as_input", "available",
           "check_shapes", "compile_estimate_s", "first_touch", "new_outputs", "prefaulted",
           "prepare", "run", "source_of"]
