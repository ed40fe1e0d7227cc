"""The two-step method as one kernel generated for one mechanism (numba).

:mod:`.fast` runs any mechanism through one generic compiled kernel that walks the
links with index tables and keeps every link's state in work arrays; its time goes to
moving that state through the cache. This module writes, once per mechanism, the
straight-line Python source of the same computation for that mechanism alone: the
loops over links, joints, meshes and step-1 blocks are unrolled at generation time,
every constant of the model (rotations, centres of mass, inertias, the step-1 inverse,
gravity) is written into the source as a literal, and one loop over the samples holds
all of a sample's state in local variables (registers), which LLVM vectorises across
samples. Cosine and sine of the joint angles are computed in that loop too (fdlibm's
polynomials, see ``_SINCOS``).

Same equations, same order of operations as :mod:`.fast` (and so as the numpy
reference): a product with a constant zero and a sum with a constant zero are left out,
a product with a constant one is the factor itself. Those are exact in IEEE arithmetic,
so the generated kernel gives the generic kernel's numbers up to the last bit (the
tests compare both with the reference), except cosine and sine: fdlibm's kernels
against the C library's, each within an ulp.

The source and numba's machine code are cached on disk by :mod:`.kernelcache` (keyed by
the source, this generator's version, the LLVM options, numba's version and the CPU), so
a mechanism is compiled once per machine, not once per run.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import kernelcache
from .fast import HAVE_NUMBA, _per_mechanism, as_input, check_shapes, get_fast_model, prefaulted

# beyond this |angle| (rad) the three-part Cody-Waite reduction of the kernel's sine
# and cosine would lose digits; the caller then takes the generic kernel (numpy's trig)
TRIG_LIMIT = 1.0e5

Sym = float | str        # a constant of the mechanism, or an expression of the sample


def _fmt(c: float) -> str:
    r = repr(float(c))
    return f"({r})" if r.startswith("-") else r


class _Writer:
    """Expressions with constants folded exactly, and the lines that name them."""

    def __init__(self):
        self.lines: list[str] = []
        self.count = 0

    def let(self, e: Sym, hint: str = "v") -> Sym:
        """A name for expression ``e`` (constants and names are returned as they are)."""
        if isinstance(e, float) or e.isidentifier():
            return e
        self.count += 1
        name = f"{hint}_{self.count}"
        self.lines.append(f"{name} = {e}")
        return name

    def lets(self, es, hint: str = "v") -> list[Sym]:
        return [self.let(e, hint) for e in es]

    @staticmethod
    def s(a: Sym) -> str:
        return _fmt(a) if isinstance(a, float) else a


def mul(a: Sym, b: Sym) -> Sym:
    if isinstance(a, float) and isinstance(b, float):
        return a * b
    if isinstance(a, float):
        a, b = b, a
    if isinstance(b, float):
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
        if b == -1.0:
            return neg(a)
        return f"({a} * {_fmt(b)})"
    return f"({a} * {b})"


def neg(a: Sym) -> Sym:
    return -a if isinstance(a, float) else f"(-{a})"


def add(a: Sym, b: Sym) -> Sym:
    if isinstance(a, float) and isinstance(b, float):
        return a + b
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, float) and a == 0.0:
        return b
    return f"({_Writer.s(a)} + {_Writer.s(b)})"


def sub(a: Sym, b: Sym) -> Sym:
    if isinstance(a, float) and isinstance(b, float):
        return a - b
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, float) and a == 0.0:
        return neg(b)
    return f"({_Writer.s(a)} - {_Writer.s(b)})"


def total(*terms: Sym) -> Sym:
    """``((t0 + t1) + t2) + ...``, left to right, as the generic kernel adds."""
    acc: Sym = 0.0
    first = True
    for t in terms:
        acc = t if first else add(acc, t)
        first = False
    return acc


def dot(a, b) -> Sym:
    return total(*(mul(x, y) for x, y in zip(a, b)))


def cross(a, b) -> list[Sym]:
    return [sub(mul(a[1], b[2]), mul(a[2], b[1])),
            sub(mul(a[2], b[0]), mul(a[0], b[2])),
            sub(mul(a[0], b[1]), mul(a[1], b[0]))]


def vadd(a, b):
    return [add(x, y) for x, y in zip(a, b)]


def vsub(a, b):
    return [sub(x, y) for x, y in zip(a, b)]


def matvec(R, v):
    """R (row-major 9) times v."""
    return [dot(R[3 * r:3 * r + 3], v) for r in range(3)]


def matTvec(R, v):
    return [dot((R[c], R[3 + c], R[6 + c]), v) for c in range(3)]


def col(R, c):
    return [R[c], R[3 + c], R[6 + c]]


def consts(a) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


# fdlibm (__ieee754_rem_pio2, __kernel_sin, __kernel_cos), without the tail term
_SINCOS = """\
    fn_{k} = np.floor(x_{k} * 0.6366197723675814 + 0.5)
    y_{k} = ((x_{k} - fn_{k} * 1.5707963267341256) - fn_{k} * 6.077100506303966e-11) - fn_{k} * 2.0222662487959506e-21
    z_{k} = y_{k} * y_{k}
    sy_{k} = y_{k} + (z_{k} * y_{k}) * (-0.16666666666666632 + z_{k} * (0.00833333333332249 + z_{k} * (-0.0001984126982985795 + z_{k} * (2.7557313707070068e-06 + z_{k} * (-2.5050760253406863e-08 + z_{k} * 1.58969099521155e-10)))))
    hz_{k} = 0.5 * z_{k}
    w_{k} = 1.0 - hz_{k}
    cy_{k} = w_{k} + (((1.0 - w_{k}) - hz_{k}) + z_{k} * (z_{k} * (0.0416666666666666 + z_{k} * (-0.001388888888887411 + z_{k} * (2.480158728947673e-05 + z_{k} * (-2.7557314351390663e-07 + z_{k} * (2.087572321298175e-09 + z_{k} * (-1.1359647557788195e-11))))))))
    q_{k} = numba.int64(fn_{k}) & 3
    sa_{k} = cy_{k} if (q_{k} & 1) == 1 else sy_{k}
    ca_{k} = sy_{k} if (q_{k} & 1) == 1 else cy_{k}
    st_{k} = -sa_{k} if q_{k} >= 2 else sa_{k}
    ct_{k} = -ca_{k} if (q_{k} == 1 or q_{k} == 2) else ca_{k}
    over += 1 if abs(x_{k}) >= {limit} else 0
