"""Reducers (strain-wave and cycloidal gearboxes): the compiled constants.

A reducer couples three links: ``input`` (wave generator / input shaft, with the motor's
rotor), ``output`` and ``housing``. Kinematically it is a gear pair with the housing as
carrier and a fixed signed ratio: (rotation of input rel. housing) = N (rotation of output
rel. housing), each rotation measured about its link's own axis direction (as a gear's
rotation relative to its carrier, docs/theory.md section 3), so it adds one row to the
mesh conditions ``C`` as a pair [j = output, k = input] with e_jk = N (the structure
matrix then shows the reducer's ratio as e_<name> = N, not as its inverse).

Statically it is a torque triple about the common axis, no mesh point and no force: with
the step-1 unknown ``tau`` (the torque on the output about its axis direction u_out) the
input gets ``-tau/N`` about u_in and the housing the reaction
``-tau (u_out - u_in/N)``; the three sum to zero and their power vanishes on every
admissible motion: ``tau (w_out - w_h).u_out - tau/N (w_in - w_h).u_in = 0``.

Admissible configuration (checked here, one line naming the key): the three links are
different links of the mechanism, and each tree path from the housing to the input and to
the output consists of joints coaxial with one common axis (the coaxial condition of a
gear axis in its carrier, with the housing as the carrier): both turn relative to the
housing through joints on that axis which the housing carries (or, for a link below the
housing, through the housing's own joint on that axis), and the input's and output's axes
are the same line.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .topology import Line3, lines_coincide, relative_axis, subtree_links


@dataclass(frozen=True)
class ReducerSet:
    """Every reducer's constants, arrays of length r."""

    names: tuple[str, ...]
    link_in: np.ndarray           # (r,) input link (wave generator / input shaft)
    link_out: np.ndarray          # (r,) output link
    housing: np.ndarray           # (r,) housing link
    kind: tuple[str, ...]         # "strain_wave" | "cycloidal" | "" (not given)
    ratio: np.ndarray             # (r,) signed N = rot(in rel housing) / rot(out rel housing)
    axis_in_in_housing: np.ndarray   # (r, 3) u_in, housing frame
    axis_out_in_housing: np.ndarray  # (r, 3) u_out, housing frame
    point_in_housing: np.ndarray     # (r, 3) a point of the common axis, housing frame
    rotation_in: np.ndarray          # (r, J) rotation of input rel. housing = joint angles @ row
    rotation_out: np.ndarray         # (r, J) the same for the output

    @classmethod
    def empty(cls) -> "ReducerSet":
        return cls((), np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros(0, dtype=int),
                   (), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)),
                   np.zeros((0, 0)), np.zeros((0, 0)))

    @property
    def count(self) -> int:
        return len(self.names)

    def torque_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """Per unit output torque: the input's torque about u_in (-1/N) and, as a vector
        factor, the housing's torque ``-(u_out - u_in/N)`` (r, 3), housing frame."""
        c_in = -1.0 / self.ratio
        return c_in, -(self.axis_out_in_housing + c_in[:, None] * self.axis_in_in_housing)


@dataclass(frozen=True)
class Edges:
    """Gear pairs then reducers, as the kinematic edges of the graph (what the structure
    matrix, the transmission lines and the circuits see): ``ratio`` is e = rot(k rel c) /
    rot(j rel c), for a reducer N with j = output, k = input, c = housing."""

    names: tuple[str, ...]
    link_j: np.ndarray
    link_k: np.ndarray
    carrier: np.ndarray
    ratio: np.ndarray

    @property
    def count(self) -> int:
        return len(self.names)


def edges(gs, rs: ReducerSet) -> Edges:
    return Edges(tuple(gs.names) + rs.names,
                 np.concatenate([gs.link_j, rs.link_out]).astype(int),
                 np.concatenate([gs.link_k, rs.link_in]).astype(int),
                 np.concatenate([gs.carrier, rs.housing]).astype(int),
                 np.concatenate([gs.ratio, rs.ratio]))


def _axis(ctx, path, parent, labels, joint_lines, housing: int, link: int, order, what: str):
    """Axis of ``link`` relative to ``housing`` and the ±1 joint-rate coefficients of its
    rotation relative to the housing (as a gear axis in its carrier)."""
    axis, coefs, off = relative_axis(parent, labels, joint_lines, housing, link)
    if off is not None:
        jname = ctx.joint_into(order[off + 1])
        raise ctx.fail(path, f"the {what} '{order[link]}' does not turn relative to the"
                       f" housing '{order[housing]}' about one axis: joint '{jname}' on"
                       " the path between them turns about another axis; the housing must"
                       f" carry the {what}'s joint (or be carried by it) on the reducer's"
                       " axis")
    return axis, coefs


