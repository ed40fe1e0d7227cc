"""The two-step method as one fused, compiled pass (numba): kinematics, inertia
wrenches, step 1, step 2 and the checks for a block of samples at a time.

Same equations, same order and same frames as the numpy reference
(:mod:`.kinematics`, :mod:`.two_step`, :mod:`.checks`), which the tests compare it
against. Layout: structure of arrays, work arrays shaped (link, component, sample) for
one block of ``BLOCK`` samples, so that every inner loop runs over contiguous samples and
is vectorised (SIMD) by LLVM; cos/sin of the joint angles come from numpy beforehand.
Nothing is allocated per sample; the work arrays are allocated once per call.
"""
from __future__ import annotations

import functools
import importlib.util
import inspect
import textwrap
import weakref
from dataclasses import dataclass

import numpy as np

# numba is imported only when a compiled kernel runs (see generic_kernel); the kernels'
# LLVM options are set only around grmtool's own compiles (see .kernelcache)
HAVE_NUMBA = importlib.util.find_spec("numba") is not None


def njit(*args, **options):
    """Marks a kernel function below: its source is compiled by numba, with these
    options, in a module of the kernel cache (:func:`generic_kernel`); here it stays
    plain Python, so importing this module imports no numba. (Names the kernels use and
    this module does not define, ``numba``, are those of that module: see
    :func:`generic_source`. Call the compiled kernel as ``generic_kernel()(...)``: calling
    ``_kernel`` itself would run it as plain, very slow, Python.)"""
    return lambda fn: fn


BLOCK = 128                 # samples per block of the work arrays
# unsigned component offsets: with unsigned indices numba emits no negative-index
# wrap-around, so LLVM can bound the accesses and vectorise the loops over samples
for _k in range(32):
    globals()[f"_K{_k}"] = np.uint64(_k * BLOCK)
_U0 = np.uint64(0)


@dataclass(frozen=True)
class FastModel:
    """The Mechanism's constants flattened into plain arrays for the compiled kernel."""

    n: int
    parent: np.ndarray
    theta_offset: np.ndarray
    rx: np.ndarray           # (L, 9)
    p_child: np.ndarray      # (L, 3)
    fixed_rot: np.ndarray    # (L, 9)
    fixed_origin: np.ndarray  # (L, 3)
    mass: np.ndarray
    com: np.ndarray          # (L, 3)
    inertia: np.ndarray      # (L, 9)
    G: np.ndarray            # (J, n)
    bearing_offset: np.ndarray
    act_joint: np.ndarray
    joint_act: np.ndarray    # (J,) actuator index or -1
    gear_c: np.ndarray
    gear_j: np.ndarray
    gear_k: np.ndarray
    mesh_rot: np.ndarray     # (m, 9)
    contact: np.ndarray      # (m, 3)
    radial_coef: np.ndarray
    axial_coef: np.ndarray
    blk_ptr: np.ndarray      # block b: equations/unknowns blk_eq[blk_ptr[b]:blk_ptr[b+1]]
    blk_eq: np.ndarray
    blk_unk: np.ndarray
    blk_inv_ptr: np.ndarray  # inverse of block b: blk_inv[blk_inv_ptr[b]: ...] (row-major b x b)
    blk_inv: np.ndarray
    kn_ptr: np.ndarray       # known unknowns of block b and their coupling rows
    kn_unk: np.ndarray
    kn_coef_ptr: np.ndarray
    kn_coef: np.ndarray      # (b x len(known)) row-major
    gravity: np.ndarray
    load_force: np.ndarray
    load_moment: np.ndarray
    load_point: np.ndarray