"""


def sincos_source() -> str:
    """A module with ``kernel(x, c, s) -> count``: the generated kernels' cosine and
    sine of the angles ``x``, alone (for the tests)."""
    body = ["x_0 = x[s]"] + [ln[4:] for ln in _SINCOS.format(k=0, limit=repr(TRIG_LIMIT)).splitlines()]
    body += ["c[s] = ct_0", "t[s] = st_0"]
    w = _Writer()
    w.lines = body
    return _module(w, [], args="x, c, t", size="x.shape[0]")


@dataclass
class _Links:
    """Each link's expressions (per link index): rotation (row-major 9) and origin in
    the world, angular velocity and acceleration, velocity and acceleration of its
    origin, and its wrench (force F, moment M about the world origin), which step 2
    accumulates; E: kinetic energy, potential energy, d(T+V)/dt, load power."""

    R: dict[int, list[Sym]]
    O: dict[int, list[Sym]]
    om: dict[int, list[Sym]]
    omd: dict[int, list[Sym]]
    vo: dict[int, list[Sym]]
    ao: dict[int, list[Sym]]
    F: dict[int, list[Sym]]
    M: dict[int, list[Sym]]
    E: list[Sym]


def kernel_source(mech, has_lf: bool, has_lm: bool, stop: int = 3) -> str:
    """The Python source of ``kernel(th, thd, thdd, lf, lm, O) -> count`` for
    ``mech``: th, thd, thdd (N, n) primary joint variables; lf, lm (N, 3) end-effector
    loads (read only when ``has_lf`` / ``has_lm``); O (K, N) the outputs, row by row as
    :func:`output_rows` lays them out; count: the samples whose angle is beyond
    :data:`TRIG_LIMIT`. ``stop`` (profiling only): 1 ends after the kinematics and the
    inertia wrenches, 2 after step 1 (writing what they computed, so that nothing is
    optimised away)."""
    rows = output_rows(mech)
    fm = get_fast_model(mech)
    w = _Writer()
    m = fm.gear_c.shape[0]
    ct, st, rate, acc = _joint_inputs(w, fm)
    s = _forward_pass(w, fm, ct, st, rate, acc)
    _end_effector_load(w, fm, s, has_lf, has_lm)
    if stop == 1:
        return _module(w, _kept(fm, s, rows))
    x = _step1(w, fm, s)
    if stop == 2:
        return _module(w, _kept(fm, s, rows)
                       + [(rows["tangential"] + u, x[u]) for u in range(m)]
                       + [(rows["motor_torque"] + a, x[m + a]) for a in range(len(x) - m)])
    out = _mesh_forces(w, fm, s, x, rows)
    _subtree_wrenches(w, fm, s)
    out += _motors_and_power(fm, s, x, rate, rows)
    out += _reactions(w, fm, s, x, rows)
    return _module(w, out)


def _joint_inputs(w: _Writer, fm):
    """Cosine and sine of the primary joint angles (computed in the kernel), and the
    rates and accelerations of all joints (secondary ones through G)."""
    n, J = fm.n, fm.parent.shape[0] - 1
    ct, st, rate, acc = {}, {}, {}, {}
    for j in range(n):
        w.lines.append(f"x_{j} = th[s, {j}] + {_fmt(fm.theta_offset[j + 1])}"
                       if fm.theta_offset[j + 1] != 0.0 else f"x_{j} = th[s, {j}]")
        w.lines += [ln[4:] for ln in _SINCOS.format(k=j, limit=repr(TRIG_LIMIT)).splitlines()]
        ct[j], st[j] = f"ct_{j}", f"st_{j}"
        rate[j] = w.let(f"thd[s, {j}]", "rt")
        acc[j] = w.let(f"thdd[s, {j}]", "ac")
    for j in range(n, J):
        G = consts(fm.G[j])
        rate[j] = w.let(total(0.0, *(mul(G[k], rate[k]) for k in range(n))), "rt")
        acc[j] = w.let(total(0.0, *(mul(G[k], acc[k]) for k in range(n))), "ac")
    return ct, st, rate, acc


def _forward_pass(w: _Writer, fm, ct, st, rate, acc) -> _Links:
    """Kinematics and inertia wrenches, link by link (as fast._forward_link)."""
    g = consts(fm.gravity)
    zero = [0.0] * 3
    s = _Links(R={0: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]}, O={0: zero},
               om={0: zero}, omd={0: zero}, vo={0: zero}, ao={0: [-g[0], -g[1], -g[2]]},
               F={0: zero}, M={0: zero}, E=[0.0, 0.0, 0.0, 0.0])
    for i in range(1, fm.parent.shape[0]):
        p, j, prim = int(fm.parent[i]), i - 1, i <= fm.n
        P = s.R[p]
        if prim:
            Mc = consts(fm.rx[i])
            e0 = consts(fm.p_child[i])
            c_, s_ = ct[j], st[j]
            Mr = [sub(mul(c_, Mc[k]), mul(s_, Mc[3 + k])) for k in range(3)]
            Mr += [add(mul(s_, Mc[k]), mul(c_, Mc[3 + k])) for k in range(3)]
            Mr = w.lets(Mr, f"m{i}") + Mc[6:9]
        else:
            Mr = consts(fm.fixed_rot[i])
            e0 = consts(fm.fixed_origin[i])
        A = w.lets([dot(P[3 * r:3 * r + 3], col(Mr, c)) for r in range(3) for c in range(3)],
                   f"R{i}")
        s.R[i] = A
        wp, wdp = s.om[p], s.omd[p]
        rt, ac_ = rate[j], acc[j]
        if prim:
            z = col(P, 2)
            e = w.lets(matvec(A, e0), f"e{i}")
        else:
            z = col(A, 2)
            e = w.lets(matvec(P, e0), f"e{i}")
        rz = w.lets([mul(rt, zc) for zc in z], f"rz{i}")
        wv = w.lets(vadd(wp, rz), f"w{i}")
        wc = cross(wp, rz)
        wd = w.lets([add(add(wdp[k], mul(ac_, z[k])), wc[k]) for k in range(3)], f"wd{i}")
        s.om[i], s.omd[i] = wv, wd
        fw, fd = (wv, wd) if prim else (wp, wdp)
        oi = w.lets(vadd(s.O[p], e), f"o{i}")
        s.O[i] = oi
        t = w.lets(cross(fw, e), f"t{i}")
        vi = w.lets(vadd(s.vo[p], t), f"v{i}")
        c1, c2 = cross(fd, e), cross(fw, t)
        ai = w.lets([add(add(s.ao[p][k], c1[k]), c2[k]) for k in range(3)], f"a{i}")
        s.vo[i], s.ao[i] = vi, ai
        d = w.lets(matvec(A, consts(fm.com[i])), f"d{i}")
        pc = w.lets(vadd(oi, d), f"pc{i}")
        u = w.lets(cross(wv, d), f"u{i}")
        vc = w.lets(vadd(vi, u), f"vc{i}")
        c1, c2 = cross(wd, d), cross(wv, u)
        accel = w.lets([add(add(ai[k], c1[k]), c2[k]) for k in range(3)], f"ac{i}")
        wl = w.lets(matTvec(A, wv), f"wl{i}")
        dl = w.lets(matTvec(A, wd), f"dl{i}")
        I = consts(fm.inertia[i])
        Iw = w.lets(matvec(I, wl), f"Iw{i}")
        gyro = cross(wl, Iw)
        nl = w.lets([add(dot(I[3 * r:3 * r + 3], dl), gyro[r]) for r in range(3)], f"nl{i}")
        Nw = w.lets(matvec(A, nl), f"N{i}")
        mi = float(fm.mass[i])
        Fi = w.lets([mul(mi, a) for a in accel], f"F{i}")
        pxF = cross(pc, Fi)
        s.F[i] = Fi
        s.M[i] = w.lets(vadd(Nw, pxF), f"M{i}")
        ke = mul(0.5, total(mul(mi, total(*(mul(v, v) for v in vc))),
                            mul(wl[0], Iw[0]), mul(wl[1], Iw[1]), mul(wl[2], Iw[2])))
        s.E[0] = w.let(add(s.E[0], ke), "E0")
        s.E[1] = w.let(sub(s.E[1], mul(mi, dot(g, pc))), "E1")
        s.E[2] = w.let(add(s.E[2], total(mul(vc[0], Fi[0]), mul(vc[1], Fi[1]), mul(vc[2], Fi[2]),
                                         mul(wv[0], Nw[0]), mul(wv[1], Nw[1]), mul(wv[2], Nw[2]))),
                       "E2")
    return s


def _end_effector_load(w: _Writer, fm, s: _Links, has_lf: bool, has_lm: bool) -> None:
    """The end-effector load (constant plus per sample, in its frame) taken off the
    end effector's wrench; its power into E[3]."""
    ee = fm.n
    A = s.R[ee]
    fl = consts(fm.load_force)
    ml = consts(fm.load_moment)
    fl = [add(fl[k], f"lf[s, {k}]") if has_lf else fl[k] for k in range(3)]
    ml = [add(ml[k], f"lm[s, {k}]") if has_lm else ml[k] for k in range(3)]
    fl, ml = w.lets(fl, "fl"), w.lets(ml, "ml")
    f_ = w.lets(matvec(A, fl), "lfe")
    m_ = w.lets(matvec(A, ml), "lme")
    rl = w.lets(matvec(A, consts(fm.load_point)), "rl")
    pl = w.lets(vadd(s.O[ee], rl), "pl")
    s.F[ee] = w.lets(vsub(s.F[ee], f_), f"F{ee}")
    plf = cross(pl, f_)
    s.M[ee] = w.lets([sub(s.M[ee][k], add(plf[k], m_[k])) for k in range(3)], f"M{ee}")
    om = s.om[ee]
    vp = w.lets(vadd(s.vo[ee], cross(om, rl)), "vp")
    s.E[3] = w.let(total(mul(f_[0], vp[0]), mul(f_[1], vp[1]), mul(f_[2], vp[2]),
                         mul(m_[0], om[0]), mul(m_[1], om[1]), mul(m_[2], om[2])), "E3")


