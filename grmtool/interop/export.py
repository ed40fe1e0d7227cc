"""Write a compiled mechanism's spanning tree as URDF or MJCF (docs/formats.md, "URDF and
MJCF").

Frames: the URDF/MJCF frame of a primary link i is its joint frame (origin o_{i-1} on the
joint axis, z along it, x = x_i), that of the base is frame 0, that of a secondary link j
its frame j turning with it; every joint is a revolute joint about its frame's z. This is
the frame set of :func:`grmtool.interop.convert.dh_to_origin_axis`. Mass properties are
exact (payload merged into the end effector). Gear couplings: the secondary joint angles
q = B theta become URDF ``<mimic>`` where a joint follows one primary joint, MJCF
``<equality><joint polycoef>`` likewise and a fixed-tendon equality where it follows
several (a differential). Loads, gear teeth and contact points are not written.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from ..model.frames import homogeneous, matrix_rpy, rot_z
from ..model.mechanism import Mechanism

def _num(v) -> str:
    """Shortest exact decimal of each number; round-off below 1e-15 is written as 0."""
    return " ".join(repr(float(x)) if abs(x) >= 1e-15 else "0" for x in np.atleast_1d(v))


def link_frames_in_joint(mech: Mechanism) -> np.ndarray:
    """C_i (L, 4, 4): the internal frame of each link in its exported frame (identity for
    the base and for secondary links at zero spin)."""
    L = mech.n_links
    C = np.tile(np.eye(4), (L, 1, 1))
    for i in range(1, mech.n_primary + 1):
        R = mech.rot_x_alpha[i]
        C[i] = homogeneous(R, R @ mech.p_in_child[i])
    return C


def joint_placements(mech: Mechanism) -> np.ndarray:
    """(L, 4, 4): each link's exported frame at zero joint angle in its parent's exported
    frame (entry 0 unused)."""
    C = link_frames_in_joint(mech)
    L = mech.n_links
    out = np.tile(np.eye(4), (L, 1, 1))
    for i in range(1, L):
        p = mech.parent[i]
        if i <= mech.n_primary:
            out[i] = C[p] @ homogeneous(rot_z(mech.theta_offset[i]), np.zeros(3))
        else:
            out[i] = C[p] @ homogeneous(mech.fixed_rot[i], mech.fixed_origin[i])
    return out


def exported_mass_properties(mech: Mechanism):
    """(mass (L,), com (L, 3), inertia about the com (L, 3, 3)) in the exported frames."""
    C = link_frames_in_joint(mech)
    com = np.einsum("lij,lj->li", C[:, :3, :3], mech.com_in_link) + C[:, :3, 3]
    inertia = np.einsum("lij,ljk,lmk->lim", C[:, :3, :3], mech.inertia_in_link, C[:, :3, :3])
    return np.array(mech.mass), com, 0.5 * (inertia + np.swapaxes(inertia, 1, 2))


def couplings(mech: Mechanism) -> list[tuple[int, list[tuple[int, float]]]]:
    """Per secondary joint s (index into joint_names): the primary joints it follows,
    [(primary joint index, coefficient)], from q_s = B theta."""
    out = []
    n = mech.n_primary
    for s in range(n, len(mech.joint_names)):
        row = mech.G[s]
        scale = max(float(np.abs(row).max()), 1e-300)
        out.append((s, [(k, float(row[k])) for k in range(n) if abs(row[k]) > 1e-14 * scale]))
    return out


def _describe(mech: Mechanism, terms) -> str:
    return " + ".join(f"{c:.6g} {mech.joint_names[k]}" for k, c in terms) or "0"


def _indent(elem: ET.Element) -> str:
    ET.indent(elem, space="  ")
    return ET.tostring(elem, encoding="unicode") + "\n"


def to_urdf(mech: Mechanism) -> str:
    """URDF text of the spanning tree."""
    robot = ET.Element("robot", name=mech.name)
    robot.append(ET.Comment(f" written by grmtool export from {mech.source or mech.name};"
                            f" gravity (frame of '{mech.link_names[0]}'): {_num(mech.gravity)} "))
    mass, com, inertia = exported_mass_properties(mech)
    for i, name in enumerate(mech.link_names):
        link = ET.SubElement(robot, "link", name=name)
        inr = ET.SubElement(link, "inertial")
        ET.SubElement(inr, "origin", xyz=_num(com[i]), rpy="0 0 0")
        ET.SubElement(inr, "mass", value=_num(mass[i]))
        I = inertia[i]
        ET.SubElement(inr, "inertia", ixx=_num(I[0, 0]), ixy=_num(I[0, 1]), ixz=_num(I[0, 2]),
                      iyy=_num(I[1, 1]), iyz=_num(I[1, 2]), izz=_num(I[2, 2]))
    X = joint_placements(mech)
    follows = dict(couplings(mech))
    for i in range(1, mech.n_links):
        jname = mech.joint_names[i - 1]
        joint = ET.SubElement(robot, "joint", name=jname, type="continuous")
        ET.SubElement(joint, "parent", link=mech.link_names[mech.parent[i]])
        ET.SubElement(joint, "child", link=mech.link_names[i])
        ET.SubElement(joint, "origin", xyz=_num(X[i][:3, 3]), rpy=_num(matrix_rpy(X[i][:3, :3])))
        ET.SubElement(joint, "axis", xyz="0 0 1")
        if i > mech.n_primary:
            terms = follows[i - 1]
            if len(terms) == 1:
                k, c = terms[0]
                ET.SubElement(joint, "mimic", joint=mech.joint_names[k], multiplier=_num(c),
                              offset="0")
            else:
                joint.append(ET.Comment(
                    f" gear coupling {jname} = {_describe(mech, terms)}: URDF's mimic follows"
                    " one joint, so this coupling is not written "))
    return '<?xml version="1.0"?>\n' + _indent(robot)


def _quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method: the largest
    of the four squared components first, so no division by a small number)."""
    t = np.trace(R)
    k = int(np.argmax([t, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        w = 0.5 * np.sqrt(1.0 + t)
        q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)]
    elif k == 1:
        x = 0.5 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / (4 * x), x, (R[0, 1] + R[1, 0]) / (4 * x), (R[0, 2] + R[2, 0]) / (4 * x)]
    elif k == 2:
        y = 0.5 * np.sqrt(1.0 - R[0, 0] + R[1, 1] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / (4 * y), (R[0, 1] + R[1, 0]) / (4 * y), y, (R[1, 2] + R[2, 1]) / (4 * y)]
    else:
        z = 0.5 * np.sqrt(1.0 - R[0, 0] - R[1, 1] + R[2, 2])
        q = [(R[1, 0] - R[0, 1]) / (4 * z), (R[0, 2] + R[2, 0]) / (4 * z), (R[1, 2] + R[2, 1]) / (4 * z), z]
    q = np.array(q)
    return q / np.linalg.norm(q)


