"""What `grmtool graph` shows, as plain data (a JSON-ready dict). No rendering here."""
from __future__ import annotations

import numpy as np

from ..model.mechanism import Mechanism



def _in_file_frame(mech, link: int, point) -> np.ndarray:
    """A point of ``link``'s internal frame in the frame the file gives it in (they differ
    for joints placed by origin/axis)."""
    E = getattr(mech, "frame_in_file", None)
    if E is None:
        return np.asarray(point)
    return E[link][:3, :3] @ np.asarray(point) + E[link][:3, 3]

def graph_data(mech: Mechanism) -> dict:
    """The mechanism's structure: links, joints, gear pairs, structure matrix, lines,
    solve order. Angles in degrees, lengths in m."""
    topo = mech.topology
    names = mech.link_names
    n = mech.n_primary
    gs = mech.gears
    links = {}
    for i, name in enumerate(names):
        cp = topo.canonical_parent[i]
        links[name] = {
            "role": topo.role[i],
            "index": i,
            "carrier": names[cp] if (cp >= 0 and i > n) else None,
            "parent": names[mech.parent[i]] if i > 0 else None,
            "joint": mech.joint_names[i - 1] if i > 0 else None,
            "axis_label": topo.axis_label[i - 1] if i > 0 else None,
            "mass": float(mech.mass[i]),
        }
    actuated = {mech.joint_names[j]: a for a, j in zip(mech.actuator_names, mech.actuator_joint)}
    joints = {}
    for j, name in enumerate(mech.joint_names):
        child = j + 1
        cp = topo.canonical_parent[child]
        joints[name] = {
            "kind": "primary" if j < n else "secondary",
            "parent": names[mech.parent[child]], "child": names[child],
            "canonical_parent": names[cp],
            "axis_label": topo.axis_label[j],
            "actuator": actuated.get(name),
        }
    pairs = {}
    for u, name in enumerate(gs.names):
        pairs[name] = {
            "links": [names[gs.link_j[u]], names[gs.link_k[u]]],
            "carrier": names[gs.carrier[u]],
            "kind": gs.kind[u],
            "teeth": [int(x) for x in gs.teeth[u]],
            "ratio": float(gs.ratio[u]),
            "radii": [float(gs.radius_j[u]), float(gs.radius_k[u])],
            "cone_angles": [float(np.rad2deg(gs.cone_j[u])), float(np.rad2deg(gs.cone_k[u]))],
            "pressure_angle": float(np.rad2deg(np.arctan(gs.tan_pressure[u]))),
            "contact": [float(x) for x in _in_file_frame(mech, gs.carrier[u], gs.contact_in_carrier[u])],
            "contact_typed": [float(x) for x in _in_file_frame(mech, gs.carrier[u], gs.contact_typed[u])],
            "contact_moved": float(np.linalg.norm(gs.contact_in_carrier[u] - gs.contact_typed[u])),
            "fundamental_circuit": list(topo.circuits[u]),
        }
    rs = mech.reducers
    reducers = {name: {"input": names[rs.link_in[r]], "output": names[rs.link_out[r]],
                       "housing": names[rs.housing[r]], "kind": rs.kind[r] or None,
                       "ratio": float(rs.ratio[r]),
                       "fundamental_circuit": list(topo.circuits[gs.count + r])}
                for r, name in enumerate(rs.names)}
    lines = [{"actuator": l.actuator, "links": list(l.links), "gear_pairs": list(l.gear_pairs),
              "level": l.level, "drives": list(l.drives)} for l in topo.lines]
    return {
        "name": mech.name,
        "description": mech.description,
        "units": {"mass": "kg", "radii": "m", "contact": "m", "contact_moved": "m",
                  "cone_angles": "deg", "pressure_angle": "deg"},
        "links": links,
        "joints": joints,
        "gear_pairs": pairs,
        **({"reducers": reducers} if reducers else {}),
        "chain": list(names[: n + 1]),
        "primary_joints": list(mech.primary_joint_names),
        "actuators": list(mech.actuator_names),
        "actuated_joints": [mech.joint_names[j] for j in mech.actuator_joint],
        "structure_matrix": [[float(x) for x in row] for row in mech.A],
        "structure_symbolic": [list(r) for r in topo.structure_symbolic],
        "secondary_map": {mech.joint_names[n + r]: [float(x) for x in mech.B[r]]
                          for r in range(mech.B.shape[0])},
        "transmission_lines": lines,
        "pseudo_triangular": topo.pseudo_triangular,
        "solve_order": topo.solve_order_text(),
        "solve_blocks": [[list(b) for b in g] for g in topo.solve_groups],
        "warnings": list(mech.warnings),
    }