def _kept(fm, s: _Links, rows) -> list[tuple[int, Sym]]:
    """What a stopped (profiling) kernel writes: the energies, and one sum of every
    wrench, so that nothing computed is optimised away."""
    keep = total(s.E[2], s.E[3], *(c for i in range(1, fm.parent.shape[0])
                                   for c in list(s.F[i]) + list(s.M[i])))
    return [(rows["kinetic_energy"], s.E[0]), (rows["potential_energy"], s.E[1]),
            (rows["power_residual"], keep)]


def _joint_frame(fm, i: int) -> int:
    """The link whose z axis is joint i-1's axis: the parent of a primary link, a
    secondary link itself."""
    return int(fm.parent[i]) if i <= fm.n else i


def _step1(w: _Writer, fm, s: _Links) -> dict[int, Sym]:
    """Step 1: subtree sums, the axial moment balance per joint, the constant blocks
    solved in order. Returns the unknowns: tangential forces, then actuator torques."""
    L = fm.parent.shape[0]
    T = {i: list(s.F[i]) + list(s.M[i]) for i in range(L)}
    for i in range(L - 1, 0, -1):
        p = int(fm.parent[i])
        if p != 0:
            T[p] = w.lets([add(a, b) for a, b in zip(T[p], T[i])], f"T{p}")
    rhs = []
    for j in range(L - 1):
        i = j + 1
        a = _joint_frame(fm, i)
        z, q = col(s.R[a], 2), s.O[a]
        qf = cross(q, T[i][:3])
        mm = [sub(T[i][3 + k], qf[k]) for k in range(3)]
        rhs.append(w.let(dot(z, mm), f"rhs{j}"))
    x: dict[int, Sym] = {}
    ptr, eq, unk = fm.blk_ptr, fm.blk_eq, fm.blk_unk
    for b in range(ptr.shape[0] - 1):
        e0_, nb = int(ptr[b]), int(ptr[b + 1] - ptr[b])
        k0, nk = int(fm.kn_ptr[b]), int(fm.kn_ptr[b + 1] - fm.kn_ptr[b])
        c0, i0 = int(fm.kn_coef_ptr[b]), int(fm.blk_inv_ptr[b])
        acc_x: dict[int, Sym] = {int(unk[e0_ + r]): 0.0 for r in range(nb)}
        for c in range(nb):
            v: Sym = rhs[int(eq[e0_ + c])]
            for q_ in range(nk):
                v = sub(v, mul(float(fm.kn_coef[c0 + c * nk + q_]), x[int(fm.kn_unk[k0 + q_])]))
            v = w.let(v, "bv")
            for r in range(nb):
                u_ = int(unk[e0_ + r])
                acc_x[u_] = add(acc_x[u_], mul(float(fm.blk_inv[i0 + r * nb + c]), v))
        for u_, e in acc_x.items():
            x[u_] = w.let(e, f"x{u_}")
    return x