def fast_model(mech) -> FastModel:
    """Flatten ``mech`` once (cache it beside the Mechanism: see :func:`get_fast_model`)."""
    L = mech.n_links
    J = mech.n_joints
    joint_act = -np.ones(J, dtype=np.int64)
    for a, j in enumerate(mech.actuator_joint):
        joint_act[j] = a
    ptr, eq, unk, iptr, inv, kptr, kun, kcp, kco = [0], [], [], [0], [], [0], [], [0], []
    for b in mech.step1_blocks:
        eq += list(b.equations)
        unk += list(b.unknowns)
        ptr.append(len(eq))
        inv += list(np.asarray(b.inverse).ravel())
        iptr.append(len(inv))
        kun += list(b.known)
        kptr.append(len(kun))
        kco += list(np.asarray(b.coupling).ravel())
        kcp.append(len(kco))
    gs = mech.gears
    f = lambda a, dt=np.float64: np.require(np.asarray(a, dtype=dt), requirements=["C", "W"])
    i64 = np.int64
    return FastModel(
        n=mech.n_primary, parent=f(mech.parent, i64), theta_offset=f(mech.theta_offset),
        rx=f(mech.rot_x_alpha.reshape(L, 9)), p_child=f(mech.p_in_child),
        fixed_rot=f(mech.fixed_rot.reshape(L, 9)), fixed_origin=f(mech.fixed_origin),
        mass=f(mech.mass), com=f(mech.com_in_link), inertia=f(mech.inertia_in_link.reshape(L, 9)),
        G=f(mech.G), bearing_offset=f(mech.bearing_offset), act_joint=f(mech.actuator_joint, i64),
        joint_act=joint_act, gear_c=f(gs.carrier, i64), gear_j=f(gs.link_j, i64),
        gear_k=f(gs.link_k, i64), mesh_rot=f(gs.mesh_rot_in_carrier.reshape(-1, 9)),
        contact=f(gs.contact_in_carrier.reshape(-1, 3)), radial_coef=f(gs.radial_coef),
        axial_coef=f(gs.axial_coef), blk_ptr=f(ptr, i64), blk_eq=f(eq, i64), blk_unk=f(unk, i64),
        blk_inv_ptr=f(iptr, i64), blk_inv=f(inv), kn_ptr=f(kptr, i64), kn_unk=f(kun, i64),
        kn_coef_ptr=f(kcp, i64), kn_coef=f(kco), gravity=f(mech.gravity),
        load_force=f(mech.load_force), load_moment=f(mech.load_moment),
        load_point=f(mech.load_point))


def _per_mechanism(store: dict, mech) -> dict:
    """A dict of values kept for ``mech`` while it lives: keyed by its id and dropped by
    a weak reference's callback, so that no cache keeps a Mechanism alive."""
    k = id(mech)
    hit = store.get(k)
    if hit is not None and hit[0]() is mech:
        return hit[1]
    d: dict = {}
    store[k] = (weakref.ref(mech, lambda _r, k=k: store.pop(k, None)), d)
    return d


_CACHE: dict = {}


def get_fast_model(mech) -> FastModel:
    """The flattened constants of ``mech``, built once per Mechanism object."""
    d = _per_mechanism(_CACHE, mech)
    fm = d.get("fm")
    if fm is None:
        fm = d["fm"] = fast_model(mech)
    return fm


# offsets of the per-link state in the work array S (link, component, sample)
_R, _O, _W, _WD, _VO, _AO, _F, _M = 0, 9, 12, 15, 18, 21, 24, 27
_NS = 30

