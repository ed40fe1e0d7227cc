"""Independent oracle: a Pinocchio model of a mechanism's spanning tree, built from the raw
mechanism YAML (``yaml.safe_load``), without any of grmtool's kinematics, frames or
compile code.

Conventions implemented here from design/model.md section 2-3 alone (and, for joints
written with ``origin``/``axis``, from URDF's meaning: the child frame is the parent frame
moved by the origin, rpy through ``pin.rpy.rpyToMatrix``; the joint turns about the axis
in the child frame, a Pinocchio revolute-unaligned joint; body frame = child frame):

- primary link i (on the chain base -> end effector): frame i at its distal end,
  ^{i-1}T_i = Rz(offset + q_i) Tz(d) Tx(a) Rx(alpha); joint i turns about z_{i-1}.
  Pinocchio joint i is a revolute-z joint whose frame is frame i-1 turned by offset + q_i
  about its z: placement = (frame i-1 in its Pinocchio joint frame) * Rz(offset). The body
  of link i (its frame) sits at Tz(d) Tx(a) Rx(alpha) in that joint frame. So the
  Pinocchio joint frame of a primary joint has its origin at o_{i-1}, z = z_{i-1} and
  x = x_i: exactly grmtool's joint frame (before the bearing offset).
- secondary link j carried by link i: frame j = frame i * Rz(theta) Tz(d) Tx(a) Rx(alpha)
  (all constant); j spins about z_j. Pinocchio joint frame = frame j (at q_j = 0), body
  frame = joint frame.
- mass properties (mass, com, inertia about the com) are in the link's frame;
  ``{axial: J, transverse: I}`` = diag(I, I, J); full tensors use xx, yy, zz and the
  matrix entries xy, xz, yz (default 0).
- ``payload`` (EE frame) is added to the end effector's body; ``load`` (force at
  ``point`` plus couple, EE frame, by the environment on the EE) is passed to rnea as
  an external force.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)
DEFAULT_PRESSURE_ANGLE_DEG = 20.0


def rot_z(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def dh_se3(theta: float, d: float, a: float, alpha: float) -> pin.SE3:
    """Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    Rz = rot_z(theta)
    return pin.SE3(Rz @ rot_x(alpha), Rz @ np.array([a, 0.0, d]))


def inertia_matrix(spec: dict | None) -> np.ndarray:
    spec = spec or {}
    if "axial" in spec or "transverse" in spec:
        i, j = float(spec["transverse"]), float(spec["axial"])
        return np.diag([i, i, j])
    xx, yy, zz = (float(spec.get(k, 0.0)) for k in ("xx", "yy", "zz"))
    xy, xz, yz = (float(spec.get(k, 0.0)) for k in ("xy", "xz", "yz"))
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def body_inertia(spec: dict | None) -> pin.Inertia:
    """pin.Inertia of a link or payload entry, in its own frame."""
    spec = spec or {}
    return pin.Inertia(float(spec.get("mass", 0.0)),
                       np.asarray(spec.get("com", [0.0, 0.0, 0.0]), dtype=float),
                       inertia_matrix(spec.get("inertia")))


