"""Properties of grmtool on random valid mechanisms (strategy: ``strategies.mechanisms``).

Every generated file must load (grmtool's loader rules are satisfied by construction),
except that the strategy's differentials now and then leave a primary joint undriven (or
give both sides one ratio): grmtool must then refuse the file for its singular structure
matrix, the oracle's A must be singular too, and the case is rejected with ``assume``
and counted (about 1 % of the cases).

Properties (spec section 10 and more): two-step (numpy and compiled engines) equals
simultaneous; power balance; statics by virtual work through A; motor torques from the
Pinocchio spanning tree, A^{-1} G^T tau_tree; the reported mesh forces and joint
reactions balance the Pinocchio tree; file order and names change nothing; YAML and
model_dump round trips change nothing.

Tolerances. Results are compared column by column (one actuator, one gear pair's
component, one joint's component over the samples), each relative to its own peak, with
an absolute floor (1e-9 in the column's unit) for columns that are identically zero up
to round-off (planar cases, unloaded directions).
"""
from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml
from hypothesis import assume, event, given, strategies as st

import grmtool
from grmtool.dynamics.fast import HAVE_NUMBA
from grmtool.schema import parse_spec

from .conftest import budget
from .oracle import (build_tree, mesh_frames, potential, static_torques, tree_balance,
                     tree_kinematics, tree_motor_torques)
from .strategies import MARGINS, STATS, mechanisms, motions

FLOOR = 1e-9           # absolute floor, in the column's unit (N, N m, W)
REL = 1e-9             # two-step vs simultaneous (spec section 7)


# ------------------------------------------------------------------------ helpers
@pytest.fixture(scope="session")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("random-mechanisms")


def _record(test: str, case) -> None:
    STATS[f"examples:{test}"] += 1
    info = case.info
    for k, v in info.items():
        if isinstance(v, int) and not isinstance(v, bool) and k not in ("n",):
            STATS[f"feat:{k}"] += v
    STATS[f"feat:dof_{info['n']}"] += 1
    event(f"dof {info['n']}")
    event(f"gear pairs {min(info['n_gears'], 8)}{'+' if info['n_gears'] >= 8 else ''}")


def write(case_raw: dict, path) -> str:
    path.write_text(yaml.safe_dump(case_raw, sort_keys=False), encoding="utf-8")
    return str(path)


def load(case, workdir, name="mech.yaml"):
    """Load the case through a YAML file. A structure matrix that grmtool calls singular
    is rejected (``assume``) after checking that the oracle's A (from the mesh velocity
    condition on the Pinocchio tree) is singular too; any other refusal fails."""
    path = write(case.raw, workdir / name)
    try:
        mech = grmtool.load_mechanism(path)
    except grmtool.MechanismError as exc:
        if "structure matrix is singular" in str(exc):
            _, _, A, _ = tree_kinematics(build_tree(case.raw))
            cond = np.linalg.cond(A)
            assert cond > 1e10, (f"grmtool calls the structure matrix singular, but the"
                                 f" oracle's has condition number {cond:.3g}: {exc}")
            STATS["load:rejected (singular A)"] += 1
            event("rejected: singular structure matrix")
            assume(False)
        STATS["load:REFUSED (a valid file)"] += 1
        raise AssertionError(f"grmtool refused a valid generated mechanism: {exc}\n"
                             + yaml.safe_dump(case.raw, sort_keys=False)) from exc
    STATS["load:loaded"] += 1
    if not mech.topology.pseudo_triangular:
        STATS["feat:coupled_structure"] += 1
        event("A not pseudo-triangular")
    return mech


def columns(x: np.ndarray) -> np.ndarray:
    return np.asarray(x, dtype=float).reshape(len(x), -1)


def mismatch(got, want, rel: float, floor: float = FLOOR) -> tuple[float, int]:
    """Worst column of max|got - want| / max(rel * peak|want|, floor): <= 1 passes. A
    column's tolerance is ``rel`` of its own peak over the samples, but at least
    ``floor`` (absolute, in the column's unit)."""
    got, want = columns(got), columns(want)
    if want.size == 0:
        return 0.0, -1
    tol = np.maximum(rel * np.abs(want).max(axis=0), floor)
    ratio = np.abs(got - want).max(axis=0) / tol
    w = int(np.argmax(ratio))
    return float(ratio[w]), w