if HAVE_NUMBA:
    @njit(cache=True, nogil=True)
    def _forward_link(W, base_in, base_e, i, p, j, prim, bs, mi, cx, cy, cz, I0, I1, I2, I3, I4, I5, I6,
                      I7, I8, M0c, M1c, M2c, M3c, M4c, M5c, M6c, M7c, M8c, ex0, ey0, ez0,
                      gx, gy, gz):
        """One link's kinematics and inertia wrench for a block of samples. For a primary
        link (prim) M?c hold Rx(alpha) and e?0 the vector p_in_child; for a secondary link
        they hold its fixed rotation and origin in the parent frame."""
        bi = numba.uint64(i) * numba.uint64(_NS * BLOCK)
        bp = numba.uint64(p) * numba.uint64(_NS * BLOCK)
        bj = numba.uint64(base_in) + numba.uint64(j) * numba.uint64(4 * BLOCK)
        be = numba.uint64(base_e)
        for s in range(numba.uint64(bs)):
            P0 = W[bp + _K0 + s]; P1 = W[bp + _K1 + s]; P2 = W[bp + _K2 + s]
            P3 = W[bp + _K3 + s]; P4 = W[bp + _K4 + s]; P5 = W[bp + _K5 + s]
            P6 = W[bp + _K6 + s]; P7 = W[bp + _K7 + s]; P8 = W[bp + _K8 + s]
            if prim:
                ct = W[bj + _K0 + s]
                st = W[bj + _K1 + s]
                M0 = ct * M0c - st * M3c; M1 = ct * M1c - st * M4c; M2 = ct * M2c - st * M5c
                M3 = st * M0c + ct * M3c; M4 = st * M1c + ct * M4c; M5 = st * M2c + ct * M5c
                M6 = M6c; M7 = M7c; M8 = M8c
            else:
                M0 = M0c; M1 = M1c; M2 = M2c; M3 = M3c; M4 = M4c; M5 = M5c
                M6 = M6c; M7 = M7c; M8 = M8c
            A0 = P0 * M0 + P1 * M3 + P2 * M6
            A1 = P0 * M1 + P1 * M4 + P2 * M7
            A2 = P0 * M2 + P1 * M5 + P2 * M8
            A3 = P3 * M0 + P4 * M3 + P5 * M6
            A4 = P3 * M1 + P4 * M4 + P5 * M7
            A5 = P3 * M2 + P4 * M5 + P5 * M8
            A6 = P6 * M0 + P7 * M3 + P8 * M6
            A7 = P6 * M1 + P7 * M4 + P8 * M7
            A8 = P6 * M2 + P7 * M5 + P8 * M8
            W[bi + _K0 + s] = A0; W[bi + _K1 + s] = A1; W[bi + _K2 + s] = A2
            W[bi + _K3 + s] = A3; W[bi + _K4 + s] = A4; W[bi + _K5 + s] = A5
            W[bi + _K6 + s] = A6; W[bi + _K7 + s] = A7; W[bi + _K8 + s] = A8
            wpx = W[bp + _K12 + s]; wpy = W[bp + _K13 + s]; wpz = W[bp + _K14 + s]
            wdpx = W[bp + _K15 + s]; wdpy = W[bp + _K16 + s]; wdpz = W[bp + _K17 + s]
            rt = W[bj + _K2 + s]
            ac_ = W[bj + _K3 + s]
            if prim:
                zx = P2; zy = P5; zz = P8
                ex = A0 * ex0 + A1 * ey0 + A2 * ez0
                ey = A3 * ex0 + A4 * ey0 + A5 * ez0
                ez = A6 * ex0 + A7 * ey0 + A8 * ez0
            else:
                zx = A2; zy = A5; zz = A8
                ex = P0 * ex0 + P1 * ey0 + P2 * ez0
                ey = P3 * ex0 + P4 * ey0 + P5 * ez0
                ez = P6 * ex0 + P7 * ey0 + P8 * ez0
            rz_x = rt * zx; rz_y = rt * zy; rz_z = rt * zz
            wx = wpx + rz_x; wy = wpy + rz_y; wz = wpz + rz_z
            wdx = wdpx + ac_ * zx + (wpy * rz_z - wpz * rz_y)
            wdy = wdpy + ac_ * zy + (wpz * rz_x - wpx * rz_z)
            wdz = wdpz + ac_ * zz + (wpx * rz_y - wpy * rz_x)
            if prim:
                fwx = wx; fwy = wy; fwz = wz; fdx = wdx; fdy = wdy; fdz = wdz
            else:
                fwx = wpx; fwy = wpy; fwz = wpz; fdx = wdpx; fdy = wdpy; fdz = wdpz
            W[bi + _K12 + s] = wx; W[bi + _K13 + s] = wy; W[bi + _K14 + s] = wz
            W[bi + _K15 + s] = wdx; W[bi + _K16 + s] = wdy; W[bi + _K17 + s] = wdz
            oix = W[bp + _K9 + s] + ex; oiy = W[bp + _K10 + s] + ey; oiz = W[bp + _K11 + s] + ez
            W[bi + _K9 + s] = oix; W[bi + _K10 + s] = oiy; W[bi + _K11 + s] = oiz
            tx = fwy * ez - fwz * ey; ty = fwz * ex - fwx * ez; tz = fwx * ey - fwy * ex
            vix = W[bp + _K18 + s] + tx; viy = W[bp + _K19 + s] + ty; viz = W[bp + _K20 + s] + tz
            aix = W[bp + _K21 + s] + (fdy * ez - fdz * ey) + (fwy * tz - fwz * ty)
            aiy = W[bp + _K22 + s] + (fdz * ex - fdx * ez) + (fwz * tx - fwx * tz)
            aiz = W[bp + _K23 + s] + (fdx * ey - fdy * ex) + (fwx * ty - fwy * tx)
            W[bi + _K18 + s] = vix; W[bi + _K19 + s] = viy; W[bi + _K20 + s] = viz
            W[bi + _K21 + s] = aix; W[bi + _K22 + s] = aiy; W[bi + _K23 + s] = aiz
            dx = A0 * cx + A1 * cy + A2 * cz
            dy = A3 * cx + A4 * cy + A5 * cz
            dz = A6 * cx + A7 * cy + A8 * cz
            px_ = oix + dx; py_ = oiy + dy; pz_ = oiz + dz
            ux = wy * dz - wz * dy; uy = wz * dx - wx * dz; uz = wx * dy - wy * dx
            vcx = vix + ux; vcy = viy + uy; vcz = viz + uz
            acx = aix + (wdy * dz - wdz * dy) + (wy * uz - wz * uy)
            acy = aiy + (wdz * dx - wdx * dz) + (wz * ux - wx * uz)
            acz = aiz + (wdx * dy - wdy * dx) + (wx * uy - wy * ux)
            wlx = A0 * wx + A3 * wy + A6 * wz
            wly = A1 * wx + A4 * wy + A7 * wz
            wlz = A2 * wx + A5 * wy + A8 * wz
            dlx = A0 * wdx + A3 * wdy + A6 * wdz
            dly = A1 * wdx + A4 * wdy + A7 * wdz
            dlz = A2 * wdx + A5 * wdy + A8 * wdz
            Iwx = I0 * wlx + I1 * wly + I2 * wlz
            Iwy = I3 * wlx + I4 * wly + I5 * wlz
            Iwz = I6 * wlx + I7 * wly + I8 * wlz
            nlx = I0 * dlx + I1 * dly + I2 * dlz + (wly * Iwz - wlz * Iwy)
            nly = I3 * dlx + I4 * dly + I5 * dlz + (wlz * Iwx - wlx * Iwz)
            nlz = I6 * dlx + I7 * dly + I8 * dlz + (wlx * Iwy - wly * Iwx)
            Nx = A0 * nlx + A1 * nly + A2 * nlz
            Ny = A3 * nlx + A4 * nly + A5 * nlz
            Nz = A6 * nlx + A7 * nly + A8 * nlz
            Fx = mi * acx; Fy = mi * acy; Fz = mi * acz
            W[bi + _K24 + s] = Fx; W[bi + _K25 + s] = Fy; W[bi + _K26 + s] = Fz
            W[bi + _K27 + s] = Nx + (py_ * Fz - pz_ * Fy)
            W[bi + _K28 + s] = Ny + (pz_ * Fx - px_ * Fz)
            W[bi + _K29 + s] = Nz + (px_ * Fy - py_ * Fx)
            W[be + _K0 + s] += 0.5 * (mi * (vcx * vcx + vcy * vcy + vcz * vcz)
                              + wlx * Iwx + wly * Iwy + wlz * Iwz)
            W[be + _K1 + s] -= mi * (gx * px_ + gy * py_ + gz * pz_)
            W[be + _K2 + s] += vcx * Fx + vcy * Fy + vcz * Fz + wx * Nx + wy * Ny + wz * Nz

    @njit(cache=True, nogil=True, fastmath=False, boundscheck=False)
    def _kernel(n, parent, theta_offset, rx, p_child, fixed_rot, fixed_origin, mass, com, inertia,
                G, bearing_offset, act_joint, joint_act, gear_c, gear_j, gear_k, mesh_rot, contact,
                radial_coef, axial_coef, blk_ptr, blk_eq, blk_unk, blk_inv_ptr, blk_inv, kn_ptr,
                kn_unk, kn_coef_ptr, kn_coef, gravity, load_force, load_moment, load_point,
                cos_t, sin_t, thd, thdd, lf, lm, has_lf, has_lm,
                out_xi, out_speed, out_t, out_rad, out_ax, out_f, out_n, out_ke, out_pe, out_pres,
                out_axres, stop):
        B = BLOCK                          # the flat work arrays are indexed with BLOCK
        N = thd.shape[1]
        L = parent.shape[0]
        J = L - 1
        m = gear_c.shape[0]
        na = act_joint.shape[0]
        # one flat work array (one object, so that LLVM needs few run-time alias checks):
        # S per-link state (see the offsets above), IN per joint cos, sin, rate, acc,
        # E kinetic energy, potential energy, d(T+V)/dt, load power
        base_in = L * _NS * B
        base_e = base_in + J * 4 * B
        W = np.zeros(base_e + 4 * B)
        S = W[:base_in].reshape((L, _NS, B))
        IN = W[base_in:base_e].reshape((J, 4, B))
        E = W[base_e:].reshape((4, B))
        T = np.zeros((L, 6, B))            # subtree sums of (F, M)
        x = np.zeros((m + na, B))
        rhs = np.zeros((J, B))
        gx, gy, gz = gravity[0], gravity[1], gravity[2]
        ee = n
        for s in range(B):
            S[0, 0, s] = 1.0
            S[0, 4, s] = 1.0
            S[0, 8, s] = 1.0
            S[0, 21, s] = -gx
            S[0, 22, s] = -gy
            S[0, 23, s] = -gz
        for s0 in range(0, N, B):
            bs = min(B, N - s0)
            e1 = s0 + bs
            # views of this block, indexed from 0 (so that LLVM can bound the accesses)
            thd_b = thd[:, s0:e1]
            thdd_b = thdd[:, s0:e1]
            cos_b = cos_t[:, s0:e1]
            sin_b = sin_t[:, s0:e1]
            lf_b = lf[s0:e1] if has_lf else lf[0:1]
            lm_b = lm[s0:e1] if has_lm else lm[0:1]
            o_xi = out_xi[s0:e1]
            o_speed = out_speed[s0:e1]
            o_t = out_t[s0:e1]
            o_rad = out_rad[s0:e1]
            o_ax = out_ax[s0:e1]
            o_f = out_f[s0:e1]
            o_n = out_n[s0:e1]
            o_ke = out_ke[s0:e1]
            o_pe = out_pe[s0:e1]
            o_pres = out_pres[s0:e1]
            o_axres = out_axres[s0:e1]
            # ---- inputs of the block: all joint rates from the primary ones (G = [I; B])
            # (inputs are transposed: (n, N), each joint's samples contiguous)
            for j in range(J):
                if j < n:
                    for s in range(bs):
                        IN[j, 2, s] = thd_b[j, s]
                        IN[j, 3, s] = thdd_b[j, s]
                        IN[j, 0, s] = cos_b[j, s]
                        IN[j, 1, s] = sin_b[j, s]
                else:
                    for s in range(bs):
                        IN[j, 2, s] = 0.0
                        IN[j, 3, s] = 0.0
                    for k in range(n):
                        g = G[j, k]
                        if g != 0.0:
                            for s in range(bs):
                                IN[j, 2, s] += g * thd_b[k, s]
                                IN[j, 3, s] += g * thdd_b[k, s]
            for k in range(3):
                for s in range(bs):
                    E[k, s] = 0.0
            # ---- forward pass over links
            for i in range(1, L):
                prim = i <= n
                if prim:
                    M_ = rx[i]
                    e_ = p_child[i]
                else:
                    M_ = fixed_rot[i]
                    e_ = fixed_origin[i]
                I_ = inertia[i]
                if prim:
                    _forward_link(W, base_in, base_e, i, parent[i], i - 1, True, bs, mass[i], com[i, 0],
                                  com[i, 1], com[i, 2], I_[0], I_[1], I_[2], I_[3], I_[4], I_[5],
                                  I_[6], I_[7], I_[8], M_[0], M_[1], M_[2], M_[3], M_[4], M_[5],
                                  M_[6], M_[7], M_[8], e_[0], e_[1], e_[2], gx, gy, gz)
                else:
                    _forward_link(W, base_in, base_e, i, parent[i], i - 1, False, bs, mass[i], com[i, 0],
                                  com[i, 1], com[i, 2], I_[0], I_[1], I_[2], I_[3], I_[4], I_[5],
                                  I_[6], I_[7], I_[8], M_[0], M_[1], M_[2], M_[3], M_[4], M_[5],
                                  M_[6], M_[7], M_[8], e_[0], e_[1], e_[2], gx, gy, gz)
            # ---- end-effector load (world): subtract from the EE's wrench; its power
            for s in range(bs):
                flx = load_force[0]; fly = load_force[1]; flz = load_force[2]
                mlx = load_moment[0]; mly = load_moment[1]; mlz = load_moment[2]
                if has_lf:
                    flx += lf_b[s, 0]; fly += lf_b[s, 1]; flz += lf_b[s, 2]
                if has_lm:
                    mlx += lm_b[s, 0]; mly += lm_b[s, 1]; mlz += lm_b[s, 2]
                A0 = S[ee, 0, s]; A1 = S[ee, 1, s]; A2 = S[ee, 2, s]
                A3 = S[ee, 3, s]; A4 = S[ee, 4, s]; A5 = S[ee, 5, s]
                A6 = S[ee, 6, s]; A7 = S[ee, 7, s]; A8 = S[ee, 8, s]
                fx = A0 * flx + A1 * fly + A2 * flz
                fy = A3 * flx + A4 * fly + A5 * flz
                fz = A6 * flx + A7 * fly + A8 * flz
                mx = A0 * mlx + A1 * mly + A2 * mlz
                my = A3 * mlx + A4 * mly + A5 * mlz
                mz = A6 * mlx + A7 * mly + A8 * mlz
                rlx = A0 * load_point[0] + A1 * load_point[1] + A2 * load_point[2]
                rly = A3 * load_point[0] + A4 * load_point[1] + A5 * load_point[2]
                rlz = A6 * load_point[0] + A7 * load_point[1] + A8 * load_point[2]
                plx = S[ee, 9, s] + rlx; ply = S[ee, 10, s] + rly; plz = S[ee, 11, s] + rlz
                S[ee, 24, s] -= fx; S[ee, 25, s] -= fy; S[ee, 26, s] -= fz
                S[ee, 27, s] -= (ply * fz - plz * fy) + mx
                S[ee, 28, s] -= (plz * fx - plx * fz) + my
                S[ee, 29, s] -= (plx * fy - ply * fx) + mz
                wex = S[ee, 12, s]; wey = S[ee, 13, s]; wez = S[ee, 14, s]
                vpx = S[ee, 18, s] + (wey * rlz - wez * rly)
                vpy = S[ee, 19, s] + (wez * rlx - wex * rlz)
                vpz = S[ee, 20, s] + (wex * rly - wey * rlx)
                E[3, s] = fx * vpx + fy * vpy + fz * vpz + mx * wex + my * wey + mz * wez
            if stop == 1:                      # profiling: kinematics only
                continue
            # ---- step 1: subtree sums, right-hand sides, block solve
            for i in range(L):
                for c in range(6):
                    for s in range(bs):
                        T[i, c, s] = S[i, 24 + c, s]
            for i in range(L - 1, 0, -1):
                p = parent[i]
                for c in range(6):
                    for s in range(bs):
                        T[p, c, s] += T[i, c, s]
            for j in range(J):
                i = j + 1
                a = parent[i] if i <= n else i        # the frame whose z is the joint axis
                for s in range(bs):
                    zx = S[a, 2, s]; zy = S[a, 5, s]; zz = S[a, 8, s]
                    qx = S[a, 9, s]; qy = S[a, 10, s]; qz = S[a, 11, s]
                    fx = T[i, 0, s]; fy = T[i, 1, s]; fz = T[i, 2, s]
                    mx = T[i, 3, s] - (qy * fz - qz * fy)
                    my = T[i, 4, s] - (qz * fx - qx * fz)
                    mz = T[i, 5, s] - (qx * fy - qy * fx)
                    rhs[j, s] = zx * mx + zy * my + zz * mz
            for b in range(blk_ptr.shape[0] - 1):
                e0 = blk_ptr[b]
                nb = blk_ptr[b + 1] - e0
                k0 = kn_ptr[b]
                nk = kn_ptr[b + 1] - k0
                c0 = kn_coef_ptr[b]
                i0 = blk_inv_ptr[b]
                for r in range(nb):
                    u = blk_unk[e0 + r]
                    for s in range(bs):
                        x[u, s] = 0.0
                for c in range(nb):
                    e = blk_eq[e0 + c]
                    for s in range(bs):
                        v = rhs[e, s]
                        for q in range(nk):
                            v -= kn_coef[c0 + c * nk + q] * x[kn_unk[k0 + q], s]
                        for r in range(nb):
                            x[blk_unk[e0 + r], s] += blk_inv[i0 + r * nb + c] * v
            if stop == 2:                      # profiling: kinematics and step 1
                continue
            # ---- step 2: mesh forces on both gears, subtree sums, reactions
            for u in range(m):
                c_ = gear_c[u]
                gj = gear_j[u]
                gk = gear_k[u]
                ar = radial_coef[u]
                aa = axial_coef[u]
                H0, H1, H2, H3, H4, H5, H6, H7, H8 = (mesh_rot[u, 0], mesh_rot[u, 1],
                                                      mesh_rot[u, 2], mesh_rot[u, 3],
                                                      mesh_rot[u, 4], mesh_rot[u, 5],
                                                      mesh_rot[u, 6], mesh_rot[u, 7],
                                                      mesh_rot[u, 8])
                k0_, k1_, k2_ = contact[u, 0], contact[u, 1], contact[u, 2]
                for s in range(bs):
                    C0 = S[c_, 0, s]; C1 = S[c_, 1, s]; C2 = S[c_, 2, s]
                    C3 = S[c_, 3, s]; C4 = S[c_, 4, s]; C5 = S[c_, 5, s]
                    C6 = S[c_, 6, s]; C7 = S[c_, 7, s]; C8 = S[c_, 8, s]
                    t = x[u, s]
                    at = abs(t)
                    lx = ar * at; ly = t; lz = aa * at
                    hx = H0 * lx + H1 * ly + H2 * lz
                    hy = H3 * lx + H4 * ly + H5 * lz
                    hz = H6 * lx + H7 * ly + H8 * lz
                    gx_ = C0 * hx + C1 * hy + C2 * hz
                    gy_ = C3 * hx + C4 * hy + C5 * hz
                    gz_ = C6 * hx + C7 * hy + C8 * hz
                    qx = S[c_, 9, s] + C0 * k0_ + C1 * k1_ + C2 * k2_
                    qy = S[c_, 10, s] + C3 * k0_ + C4 * k1_ + C5 * k2_
                    qz = S[c_, 11, s] + C6 * k0_ + C7 * k1_ + C8 * k2_
                    mx = qy * gz_ - qz * gy_
                    my = qz * gx_ - qx * gz_
                    mz = qx * gy_ - qy * gx_
                    S[gj, 24, s] -= gx_; S[gj, 25, s] -= gy_; S[gj, 26, s] -= gz_
                    S[gj, 27, s] -= mx; S[gj, 28, s] -= my; S[gj, 29, s] -= mz
                    S[gk, 24, s] += gx_; S[gk, 25, s] += gy_; S[gk, 26, s] += gz_
                    S[gk, 27, s] += mx; S[gk, 28, s] += my; S[gk, 29, s] += mz
                    o_t[s, u] = t
                    o_rad[s, u] = lx
                    o_ax[s, u] = lz
            for i in range(L - 1, 0, -1):
                p = parent[i]
                for c in range(24, 30):
                    for s in range(bs):
                        S[p, c, s] += S[i, c, s]
            for s in range(bs):
                pw = 0.0
                for a in range(na):
                    xi = x[m + a, s]
                    sp = IN[act_joint[a], 2, s]
                    o_xi[s, a] = xi
                    o_speed[s, a] = sp
                    pw += xi * sp
                o_ke[s] = E[0, s]
                o_pe[s] = E[1, s]
                o_pres[s] = pw + E[3, s] - E[2, s]
                o_axres[s] = 0.0
            for j in range(J):
                i = j + 1
                off = bearing_offset[j]
                aj = joint_act[j]
                a = parent[i] if i <= n else i
                for s in range(bs):
                    zx = S[a, 2, s]; zy = S[a, 5, s]; zz = S[a, 8, s]
                    xx = S[i, 0, s]; xy = S[i, 3, s]; xz = S[i, 6, s]
                    if i <= n:
                        yx = zy * xz - zz * xy; yy = zz * xx - zx * xz; yz = zx * xy - zy * xx
                    else:
                        yx = S[i, 1, s]; yy = S[i, 4, s]; yz = S[i, 7, s]
                    bx = S[a, 9, s] + off * zx; by = S[a, 10, s] + off * zy
                    bz = S[a, 11, s] + off * zz
                    fx = S[i, 24, s]; fy = S[i, 25, s]; fz = S[i, 26, s]
                    mx = S[i, 27, s] - (by * fz - bz * fy)
                    my = S[i, 28, s] - (bz * fx - bx * fz)
                    mz = S[i, 29, s] - (bx * fy - by * fx)
                    o_f[s, j, 0] = xx * fx + xy * fy + xz * fz
                    o_f[s, j, 1] = yx * fx + yy * fy + yz * fz
                    o_f[s, j, 2] = zx * fx + zy * fy + zz * fz
                    o_n[s, j, 0] = xx * mx + xy * my + xz * mz
                    o_n[s, j, 1] = yx * mx + yy * my + yz * mz
                    nz = zx * mx + zy * my + zz * mz
                    if aj >= 0:
                        nz -= x[m + aj, s]
                    if abs(nz) > o_axres[s]:
                        o_axres[s] = abs(nz)


