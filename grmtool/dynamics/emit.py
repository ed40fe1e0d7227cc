"""The one source of grmtool's compiled two-step kernels: a generator that writes the
straight-line Python source of the whole two-step method for one mechanism, which numba
compiles (:mod:`.kernels` loads and runs it).

The loops over links, joints, meshes and step-1 blocks are unrolled when the source is
written, and one loop over the samples holds all of a sample's state in local variables
(registers); a kernel with friction runs in blocks of samples instead, its fixed point
one loop over the block per round, vectorised across samples (:func:`_blocked`). Cosine and sine of the joint angles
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

import re
from dataclasses import dataclass

import numpy as np

from .emit_friction import SAMPLE_TOLERANCE, fixed_point
from .friction import MAX_ITERATIONS
from .emit_loads import (mesh_forces, motors_and_power, reactions, reducer_couples, solve_blocks,
                         step1, step1_rhs, subtree_wrenches)
from .emit_motion import TRIG_LIMIT, end_effector_load, forward_pass, joint_inputs, kept, sincos_lines
from .symbolic import Sym, Writer, s as src

ARGS = "th, thd, thdd, lf, lm, C, O, lo, hi"
LOOP = "range(lo, hi)"       # (unsigned indices measured no faster)
BLOCK = 32                   # samples per block of a kernel with the friction fixed point
# a friction kernel's lines before the round longer than this stay a scalar loop (LLVM
# then takes ~5 s less to compile the reducer arm's); shorter ones read the block's
# inputs from a unit-stride copy and run vectorised (bendix-wrist-friction 864 -> 730 ns
# a sample). The earlier measurement "as fast as vectorised" on bendix-wrist and
# reducer-arm-sized was of the scalar copy of the loop LLVM runs where a load's stride
# is not 1 (th[s, j]: stride n)
VECTOR_PASS1_LINES = 600
# tanh(x) rounds to exactly +-1 in double precision for |x| > 19.07; the C library
# (glibc) returns +-1 for |x| >= 22 without computing (numpy's tanh, the reference's,
# too): a friction kernel takes the sign there and calls tanh only below (a regularised
# speed beyond 22 speed scales, most samples of a motion that is not near a stop)
TANH_ONE = 22.0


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
    ``out`` (output row, expression); with a fixed point (``w.rounds``), the block loops
    of :func:`_blocked`."""
    stores = [f"O[{r}, s] = {src(e)}" for r, e in out]
    if getattr(w, "rounds", None) is not None:
        body = _blocked(w, stores)
    else:
        body = f"    for s in {loop}:\n" + "\n".join("        " + ln for ln in w.lines + stores)
    pre = "".join("    " + ln + "\n" for ln in w.preamble())
    kind = ("one mechanism's constants as literals" if w.mode == "literal"
            else "one topology; the constants are the argument C")
    imports = ("from grmtool.dynamics.kernel_ops import fma, is_zero, le, prefetch_w, select\n"
               if "select(" in body else "")
    source = f'''"""Generated by grmtool.dynamics.emit ({kind}): do not edit."""
import numba
import numpy as np
from numba import njit
{imports}

@njit(cache=True, nogil=True, fastmath=False, boundscheck=False, error_model="numpy")
def kernel({args}):
    over = 0
{pre}{body}
    return over
'''
    return KernelSource(source, w.constants())


_NAME = re.compile(r"(?<![\w.])[A-Za-z_]\w*")
_DEFINES = re.compile(r"^\s*([A-Za-z_]\w*) = ")


def _defined(lines: list[str]) -> set[str]:
    return {m.group(1) for m in map(_DEFINES.match, lines) if m}


def _used(lines: list[str]) -> set[str]:
    return {n for ln in lines for n in _NAME.findall(ln)}