def outputs(res, joint_order=None, gear_order=None, act_order=None) -> dict[str, np.ndarray]:
    """Every physical output, columns in the given name orders (default: as returned)."""
    mech = res.mechanism
    jidx = (slice(None) if joint_order is None else
            [mech.joint_names.index(j) for j in joint_order])
    gidx = (slice(None) if gear_order is None else
            [res.tangential.names.index(g) for g in gear_order])
    aidx = (slice(None) if act_order is None else
            [res.motor_torque.names.index(a) for a in act_order])
    return {
        "motor_torque": res.motor_torque.array[:, aidx],
        "motor_speed": res.motor_speed.array[:, aidx],
        "tangential": res.tangential.array[:, gidx],
        "radial": res.radial.array[:, gidx],
        "axial": res.axial.array[:, gidx],
        "joint_force": res.joint_force[:, jidx],
        "joint_moment": res.joint_moment[:, jidx],
    }


def margin(test: str, ratio: float) -> None:
    """Keep the worst error/tolerance ratio of each property (printed in the summary)."""
    MARGINS[test] = max(MARGINS.get(test, 0.0), float(ratio))


def differences(a: dict, b: dict, rel: float, what: str, case) -> str:
    """'' when every output group of a matches b (see ``mismatch``), else a report.
    Callers assert on it themselves, so that each comparison fails on its own line and
    Hypothesis keeps (and shrinks) distinct failures apart."""
    bad = []
    for key in a:
        r, w = mismatch(a[key], b[key], rel)
        margin(what, r)
        if r > 1.0:
            bad.append(f"{what}: {key} column {w} differs by {r:.3g} times its tolerance"
                       f" ({rel:g} of its peak, floor {FLOOR:g})")
    return "\n".join(bad + [yaml.safe_dump(case.raw, sort_keys=False)]) if bad else ""


def _extra_load(data, N: int):
    if not data.draw(st.booleans(), label="time-varying load"):
        return None, None
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="load seed"))
    return rng.normal(0.0, 10.0, (N, 3)), rng.normal(0.0, 1.0, (N, 3))


# ------------------------------------------------------------------------ 0. the strategy
@budget(30)
@given(case=mechanisms())
def test_generated_mechanisms_load_with_the_drawn_geometry(case, workdir):
    """Every drawn file loads; grmtool's exact pitch points are the drawn contacts (the
    strategy computes exact pitch points), its gear kinds are the drawn ones, and its G
    is the one of the mesh velocity condition on the Pinocchio tree."""
    _record("load_and_geometry", case)
    mech = load(case, workdir)
    gs = mech.gears
    raw = case.raw
    for u, name in enumerate(gs.names):
        typed = np.asarray(raw["gears"][name]["contact"])
        move = np.linalg.norm(gs.contact_in_carrier[u] - typed)
        r = min(gs.radius_j[u], gs.radius_k[u])
        assert move <= 1e-9 * max(r, 1.0), f"{name}: grmtool moved the contact by {move:.3e} m"
    assert sorted(gs.kind) == sorted(case.info["kinds"])
    tree = build_tree(raw)
    names, G, A, resid = tree_kinematics(tree)
    assert resid <= 1e-12, f"mesh velocity equations inconsistent (residual {resid:.3e})"
    rows = [mech.joint_names.index(j) for j in names]
    r, _ = mismatch(mech.G[rows], G, 1e-9, floor=1e-9)
    margin("G from mesh velocities", r)
    assert r <= 1.0, f"grmtool's G differs from the mesh velocity condition ({r:.3g} x tol)"
    assert list(mech.actuator_names) == list(raw["actuators"])
    np.testing.assert_allclose(mech.A, A, rtol=0, atol=1e-9 * max(1.0, np.abs(A).max()))