def compile_reducers(ctx, order: list[str], parent: np.ndarray, labels: list[int],
                     joint_lines: list[Line3], T: np.ndarray, scale: float):
    """Check the reducers' configuration; return (ReducerSet, rows), rows[r] = (rel_out,
    rel_in) joint -> ±1 coefficients of each rotation relative to the housing (the
    reducer as an edge [j = output, k = input] of ratio N)."""
    spec = ctx.spec
    index = {name: i for i, name in enumerate(order)}
    names, rows, link_in, link_out, housing, kinds, ratios = [], [], [], [], [], [], []
    u_in, u_out, pts = [], [], []
    for rname, red in (getattr(spec, "reducers", None) or {}).items():
        base = ("reducers", rname)
        for key in ("input", "output", "housing"):
            if getattr(red, key) not in index:
                raise ctx.fail(base + (key,), f"'{getattr(red, key)}' is not a link; links are: "
                               + ", ".join(order))
        i, o, h = index[red.input], index[red.output], index[red.housing]
        if len({i, o, h}) < 3:
            key = "housing" if h in (i, o) else "output"
            raise ctx.fail(base + (key,), "a reducer joins three different links: input,"
                           " output and housing")
        axis_i, rel_i = _axis(ctx, base + ("input",), parent, labels, joint_lines, h, i, order,
                              "input")
        axis_o, rel_o = _axis(ctx, base + ("output",), parent, labels, joint_lines, h, o, order,
                              "output")
        if not lines_coincide(axis_i, axis_o, 1e-9 * scale):
            raise ctx.fail(base + ("output",), f"the output '{red.output}' does not turn about"
                           f" the input '{red.input}''s axis: a reducer's input and output are"
                           " coaxial (their joints' axes must be the same line)")
        Rh, oh = T[h][:3, :3], T[h][:3, 3]
        names.append(rname)
        rows.append((rel_o, rel_i))
        link_in.append(i)
        link_out.append(o)
        housing.append(h)
        kinds.append(red.kind or "")
        ratios.append(float(red.ratio))
        u_in.append(Rh.T @ axis_i.direction)
        u_out.append(Rh.T @ axis_o.direction)
        pts.append(Rh.T @ (axis_o.point - oh))
    r = len(names)
    J = len(joint_lines)
    rot = np.zeros((2, r, J))
    for x, (rel_o, rel_i) in enumerate(rows):
        for side, rel in ((0, rel_i), (1, rel_o)):
            for j, c in rel.items():
                rot[side, x, j] += c
    rs = ReducerSet(tuple(names), np.array(link_in, dtype=int), np.array(link_out, dtype=int),
                    np.array(housing, dtype=int), tuple(kinds), np.array(ratios, dtype=float),
                    np.array(u_in, dtype=float).reshape(r, 3),
                    np.array(u_out, dtype=float).reshape(r, 3),
                    np.array(pts, dtype=float).reshape(r, 3), rot[0], rot[1])
    return rs, rows


def step1_columns(parent: np.ndarray, joint_lines: list[Line3], rs: ReducerSet,
                  T: np.ndarray) -> np.ndarray:
    """(J, r) columns of the step-1 matrix: the moment about joint J's axis, per unit
    output torque, of the reducer's torques on the links of J's subtree (world frame at
    the reference pose; constant, since a non-zero entry needs J on a path from the
    housing to the input or output, hence coaxial with the reducer)."""
    J = len(joint_lines)
    out = np.zeros((J, rs.count))
    if not rs.count:
        return out
    c_in, c_h = rs.torque_coefficients()
    for r in range(rs.count):
        Rh = T[rs.housing[r]][:3, :3]
        torque = {int(rs.link_out[r]): Rh @ rs.axis_out_in_housing[r],
                  int(rs.link_in[r]): c_in[r] * (Rh @ rs.axis_in_in_housing[r]),
                  int(rs.housing[r]): Rh @ c_h[r]}
        for j in range(J):
            inside = subtree_links(parent, j + 1)
            v = sum((t for link, t in torque.items() if inside[link]), np.zeros(3))
            coef = float(np.dot(v, joint_lines[j].direction))
            out[j, r] = coef if abs(coef) > 1e-12 else 0.0
    return out


def torques_world(mech, motion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per unit output torque, the world torque vectors (N, r, 3) on output, input and
    housing (for step 2 and the outputs)."""
    rs = mech.reducers
    Rh = motion.rot[:, rs.housing]                          # (N, r, 3, 3)
    c_in, c_h = rs.torque_coefficients()
    on_out = np.einsum("nrij,rj->nri", Rh, rs.axis_out_in_housing)
    on_in = c_in[None, :, None] * np.einsum("nrij,rj->nri", Rh, rs.axis_in_in_housing)
    on_h = np.einsum("nrij,rj->nri", Rh, c_h)
    return on_out, on_in, on_h
