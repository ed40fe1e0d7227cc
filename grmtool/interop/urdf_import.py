"""Read a URDF into a commented grmtool mechanism file (docs/formats.md, "URDF and MJCF");
the file is parsed by :mod:`.urdf_read`.

- links: mass, centre of mass and inertia, moved from URDF's inertial frame into the link
  frame (com = inertial origin xyz, I = R I_inertial R^T); geometry is ignored (so are
  ``package://`` mesh URIs);
- revolute and continuous joints: ``origin``/``axis`` joints with URDF's numbers (the file
  is written with ``angle_unit: rad``); limits are not kept;
- fixed joints: the child is merged into its parent (mass properties by the parallel-axis
  theorem, later joints re-placed in the parent's frame);
- prismatic, floating and planar joints are refused, naming the joint;
- every moving joint gets a motor (a ``SimpleTransmission`` of reduction 1 is a direct
  drive); a ``<mimic>`` joint whose leader shares its parent link and a parallel axis
  becomes a spur pair (teeth from the multiplier); any other mimic or transmission
  (a reduction, a differential) becomes a placeholder gear pair whose ``TODO`` values
  the loader refuses, naming what to fill in.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..model.frames import axis_frame, homogeneous, inverse_transform, matrix_rpy
from .urdf_read import URDFError, _Joint, _read  # noqa: F401  (URDFError: the importer's error)


@dataclass
class _Body:
    """Mass properties about the link frame's origin collected from merged links."""
    mass: float = 0.0
    first: np.ndarray = field(default_factory=lambda: np.zeros(3))    # sum m c
    second: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))  # inertia about origin
    merged: list = field(default_factory=list)

    def add(self, m: float, com: np.ndarray, I_com: np.ndarray) -> None:
        self.mass += m
        self.first += m * com
        self.second += I_com + m * (np.dot(com, com) * np.eye(3) - np.outer(com, com))

    def about_com(self) -> tuple[float, np.ndarray, np.ndarray]:
        if self.mass <= 0:
            return 0.0, np.zeros(3), np.zeros((3, 3))
        c = self.first / self.mass
        I = self.second - self.mass * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
        return self.mass, c, 0.5 * (I + I.T)


def _num(x: float) -> str:
    x = float(x)
    if abs(x) < 1e-15:
        return "0"
    if x == int(x) and abs(x) < 1e6:
        return str(int(x))
    return repr(x)


_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*\Z")
_YAML_WORDS = {"y", "n", "yes", "no", "on", "off", "true", "false", "null", "todo"}


def _q(name: str) -> str:
    """A name as a YAML scalar: plain where that reads back as the same string, else
    double-quoted."""
    if _PLAIN.match(name) and name.lower() not in _YAML_WORDS:
        return name
    return json.dumps(name)


def _vec(v) -> str:
    return "[" + ", ".join(_num(x) for x in v) + "]"


_JOINTS_HEAD = "joints:    # parent -> child; origin in the parent's frame, axis in the child's"