def _mesh_forces(w: _Writer, fm, s: _Links, x, rows) -> list[tuple[int, Sym]]:
    """Each pair's contact force (from t and the constant radial and axial
    coefficients) onto both gears' wrenches; the mesh-force outputs."""
    out = []
    for u_ in range(fm.gear_c.shape[0]):
        c_, gj, gk = int(fm.gear_c[u_]), int(fm.gear_j[u_]), int(fm.gear_k[u_])
        t_ = x[u_]
        at = w.let(f"abs({t_})" if isinstance(t_, str) else abs(t_), "at")
        lx = w.let(mul(float(fm.radial_coef[u_]), at), "lx")
        lz = w.let(mul(float(fm.axial_coef[u_]), at), "lz")
        h = w.lets(matvec(consts(fm.mesh_rot[u_]), [lx, t_, lz]), "h")
        C = s.R[c_]
        gf = w.lets(matvec(C, h), "gf")
        kc = consts(fm.contact[u_])
        q = w.lets([total(s.O[c_][r], mul(C[3 * r], kc[0]), mul(C[3 * r + 1], kc[1]),
                          mul(C[3 * r + 2], kc[2])) for r in range(3)], "q")
        mom = w.lets(cross(q, gf), "mm")
        if gj != 0:
            s.F[gj] = w.lets(vsub(s.F[gj], gf), f"F{gj}")
            s.M[gj] = w.lets(vsub(s.M[gj], mom), f"M{gj}")
        if gk != 0:
            s.F[gk] = w.lets(vadd(s.F[gk], gf), f"F{gk}")
            s.M[gk] = w.lets(vadd(s.M[gk], mom), f"M{gk}")
        out += [(rows["tangential"] + u_, t_), (rows["radial"] + u_, lx), (rows["axial"] + u_, lz)]
    return out


