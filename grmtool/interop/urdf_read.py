"""Read a URDF file into what the importer needs (:mod:`.urdf_import`): each link's mass
properties in the link frame (com = inertial origin xyz, I = R I_inertial R^T), the
joints (kind, parent, child, origin, axis, mimic), the transmissions; one-line errors
(:class:`URDFError`) naming the file and the element.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GrmError
from ..model.frames import homogeneous, rpy_matrix


class URDFError(GrmError):
    """The URDF cannot be imported as a geared robotic mechanism."""




@dataclass
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    T: np.ndarray            # origin (4x4) in the parent link's frame
    axis: np.ndarray
    mimic: tuple[str, float, float] | None = None


def _floats(text: str | None, n: int, default: float, where: str) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    try:
        vals = [float(x) for x in text.split()]
    except ValueError:
        raise URDFError(f"{where}: expected {n} numbers, got {text!r}") from None
    if len(vals) != n or not np.all(np.isfinite(vals)):
        raise URDFError(f"{where}: expected {n} finite numbers, got {text!r}")
    return np.array(vals)


def _origin(elem, where: str) -> np.ndarray:
    o = elem.find("origin") if elem is not None else None
    if o is None:
        return np.eye(4)
    return homogeneous(rpy_matrix(_floats(o.get("rpy"), 3, 0.0, where + " origin rpy")),
                       _floats(o.get("xyz"), 3, 0.0, where + " origin xyz"))



def _read(path: Path, fixed: tuple[str, ...] = ()):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise URDFError(f"not a readable URDF (XML): {exc}", file=str(path)) from None
    except OSError as exc:
        raise URDFError(f"cannot read: {exc.strerror or exc}", file=str(path)) from None
    if root.tag != "robot":
        raise URDFError(f"the root element is <{root.tag}>, not <robot>", file=str(path))
    inertial = {}
    for link in root.findall("link"):
        name = link.get("name")
        inr = link.find("inertial")
        m, c, I = 0.0, np.zeros(3), np.zeros((3, 3))
        if inr is not None:
            where = f"link '{name}' inertial"
            mass = inr.find("mass")
            m = float(_floats(mass.get("value") if mass is not None else "0", 1, 0.0, where + " mass")[0])
            T = _origin(inr, where)
            ie = inr.find("inertia")
            g = lambda k: float(_floats(ie.get(k) if ie is not None else None, 1, 0.0, f"{where} {k}")[0])
            Ii = np.array([[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")],
                           [g("ixz"), g("iyz"), g("izz")]])
            c, I = T[:3, 3], T[:3, :3] @ Ii @ T[:3, :3].T
        inertial[name] = (m, c, I)
    joints = []
    names = {j.get("name") for j in root.findall("joint")}
    for name in fixed:
        if name not in names:
            raise URDFError(f"--fix '{name}' is not a joint of the URDF", file=str(path))
    for j in root.findall("joint"):
        name, kind = j.get("name"), j.get("type")
        if name in fixed:
            kind = "fixed"              # held at zero: its child sits at the joint's origin
        if kind not in ("revolute", "continuous", "fixed"):
            raise URDFError(f"joint '{name}' is {kind}: grmtool models revolute joints only"
                            " (revolute, continuous; fixed joints are merged): hold it at zero"
                            f" with --fix {name}, or remove it", file=str(path))
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            raise URDFError(f"joint '{name}' needs <parent link> and <child link>", file=str(path))
        ax = j.find("axis")          # URDF's default axis is [1, 0, 0]
        axis = (_floats(ax.get("xyz"), 3, 0.0, f"joint '{name}' axis") if ax is not None
                else np.array([1.0, 0.0, 0.0]))
        if kind != "fixed" and np.linalg.norm(axis) < 1e-12:
            raise URDFError(f"joint '{name}' has a zero axis", file=str(path))
        mimic = None
        me = j.find("mimic")
        if me is not None:
            mimic = (me.get("joint"), float(me.get("multiplier", 1.0)), float(me.get("offset", 0.0)))
        joints.append(_Joint(name, kind, p.get("link"), c.get("link"), _origin(j, f"joint '{name}'"),
                             axis, mimic))
    transmissions = []
    for t in root.findall("transmission"):
        ttype = (t.findtext("type") or t.get("type") or "").strip()
        tj = [x.get("name") for x in t.findall("joint")]
        red = [x.findtext("mechanicalReduction") for x in t.findall("actuator")]
        red = [float(r) for r in red if r is not None and r.strip()]
        actuators = [x.get("name") for x in t.findall("actuator")]
        transmissions.append((t.get("name"), ttype, tj, actuators, red))
    return root.get("name") or path.stem, inertial, joints, transmissions