def to_mjcf(mech: Mechanism) -> str:
    """MJCF text of the spanning tree (MuJoCo)."""
    root = ET.Element("mujoco", model=mech.name)
    root.append(ET.Comment(f" written by grmtool export from {mech.source or mech.name} "))
    mass, com, inertia = exported_mass_properties(mech)
    light = massless_bodies(mech)
    bounds = {"boundmass": "0", "boundinertia": "0"}
    if light:       # MuJoCo refuses moving bodies without mass or inertia
        bounds = {"boundmass": repr(MJCF_MIN_MASS), "boundinertia": repr(MJCF_MIN_INERTIA)}
        root.append(ET.Comment(f" massless in the mechanism, given {MJCF_MIN_MASS:g} kg and"
                               f" {MJCF_MIN_INERTIA:g} kg m^2 (MuJoCo needs mass on moving"
                               f" bodies): {', '.join(light)} "))
    ET.SubElement(root, "compiler", angle="radian", autolimits="true", balanceinertia="false",
                  **bounds)
    ET.SubElement(root, "option", gravity=_num(mech.gravity))
    world = ET.SubElement(root, "worldbody")
    X = joint_placements(mech)
    bodies = {0: world}
    for i in range(1, mech.n_links):
        body = ET.SubElement(bodies[mech.parent[i]], "body", name=mech.link_names[i],
                             pos=_num(X[i][:3, 3]), quat=_num(_quat(X[i][:3, :3])))
        I = inertia[i]
        ET.SubElement(body, "inertial", pos=_num(com[i]), mass=_num(mass[i]),
                      fullinertia=_num([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]))
        ET.SubElement(body, "joint", name=mech.joint_names[i - 1], type="hinge", axis="0 0 1",
                      pos="0 0 0")
        bodies[i] = body
    tendons, equalities = [], []
    for s, terms in couplings(mech):
        jname = mech.joint_names[s]
        if len(terms) == 1:
            k, c = terms[0]
            equalities.append(ET.Element("joint", name=f"couple_{jname}", joint1=jname,
                                         joint2=mech.joint_names[k],
                                         polycoef=_num([0.0, c, 0.0, 0.0, 0.0])))
        else:               # q_s - sum c_k q_k = 0 through a fixed tendon
            t = ET.Element("fixed", name=f"couple_{jname}")
            ET.SubElement(t, "joint", joint=jname, coef="1")
            for k, c in terms:
                ET.SubElement(t, "joint", joint=mech.joint_names[k], coef=_num(-c))
            tendons.append(t)
            equalities.append(ET.Element("tendon", name=f"couple_{jname}", tendon1=f"couple_{jname}",
                                         polycoef="0 0 0 0 0"))
    if tendons:
        ET.SubElement(root, "tendon").extend(tendons)
    if equalities:
        ET.SubElement(root, "equality").extend(equalities)
    return _indent(root)


MJCF_MIN_MASS = 1e-9       # kg, MuJoCo's compiler bound for massless moving bodies
MJCF_MIN_INERTIA = 1e-15   # kg m^2


def massless_bodies(mech: Mechanism) -> list[str]:
    """Moving links without mass or with a zero principal moment of inertia (MuJoCo refuses
    them; the MJCF gives them MJCF_MIN_MASS and MJCF_MIN_INERTIA)."""
    _, _, inertia = exported_mass_properties(mech)
    return [mech.link_names[i] for i in range(1, mech.n_links)
            if mech.mass[i] <= 0 or np.linalg.eigvalsh(inertia[i]).min() <= 0]


def export_text(mech: Mechanism, fmt: str) -> str:
    if fmt == "urdf":
        return to_urdf(mech)
    if fmt == "mjcf":
        return to_mjcf(mech)
    raise ValueError(f"unknown format {fmt!r}: urdf or mjcf")