def _subtree_wrenches(w: _Writer, fm, s: _Links) -> None:
    """Each link's wrench becomes that of its subtree, leaves first."""
    for i in range(fm.parent.shape[0] - 1, 0, -1):
        p = int(fm.parent[i])
        if p != 0:
            s.F[p] = w.lets(vadd(s.F[p], s.F[i]), f"F{p}")
            s.M[p] = w.lets(vadd(s.M[p], s.M[i]), f"M{p}")


def _motors_and_power(fm, s: _Links, x, rate, rows) -> list[tuple[int, Sym]]:
    """Motor torques and speeds, the energies and the power residual."""
    m = fm.gear_c.shape[0]
    out = []
    pw: Sym = 0.0
    for a_ in range(fm.act_joint.shape[0]):
        xi, sp = x[m + a_], rate[int(fm.act_joint[a_])]
        out += [(rows["motor_torque"] + a_, xi), (rows["motor_speed"] + a_, sp)]
        pw = add(pw, mul(xi, sp))
    return out + [(rows["kinetic_energy"], s.E[0]), (rows["potential_energy"], s.E[1]),
                  (rows["power_residual"], sub(add(pw, s.E[3]), s.E[2]))]


def _reactions(w: _Writer, fm, s: _Links, x, rows) -> list[tuple[int, Sym]]:
    """Each joint's reaction in its bearing frame (x from the child link, z the axis),
    and the largest axial residual over the joints."""
    m = fm.gear_c.shape[0]
    out = []
    axres: Sym = 0.0
    for j in range(fm.parent.shape[0] - 1):
        i = j + 1
        off, aj = float(fm.bearing_offset[j]), int(fm.joint_act[j])
        a = _joint_frame(fm, i)
        z = col(s.R[a], 2)
        xv = col(s.R[i], 0)
        y = w.lets(cross(z, xv), "y") if i <= fm.n else col(s.R[i], 1)
        bp = w.lets([add(s.O[a][k], mul(off, z[k])) for k in range(3)], "bp")
        f = s.F[i]
        bf = cross(bp, f)
        mm = w.lets([sub(s.M[i][k], bf[k]) for k in range(3)], "jm")
        r0 = rows["joint_force"] + 3 * j
        out += [(r0, dot(xv, f)), (r0 + 1, dot(y, f)), (r0 + 2, dot(z, f))]
        r1 = rows["joint_moment"] + 2 * j
        out += [(r1, dot(xv, mm)), (r1 + 1, dot(y, mm))]
        nz = dot(z, mm)
        if aj >= 0:
            nz = sub(nz, x[m + aj])
        nz = w.let(nz, "nz")
        axres = w.let(f"max({_Writer.s(axres)}, abs({_Writer.s(nz)}))", "axr")
    out.append((rows["axial_residual"], axres))
    return out