@functools.lru_cache(maxsize=1)
def generic_source() -> str:
    """The module of the generic kernel, as the kernel cache compiles it: the functions
    marked ``@njit`` above, with their constants."""
    head = ["import numba", "import numpy as np", "from numba import njit", "",
            f"BLOCK = {BLOCK}", f"_NS = {_NS}", "_U0 = np.uint64(0)"]
    head += [f"_K{k} = np.uint64({k * BLOCK})" for k in range(32)]
    body = [textwrap.dedent(inspect.getsource(f)) for f in (_forward_link, _kernel)]
    return "\n".join(head) + "\n\n\n" + "\n\n".join(body)


GENERIC_COMPILE_S = 20.0     # about, on this 2-core machine (measured 21 s under load)


def generic_kernel():
    """The generic kernel (compiled on its first call, or loaded from the cache)."""
    from . import kernelcache
    # the outputs motor_torque ... joint_moment (arguments 42-48) are (N, k) views whose
    # layout (C, F or strided) depends on k: one machine code takes them all
    return kernelcache.load(generic_source(), "_kernel", GENERIC_COMPILE_S,
                            any_layout=tuple(range(42, 49)))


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


def _new_outputs(cols, N, J, m, na) -> dict:
    return {
        "motor_torque": cols(na), "motor_speed": cols(na),
        "tangential": cols(m), "radial": cols(m), "axial": cols(m),
        "joint_force": cols(J, 3), "joint_moment": cols(J, 2),
        "kinetic_energy": prefaulted(N), "potential_energy": prefaulted(N),
        "power_residual": prefaulted(N), "axial_residual": prefaulted(N),
    }


