"""The one source of grmtool's compiled two-step kernels: a generator that writes the
straight-line Python source of the whole two-step method for one mechanism, which numba
compiles (:mod:`.kernels` loads and runs it).

The loops over links, joints, meshes and step-1 blocks are unrolled when the source is
written, and one loop over the samples holds all of a sample's state in local variables
(registers), which LLVM vectorises across samples. Cosine and sine of the joint angles
are computed in that loop too (fdlibm's polynomials, :data:`.emit_motion.SINCOS`), or,
for angles beyond :data:`.emit_motion.TRIG_LIMIT`, by the C library (``trig="libm"``).
The stages are written by :mod:`.emit_motion` (kinematics, inertia wrenches, the
end-effector load), :mod:`.emit_loads` (step 1, step 2 with the reducers' couples, the
checks) and, for a model with friction, :mod:`.emit_friction` (both steps iterated to
each sample's fixed point), with the
expressions of :mod:`.symbolic`.

The same generator writes two kinds of kernel (``mode``):

- ``"literal"``, the *generated* kernel of one mechanism: every constant of the model
  (rotations, centres of mass, inertias, mesh frames, the step-1 inverses, gravity) is a
  literal in the source and the exact folds (a product with 0 left out, with 1 the
  factor itself) apply;
- ``"argument"``, the *topology* kernel: every constant is read from the kernel's
  argument ``C`` (``k_17 = C[17]`` before the sample loop) and nothing that depends on
  the numbers is folded, so the source depends only on the mechanism's topology (links,
  joints, meshes, step-1 block structure). One compile serves every mechanism of that
  topology, e.g. every variant of a sweep that changes dimensions, masses or ratios.

Same equations, same order of operations as the numpy reference (:mod:`.kinematics`,
:mod:`.two_step`, :mod:`.checks`), which the tests compare both kinds against; the
folds are exact in IEEE arithmetic (``fastmath`` stays off), so the two kinds differ
only where a sign of zero does.

``stop`` (profiling only, ``grmtool analyze --profile``): the source ends after the
kinematics and the inertia wrenches (1) or after step 1 (2), writing what it computed
so that nothing is optimised away. The production kernel (3) has no such branch.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .emit_friction import fixed_point
from .emit_loads import (mesh_forces, motors_and_power, reactions, reducer_couples, solve_blocks,
                         step1, step1_rhs, subtree_wrenches)
from .emit_motion import TRIG_LIMIT, end_effector_load, forward_pass, joint_inputs, kept, sincos_lines
from .symbolic import Sym, Writer, s as src

ARGS = "th, thd, thdd, lf, lm, C, O, lo, hi"
LOOP = "range(lo, hi)"       # (unsigned indices measured no faster)


@dataclass(frozen=True)
class KernelSource:
    """A kernel's module source and the constants argument ``C`` it takes."""

    source: str
    constants: np.ndarray