def _module(w: _Writer, out: list[tuple[int, Sym]], args: str = "th, thd, thdd, lf, lm, O",
            size: str = "O.shape[1]") -> str:
    """The generated module: the sample loop of ``w``'s lines, then the stores ``out``
    (output row, expression)."""
    for r, e in out:
        w.lines.append(f"O[{r}, s] = {_Writer.s(e)}")
    body = "\n".join("        " + ln for ln in w.lines)
    return f'''"""Generated by grmtool.dynamics.generated for one mechanism: do not edit."""
import numba
import numpy as np
from numba import njit


@njit(cache=True, nogil=True, fastmath=False, boundscheck=False, error_model="numpy")
def kernel({args}):
    N = {size}
    over = 0
    for s in range(N):
{body}
    return over
'''


def output_rows(mech) -> dict[str, int]:
    """First row of each output in the kernel's (K, N) output array."""
    J, m, na = mech.n_joints, mech.gears.count, mech.n_actuators
    sizes = [("motor_torque", na), ("motor_speed", na), ("tangential", m), ("radial", m),
             ("axial", m), ("joint_force", 3 * J), ("joint_moment", 2 * J),
             ("kinetic_energy", 1), ("potential_energy", 1), ("power_residual", 1),
             ("axial_residual", 1)]
    rows, r = {}, 0
    for name, k in sizes:
        rows[name] = r
        r += k
    rows["_count"] = r
    return rows