# ------------------------------------------------------------------------ 1. methods agree
def _same_results(a, ref, label: str, case) -> None:
    """Every output of ``a`` equals the reference's (REL of each column's peak), the
    energies and the power residual included."""
    diff = differences(outputs(a), outputs(ref), REL, label, case)
    assert not diff, diff
    for key in ("kinetic_energy", "potential_energy", "power_residual"):
        x, y = getattr(a, key)[:, None], getattr(ref, key)[:, None]
        r, _ = mismatch(x, y, REL, floor=max(FLOOR, 1e-12 * np.abs(ref.motor_power.array).max(initial=0)))
        margin(label, r)
        assert r <= 1.0, f"{label}: {key} differs"


@budget(50)
@given(case=mechanisms(), data=st.data())
def test_two_step_equals_simultaneous(case, data, workdir):
    """The two-step method (the numpy reference; the compiled kernels below are tested
    against it) against the simultaneous method, every output, 1e-9 of each column's peak
    (floor 1e-9 absolute)."""
    _record("two_step_vs_simultaneous", case)
    mech = load(case, workdir)
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))

    def run(**kw):
        return grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                        load_moment=lm, **kw)

    ref = run(method="two-step", engine="numpy")
    sim = run(method="simultaneous")
    assert sim.inconsistent is None or not np.any(sim.inconsistent), \
        "the simultaneous method found no sign-consistent solution"
    diff = differences(outputs(ref), outputs(sim), REL, "two-step vs simultaneous", case)
    assert not diff, diff


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@budget(1)                                  # each example compiles its own two kernels (~10 s)
@given(case=mechanisms(max_n=4), data=st.data())
def test_compiled_kernels_equal_numpy(case, data, workdir):
    """Both compiled kernels of the one generator (grmtool.dynamics.emit) against the
    numpy reference, every output: the mechanism's generated kernel (constants as
    literals) and its topology kernel (``engine="compiled"``, constants as an argument;
    every random mechanism is a topology of its own, so each compiles), which do the
    same operations and so give the same numbers. The exhaustive run draws more and
    larger mechanisms (below)."""
    _compiled_equal_numpy(case, data, workdir)


@pytest.mark.exhaustive
@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@budget(4)
@given(case=mechanisms(), data=st.data())
def test_compiled_kernels_equal_numpy_exhaustive(case, data, workdir):
    _compiled_equal_numpy(case, data, workdir)


def _compiled_equal_numpy(case, data, workdir):
    from grmtool.dynamics.generated import TRIG_LIMIT
    _record("compiled_kernels_vs_numpy", case)
    mech = load(case, workdir)
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))
    assert np.abs(theta).max() < TRIG_LIMIT / 2      # (beyond, the C library's trig runs)

    def run(engine):
        return grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                        load_moment=lm, engine=engine)

    ref, gen, topo = run("numpy"), run("generated"), run("compiled")
    _same_results(gen, ref, "generated vs numpy two-step", case)
    _same_results(topo, ref, "topology vs numpy two-step", case)
    for key in ("motor_torque", "tangential", "radial", "axial"):
        assert np.array_equal(getattr(gen, key).array, getattr(topo, key).array), key
    for key in ("joint_force", "joint_moment", "power_residual", "axial_residual"):
        assert np.array_equal(getattr(gen, key), getattr(topo, key)), key