def kernel_source(fm, rows, has_lf: bool, has_lm: bool, stop: int = 3,
                  mode: str = "literal", trig: str = "fdlibm") -> KernelSource:
    """The module of ``kernel(th, thd, thdd, lf, lm, C, O, lo, hi) -> count`` (the samples
    ``lo:hi``) for the flattened
    mechanism ``fm`` (:func:`.fastmodel.get_fast_model`): th, thd, thdd (N, n) primary
    joint variables; lf, lm (N, 3) end-effector loads (read only when ``has_lf`` /
    ``has_lm``); C the model's constants (``mode="argument"``); O (K, N) the outputs, row
    by row as ``rows`` (:func:`output_rows`) lays them out; count: the samples whose angle
    is beyond :data:`TRIG_LIMIT` (always 0 with ``trig="libm"``)."""
    if trig not in ("fdlibm", "libm"):
        raise ValueError(f"unknown trig {trig!r}")
    w = Writer(mode)
    m = fm.gear_c.shape[0]
    ct, st, rate, acc = joint_inputs(w, fm, trig)
    s = forward_pass(w, fm, ct, st, rate, acc)
    end_effector_load(w, fm, s, has_lf, has_lm)
    if stop == 1:
        return _module(w, kept(fm, s, rows))
    if stop == 3 and int(fm.fr_on[0]):          # friction: the fixed point per sample
        rhs0 = step1_rhs(w, fm, s)
        xs, s_fin, out, power_loss = fixed_point(w, fm, s, rhs0, solve_blocks(w, fm, rhs0),
                                                 rate, rows)
        out += motors_and_power(fm, s_fin, xs, rate, rows, power_loss)
        out += reactions(w, fm, s_fin, xs, rows)
        return _module(w, out)
    x = step1(w, fm, s)
    if stop == 2:
        return _module(w, kept(fm, s, rows)
                       + [(rows["tangential"] + u, x[u]) for u in range(m)]
                       + [(rows["motor_torque"] + a, x[m + a]) for a in range(len(fm.act_joint))])
    out = mesh_forces(w, fm, s, x, rows)
    out += reducer_couples(w, fm, s, x, rows)
    subtree_wrenches(w, fm, s)
    out += motors_and_power(fm, s, x, rate, rows)
    out += reactions(w, fm, s, x, rows)
    return _module(w, out)


def _module(w: Writer, out: list[tuple[int, Sym]], args: str = ARGS,
            loop: str = LOOP) -> KernelSource:
    """The module: ``w``'s constants read, the sample loop of its lines, then the stores
    ``out`` (output row, expression)."""
    lines = w.lines + [f"O[{r}, s] = {src(e)}" for r, e in out]
    body = "\n".join("        " + ln for ln in lines)
    pre = "".join("    " + ln + "\n" for ln in w.preamble())
    kind = ("one mechanism's constants as literals" if w.mode == "literal"
            else "one topology; the constants are the argument C")
    source = f'''"""Generated by grmtool.dynamics.emit ({kind}): do not edit."""
import numba
import numpy as np
from numba import njit


@njit(cache=True, nogil=True, fastmath=False, boundscheck=False, error_model="numpy")
def kernel({args}):
    over = 0
{pre}    for s in {loop}:
{body}
    return over
'''
    return KernelSource(source, w.constants())


def sincos_source() -> str:
    """A module with ``kernel(x, c, t) -> count``: the kernels' cosine and sine of the
    angles ``x``, alone (for the tests)."""
    w = Writer()
    w.lines = ["x_0 = x[s]"] + sincos_lines(0, "fdlibm") + ["c[s] = ct_0", "t[s] = st_0"]
    return _module(w, [], args="x, c, t", loop="range(x.shape[0])").source


def output_rows(mech) -> dict[str, int]:
    """First row of each output in the kernel's (K, N) output array."""
    J, m, na = mech.n_joints, mech.gears.count, mech.n_actuators
    sizes = [("motor_torque", na), ("motor_speed", na), ("tangential", m), ("radial", m),
             ("axial", m), ("joint_force", 3 * J), ("joint_moment", 2 * J),
             ("kinetic_energy", 1), ("potential_energy", 1), ("power_residual", 1),
             ("axial_residual", 1), ("reducer_torque", mech.reducers.count)]
    na_f, m_f, J_f, one = ((na, m, J, 1) if mech.has_friction else (0, 0, 0, 0))
    sizes += [("mesh_couple", m_f), ("mesh_loss", m_f), ("mesh_input", m_f),
              ("bearing_torque", J_f), ("bearing_loss", J_f), ("rotor_torque", na_f),
              ("rotor_loss", na_f), ("fr_iterations", one), ("fr_change", one)]
    rows, r = {}, 0
    for name, k in sizes:
        rows[name] = r
        r += k
    rows["_count"] = r
    return rows


__all__ = ["KernelSource", "TRIG_LIMIT", "kernel_source", "output_rows", "sincos_source"]