@dataclass
class Tree:
    """The spanning tree as a Pinocchio model, plus the bookkeeping to use it."""

    raw: dict
    model: pin.Model
    data: pin.Data
    base: str
    end_effector: str
    chain_links: list[str]                 # base, link 1, ..., link n (= end effector)
    primary_joints: list[str]              # chain order
    joint_id: dict[str, int]               # joint name -> Pinocchio joint id
    joint_child: dict[str, str]
    joint_parent: dict[str, str]
    link_jid: dict[str, int]               # link name -> Pinocchio joint id carrying it
    link_in_joint: dict[str, pin.SE3]      # link frame in its Pinocchio joint frame
    joint_of_link: dict[str, str] = field(default_factory=dict)

    # ---- vectors -----------------------------------------------------------------------
    def index(self, joint_names) -> np.ndarray:
        """Pinocchio v (= q, all joints are revolute) index of each named joint."""
        return np.array([self.model.joints[self.joint_id[n]].idx_v for n in joint_names])

    def to_pin(self, joint_names, values) -> np.ndarray:
        """A vector over the named joints -> Pinocchio's q/v ordering."""
        out = np.zeros(self.model.nv)
        out[self.index(joint_names)] = np.asarray(values, dtype=float)
        return out

    def from_pin(self, joint_names, vec) -> np.ndarray:
        return np.asarray(vec)[self.index(joint_names)]

    # ---- loads -------------------------------------------------------------------------
    def load_wrench(self, extra_force=None, extra_moment=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(force, moment, point) of the EE load in the EE frame (file's constant load
        plus an optional extra part acting at the same point)."""
        load = self.raw.get("load") or {}
        f = np.asarray(load.get("force", [0.0, 0.0, 0.0]), dtype=float)
        m = np.asarray(load.get("moment", [0.0, 0.0, 0.0]), dtype=float)
        p = np.asarray(load.get("point", [0.0, 0.0, 0.0]), dtype=float)
        if extra_force is not None:
            f = f + np.asarray(extra_force, dtype=float)
        if extra_moment is not None:
            m = m + np.asarray(extra_moment, dtype=float)
        return f, m, p

    def zero_fext(self) -> list:
        return [pin.Force.Zero() for _ in range(self.model.njoints)]

    def load_fext(self, extra_force=None, extra_moment=None) -> list:
        """External forces (on the bodies, each in its joint's local frame) for the load."""
        fext = self.zero_fext()
        f, m, p = self.load_wrench(extra_force, extra_moment)
        # wrench about the EE frame origin, EE frame, then into the EE's joint frame
        w_link = pin.Force(f, m + np.cross(p, f))
        ee = self.end_effector
        fext[self.link_jid[ee]] = self.link_in_joint[ee].act(w_link)
        return fext

    def add_point_force(self, fext: list, link: str, force_world, point_world) -> None:
        """Add a world-frame force acting at a world point on ``link`` to ``fext``
        (forwardKinematics must have been run on self.data)."""
        jid = self.link_jid[link]
        oMi = self.data.oMi[jid]
        R, o = oMi.rotation, oMi.translation
        f = np.asarray(force_world, dtype=float)
        r = np.asarray(point_world, dtype=float) - o
        fext[jid] = fext[jid] + pin.Force(R.T @ f, R.T @ np.cross(r, f))

    def add_couple(self, fext: list, link: str, moment_world) -> None:
        """Add a world-frame pure couple on ``link`` to ``fext`` (nothing on the base)."""
        if link == self.base:
            return
        R = self.data.oMi[self.link_jid[link]].rotation
        fext[self.link_jid[link]] = fext[self.link_jid[link]] + pin.Force(
            np.zeros(3), R.T @ np.asarray(moment_world, dtype=float))

    def reducer_axis(self, link: str, housing: str) -> np.ndarray:
        """World direction of the axis ``link`` turns about relative to ``housing`` in a
        reducer: the link's own joint's axis when the housing carries it, else (the housing
        is carried by the link) the housing's joint's axis."""
        joints = self.raw["joints"]
        if link != self.base and joints[self.joint_of_link[link]]["parent"] == housing:
            return self.axis_world(link)[1]
        assert joints[self.joint_of_link[housing]]["parent"] == link, "not a reducer the test knows"
        return self.axis_world(housing)[1]

    # ---- dynamics ----------------------------------------------------------------------
    def rnea(self, joint_names, q, v, a, fext=None) -> np.ndarray:
        """Tree joint torques (in joint_names order) for tree motion given per joint."""
        qp, vp, ap = (self.to_pin(joint_names, x) for x in (q, v, a))
        if fext is None:
            tau = pin.rnea(self.model, self.data, qp, vp, ap)
        else:
            tau = pin.rnea(self.model, self.data, qp, vp, ap, fext)
        return self.from_pin(joint_names, tau)

    # ---- kinematics --------------------------------------------------------------------
    def forward(self, joint_names, q, v=None) -> None:
        qp = self.to_pin(joint_names, q)
        if v is None:
            pin.forwardKinematics(self.model, self.data, qp)
        else:
            pin.forwardKinematics(self.model, self.data, qp, self.to_pin(joint_names, v))

    def link_placement(self, link: str) -> pin.SE3:
        """World placement of the link's frame (after forward())."""
        if link == self.base:
            return pin.SE3.Identity()
        return self.data.oMi[self.link_jid[link]] * self.link_in_joint[link]

    def point_velocity(self, link: str, point_world) -> np.ndarray:
        """World velocity of the material point of ``link`` at a world point (after
        forward() with velocities)."""
        if link == self.base:
            return np.zeros(3)
        jid = self.link_jid[link]
        vw = self.data.oMi[jid].act(self.data.v[jid])      # spatial velocity, world frame
        return vw.linear + np.cross(vw.angular, np.asarray(point_world, dtype=float))

    def axis_world(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """(point, unit direction) of the axis the link turns about (its own joint's z, or
        its axis for an origin/axis joint)."""
        oMi = self.data.oMi[self.link_jid[link]]
        return oMi.translation.copy(), oMi.rotation @ self.axis_local(self.joint_of_link[link])

    # ---- grmtool's joint frames (design/model.md section 2; docs/formats.md "Joint frames")
    def axis_local(self, joint: str) -> np.ndarray:
        """Unit joint axis in its Pinocchio joint frame."""
        j = self.raw["joints"][joint]
        if "axis" not in j:
            return np.array([0.0, 0.0, 1.0])
        a = np.asarray(j["axis"], dtype=float)
        return a / np.linalg.norm(a)

    def joint_frame_rotation(self, joint: str, q: float) -> np.ndarray:
        """R with v_grmtool = R v_pin: a vector in the Pinocchio joint frame (turned by the
        joint angle q) expressed in grmtool's joint frame. D-H: the frames coincide for a
        primary joint; a secondary one's grmtool frame does not turn (Rz(q)). origin/axis
        (the documented rule): z = axis, x = the common normal of the axis and the next
        primary joint's axis (towards the child frame's x), else the child's x (its y when
        x is along the axis) made perpendicular to the axis; a secondary joint's frame is
        that frame at q = 0."""
        j = self.raw["joints"][joint]
        secondary = joint not in self.primary_joints
        if "axis" not in j:
            return rot_z(q) if secondary else np.eye(3)
        a = self.axis_local(joint)
        hint = np.array([1.0, 0.0, 0.0])
        if np.linalg.norm(hint - np.dot(hint, a) * a) < 1e-6:
            hint = np.array([0.0, 1.0, 0.0])
        x = hint - np.dot(hint, a) * a
        x /= np.linalg.norm(x)
        if not secondary:
            k = self.primary_joints.index(joint)
            if k + 1 < len(self.primary_joints):
                nxt = self.raw["joints"][self.primary_joints[k + 1]]
                if "axis" in nxt:
                    o = nxt.get("origin") or {}
                    to_rad = 1.0 if self.raw.get("angle_unit", "deg") == "rad" else np.pi / 180.0
                    Ro = pin.rpy.rpyToMatrix(np.asarray(o.get("rpy", [0.0] * 3), dtype=float) * to_rad)
                    n = Ro @ self.axis_local(self.primary_joints[k + 1])
                else:
                    n = np.array([0.0, 0.0, 1.0])
                c = np.cross(a, n)
                if np.linalg.norm(c) > 1e-9:
                    c /= np.linalg.norm(c)
                    x = c if np.dot(c, x) >= 0 else -c
        K = np.column_stack([x, np.cross(a, x), a])
        if secondary:
            return K.T @ pin.AngleAxis(q, a).matrix()
        return K.T

    def potential_energy(self, joint_names, q) -> float:
        """V = -M g . c (zero at the base origin), from Pinocchio's centre of mass."""
        qp = self.to_pin(joint_names, q)
        com = pin.centerOfMass(self.model, self.data, qp)
        return float(-self.data.mass[0] * np.dot(self.model.gravity.linear, com))

    def kinetic_energy(self, joint_names, q, v) -> float:
        qp, vp = self.to_pin(joint_names, q), self.to_pin(joint_names, v)
        return float(pin.computeKineticEnergy(self.model, self.data, qp, vp))


def load_raw(source) -> dict:
    if isinstance(source, dict):
        return source
    with open(Path(source), encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def build_tree(source) -> Tree:
    """Pinocchio model of the spanning tree of a mechanism file (path or parsed dict)."""
    raw = load_raw(source)
    to_rad = 1.0 if raw.get("angle_unit", "deg") == "rad" else np.pi / 180.0
    links: dict = raw["links"]
    joints: dict = raw["joints"]
    base, ee = raw["base"], raw["end_effector"]

    by_child = {j["child"]: name for name, j in joints.items()}
    chain = [ee]
    while chain[-1] != base:
        chain.append(joints[by_child[chain[-1]]]["parent"])
    chain.reverse()
    primary_joints = [by_child[link] for link in chain[1:]]
    primary_set = set(primary_joints)

    model = pin.Model()
    model.gravity = pin.Motion(np.asarray(raw.get("gravity", DEFAULT_GRAVITY), dtype=float),
                               np.zeros(3))
    link_jid = {base: 0}
    link_in_joint = {base: pin.SE3.Identity()}
    joint_id: dict[str, int] = {}
    pending = dict(joints)
    while pending:
        ready = [n for n, j in pending.items() if j["parent"] in link_jid]
        if not ready:
            raise ValueError(f"joints not connected to the base: {sorted(pending)}")
        # depth first (every subtree's joints contiguous, as Pinocchio's crba assumes):
        # add the ready joint on the most recently added link, then look again
        for name in [max(ready, key=lambda r: link_jid[pending[r]["parent"]])]:
            j = pending.pop(name)
            parent, child = j["parent"], j["child"]
            if "axis" in j:             # URDF meaning: child = parent * origin, turns about axis
                o = j.get("origin") or {}
                rpy = np.asarray(o.get("rpy", [0.0, 0.0, 0.0]), dtype=float) * to_rad
                placement = link_in_joint[parent] * pin.SE3(pin.rpy.rpyToMatrix(rpy),
                                                            np.asarray(o.get("xyz", [0.0] * 3), dtype=float))
                axis = np.asarray(j["axis"], dtype=float)
                jid = model.addJoint(link_jid[parent],
                                     pin.JointModelRevoluteUnaligned(axis / np.linalg.norm(axis)),
                                     placement, name)
                inertia = body_inertia(links.get(child))
                ispec = (links.get(child) or {}).get("inertia") or {}
                if "axial" in ispec:        # {axial, transverse}: about the joint axis
                    u = axis / np.linalg.norm(axis)
                    It = float(ispec["transverse"]) * (np.eye(3) - np.outer(u, u)) \
                        + float(ispec["axial"]) * np.outer(u, u)
                    inertia = pin.Inertia(inertia.mass, inertia.lever, It)
                if child == ee and raw.get("payload"):
                    inertia = inertia + body_inertia(raw["payload"])
                model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
                joint_id[name] = jid
                link_jid[child] = jid
                link_in_joint[child] = pin.SE3.Identity()
                continue
            dh = j.get("dh") or {}
            a, d = float(dh.get("a", 0.0)), float(dh.get("d", 0.0))
            alpha = float(dh.get("alpha", 0.0)) * to_rad
            theta = float(dh.get("theta", 0.0)) * to_rad
            if name in primary_set:
                placement = link_in_joint[parent] * dh_se3(theta, 0.0, 0.0, 0.0)
                body = dh_se3(0.0, d, a, alpha)
            else:
                placement = link_in_joint[parent] * dh_se3(theta, d, a, alpha)
                body = pin.SE3.Identity()
            jid = model.addJoint(link_jid[parent], pin.JointModelRZ(), placement, name)
            inertia = body_inertia(links.get(child))
            if child == ee and raw.get("payload"):
                inertia = inertia + body_inertia(raw["payload"])
            model.appendBodyToJoint(jid, body.act(inertia), pin.SE3.Identity())
            joint_id[name] = jid
            link_jid[child] = jid
            link_in_joint[child] = body
    tree = Tree(raw=raw, model=model, data=model.createData(), base=base, end_effector=ee,
                chain_links=chain, primary_joints=primary_joints, joint_id=joint_id,
                joint_child={n: j["child"] for n, j in joints.items()},
                joint_parent={n: j["parent"] for n, j in joints.items()},
                link_jid=link_jid, link_in_joint=link_in_joint,
                joint_of_link=dict(by_child))
    return tree


def pressure_angle(raw: dict, gear: str) -> float:
    """Pressure angle (rad) of a gear pair from the raw file (default 20 deg)."""
    to_rad = 1.0 if raw.get("angle_unit", "deg") == "rad" else np.pi / 180.0
    g = raw["gears"][gear]
    val = g.get("pressure_angle")
    return float(val) * to_rad if val is not None else np.deg2rad(DEFAULT_PRESSURE_ANGLE_DEG)


# ---- shared test helpers (no grmtool internals) ------------------------------------------

MECH_DIR = Path(__file__).resolve().parents[2] / "mechanisms"


def mechanism_files() -> list[Path]:
    """Every shipped mechanism file (globbed when the tests are collected; the sweep
    files ``*-sweep.yaml`` are not mechanisms)."""
    return sorted(p for p in MECH_DIR.glob("*.yaml") if not p.name.endswith("-sweep.yaml"))


def random_motion(rng: np.random.Generator, N: int, n: int):
    """(theta, theta_d, theta_dd), each (N, n): random joint variables, rates, accelerations."""
    theta = rng.uniform(-np.pi, np.pi, (N, n))
    theta_d = rng.normal(0.0, 2.0, (N, n))
    theta_dd = rng.normal(0.0, 5.0, (N, n))
    return theta, theta_d, theta_dd


def with_random_load(raw: dict, rng: np.random.Generator) -> dict:
    """A copy of a raw mechanism with a constant random end-effector load."""
    out = dict(raw)
    out["load"] = {"force": [float(x) for x in rng.normal(0.0, 20.0, 3)],
                   "moment": [float(x) for x in rng.normal(0.0, 2.0, 3)],
                   "point": [float(x) for x in rng.uniform(-0.05, 0.05, 3)]}
    return out


def write_yaml(path: Path, raw: dict) -> Path:
    path.write_text(yaml.safe_dump(raw, sort_keys=False), encoding="utf-8")
    return path


def column_mismatch(got: np.ndarray, want: np.ndarray, floor_rel: float = 1e-6,
                    floor_abs: float = 1e-12) -> tuple[float, int, float, float]:
    """Largest relative difference over the columns of (N, k) arrays, each column scaled
    by its own peak |want| over the samples. A column that is structurally zero (planar
    mechanisms, unloaded directions) would be compared against round-off, so the scale
    has a floor: ``floor_rel`` times the group's largest peak (1e-6, so such a column is
    held to 1e-15 of the group's magnitude, a few machine epsilons) and a tiny absolute
    floor. Returns (rel, worst column, its absolute error, its peak)."""
    got = np.asarray(got, dtype=float).reshape(len(got), -1)
    want = np.asarray(want, dtype=float).reshape(len(want), -1)
    if want.size == 0:
        return 0.0, -1, 0.0, 0.0
    col = np.abs(want).max(axis=0)
    scale = np.maximum(col, max(floor_rel * col.max(), floor_abs))
    err = np.abs(got - want).max(axis=0)
    rel = err / scale
    w = int(rel.argmax())
    return float(rel[w]), w, float(err[w]), float(col[w])