def cache_dir() -> Path:
    """Where generated kernels (source and machine code) are kept: see
    :func:`grmtool.dynamics.kernelcache.cache_dir`."""
    return kernelcache.cache_dir()


def compile_estimate_s(source: str) -> float:
    """About how long numba takes to compile ``source`` on this (2-core) machine: ~4 s
    for the 32 kB of paper-3dof's kernel, growing with the source."""
    return 1.0 + len(source) / 10_000


def _load(source: str) -> kernelcache.Kernel:
    """The kernel of ``source``, through the on-disk cache (:mod:`.kernelcache`): numba
    compiles it on the first call, or loads its cached machine code."""
    return kernelcache.load(source, "kernel", compile_estimate_s(source))


# generated sources per Mechanism: held beside the Mechanism (a weak reference), so that
# this cache never keeps a Mechanism alive
_SOURCES: dict = {}


def _source(mech, has_lf: bool, has_lm: bool, stop: int) -> str:
    per_mech = _per_mechanism(_SOURCES, mech)
    k = (has_lf, has_lm, stop)
    src = per_mech.get(k)
    if src is None:
        src = per_mech[k] = kernel_source(mech, has_lf, has_lm, stop)
    return src


def available(mech, has_lf: bool = False, has_lm: bool = False) -> bool:
    """Whether the kernel of ``mech`` is loaded in this process or whole in the cache on
    this machine (machine code for this CPU, numba and generator): then it costs no
    compilation to use. Imports no numba."""
    if not HAVE_NUMBA:
        return False
    return kernelcache.is_cached(_source(mech, has_lf, has_lm, 3))


def new_outputs(mech, N: int) -> dict:
    """The kernel's (K, N) output array (key ``"_O"``) and the (N, ...) views of it that
    :func:`two_step_generated` returns, laid out as :func:`output_rows` says."""
    rows = output_rows(mech)
    J, m, na = mech.n_joints, mech.gears.count, mech.n_actuators
    O = prefaulted((rows["_count"], N))

    def part(name, k):
        return O[rows[name]:rows[name] + k]
    out = {name: part(name, k).T for name, k in (("motor_torque", na), ("motor_speed", na),
                                                  ("tangential", m), ("radial", m), ("axial", m))}
    out["joint_force"] = part("joint_force", 3 * J).reshape(J, 3, N).transpose(2, 0, 1)
    out["joint_moment"] = part("joint_moment", 2 * J).reshape(J, 2, N).transpose(2, 0, 1)
    for name in ("kinetic_energy", "potential_energy", "power_residual", "axial_residual"):
        out[name] = O[rows[name]]
    out["_O"] = O
    return out


def two_step_generated(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                       stop: int = 3, out: dict | None = None) -> dict | None:
    """As :func:`grmtool.dynamics.fast.two_step_fast` (same outputs, same ``stop`` and
    ``out``), by the mechanism's own generated kernel. Returns None, having computed
    nothing to keep, when an angle is beyond :data:`TRIG_LIMIT`: the caller then takes
    the generic kernel."""
    if not HAVE_NUMBA:
        raise RuntimeError("the generated kernel needs numba")
    check_shapes(mech, theta, theta_d, theta_dd, load_force, load_moment)
    th = as_input(theta)
    N = th.shape[0]
    has_lf, has_lm = load_force is not None, load_moment is not None
    kernel = _load(_source(mech, has_lf, has_lm, stop))
    if out is None or out.get("_O") is None or out["_O"].shape[1] != N:
        out = new_outputs(mech, N)
    dummy = np.zeros((1, 3))
    lf = as_input(load_force) if has_lf else dummy
    lm = as_input(load_moment) if has_lm else dummy
    over = kernel(th, as_input(theta_d), as_input(theta_dd), lf, lm, out["_O"])
    return None if over else out
