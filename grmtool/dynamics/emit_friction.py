"""The generated kernels' friction stage (see :mod:`.emit`; the laws of
:mod:`.friction`, docs/theory.md section 10): after the frictionless step 1 and step 2,
each sample iterates both steps to its own fixed point. This module writes one sample's
lines (before the round, one round, after it; :class:`Rounds` marks them);
:func:`.emit._blocked` lays them out in blocks of samples, one vectorised loop per round.

Per round (as :func:`.two_step.two_step_with_friction`): step 2 of the previous round's
unknowns less its friction moments (in the first round the frictionless step 2: the
rotors' moments, known from the start, scaled by 0), the mesh couples ``c`` from the
tangential forces of the previous round, the bearing friction from the joint-frame
reactions of that step 2 (rotor friction and drag do not depend on the loads), the
friction moments on the links, step 1 with ``rhs = rhs0 - axis . (subtree sum of the
friction moments)`` (the same block inverses). The round ends the iteration when
``max|delta| <= SAMPLE_TOLERANCE * max|new|`` (1e-13) for the tangential forces and for
the other unknowns (motor and reducer torques) of this sample: the reference's criterion
is a change of 1e-12 (:data:`.friction.TOLERANCE`) relative to the peak over *all*
samples, which a sample's own peak never exceeds, and the tenfold margin keeps the last
round's friction terms (from the previous round's loads, as in the reference) within
~1e-13 of the reference's. At most :data:`.friction.MAX_ITERATIONS` rounds; the kernel
writes each sample's rounds and last change, and the caller warns when a change is above
:data:`.friction.TOLERANCE` (not converged, e.g. a self-locking joint).

Bit for bit the reference's operations, with two exact rewrites: the couple's factor
per sign of ``t`` before the rounds (:meth:`FrictionStage.factors`), a bearing's division
by its diameter by a fused correction of the reciprocal's product (:func:`_exact_div`).

Constants: only those of :class:`.fastmodel.FastModel` (``fr_*``), through
:meth:`.symbolic.Writer.const`; a lossless pair (1 - eta = 0), a joint without bearing
friction, an actuator without rotor friction write no code (their pattern is 0).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from .emit_loads import joint_reaction, mesh_forces, reducer_couples, solve_blocks, subtree_wrenches
from .emit_motion import Links, joint_frame
from .friction import MAX_ITERATIONS

# a sample stops when its unknowns change by less than this (relative to its own peak)
SAMPLE_TOLERANCE = 1e-13
from .symbolic import Sym, Writer, add, col, dot, matvec, mul, s as src, sub, total

BIG = "1e-300"


def _assign(w: Writer, name: str, e: Sym) -> str:
    w.lines.append(f"{w.pad}{name} = {src(e)}")
    return name


def _div(a: Sym, b: Sym) -> Sym:
    if isinstance(a, float) and a == 0.0:
        return 0.0
    return f"({src(a)} / {src(b)})"


def _exact_div(w: Writer, x: Sym, d: Sym) -> Sym:
    """``x / d`` for a model constant ``d``, bit for bit, without a division in the
    round (a vector division or square root takes the divider ~16 cycles per 8 lanes;
    the bearing terms' were ~10 % of a friction kernel's time): with y = RN(1/d) (Python's
    1/d, or the kernel's once before the sample loop), q0 = RN(x y) is within 2 ulps of
    x/d, one correction q1 = RN(q0 + RN(x - d q0) y) (fused) within half an ulp and a
    tiny bit, and from a q within one ulp, q + (x - d q) y rounded once is RN(x/d) with
    x - d q exact (Markstein's theorem; e.g. Muller et al., Handbook of Floating-Point
    Arithmetic, section 4.7). Where x is not finite (x - d q0 is NaN), q0: x/d there
    (inf or NaN). Subnormal quotients are not covered (not met: a bearing's moment
    divided by its diameter)."""
    if isinstance(d, float) and d == 0.0:
        return _div(x, d)
    y = 1.0 / d if isinstance(d, float) else w.reciprocal(d)
    x = w.let(x, "dv")
    q0 = w.let(mul(x, y), "q0")
    r0 = w.let(f"fma((-{src(q0)}), {src(d)}, {src(x)})", "r0")
    q1 = w.let(f"fma({r0}, {src(y)}, {src(q0)})", "q1")
    r1 = w.let(f"fma((-{q1}), {src(d)}, {src(x)})", "r1")
    q2 = w.let(f"fma({r1}, {src(y)}, {q1})", "q2")
    return w.let(f"select(({r0} - {r0}), {src(q0)}, {q2})", "qd")


def _hypot(w: Writer, a: Sym, b: Sym) -> str:
    """sqrt(a^2 + b^2): the machine's square root (the C library's hypot, a call per
    use, measured ~4x slower here; the two differ by an ulp, the reference uses hypot)."""
    a, b = w.let(a, "ha"), w.let(b, "hb")
    return f"np.sqrt({src(a)} * {src(a)} + {src(b)} * {src(b)})"


@dataclass(frozen=True)
class Rounds:
    """Where the fixed point's round is in a Writer's lines (``lines[start:end]``, the
    lines of one round of one sample) and the state it carries from round to round
    (the names it reads from the round before and leaves for the next; the convergence
    test on ``chg_`` is :func:`.emit._blocked`'s). ``lines[pre:start]``: the lines that
    read the tanh values (computed after the lines before ``pre``) and not the round's
    state, once per sample before the rounds."""

    start: int
    end: int
    carried: list
    pre: int | None = None


class FrictionStage:
    """The constant parts of the friction model and the state carried between rounds."""

    def __init__(self, w: Writer, fm, s: Links, rate):
        self.w, self.fm, self.rate = w, fm, rate
        m, J = fm.gear_c.shape[0], fm.parent.shape[0] - 1
        ws = w.const(fm.fr_ws[0])
        self.lossy = [u for u in range(m) if float(fm.fr_loss[u]) != 0.0]
        self.mu_joints = [j for j in range(J) if float(fm.fr_mu[j]) != 0.0]
        self.fr_joints = [j for j in range(J) if j in self.mu_joints or float(fm.fr_drag[j]) != 0.0]
        acts = range(fm.act_joint.shape[0])
        self.rotor_acts = [a for a in acts if float(fm.fr_visc[a]) != 0.0
                           or float(fm.fr_coul[a]) != 0.0]
        self.axis = {j: col(s.R[joint_frame(fm, j + 1)], 2) for j in range(J)}
        # omega_jc (every pair: the mesh input power needs it) and the world direction of w
        self.omega = {u: w.let(total(0.0, *(mul(w.const(fm.fr_rot_j[u, j]), rate[j])
                                            for j in range(J))), "wjc") for u in range(m)}
        self._tanh: dict[str, Sym] = {}
        self.tanh_w = {u: self.tanh(_div(self.omega[u], ws), "thw") for u in self.lossy}
        self.w_world = {}
        for u in self.lossy:
            C = s.R[int(fm.gear_c[u])]
            wm = w.lets(matvec(w.consts(fm.mesh_rot[u]), w.consts(fm.fr_w[u])), "wm")
            self.w_world[u] = w.lets(matvec(C, wm), "ww")
        need_reg = set(self.fr_joints) | {int(fm.act_joint[a]) for a in self.rotor_acts}
        self.reg = {j: self.tanh(_div(rate[j], ws), "reg") for j in sorted(need_reg)}
        self.rotor = {}
        for a in self.rotor_acts:
            ja = int(fm.act_joint[a])
            v = add(mul(w.const(fm.fr_visc[a]), rate[ja]), mul(w.const(fm.fr_coul[a]), self.reg[ja]))
            # an expression, not a name: it reads a tanh, which the blocked kernel
            # (:func:`.emit._blocked`) computes after the lines before the round
            self.rotor[a] = f"(-{src(v)})"

    def tanh(self, x: Sym, hint: str) -> Sym:
        """The name of ``np.tanh(x)``, one per argument (a mesh's rate in its carrier is
        often a joint's rate)."""
        key = src(x)
        if key not in self._tanh:
            self._tanh[key] = self.w.let(f"np.tanh({key})", hint)
        return self._tanh[key]

    def factors(self) -> None:
        """Per lossy pair, the factor ``(1+sigma)/(2 D+) + (1-sigma)/(2 D-)`` of its couple
        for each value sigma = sign(t) tanh(omega/omega_s) takes (t > 0: the tanh, t < 0:
        minus it, t = 0: 0), once per sample before the rounds (after the tanh), with
        the reference's operations: 1 + (-x) is 1 - x in IEEE arithmetic, and (1 ± 0)
        0.5 is 0.5, so the round's pick of one (:meth:`couples`) is the reference's
        factor bit for bit, without the two divisions per pair and round."""
        w, fm = self.w, self.fm
        self.fac = {}
        for u in self.lossy:
            th, dp, dm = self.tanh_w[u], w.const(fm.fr_dplus[u]), w.const(fm.fr_dminus[u])
            pos = add(_div(mul(0.5, add(1.0, th)), dp), _div(mul(0.5, sub(1.0, th)), dm))
            neg = add(_div(mul(0.5, sub(1.0, th)), dp), _div(mul(0.5, add(1.0, th)), dm))
            zero = add(_div(0.5, dp), _div(0.5, dm))
            self.fac[u] = (w.let(pos, "fcp"), w.let(neg, "fcn"), w.let(zero, "fc0"))

    # ------------------------------------------------------------------ one round's terms
    def couples(self, t: dict[int, Sym]) -> dict[int, Sym]:
        """Per lossy pair, its couple c from t (the factor picked as :meth:`factors`
        says: t <= 0 and 0 <= t is t = 0)."""
        w, fm = self.w, self.fm
        out = {}
        for u in self.lossy:
            sg = w.let(f"(np.sign({src(t[u])}) * {self.tanh_w[u]})", "sg")
            pos, neg, zero = self.fac[u]
            tu = src(t[u])
            fac = (f"select(le({tu}, 0.0), select(le(0.0, {tu}), {src(zero)}, {src(neg)}),"
                   f" {src(pos)})")
            c = mul(mul(mul(f"(-{sg})", w.const(fm.fr_radius[u])), t[u]), w.const(fm.fr_loss[u]))
            out[u] = w.let(mul(c, w.let(fac, "fac")), "cf")
        return out

    def bearings(self, floc: dict[int, list[Sym]]) -> dict[int, Sym]:
        """Bearing friction moment of parent on child (axial), per joint with friction."""
        w, fm = self.w, self.fm
        out = {}
        for j in self.fr_joints:
            d = w.const(fm.fr_dia[j])
            size: Sym = w.const(fm.fr_drag[j])
            if j in self.mu_joints:
                fx, fy, fz, mx, my = floc[j]
                P = add(add(_hypot(w, fx, fy), f"abs({src(fz)})"),
                        _exact_div(w, mul(2.0, _hypot(w, mx, my)), d))
                size = add(_div(mul(mul(w.const(fm.fr_mu[j]), w.let(P, "P")), d), 2.0), size)
            out[j] = w.let(mul(f"(-{src(size)})", self.reg[j]), "bj")
        return out

    def moments(self, c: dict[int, Sym], bearing: dict[int, Sym],
                rotor_scale: Sym = 1.0) -> dict[int, list[Sym]]:
        """Per link, the friction moments on it (world), as :func:`.friction.friction_moments`
        (the rotors' times ``rotor_scale``)."""
        w, fm = self.w, self.fm
        L = fm.parent.shape[0]
        out: dict[int, list[Sym]] = {i: [0.0, 0.0, 0.0] for i in range(L)}
        for u in self.lossy:
            cw = w.lets([mul(c[u], x) for x in self.w_world[u]], "cw")
            j, k = int(fm.gear_j[u]), int(fm.gear_k[u])
            out[j] = [add(a, b) for a, b in zip(out[j], cw)]
            out[k] = [sub(a, b) for a, b in zip(out[k], cw)]
        for j in range(L - 1):
            a_ = int(fm.joint_act[j])
            axial: Sym = bearing.get(j, 0.0)
            if a_ >= 0 and a_ in self.rotor:
                axial = add(axial, mul(self.rotor[a_], rotor_scale))
            if isinstance(axial, float) and axial == 0.0:
                continue
            am = w.lets([mul(axial, x) for x in self.axis[j]], "am")
            p = int(fm.parent[j + 1])
            out[j + 1] = [add(a, b) for a, b in zip(out[j + 1], am)]
            out[p] = [sub(a, b) for a, b in zip(out[p], am)]
        return {i: w.lets(v, f"X{i}") for i, v in out.items()}

    def rhs(self, rhs0: list[Sym], ext: dict[int, list[Sym]]) -> list[Sym]:
        w, fm = self.w, self.fm
        L = fm.parent.shape[0]
        sub_ = {i: list(v) for i, v in ext.items()}
        for i in range(L - 1, 0, -1):
            p = int(fm.parent[i])
            sub_[p] = w.lets([add(a, b) for a, b in zip(sub_[p], sub_[i])], f"XS{p}")
        return [w.let(sub(rhs0[j], dot(self.axis[j], sub_[j + 1])), f"rh{j}")
                for j in range(L - 1)]


def step2(w: Writer, fm, s0: Links, x, ext, rows):
    """Step 2 from the wrenches ``s0`` (inertia less load) less the friction moments
    ``ext``: the mesh forces and reducer couples of ``x``, then the subtree wrenches.
    Returns (the Links, the mesh and reducer outputs)."""
    M = {i: (w.lets([sub(a, b) for a, b in zip(s0.M[i], ext[i])], f"M{i}") if i in ext else
             list(s0.M[i])) for i in s0.M}
    s2 = replace(s0, F={i: list(v) for i, v in s0.F.items()}, M=M)
    out = mesh_forces(w, fm, s2, x, rows)
    out += reducer_couples(w, fm, s2, x, rows)
    subtree_wrenches(w, fm, s2)
    return s2, out


def fixed_point(w: Writer, fm, s0: Links, rhs0: list[Sym], x0: dict[int, Sym], rate, rows):
    """The iteration (see the module). Returns (x, the Links after the final step 2, the
    step-2 outputs, the friction outputs, the loss power)."""
    st = FrictionStage(w, fm, s0, rate)
    m = fm.gear_c.shape[0]
    unknowns = sorted(x0)
    xs = {k: _assign(w, f"xs_{k}", x0[k]) for k in unknowns}
    tu = {u: _assign(w, f"tu_{u}", 0.0) for u in range(m)}
    cs = {u: _assign(w, f"cs_{u}", 0.0) for u in st.lossy}
    bs = {j: _assign(w, f"bs_{j}", 0.0) for j in st.fr_joints}
    _assign(w, "chg_", 0.0)
    _assign(w, "it_", 0.0)
    pre = len(w.lines)                   # once per sample, after the tanh
    st.factors()
    start = len(w.lines)                 # the round: one pass over a block's samples
    # the reactions the bearing friction takes: step 2 of the previous round (its x and
    # friction moments), in the first round the frictionless one (no friction moment:
    # the rotor's, known from the start, is scaled by 0)
    first = w.let("min(it_, 1.0)", "rf")
    _assign(w, "it_", "itr_ * 1.0")
    s_prev, _ = step2(w, fm, s0, xs, st.moments(cs, bs, first), rows)
    fs = {j: joint_reaction(w, fm, s_prev, j)[:5] for j in st.mu_joints}
    for u in range(m):
        _assign(w, tu[u], xs[u])
    c = st.couples(tu)
    b = st.bearings(fs)
    ext = st.moments(c, b)
    xn = solve_blocks(w, fm, st.rhs(rhs0, ext))
    parts = [[k for k in unknowns if k < m], [k for k in unknowns if k >= m]]
    chg = []
    for part in parts:
        if not part:
            continue
        dmax = w.let(f"max({', '.join('abs(' + src(sub(xn[k], xs[k])) + ')' for k in part)})"
                     if len(part) > 1 else f"abs({src(sub(xn[part[0]], xs[part[0]]))})", "dx")
        peak = w.let(f"max({', '.join('abs(' + src(xn[k]) + ')' for k in part)}, {BIG})", "pk")
        chg.append(f"({dmax} / {peak})")
    _assign(w, "chg_", f"max({', '.join(chg)})" if len(chg) > 1 else (chg[0] if chg else 0.0))
    for u in st.lossy:
        _assign(w, cs[u], c[u])
    for j in st.fr_joints:
        _assign(w, bs[j], b[j])
    for k in unknowns:
        _assign(w, xs[k], xn[k])
    carried = ([xs[k] for k in unknowns] + [tu[u] for u in range(m)] + [cs[u] for u in st.lossy]
               + [bs[j] for j in st.fr_joints] + ["chg_", "it_"])
    w.rounds = Rounds(start, len(w.lines), carried, pre)
    # the final step 2 (the same operations as the last round's, all outputs)
    ext = st.moments(cs, bs)
    s_fin, out = step2(w, fm, s0, xs, ext, rows)
    loss_out, power_loss = losses(w, fm, st, tu, cs, bs, rate, rows)
    out += loss_out
    return xs, s_fin, out, power_loss


def losses(w: Writer, fm, st: FrictionStage, tu, cs, bs, rate, rows):
    """The friction outputs (as :func:`.friction.losses`) and the total loss power."""
    m, J, na = fm.gear_c.shape[0], fm.parent.shape[0] - 1, fm.act_joint.shape[0]
    out = []
    mesh_sum: Sym = 0.0
    for u in range(m):
        om = st.omega[u]
        c = cs.get(u, 0.0)
        loss = mul(mul(f"(-{c})", om), w.const(fm.fr_kappa[u])) if u in cs else 0.0
        loss = w.let(loss, "ml")
        pitch = w.let(mul(mul(w.const(fm.fr_radius[u]), tu[u]), om), "pt")
        w2 = w.const(fm.fr_w[u, 2])
        into_j = sub(pitch, 0.0) if u not in cs else add(pitch, mul(mul(c, w2), om))
        into_k = (f"(-{pitch})" if u not in cs else
                  sub(f"(-{pitch})", mul(mul(c, sub(w2, w.const(fm.fr_kappa[u]))), om)))
        out += [(rows["mesh_couple"] + u, c), (rows["mesh_loss"] + u, loss),
                (rows["mesh_input"] + u, f"max(abs({src(into_j)}), abs({src(into_k)}))")]
        mesh_sum = loss if u == 0 else add(mesh_sum, loss)
    bear_sum: Sym = 0.0
    for j in range(J):
        bt = bs.get(j, 0.0)
        bl = w.let(mul(f"(-{bt})", rate[j]) if j in bs else 0.0, "bl")
        out += [(rows["bearing_torque"] + j, bt), (rows["bearing_loss"] + j, bl)]
        bear_sum = bl if j == 0 else add(bear_sum, bl)
    rot_sum: Sym = 0.0
    for a in range(na):
        rt = st.rotor.get(a, 0.0)
        rl = w.let(mul(f"(-{rt})", rate[int(fm.act_joint[a])]) if a in st.rotor else 0.0, "rl")
        out += [(rows["rotor_torque"] + a, rt), (rows["rotor_loss"] + a, rl)]
        rot_sum = rl if a == 0 else add(rot_sum, rl)
    out += [(rows["fr_iterations"], "it_"), (rows["fr_change"], "chg_")]
    return out, w.let(add(add(mesh_sum, bear_sum), rot_sum), "pl")
