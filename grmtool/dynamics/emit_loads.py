"""The generated kernels' second stage (see :mod:`.emit`): step 1 (subtree sums, the
axial moment balance per joint, the constant blocks solved in order), step 2 (mesh
forces onto both gears, subtree wrenches, joint reactions), motor power and the checks.
Same equations and order of operations as the numpy reference (:mod:`.two_step`,
:mod:`.checks`); every model constant enters through :meth:`.symbolic.Writer.const`.
"""
from __future__ import annotations

from .emit_motion import Links, joint_frame
from .symbolic import Sym, Writer, add, col, cross, dot, matvec, mul, s as src, sub, total, vadd, vsub


def step1(w: Writer, fm, s: Links) -> dict[int, Sym]:
    """Step 1. Returns the unknowns: tangential forces, actuator torques, reducer torques."""
    return solve_blocks(w, fm, step1_rhs(w, fm, s))


def step1_rhs(w: Writer, fm, s: Links) -> list[Sym]:
    """Per joint, the moment about its axis of its subtree's wrench."""
    L = fm.parent.shape[0]
    T = {i: list(s.F[i]) + list(s.M[i]) for i in range(L)}
    for i in range(L - 1, 0, -1):
        p = int(fm.parent[i])
        if p != 0:
            T[p] = w.lets([add(a, b) for a, b in zip(T[p], T[i])], f"T{p}")
    rhs = []
    for j in range(L - 1):
        i = j + 1
        a = joint_frame(fm, i)
        z, q = col(s.R[a], 2), s.O[a]
        qf = cross(q, T[i][:3])
        mm = [sub(T[i][3 + k], qf[k]) for k in range(3)]
        rhs.append(w.let(dot(z, mm), f"rhs{j}"))
    return rhs


def solve_blocks(w: Writer, fm, rhs: list[Sym]) -> dict[int, Sym]:
    """The step-1 unknowns from the right-hand sides, block by block in the solve order."""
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
                v = sub(v, mul(w.const(fm.kn_coef[c0 + c * nk + q_]), x[int(fm.kn_unk[k0 + q_])]))
            v = w.let(v, "bv")
            for r in range(nb):
                u_ = int(unk[e0_ + r])
                acc_x[u_] = add(acc_x[u_], mul(w.const(fm.blk_inv[i0 + r * nb + c]), v))
        for u_, e in acc_x.items():
            x[u_] = w.let(e, f"x{u_}")
    return x


def mesh_forces(w: Writer, fm, s: Links, x, rows) -> list[tuple[int, Sym]]:
    """Each pair's contact force (from t and the radial and axial coefficients) onto
    both gears' wrenches; the mesh-force outputs."""
    out = []
    for u_ in range(fm.gear_c.shape[0]):
        c_, gj, gk = int(fm.gear_c[u_]), int(fm.gear_j[u_]), int(fm.gear_k[u_])
        t_ = x[u_]
        at = w.let(f"abs({t_})" if isinstance(t_, str) else abs(t_), "at")
        lx = w.let(mul(w.const(fm.radial_coef[u_]), at), "lx")
        lz = w.let(mul(w.const(fm.axial_coef[u_]), at), "lz")
        h = w.lets(matvec(w.consts(fm.mesh_rot[u_]), [lx, t_, lz]), "h")
        C = s.R[c_]
        gf = w.lets(matvec(C, h), "gf")
        kc = w.consts(fm.contact[u_])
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