# ------------------------------------------------------------------------ 2. power balance
@budget(40)
@given(case=mechanisms(), data=st.data())
def test_power_balance(case, data, workdir):
    """|residual| <= 1e-9 max|motor power| + floor, every sample. The floor, 1e-13 W
    (1 + T_max * (max rate) + max|P|), is the round-off of the energy-rate sum when the
    motor powers are ~0 (a massless or weightless case at rest); observed residuals are
    below 1e-14 of the peak motor power."""
    _record("power_balance", case)
    mech = load(case, workdir)
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                   load_moment=lm)
    P = np.abs(res.motor_power.array)
    peak = P.max(initial=0.0)
    # the floor: round-off of the energy-rate sum, whose terms are each link's v.F* and
    # w.N* (bounded by the kinetic-energy rate scale |T|/s ~ max(T) * max|rate|)
    rate = np.abs(res.motor_speed.array).max(initial=0.0) + np.abs(theta_d).max()
    floor = 1e-13 * (1.0 + res.kinetic_energy.max() * rate + peak)
    bound = 1e-9 * peak + floor
    worst = float(np.abs(res.power_residual).max())
    margin("power balance", worst / bound)
    assert worst <= bound, (f"power residual {worst:.3e} W > {bound:.3e} W (peak motor power"
                            f" {peak:.3e} W)\n" + yaml.safe_dump(case.raw, sort_keys=False))


# ------------------------------------------------------------------------ 3. statics
@budget(35)
@given(case=mechanisms(), data=st.data())
def test_statics_through_structure_matrix(case, data, workdir):
    """Zero motion: xi = A^{-1} tau, tau_i = dV/dtheta_i - W_i (virtual work through
    Q = A^T theta), V from Pinocchio's centre of mass on q = G theta, W the file's load.

    Error budget: 5-point central differences with h = 1e-3 rad have a truncation error
    ~h^4/30 |V^(5)| and a round-off ~eps |V| / h; with |V^(k)| <~ E (the energy scale of
    oracle.static_torques) both are below ~1e-12 E, so A xi - tau is held to 1e-8 E (a
    wrong mass, lever, ratio or load arm is off by >> 1e-8 of E). grmtool's own potential
    energy must equal Pinocchio's to 1e-12 E."""
    _record("statics", case)
    mech = load(case, workdir)
    theta, zero, _ = data.draw(motions(mech.n_primary, zero_rates=True), label="poses")
    res = grmtool.inverse_dynamics(mech, theta, zero, zero)
    assert np.abs(res.motor_speed.array).max(initial=0.0) == 0.0
    tree = build_tree(case.raw)
    names, G, A, _ = tree_kinematics(tree)
    for s in range(len(theta)):
        tau, E = static_torques(tree, names, G, theta[s])
        E = max(E, 1e-9)
        xi = res.motor_torque.array[s]
        err = np.abs(A @ xi - tau).max()
        margin("statics", err / (1e-8 * E))
        assert err <= 1e-8 * E, (f"sample {s}: |A xi - dV/dtheta + W| = {err:.3e} (E {E:.3e})\n"
                                 + yaml.safe_dump(case.raw, sort_keys=False))
        expected = np.linalg.solve(A, tau)
        tol = 1e-8 * E * np.abs(np.linalg.inv(A)).sum(axis=1).max()
        assert np.abs(xi - expected).max() <= tol
        V = potential(tree, names, G, theta[s])
        assert abs(res.potential_energy[s] - V) <= 1e-12 * E, (
            f"potential energy {res.potential_energy[s]!r} vs Pinocchio {V!r}")


# ------------------------------------------------------------------------ 4. tree dynamics
@budget(45)
@given(case=mechanisms(), data=st.data())
def test_motor_torques_from_spanning_tree(case, data, workdir):
    """xi = A^{-1} G^T tau_tree with tau_tree = Pinocchio rnea of the spanning tree on
    q = G theta (G, A from the mesh velocity condition on the tree, not from grmtool).
    Each actuator within 1e-9 of its own peak; floor 1e-15 of the largest peak (an
    actuator with almost no load sees the others' round-off through A^{-1}) or 1e-9 N m.
    Every joint's rate and the motor speeds are G theta_d of the oracle."""
    _record("spanning_tree", case)
    mech = load(case, workdir)
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                   load_moment=lm)
    tree = build_tree(case.raw)
    names, G, A, _ = tree_kinematics(tree)
    want = tree_motor_torques(tree, names, G, A, theta, theta_d, theta_dd, lf, lm)
    rows = [names.index(j) for j in mech.joint_names]
    rate = theta_d @ G[rows].T
    r, _ = mismatch(res.joint_rate, rate, 1e-12, floor=1e-12)
    assert r <= 1.0, "joint rates differ from G theta_d"
    r, _ = mismatch(res.motor_speed.array, theta_d @ A, 1e-12, floor=1e-12)
    assert r <= 1.0, "motor speeds differ from A^T theta_d"
    floor = max(1e-15 * np.abs(want).max(initial=0.0), FLOOR)
    r, w = mismatch(res.motor_torque.array, want, 1e-9, floor=floor)
    margin("spanning tree", r)
    assert r <= 1.0, (f"actuator {mech.actuator_names[w]}: motor torque differs from"
                       f" A^-1 G^T tau_tree by {r:.3g} x its tolerance\n"
                       + yaml.safe_dump(case.raw, sort_keys=False))