def two_step_fast(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                  stop: int = 3, out: dict | None = None) -> dict:
    """Full two-step analysis, compiled. Returns a dict of output arrays (N, ...):
    motor_torque, motor_speed, tangential, radial, axial, joint_force, joint_moment (x, y),
    kinetic_energy, potential_energy, power_residual, axial_residual.
    ``stop`` (profiling only): 1 stops after the kinematics, 2 after step 1.
    ``out``: the dict returned by an earlier call with the same N, whose arrays are
    overwritten (preallocated outputs: no page faults for a new 250 B/sample)."""
    check_shapes(mech, theta, theta_d, theta_dd, load_force, load_moment)
    fm = get_fast_model(mech)
    theta = np.ascontiguousarray(theta, dtype=np.float64)
    N = theta.shape[0]
    J, m, na = mech.n_joints, mech.gears.count, mech.n_actuators
    ang = as_input(theta.T) + fm.theta_offset[1:fm.n + 1, None]   # (n, N), C-contiguous
    cos_t, sin_t = np.cos(ang), np.sin(ang)
    # outputs are laid out column by column (each column contiguous over the samples) and
    # returned as (N, ...) views: the kernel writes them with unit stride and the tables
    # are written from them without transposing copies
    def cols(*shape):
        return prefaulted(shape + (N,)).transpose((len(shape),) + tuple(range(len(shape))))
    if out is None or out["kinetic_energy"].shape != (N,):
        out = _new_outputs(cols, N, J, m, na)
    dummy = np.zeros((1, 3))
    lf = dummy if load_force is None else as_input(load_force)
    lm = dummy if load_moment is None else as_input(load_moment)
    # (a call may compile a new specialisation: see .kernelcache)
    generic_kernel()(fm.n, fm.parent, fm.theta_offset, fm.rx, fm.p_child, fm.fixed_rot, fm.fixed_origin,
            fm.mass, fm.com, fm.inertia, fm.G, fm.bearing_offset, fm.act_joint, fm.joint_act,
            fm.gear_c, fm.gear_j, fm.gear_k, fm.mesh_rot, fm.contact, fm.radial_coef,
            fm.axial_coef, fm.blk_ptr, fm.blk_eq, fm.blk_unk, fm.blk_inv_ptr, fm.blk_inv,
            fm.kn_ptr, fm.kn_unk, fm.kn_coef_ptr, fm.kn_coef, fm.gravity, fm.load_force,
            fm.load_moment, fm.load_point, cos_t, sin_t,
            as_input(np.asarray(theta_d, dtype=np.float64).T),
            as_input(np.asarray(theta_dd, dtype=np.float64).T), lf, lm,
            load_force is not None, load_moment is not None,
            out["motor_torque"], out["motor_speed"], out["tangential"], out["radial"],
            out["axial"], out["joint_force"], out["joint_moment"], out["kinetic_energy"],
            out["potential_energy"], out["power_residual"], out["axial_residual"], stop)
    return out