def reducer_couples(w: Writer, fm, s: Links, x, rows) -> list[tuple[int, Sym]]:
    """Each reducer's torques (pure couples, no force) off its output, input and housing
    links' moments, as :func:`.reducers.apply_torques`: with R_h the housing's world
    rotation, tau R_h u_out on the output, tau (-1/N) R_h u_in on the input, tau R_h c_h on
    the housing; tau is the step-1 unknown after the tangential forces and the motor
    torques. The reducer-torque outputs."""
    base = fm.gear_c.shape[0] + fm.act_joint.shape[0]
    out = []
    for r in range(fm.red_in.shape[0]):
        tau = x[base + r]
        Rh = s.R[int(fm.red_h[r])]
        c_in = w.const(fm.red_c_in[r])
        on_out = w.lets(matvec(Rh, w.consts(fm.red_u_out[r])), "ro")
        on_in = w.lets([mul(c_in, v) for v in matvec(Rh, w.consts(fm.red_u_in[r]))], "ri")
        on_h = w.lets(matvec(Rh, w.consts(fm.red_c_h[r])), "rh")
        for link, on in ((int(fm.red_out[r]), on_out), (int(fm.red_in[r]), on_in),
                         (int(fm.red_h[r]), on_h)):
            if link != 0:
                s.M[link] = w.lets([sub(s.M[link][k], mul(tau, on[k])) for k in range(3)],
                                   f"M{link}")
        out.append((rows["reducer_torque"] + r, tau))
    return out


def subtree_wrenches(w: Writer, fm, s: Links) -> None:
    """Each link's wrench becomes that of its subtree, leaves first."""
    for i in range(fm.parent.shape[0] - 1, 0, -1):
        p = int(fm.parent[i])
        if p != 0:
            s.F[p] = w.lets(vadd(s.F[p], s.F[i]), f"F{p}")
            s.M[p] = w.lets(vadd(s.M[p], s.M[i]), f"M{p}")


def motors_and_power(fm, s: Links, x, rate, rows, power_loss: Sym = 0.0) -> list[tuple[int, Sym]]:
    """Motor torques and speeds, the energies and the power residual (less the friction
    loss power ``power_loss``)."""
    m = fm.gear_c.shape[0]
    out = []
    pw: Sym = 0.0
    for a_ in range(fm.act_joint.shape[0]):
        xi, sp = x[m + a_], rate[int(fm.act_joint[a_])]
        out += [(rows["motor_torque"] + a_, xi), (rows["motor_speed"] + a_, sp)]
        pw = add(pw, mul(xi, sp))
    return out + [(rows["kinetic_energy"], s.E[0]), (rows["potential_energy"], s.E[1]),
                  (rows["power_residual"], sub(sub(add(pw, s.E[3]), s.E[2]), power_loss))]


def joint_reaction(w: Writer, fm, s: Links, j: int) -> list[Sym]:
    """Joint j's reaction from the subtree wrench of its child, in its bearing frame:
    force x, y, z and moment x, y, z about the bearing centre (expressions, not named)."""
    i = j + 1
    off = w.const(fm.bearing_offset[j])
    a = joint_frame(fm, i)
    z = col(s.R[a], 2)
    xv = col(s.R[i], 0)
    y = w.lets(cross(z, xv), "y") if i <= fm.n else col(s.R[i], 1)
    bp = w.lets([add(s.O[a][k], mul(off, z[k])) for k in range(3)], "bp")
    f = s.F[i]
    bf = cross(bp, f)
    mm = w.lets([sub(s.M[i][k], bf[k]) for k in range(3)], "jm")
    return [dot(xv, f), dot(y, f), dot(z, f), dot(xv, mm), dot(y, mm), dot(z, mm)]


def reactions(w: Writer, fm, s: Links, x, rows) -> list[tuple[int, Sym]]:
    """Each joint's reaction in its bearing frame (x from the child link, z the axis),
    and the largest axial residual over the joints."""
    m = fm.gear_c.shape[0]
    out = []
    axres: Sym = 0.0
    for j in range(fm.parent.shape[0] - 1):
        aj = int(fm.joint_act[j])
        fx, fy, fz, mx, my, nz = joint_reaction(w, fm, s, j)
        r0 = rows["joint_force"] + 3 * j
        out += [(r0, fx), (r0 + 1, fy), (r0 + 2, fz)]
        r1 = rows["joint_moment"] + 2 * j
        out += [(r1, mx), (r1 + 1, my)]
        if aj >= 0:
            nz = sub(nz, x[m + aj])
        nz = w.let(nz, "nz")
        axres = w.let(f"max({src(axres)}, abs({src(nz)}))", "axr")
    out.append((rows["axial_residual"], axres))
    return out