# ------------------------------------------------------------------------ 4b. reactions
def _pressure_angle(raw: dict, gear: dict) -> float:
    val = gear.get("pressure_angle")
    if val is None:
        return math.radians(20.0)
    return float(val) if raw.get("angle_unit", "deg") == "rad" else math.radians(float(val))


@budget(35)
@given(case=mechanisms(), data=st.data())
def test_reported_forces_balance_the_tree(case, data, workdir):
    """grmtool's mesh forces (in the spec's mesh frame: x from j's gear centre to the
    pitch point, z along j's gear axis, y = z x x), applied to the Pinocchio tree (k's
    gear on j's at the pitch point, the opposite on k) with the load, leave exactly the
    motor torques at the actuated joints and nothing at the others; the force each
    parent then transmits to its child is grmtool's joint reaction (joint frames of spec
    section 2, moments about the bearing centre). And each separating force S (radial +
    axial) has |S| = tan(phi) |t|, is normal to the pitch line, and pushes j away from k.

    Tolerances: tree torques within 1e-9 of the largest joint moment or motor torque;
    reactions within 1e-9 of each column's peak, floor 1e-12 of the largest reaction of
    its kind (round-off of the other loads) or 1e-9 absolute."""
    _record("forces_balance_tree", case)
    mech = load(case, workdir)
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                   load_moment=lm)
    raw = case.raw
    tree = build_tree(raw)
    names, G, A, _ = tree_kinematics(tree)
    gear_names = list(raw.get("gears") or {})
    gidx = [res.tangential.names.index(g) for g in gear_names]
    jrows = [mech.joint_names.index(j) for j in names]
    act_rows = [names.index(a["joint"]) for a in raw["actuators"].values()]
    N, J = len(theta), len(names)
    tau, jf, jm = np.zeros((N, J)), np.zeros((N, J, 3)), np.zeros((N, J, 3))
    for s in range(N):
        q, v, acc = G @ theta[s], G @ theta_d[s], G @ theta_dd[s]
        frames = mesh_frames(tree, names, q)
        forces = []
        for u, fr in zip(gidx, frames):
            t, rad, ax = (res.tangential.array[s, u], res.radial.array[s, u],
                          res.axial.array[s, u])
            forces.append(rad * fr["x"] + t * fr["y"] + ax * fr["z"])
            _check_separating_force(raw, gear_names[gidx.index(u)], fr, t, rad, ax, case)
        tau[s], jf[s], jm[s] = tree_balance(tree, names, q, v, acc, forces, frames,
                                            None if lf is None else lf[s],
                                            None if lm is None else lm[s])
    expected = np.zeros((N, J))
    expected[:, act_rows] = res.motor_torque.array
    scale = max(np.abs(jm).max(initial=0.0), np.abs(res.motor_torque.array).max(initial=0.0),
                FLOOR)
    err = np.abs(tau - expected).max(initial=0.0)
    margin("forces balance tree", err / (1e-9 * scale))
    assert err <= 1e-9 * scale, (
        f"tree torque - motor torque per joint {dict(zip(names, np.abs(tau - expected).max(axis=0)))}"
        f" (scale {scale:.3e})\n" + yaml.safe_dump(raw, sort_keys=False))
    for key, got, want in (("joint_force", res.joint_force[:, jrows], jf),
                           ("joint_moment", res.joint_moment[:, jrows], jm[:, :, :2])):
        floor = max(FLOOR, 1e-12 * np.abs(want).max(initial=0.0))
        r, w = mismatch(got, want, 1e-9, floor=floor)
        margin("reactions vs tree", r)
        assert r <= 1.0, (f"{key} of joint {names[w // want.shape[2]]} ({'xyz'[w % want.shape[2]]})"
                          f" differs from the tree's by {r:.3g} x its tolerance\n"
                          + yaml.safe_dump(raw, sort_keys=False))