def _renamed(lines: list[str], env: dict[str, str], taken: set[str]) -> list[str]:
    """Straight-line ``lines`` in single assignment: each read of a name becomes its
    current version (``env``, updated), each assignment to a name assigned before (in
    ``taken``, updated) a new version ``name__k``. numba's own SSA reconstruction costs
    (names assigned more than once) x (blocks of the function): with the three loops of
    :func:`_blocked` it tripled the compile time of a friction kernel."""
    out = []
    for ln in lines:
        m = _DEFINES.match(ln)
        rhs = ln[m.end():] if m else ln
        rhs = _NAME.sub(lambda x: env.get(x.group(0), x.group(0)), rhs)
        if not m:
            out.append(rhs)
            continue
        name = m.group(1)
        new = name
        k = 1
        while new in taken:
            new = f"{name}__{k}"
            k += 1
        taken.add(new)
        env[name] = new
        out.append(f"{new} = {rhs}")
    return out


_STORE = re.compile(r"^O\[(\d+), s\] = ")
_INPUT = re.compile(r"(?<![\w.])(?:th|thd|thdd|lf|lm)\[s, \d+\]")
_TANH = re.compile(r"^([A-Za-z_]\w*) = np\.tanh\((.*)\)$")

def _blocked(w: Writer, stores: list[str]) -> str:
    """The sample loop of a kernel with the friction fixed point (:mod:`.emit_friction`),
    in blocks of :data:`BLOCK` samples, three loops per block, each a straight-line body
    over the block's samples (so that LLVM vectorises each across samples, which the
    per-sample iteration, a loop with an exit inside the sample loop, never was):

    1. the lines before the round (kinematics, the frictionless steps, the constant
       friction terms), writing what the rounds and the end read to the work array
       ``W[row, i]`` (rows of BLOCK samples);
    2. the rounds: ``for round: for sample in block:`` one round of every sample that
       has not yet converged; a converged sample (``chg_ <= SAMPLE_TOLERANCE`` after a
       round) keeps its state from then on (a select, not a branch), so that each
       sample's results are those of its own iteration, bit for bit, whatever the block
       or the thread split; the block's rounds end when all its samples converged, or
       after MAX_ITERATIONS;
    3. the lines after the round (the final step 2, the losses) and the stores of the
       outputs.

    The sample indices are unsigned (numba then writes no wrap-around of a negative
    index, which kept LLVM from vectorising these loops; pass 1 longer than
    :data:`VECTOR_PASS1_LINES` takes a signed one and stays scalar; a shorter one reads
    the block's inputs from the unit-stride copy ``Ib``), and every pass is written in
    single assignment (:func:`_renamed`). At a block's start the next block's output
    columns are prefetched (:func:`_prefetch_lines`); the tanh is computed only where it
    is not exactly ±1 (:data:`TANH_ONE`); the lines between ``Rounds.pre`` and the round
    (the couple factors of :meth:`.emit_friction.FrictionStage.factors`) run once per
    sample after the tanh.
    """
    r = w.rounds
    # pass 3 writes the block's outputs to Ob (rows of BLOCK samples), a plain copy loop
    # then to O: stores to ~100 rows of O, at a stride LLVM does not know, would need more
    # run-time overlap checks than it makes, and pass 3 stayed scalar
    out_rows = [int(_STORE.match(ln).group(1)) for ln in stores]
    stores = [_STORE.sub(r"Ob[\1, i] = ", ln) for ln in stores]
    pre_at = r.start if r.pre is None else r.pre
    pass1, pre, rnd = w.lines[:pre_at], w.lines[pre_at:r.start], w.lines[r.start:r.end]
    pass3 = w.lines[r.end:] + stores
    carried = list(r.carried)
    # each tanh: pass 1 writes its argument to W, a loop over those rows makes it tanh
    tanh = []
    for k, ln in enumerate(pass1):
        m = _TANH.match(ln)
        if m:
            tanh.append(m.group(1))
            pass1[k] = f"{m.group(1)} = {m.group(2)}"
    early = _used([ln.split(" = ", 1)[1] for ln in pass1 if " = " in ln]) & set(tanh)
    d1, dp, dr = _defined(pass1), _defined(pre), _defined(rnd)
    cset = set(carried)
    imp_r = sorted((_used(rnd) & (d1 | dp)) - cset)
    imp_3 = sorted((_used(pass3) & (d1 | dp)) - cset)
    imp_p = sorted(_used(pre) & d1)
    leak = (_used(pass3) & dr) - cset - _defined(pass3)
    if leak or early or (_used(pre) & (cset | dr)):
        raise AssertionError(f"the end of the fixed point reads names of its round: {sorted(leak)}"
                             f" or the lines before it read a tanh: {sorted(early)}"
                             f" or the lines before the round its state")
    # W's rows: the carried state, what pass 1 leaves for later, the tanh (made so in
    # place after pass 1), what the lines after the tanh leave for the rounds and the end
    from_pre = sorted((set(imp_r) | set(imp_3)) & dp)
    names = (carried + sorted((set(imp_r) | set(imp_3) | set(imp_p)) - set(tanh) - dp - cset)
             + tanh + from_pre)
    row = {n: i for i, n in enumerate(names)}
    done = len(names)
    B = BLOCK
    taken = {"i", "s", "n", "b0", "W", "Ob", "Ib", "ulo", "uhi", "ub", "over", "act_", "dn_", "nd_",
             "itr_", "k", "x_", "ax_", "big_", "y_", "kf_", "hi_", "lo_", "r_", "z_", "c_", "q_",
             "e_", "m_", "th_", "Tq", "sat_", "j_"}

    def at(n):
        return f"W[{row[n] if n != '_done' else done}, i]"
    p4, p8, p12 = " " * 8, " " * 12, " " * 16
    out = [f"    W = np.zeros(({done + 1}, {B}))",
           "    ulo, uhi, ub = numba.uint64(lo), numba.uint64(hi), numba.uint64(" + str(B) + ")",
           "    for b0 in range(ulo, uhi, ub):",
           f"{p4}n = min(ub, uhi - b0)",
           *_prefetch_lines(_runs(out_rows), B, p4)]
    vector1 = len(pass1) <= VECTOR_PASS1_LINES
    if vector1:
        # the block's inputs first copied to Ib (unit stride): LLVM's vectorised pass 1
        # runs only where the stride of its loads is 1 (a run-time check it versions the
        # loop on), th[s, j] has stride n, and all but 1-dof mechanisms ran scalar
        inputs = sorted({m_.group(0) for ln in pass1 for m_ in _INPUT.finditer(ln)})
        ib = {x: k for k, x in enumerate(inputs)}
        pass1 = [_INPUT.sub(lambda m_: f"Ib[{ib[m_.group(0)]}, i]", ln) for ln in pass1]
        out.insert(0, f"    Ib = np.empty(({max(len(inputs), 1)}, {B}))")
        out += [f"{p4}for i in range(n):", f"{p8}s = b0 + i"]
        out += [f"{p8}Ib[{k}, i] = {x}" for x, k in ib.items()]
    out += [f"{p4}for i in range(n):",
            f"{p8}s = b0 + i" if vector1 else f"{p8}s = numba.int64(b0 + i)"]
    env: dict[str, str] = {}
    out += [p8 + ln for ln in _renamed(pass1, env, taken)]
    out += [f"{p8}{at(n)} = {env[n]}" for n in names if n not in dp] + [f"{p8}{at('_done')} = 0.0"]
    out += [f"{p4}for i in range(n, ub):", f"{p8}{at('_done')} = 1.0"]
    if tanh:
        # where the C library's tanh is exactly +-1 (|x| >= TANH_ONE), its sign; the
        # others' columns listed (branch-free: a branch per value, taken at random,
        # measured ~12 % of bendix-wrist-friction's time) and their tanh called after
        out += [f"{p4}for k in range({row[tanh[0]]}, {row[tanh[0]] + len(tanh)}):",
                f"{p8}m_ = 0",
                f"{p8}for i in range(ub):",
                f"{p12}x_ = W[k, i]",
                f"{p12}sat_ = le({TANH_ONE!r}, abs(x_))",
                f"{p12}W[k, i] = select(sat_, np.sign(x_), x_)",
                f"{p12}Tq[m_] = i",
                f"{p12}m_ += is_zero(sat_)",
                f"{p8}for j_ in range(m_):",
                f"{p12}W[k, Tq[j_]] = np.tanh(W[k, Tq[j_]])"]
        out.insert(0, f"    Tq = np.empty({B}, dtype=np.uint64)")
    if pre:                              # the lines after the tanh, once per sample
        out.append(f"{p4}for i in range(ub):")
        env = {}
        for n in imp_p:
            env[n] = _renamed([f"{n} = {at(n)}"], {}, taken)[0].split(" = ")[0]
            out.append(f"{p8}{env[n]} = {at(n)}")
        out += [p8 + ln for ln in _renamed(pre, env, taken)]
        out += [f"{p8}{at(n)} = {env[n]}" for n in from_pre]
    out += [f"{p4}for itr_ in range(1, {MAX_ITERATIONS + 1}):",
            f"{p8}act_ = 0",
            f"{p8}for i in range(ub):",
            f"{p12}dn_ = {at('_done')}"]
    env = {}
    for n in imp_r + carried:
        env[n] = _renamed([f"{n} = {at(n)}"], {}, taken)[0].split(" = ")[0]
        out.append(f"{p12}{env[n]} = {at(n)}")
    old = dict(env)
    out += [p12 + ln for ln in _renamed(rnd, env, taken)]
    out += [f"{p12}{at(n)} = select(dn_, {old[n]}, {env[n]})" for n in carried]
    out += [f"{p12}nd_ = select(dn_, 1.0, le({env['chg_']}, {SAMPLE_TOLERANCE!r}))",
            f"{p12}{at('_done')} = nd_",
            f"{p12}act_ += is_zero(nd_)",
            f"{p8}if act_ == 0:",
            f"{p12}break",
            f"{p4}for i in range(n):",
            f"{p8}s = b0 + i"]
    env = {}
    for n in carried + imp_3:
        env[n] = _renamed([f"{n} = 0"], {}, taken)[0].split(" = ")[0]
        out.append(f"{p8}{env[n]} = {at(n)}")
    out += [p8 + ln for ln in _renamed(pass3, env, taken)]
    for a, b in _runs(out_rows):
        out += [f"{p4}for k in range({a}, {b}):", f"{p8}for i in range(n):",
                f"{p12}O[k, b0 + i] = Ob[k, i]"]
    out.insert(0, f"    Ob = np.empty(({max(out_rows, default=0) + 1}, {B}))")
    return "\n".join(out)


def _runs(rows: list[int]) -> list[list[int]]:
    """The sorted distinct ``rows`` as runs ``[a, b)`` of consecutive ones."""
    runs: list[list[int]] = []
    for k in sorted(set(rows)):
        if runs and runs[-1][1] == k:
            runs[-1][1] = k + 1
        else:
            runs.append([k, k + 1])
    return runs


def _prefetch_lines(runs: list[list[int]], B: int, pad: str) -> list[str]:
    """At a block's start, a prefetch (for writing) of each cache line of the next
    block's columns of every output row (:func:`.kernel_ops.prefetch_w`; the last column
    of the call at most). The copy of a block's ~100 output rows to O, each a 256-byte
    run at a stride of N doubles, is too many streams for the hardware prefetcher: it
    waited on memory for each row, ~1/5 of a friction kernel's time (bendix-wrist). No
    effect on any value."""
    out = []
    for a, b in runs:
        out += [f"{pad}for k in range({a}, {b}):",
                f"{pad}    for q in range(0, {B + 8}, 8):",
                f"{pad}        prefetch_w(O, k, min(numba.int64(b0) + {B} + q, hi - 1))"]
    return out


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