def import_urdf(path, *, end_effector: str | None = None, direct_drive: bool = False,
                fixed: tuple[str, ...] | list[str] = ()) -> tuple[str, list[str]]:
    """The mechanism file text for a URDF, and short notes for the user. With
    ``direct_drive`` every transmission is read as a motor on its joint (the reduction is
    kept as a comment; motor torques are then joint torques). Joints named in ``fixed``
    (of any type, e.g. a gripper's prismatic fingers) are held at zero and merged."""
    path = Path(path)
    fixed = tuple(fixed)
    robot, inertial, joints, transmissions = _read(path, fixed)
    transmissions = [t for t in transmissions if not set(t[2]) <= set(fixed) or not t[2]]
    file = str(path)
    parent_joint: dict[str, str] = {}
    for j in joints:
        if j.child in parent_joint:
            raise URDFError(f"link '{j.child}' is the child of joints '{parent_joint[j.child]}'"
                            f" and '{j.name}': a URDF is a tree", file=file)
        parent_joint[j.child] = j.name
    children = {j.child for j in joints}
    roots = [name for name in inertial if name not in children]
    if len(roots) != 1:
        raise URDFError(f"expected one root link, found {len(roots)}: {', '.join(roots)}", file=file)
    base = roots[0]
    by_parent: dict[str, list[_Joint]] = {}
    for j in joints:
        if j.child not in inertial or j.parent not in inertial:
            raise URDFError(f"joint '{j.name}' names a link that is not defined", file=file)
        by_parent.setdefault(j.parent, []).append(j)
    # merge fixed joints: each URDF link -> (body, its frame in the body's frame)
    owner: dict[str, tuple[str, np.ndarray]] = {base: (base, np.eye(4))}
    bodies: dict[str, _Body] = {base: _Body()}
    moving: list[_Joint] = []
    stack = [base]
    while stack:
        link = stack.pop()
        body, T = owner[link]
        m, c, I = inertial[link]
        bodies[body].add(m, T[:3, :3] @ c + T[:3, 3], T[:3, :3] @ I @ T[:3, :3].T)
        if link != body:
            bodies[body].merged.append(link)
        for j in by_parent.get(link, []):
            if j.kind == "fixed":
                owner[j.child] = (body, T @ j.T)
            else:
                owner[j.child] = (j.child, np.eye(4))
                bodies[j.child] = _Body()
                moving.append(_Joint(j.name, j.kind, body, j.child, T @ j.T,
                                     j.axis / np.linalg.norm(j.axis), j.mimic))
            stack.append(j.child)
    lost = [x for x in inertial if x not in owner]
    if lost:
        raise URDFError(f"links not connected to the root '{base}': {', '.join(lost)}", file=file)
    if not moving:
        raise URDFError("the URDF has no revolute or continuous joint", file=file)
    fixed_names = {j.name: j for j in joints if j.kind == "fixed"}
    mov_children = {j.parent for j in moving}
    leaves = [j.child for j in moving if j.child not in mov_children]
    if end_effector is None:
        cand = [x for x in leaves if not any(j.child == x and j.mimic for j in moving)]
        if len(cand) != 1:
            raise URDFError(f"the joint tree has {len(cand)} ends ({', '.join(cand)}): choose the"
                            " end effector with --end-effector", file=file)
        end_effector = cand[0]
    else:
        if end_effector not in owner:
            raise URDFError(f"--end-effector '{end_effector}' is not a link of the URDF", file=file)
        end_effector = owner[end_effector][0]
    joint_by_child = {j.child: j for j in moving}
    # the end effector's x must be perpendicular to its joint axis: turn its frame if not
    notes = [f"held at zero and merged (--fix): {', '.join(fixed)}"] if fixed else []
    ee_joint = joint_by_child.get(end_effector)
    if ee_joint is None:
        raise URDFError(f"the end effector '{end_effector}' is not moved by any joint", file=file)
    if abs(ee_joint.axis[0]) > 1e-9:
        R = axis_frame(ee_joint.axis)
        E = homogeneous(R, np.zeros(3))
        Einv = inverse_transform(E)
        ee_joint.T = ee_joint.T @ E
        ee_joint.axis = np.array([0.0, 0.0, 1.0])
        b = bodies[end_effector]
        b.first, b.second = R.T @ b.first, R.T @ b.second @ R
        for j in moving:
            if j.parent == end_effector:
                j.T = Einv @ j.T
        notes.append(f"the frame of '{end_effector}' is turned so that its z is its joint axis")
    # transmissions
    reductions: dict[str, tuple[str, float, str]] = {}
    placeholders: list[str] = []
    actuator_name: dict[str, str] = {}
    direct_notes: dict[str, str] = {}
    for tname, ttype, tj, tacts, red in transmissions:
        simple = ttype.endswith("SimpleTransmission")
        if simple and len(tj) == 1 and len(red) <= 1:
            r = red[0] if red else 1.0
            if abs(abs(r) - 1.0) <= 1e-12 or direct_drive:
                actuator_name[tj[0]] = tacts[0] if tacts and tacts[0] else f"M_{tj[0]}"
                if abs(abs(r) - 1.0) > 1e-12:
                    direct_notes[tj[0]] = f"{tname}: reduction {r:g} not modelled (--direct-drive)"
            else:
                reductions[tj[0]] = (tname, r, tacts[0] if tacts else f"M_{tj[0]}")
        elif direct_drive:
            for x in tj:
                direct_notes[x] = f"{tname} ({ttype or 'no type'}) not modelled (--direct-drive)"
        else:
            placeholders.append(f"{tname} ({ttype or 'no type'}, joints {', '.join(tj)})")

    # ---- chain and roles
    chain = [end_effector]
    while chain[-1] != base:
        chain.append(joint_by_child[chain[-1]].parent)
    chain.reverse()
    primary = set(chain[1:])
    lines: list[str] = []
    w = lines.append
    w(f"# {robot}: imported by `grmtool import urdf` from {path.name}")
    w("# Joints keep URDF's frames: origin {xyz (m), rpy (rad)} places the child frame in the")
    w("# parent frame; the joint turns about axis (in the child frame). docs/formats.md, \"Joint")
    w("# frames\" and \"URDF and MJCF\", says what this means and what is not imported (geometry,")
    w("# limits, damping).")
    if fixed_names:
        w("# Fixed joints merged into their parent link: " + ", ".join(
            f"{n} ({j.child} into {owner[j.child][0]})" for n, j in fixed_names.items()) + ".")
    for note in notes:
        w(f"# Note: {note}.")
    w(f"name: {_q(robot)}")
    w(f"description: {json.dumps(f'{robot}, imported from {path.name}')}")
    w("angle_unit: rad")
    w("gravity: [0, 0, -9.81]")
    w(f"base: {_q(base)}")
    w(f"end_effector: {_q(end_effector)}        # the chain: {' -> '.join(chain)}")
    w("")
    w("links:     # mass (kg), centre of mass (m), inertia about it (kg m^2), in the link's frame")
    for name, b in bodies.items():
        m, c, I = b.about_com()
        merged = f"   # with {', '.join(b.merged)}" if b.merged else ""
        role = "" if name in primary or name == base else "   # secondary"
        w(f"  {_q(name)}: {{mass: {_num(m)}, com: {_vec(c)},")
        w(f"    inertia: {{xx: {_num(I[0, 0])}, yy: {_num(I[1, 1])}, zz: {_num(I[2, 2])},"
          f" xy: {_num(I[0, 1])}, xz: {_num(I[0, 2])}, yz: {_num(I[1, 2])}}}}}{merged}{role}")
    w("")
    w(_JOINTS_HEAD)
    for j in moving:
        rpy = matrix_rpy(j.T[:3, :3])
        w(f"  {_q(j.name)}: {{parent: {_q(j.parent)}, child: {_q(j.child)},   # {j.kind}")
        w(f"    origin: {{xyz: {_vec(j.T[:3, 3])}, rpy: {_vec(rpy)}}}, axis: {_vec(j.axis)}}}")
    # ---- gears from mimic joints and reductions
    gear_lines: list[str] = []
    extra_links: list[str] = []
    extra_joints: list[str] = []
    for j in moving:
        if not j.mimic:
            continue
        leader_name, mult, offset = j.mimic
        leader = next((x for x in moving if x.name == leader_name), None)
        placed = None
        if leader is not None and leader.parent == j.parent and abs(mult) > 0:
            a_l = leader.T[:3, :3] @ leader.axis
            a_m = j.T[:3, :3] @ j.axis
            d = j.T[:3, 3] - leader.T[:3, 3]
            sep = d - np.dot(d, a_l) * a_l
            D = float(np.linalg.norm(sep))
            if np.linalg.norm(np.cross(a_l, a_m)) < 1e-9 and D > 1e-9 and not (mult > 0 and abs(mult - 1) < 1e-9):
                frac = Fraction(abs(mult)).limit_denominator(200)
                zj, zk = frac.numerator, frac.denominator
                while zj < 12 or zk < 12:
                    zj, zk = 2 * zj, 2 * zk
                ratio = zj / zk                   # r_j / r_k
                # q_k = e q_j about k's axis; the gear axes' directions decide e's sign
                e_sign = np.sign(mult) * np.sign(np.dot(a_l, a_m))
                u = sep / D
                if e_sign < 0:          # external: between the axes
                    r_j = D * ratio / (1 + ratio)
                else:                   # internal: beyond the smaller gear
                    r_j = D * ratio / (ratio - 1) if ratio > 1 else -D * ratio / (1 - ratio)
                point = leader.T[:3, 3] + np.dot(d, a_l) * a_l + r_j * u
                placed = (zj, zk, point)
        if placed is not None:
            zj, zk, point = placed
            gear_lines.append(f"  {_q(j.name + '_mimic')}: {{links: [{_q(leader.child)}, {_q(j.child)}],"
                              f" teeth: [{zj}, {zk}], carrier: {_q(j.parent)},")
            gear_lines.append(f"    contact: {_vec(point)}}}   # from <mimic multiplier=\"{mult:g}\">"
                              + (f"; offset {offset:g} dropped (a turn of an axisymmetric link)" if offset else ""))
        else:
            lead = _q(leader.child) if leader is not None else '"TODO"'
            gear_lines.append(f"  {_q(j.name + '_mimic')}: {{links: [{lead}, {_q(j.child)}],"
                              " teeth: [TODO, TODO], carrier: TODO,")
            todo = (f"TODO: the gear pair that makes joint {j.name} follow {leader_name} x {mult:g};"
                    " the URDF does not place it (give links, teeth, carrier, contact)")
            gear_lines.append(f"    contact: {json.dumps(todo)}}}")
    for jname, (tname, r, act) in reductions.items():
        j = next(x for x in moving if x.name == jname)
        rotor, shaft = _q(f"{act}_rotor"), _q(f"{act}_shaft")
        extra_links.append(f"  {rotor}: {{mass: 0, inertia: {{axial: 0, transverse: 0}}}}"
                           f"   # TODO: the motor rotor of {tname}")
        extra_joints.append(f"  {shaft}: {{parent: {_q(j.parent)}, child: {rotor},"
                            f" origin: {json.dumps(f'TODO: where the motor of {tname} sits on {j.parent}')},"
                            " axis: [0, 0, 1]}")
        gear_lines.append(f"  {_q(tname)}: {{links: [{rotor}, {_q(j.child)}], teeth: [TODO, TODO],"
                          f" carrier: {_q(j.parent)},")
        todo = f"TODO: the mesh of the reduction {r:g} of {tname} (the URDF gives the ratio, not the gears)"
        gear_lines.append(f"    contact: {json.dumps(todo)}}}")
    if extra_links:     # motor rotors behind a reduction: after the links, the joints
        at = lines.index(_JOINTS_HEAD) - 1
        lines[at:at] = ["  # motor rotors behind a reduction: placeholders to fill in"] + extra_links
        w("  # motors behind a reduction: placeholders to fill in")
        lines.extend(extra_joints)
    if placeholders:
        w("")
        w("# Transmissions the import could not turn into gear pairs (fill in a gear train):")
        for p in placeholders:
            w(f"#   {p}")
        gear_lines.append(f"  TODO_transmissions: {json.dumps('TODO: gear pairs for ' + '; '.join(placeholders))}")
    if gear_lines:
        w("")
        w("gears:     # [actuator side, output side]; contact point in the carrier's frame")
        lines.extend(gear_lines)
    w("")
    w("actuators: # one motor per driven joint")
    for j in moving:
        if j.mimic:
            continue
        if j.name in reductions:
            tname, r, act = reductions[j.name]
            w(f"  {_q(act)}: {{joint: {_q(act + '_shaft')}}}   # through the reduction {r:g} of {tname}")
        else:
            note = f"   # {direct_notes[j.name]}" if j.name in direct_notes else ""
            w(f"  {_q(actuator_name.get(j.name, 'M_' + j.name))}: {{joint: {_q(j.name)}}}{note}")
    return "\n".join(lines) + "\n", notes