def _check_separating_force(raw, gname, fr, t, rad, ax, case) -> None:
    S = rad * fr["x"] + ax * fr["z"]
    tanphi = math.tan(_pressure_angle(raw, raw["gears"][gname]))
    p, oj, zj, ok, zk = fr["p"], fr["oj"], fr["zj"], fr["ok"], fr["zk"]
    tol = 1e-12 * abs(t) + 1e-12
    assert abs(np.linalg.norm(S) - tanphi * abs(t)) <= 1e-10 * abs(t) + 1e-12, \
        f"{gname}: |S| = {np.linalg.norm(S):.6g} but tan(phi) |t| = {tanphi * abs(t):.6g}"
    if np.linalg.norm(np.cross(zj, zk)) < 1e-9:
        line = zj
        cj = oj + np.dot(p - oj, zj) * zj
        ck = ok + np.dot(p - ok, zk) * zk
        ring_j = np.dot(cj - p, ck - p) > 0 and np.linalg.norm(p - cj) > np.linalg.norm(p - ck)
    else:
        M = np.stack([zj, -zk], axis=1)
        st_, *_ = np.linalg.lstsq(M, ok - oj, rcond=None)
        apex = oj + st_[0] * zj
        line = (p - apex) / np.linalg.norm(p - apex)
        ring_j = False
    assert abs(np.dot(S, line)) <= 1e-9 * abs(t) + 1e-12, f"{gname}: S not normal to the pitch line"
    assert np.dot(S, fr["x"]) * (1.0 if ring_j else -1.0) >= -tol, f"{gname}: S pulls j towards k"


# ------------------------------------------------------------------------ 5. file order
def _shuffled(d: dict, perm) -> dict:
    keys = list(d)
    return {keys[i]: d[keys[i]] for i in perm}


@st.composite
def reordered(draw, raw: dict) -> dict:
    """The same mechanism with the entries of every mapping in a new order (links,
    joints, gears, actuators, the keys inside each entry, and the top-level keys)."""
    out = copy.deepcopy(raw)
    for key in ("links", "joints", "gears", "actuators"):
        if out.get(key):
            out[key] = _shuffled(out[key], draw(st.permutations(range(len(out[key])))))
            for name, entry in list(out[key].items()):
                if isinstance(entry, dict) and entry:
                    entry = _shuffled(entry, draw(st.permutations(range(len(entry)))))
                    for sub, val in list(entry.items()):
                        if isinstance(val, dict) and val:
                            entry[sub] = _shuffled(val, draw(st.permutations(range(len(val)))))
                    out[key][name] = entry
    return _shuffled(out, draw(st.permutations(range(len(out)))))


NAME_CHARS = st.characters(codec="utf-8", categories=("L", "N", "P", "S", "Zs"),
                           exclude_characters="\x85\u2028\u2029")


