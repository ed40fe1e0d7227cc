"""Rewrite a mechanism's D-H joints as URDF-style ``origin``/``axis`` joints.

The rewritten file describes the same mechanism: with URDF's meaning the frame of a
primary link i becomes its joint frame (origin o_{i-1} on the joint axis, z along it,
x = x_i), which is the D-H frame i moved back by E_i = Tz(d) Tx(a) Rx(alpha); so every
quantity given in a primary link's frame (centre of mass, inertia, contact points of the
pairs it carries, the placement of its secondary joints, the payload and load of the end
effector) is re-expressed through E_i. Secondary link frames do not change. Works on the
raw YAML mapping (comments are not kept).
"""
from __future__ import annotations

import copy

import numpy as np

from ..model.frames import dh_transform, homogeneous, matrix_rpy, rot_z, rpy_matrix


def _chain(raw: dict) -> list[str]:
    by_child = {j["child"]: j for j in raw["joints"].values()}
    chain = [raw["end_effector"]]
    while chain[-1] != raw["base"]:
        chain.append(by_child[chain[-1]]["parent"])
    return chain[::-1]


def _inertia_matrix(spec: dict | None) -> np.ndarray:
    spec = spec or {}
    if "axial" in spec:
        i, j = float(spec["transverse"]), float(spec["axial"])
        return np.diag([i, i, j])
    g = lambda k: float(spec.get(k, 0.0))
    return np.array([[g("xx"), g("xy"), g("xz")], [g("xy"), g("yy"), g("yz")],
                     [g("xz"), g("yz"), g("zz")]])


def _tensor(I: np.ndarray) -> dict:
    return {"xx": float(I[0, 0]), "yy": float(I[1, 1]), "zz": float(I[2, 2]),
            "xy": float(I[0, 1]), "xz": float(I[0, 2]), "yz": float(I[1, 2])}


def _point(E: np.ndarray, p) -> list[float]:
    return [float(v) for v in E[:3, :3] @ np.asarray(p, dtype=float) + E[:3, 3]]


def _vector(E: np.ndarray, v) -> list[float]:
    return [float(x) for x in E[:3, :3] @ np.asarray(v, dtype=float)]


def _origin(T: np.ndarray, to_file: float) -> dict:
    return {"xyz": [float(v) for v in T[:3, 3]],
            "rpy": [float(v) / to_file for v in matrix_rpy(T[:3, :3])]}


def dh_to_origin_axis(raw: dict, joints=None) -> dict:
    """A copy of the raw mechanism mapping with every ``dh`` joint (or those named in
    ``joints``) written as ``origin``/``axis``, and link-frame quantities moved to the new
    link frames. A ``dh`` joint left as it is must not hang on a link whose frame moves
    (ValueError)."""
    selected = set(raw["joints"]) if joints is None else set(joints)
    out = copy.deepcopy(raw)
    to_rad = 1.0 if raw.get("angle_unit", "deg") == "rad" else np.pi / 180.0
    chain = _chain(raw)
    primary = set(chain[1:])
    joint_of = {j["child"]: name for name, j in raw["joints"].items()}
    # E[link]: D-H frame of the link in its new (joint) frame
    E: dict[str, np.ndarray] = {}
    for link in raw["links"]:
        E[link] = np.eye(4)
        if link in primary and joint_of[link] in selected:
            if "axis" not in raw["joints"][joint_of[link]]:
                dh = raw["joints"][joint_of[link]].get("dh") or {}
                E[link] = dh_transform(float(dh.get("a", 0.0)), float(dh.get("alpha", 0.0)) * to_rad,
                                       float(dh.get("d", 0.0)), 0.0)
    for name, joint in raw["joints"].items():
        new = out["joints"][name]
        Ep = E[joint["parent"]]
        if "axis" in joint:
            o = joint.get("origin") or {}
            T = homogeneous(rpy_matrix(np.array(o.get("rpy", [0, 0, 0]), dtype=float) * to_rad),
                            o.get("xyz", [0.0, 0.0, 0.0]))
            new["origin"] = _origin(Ep @ T, to_rad)
            continue
        if name not in selected:
            if not np.array_equal(Ep, np.eye(4)):
                raise ValueError(f"joint '{name}' stays dh but its parent's frame moves:"
                                 " convert it too")
            continue
        dh = joint.get("dh") or {}
        a, d = float(dh.get("a", 0.0)), float(dh.get("d", 0.0))
        alpha, theta = float(dh.get("alpha", 0.0)) * to_rad, float(dh.get("theta", 0.0)) * to_rad
        if joint["child"] in primary:
            T = Ep @ homogeneous(rot_z(theta), np.zeros(3))
        else:
            T = Ep @ dh_transform(a, alpha, d, theta)
        new.pop("dh", None)
        rebuilt = {"parent": new.pop("parent"), "child": new.pop("child"),
                   "origin": _origin(T, to_rad), "axis": [0.0, 0.0, 1.0]}
        rebuilt.update(new)
        out["joints"][name] = rebuilt
    for link, spec in raw["links"].items():
        if link not in primary or np.allclose(E[link], np.eye(4), atol=0.0):
            continue
        spec = spec or {}
        new = dict(out["links"][link] or {})
        new["com"] = _point(E[link], spec.get("com", [0.0, 0.0, 0.0]))
        R = E[link][:3, :3]
        new["inertia"] = _tensor(R @ _inertia_matrix(spec.get("inertia")) @ R.T)
        out["links"][link] = new
    for gname, gear in (raw.get("gears") or {}).items():
        out["gears"][gname]["contact"] = _point(E[gear["carrier"]], gear["contact"])
    Ee = E[raw["end_effector"]]
    if raw.get("payload"):
        p = raw["payload"]
        out["payload"]["com"] = _point(Ee, p.get("com", [0.0, 0.0, 0.0]))
        R = Ee[:3, :3]
        out["payload"]["inertia"] = _tensor(R @ _inertia_matrix(p.get("inertia")) @ R.T)
    if raw.get("load"):
        ld = raw["load"]
        new = out["load"]
        for key in ("force", "moment"):
            if key in ld:
                new[key] = _vector(Ee, ld[key])
        new["point"] = _point(Ee, ld.get("point", [0.0, 0.0, 0.0]))
    return out


def end_effector_rotation(raw: dict) -> np.ndarray:
    """Rotation taking end-effector-frame vectors of ``raw`` to those of its
    :func:`dh_to_origin_axis` rewrite (for load columns of a trajectory)."""
    to_rad = 1.0 if raw.get("angle_unit", "deg") == "rad" else np.pi / 180.0
    joint = next(j for j in raw["joints"].values() if j["child"] == raw["end_effector"])
    if "axis" in joint:
        return np.eye(3)
    dh = joint.get("dh") or {}
    return dh_transform(0.0, float(dh.get("alpha", 0.0)) * to_rad, 0.0, 0.0)[:3, :3]
