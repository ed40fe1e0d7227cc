"""The generated kernels' first stage (see :mod:`.emit`): the joint inputs with their
sine and cosine, the kinematics and inertia wrench of every link, the end-effector
load. Same equations and order of operations as the numpy reference
(:mod:`.kinematics`); every model constant enters through :meth:`.symbolic.Writer.const`.
"""
from __future__ import annotations

from dataclasses import dataclass

from .symbolic import Sym, Writer, add, col, cross, dot, matTvec, matvec, mul, s as src, sub, total, vadd, vsub

# beyond this |angle| (rad) the three-part Cody-Waite reduction of the kernel's sine
# and cosine would lose digits; such samples are counted, and the caller runs them
# through the kernel of the same source with the C library's sine and cosine
TRIG_LIMIT = 1.0e5

# fdlibm (__ieee754_rem_pio2, __kernel_sin, __kernel_cos), without the tail term
SINCOS = """\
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
# the C library's (numba's np.cos, np.sin of a scalar): any angle, not vectorised
LIBM = """\
ct_{k} = np.cos(x_{k})
st_{k} = np.sin(x_{k})
"""


def sincos_lines(k: int, trig: str) -> list[str]:
    """The lines computing ``ct_k``, ``st_k`` of the angle ``x_k``."""
    text = SINCOS if trig == "fdlibm" else LIBM
    return text.format(k=k, limit=repr(TRIG_LIMIT)).splitlines()


@dataclass
class Links:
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


def joint_frame(fm, i: int) -> int:
    """The link whose z axis is joint i-1's axis: the parent of a primary link, a
    secondary link itself."""
    return int(fm.parent[i]) if i <= fm.n else i


def joint_inputs(w: Writer, fm, trig: str):
    """Cosine and sine of the primary joint angles (computed in the kernel), and the
    rates and accelerations of all joints (secondary ones through G)."""
    n, J = fm.n, fm.parent.shape[0] - 1
    ct, st, rate, acc = {}, {}, {}, {}
    for j in range(n):
        w.lines.append(f"x_{j} = {src(add(f'th[s, {j}]', w.const(fm.theta_offset[j + 1])))}")
        w.lines += sincos_lines(j, trig)
        ct[j], st[j] = f"ct_{j}", f"st_{j}"
        rate[j] = w.let(f"thd[s, {j}]", "rt")
        acc[j] = w.let(f"thdd[s, {j}]", "ac")
    for j in range(n, J):
        G = w.consts(fm.G[j])
        rate[j] = w.let(total(0.0, *(mul(G[k], rate[k]) for k in range(n))), "rt")
        acc[j] = w.let(total(0.0, *(mul(G[k], acc[k]) for k in range(n))), "ac")
    return ct, st, rate, acc


def forward_pass(w: Writer, fm, ct, st, rate, acc) -> Links:
    """Kinematics and inertia wrenches, link by link, base first."""
    g = w.consts(fm.gravity)
    zero = [0.0] * 3
    s = Links(R={0: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]}, O={0: zero},
              om={0: zero}, omd={0: zero}, vo={0: zero}, ao={0: [sub(0.0, c) for c in g]},
              F={0: zero}, M={0: zero}, E=[0.0, 0.0, 0.0, 0.0])
    for i in range(1, fm.parent.shape[0]):
        p, j, prim = int(fm.parent[i]), i - 1, i <= fm.n
        P = s.R[p]
        if prim:
            Mc = w.consts(fm.rx[i])
            e0 = w.consts(fm.p_child[i])
            c_, s_ = ct[j], st[j]
            Mr = [sub(mul(c_, Mc[k]), mul(s_, Mc[3 + k])) for k in range(3)]
            Mr += [add(mul(s_, Mc[k]), mul(c_, Mc[3 + k])) for k in range(3)]
            Mr = w.lets(Mr, f"m{i}") + Mc[6:9]
        else:
            Mr = w.consts(fm.fixed_rot[i])
            e0 = w.consts(fm.fixed_origin[i])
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
        d = w.lets(matvec(A, w.consts(fm.com[i])), f"d{i}")
        pc = w.lets(vadd(oi, d), f"pc{i}")
        u = w.lets(cross(wv, d), f"u{i}")
        vc = w.lets(vadd(vi, u), f"vc{i}")
        c1, c2 = cross(wd, d), cross(wv, u)
        accel = w.lets([add(add(ai[k], c1[k]), c2[k]) for k in range(3)], f"ac{i}")
        wl = w.lets(matTvec(A, wv), f"wl{i}")
        dl = w.lets(matTvec(A, wd), f"dl{i}")
        I = w.consts(fm.inertia[i])
        Iw = w.lets(matvec(I, wl), f"Iw{i}")
        gyro = cross(wl, Iw)
        nl = w.lets([add(dot(I[3 * r:3 * r + 3], dl), gyro[r]) for r in range(3)], f"nl{i}")
        Nw = w.lets(matvec(A, nl), f"N{i}")
        mi = w.const(fm.mass[i])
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


def end_effector_load(w: Writer, fm, s: Links, has_lf: bool, has_lm: bool) -> None:
    """The end-effector load (constant plus per sample, in its frame) taken off the
    end effector's wrench; its power into E[3]."""
    ee = fm.n
    A = s.R[ee]
    fl = w.consts(fm.load_force)
    ml = w.consts(fm.load_moment)
    fl = [add(fl[k], f"lf[s, {k}]") if has_lf else fl[k] for k in range(3)]
    ml = [add(ml[k], f"lm[s, {k}]") if has_lm else ml[k] for k in range(3)]
    fl, ml = w.lets(fl, "fl"), w.lets(ml, "ml")
    f_ = w.lets(matvec(A, fl), "lfe")
    m_ = w.lets(matvec(A, ml), "lme")
    rl = w.lets(matvec(A, w.consts(fm.load_point)), "rl")
    pl = w.lets(vadd(s.O[ee], rl), "pl")
    s.F[ee] = w.lets(vsub(s.F[ee], f_), f"F{ee}")
    plf = cross(pl, f_)
    s.M[ee] = w.lets([sub(s.M[ee][k], add(plf[k], m_[k])) for k in range(3)], f"M{ee}")
    om = s.om[ee]
    vp = w.lets(vadd(s.vo[ee], cross(om, rl)), "vp")
    s.E[3] = w.let(total(mul(f_[0], vp[0]), mul(f_[1], vp[1]), mul(f_[2], vp[2]),
                         mul(m_[0], om[0]), mul(m_[1], om[1]), mul(m_[2], om[2])), "E3")


def kept(fm, s: Links, rows) -> list[tuple[int, Sym]]:
    """What a stopped (profiling) kernel writes: the energies, and one sum of every
    wrench, so that nothing computed is optimised away."""
    keep = total(s.E[2], s.E[3], *(c for i in range(1, fm.parent.shape[0])
                                   for c in list(s.F[i]) + list(s.M[i])))
    return [(rows["kinetic_energy"], s.E[0]), (rows["potential_energy"], s.E[1]),
            (rows["power_residual"], keep)]