@st.composite
def renamed(draw, raw: dict) -> tuple[dict, dict]:
    """The same mechanism with every link, joint, gear pair and actuator renamed (any
    printable text, YAML-special words included); returns (raw, old -> new per kind)."""
    names = st.text(NAME_CHARS, min_size=1, max_size=8).filter(lambda x: x.strip() == x)
    maps = {}
    for kind in ("links", "joints", "gears", "actuators"):
        old = list(raw.get(kind) or {})
        new = draw(st.lists(names, min_size=len(old), max_size=len(old), unique=True))
        maps[kind] = dict(zip(old, new))
    L, J, G, A = (maps[k] for k in ("links", "joints", "gears", "actuators"))
    out = copy.deepcopy(raw)
    out["base"], out["end_effector"] = L[raw["base"]], L[raw["end_effector"]]
    out["links"] = {L[k]: v for k, v in out["links"].items()}
    out["joints"] = {J[k]: {**v, "parent": L[v["parent"]], "child": L[v["child"]]}
                     for k, v in out["joints"].items()}
    if "gears" in out:
        out["gears"] = {G[k]: {**v, "links": [L[x] for x in v["links"]],
                               "carrier": L[v["carrier"]]} for k, v in out["gears"].items()}
    out["actuators"] = {A[k]: {**v, "joint": J[v["joint"]]} for k, v in out["actuators"].items()}
    return out, maps


@budget(35)
@given(case=mechanisms(), data=st.data())
def test_file_order_and_names_change_nothing(case, data, workdir):
    """Reordering every mapping (and, half of the time, renaming everything) gives the
    same results, matched by name. Reordering renumbers the secondary links (file order)
    and the summations, so results agree to round-off: 1e-11 of each column's peak (floor
    1e-9 absolute)."""
    _record("file_order_and_names", case)
    mech = load(case, workdir)
    raw2 = data.draw(reordered(case.raw), label="reordered")
    maps = {k: {x: x for x in (case.raw.get(k) or {})} for k in ("joints", "gears", "actuators")}
    if data.draw(st.booleans(), label="rename"):
        raw2, maps = data.draw(renamed(raw2), label="renamed")
        event("renamed")
    mech2 = load(case.__class__(raw=raw2, info=case.info), workdir, "reordered.yaml")
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    a = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    b = grmtool.inverse_dynamics(mech2, theta, theta_d, theta_dd)
    order = dict(joint_order=[maps["joints"][j] for j in mech.joint_names],
                 gear_order=[maps["gears"][g] for g in a.tangential.names],
                 act_order=[maps["actuators"][x] for x in a.motor_torque.names])
    diff = differences(outputs(b, **order), outputs(a), 1e-11, "reordered file", case)
    assert not diff, diff
    np.testing.assert_allclose(b.kinetic_energy, a.kinetic_energy, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(b.potential_energy, a.potential_energy, rtol=1e-11, atol=1e-12)


# ------------------------------------------------------------------------ 6. round trips
def _identical(a, b, case, what: str) -> None:
    for key, x in outputs(a).items():
        y = outputs(b)[key]
        assert np.array_equal(x, y), f"{what}: {key} changed\n" + yaml.safe_dump(case.raw, sort_keys=False)


@budget(25)
@given(case=mechanisms(), data=st.data())
def test_yaml_round_trip(case, data, workdir):
    """The dict dumped to YAML and re-read is the same mechanism, bit for bit: loading
    the file equals compiling the dict in memory, and dump(load(dump(raw))) is a fixed
    point."""
    _record("yaml_round_trip", case)
    mech = load(case, workdir)
    text = yaml.safe_dump(case.raw, sort_keys=False)
    again, _ = grmtool.schema.load_yaml_text(text)
    assert again == case.raw
    assert yaml.safe_dump(again, sort_keys=False) == text
    mem = grmtool.compile_mechanism(parse_spec(copy.deepcopy(case.raw)))
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    _identical(grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd),
               grmtool.inverse_dynamics(mem, theta, theta_d, theta_dd), case, "file vs dict")


@budget(20)
@given(case=mechanisms(), data=st.data())
def test_spec_model_dump_round_trip(case, data, workdir):
    """grmtool.load_spec(path)[0].model_dump() written as YAML and loaded again gives the
    same results, bit for bit."""
    _record("model_dump_round_trip", case)
    mech = load(case, workdir)
    spec, _ = grmtool.load_spec(mech.source)
    path = write(spec.model_dump(), workdir / "dumped.yaml")
    mech2 = grmtool.load_mechanism(path)
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    _identical(grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd),
               grmtool.inverse_dynamics(mech2, theta, theta_d, theta_dd), case, "model_dump")
