"""The only spec -> arrays step: validate the loader rules and build the immutable
:class:`~grmtool.model.mechanism.Mechanism` once.

Every rule failure raises :class:`~grmtool.errors.MechanismError` naming the file, the
key path and its YAML line, and saying what would be valid. ``compile_mechanism`` is the
sequence of named steps; each lives in its own module of this folder:

- :mod:`.plausibility` numbers too large, unit slips (reach, gear size, angles), inertias;
- :mod:`.link_tree` the joint tree, the chain of primary links and the secondary links;
- :mod:`.link_frames` the link frames' kinematic constants (D-H or origin/axis, radians);
- :mod:`.mass_properties` masses, centres of mass, inertias in the internal frames;
- :mod:`.actuators` one actuator per primary joint; the structure matrix B, G, A;
- :mod:`.gear_set` the gear pairs compiled into a GearSet;
- :mod:`.transmission` the step-1 matrix, the solve order and the canonical graph.
"""
from __future__ import annotations

import numpy as np

from ..errors import MechanismError
from ..schema import LineMap, MechanismSpec
from .actuators import actuator_joints, structure_matrix
from .context import CompileContext
from .gear_set import gear_set
from .link_frames import dh_frames, general_frames, reference_joint_lines, reference_pose
from .link_tree import order_links
from .mass_properties import mass_properties
from .mechanism import Mechanism
from .friction import build_friction
from .plausibility import angle_hint, check_magnitudes, check_reach
from .reducers import compile_reducers, edges as reducer_edges
from .sizing_part import compiled_parts
from .topology import axis_labels
from .transmission import step1_plan, topology


def compile_mechanism(spec: MechanismSpec, lines: LineMap | None = None,
                      file: str | None = None) -> Mechanism:
    """Check the loader rules and compile a validated spec into a :class:`Mechanism`."""
    try:
        return _compile(spec, lines, file)
    except MechanismError as exc:
        # a geometric or structural rule broken by an angle in the other unit: say so
        hint = (angle_hint(CompileContext(spec, lines, file))
                if (exc.key or "").startswith(("gears", "actuators")) else "")
        if not hint:
            raise
        raise MechanismError(f"{exc.message}; {hint}", file=exc.file, key=exc.key,
                             line=exc.line) from None


def _compile(spec: MechanismSpec, lines: LineMap | None, file: str | None) -> Mechanism:
    ctx = CompileContext(spec, lines, file)
    check_magnitudes(ctx)
    order, n, joint_of, parent_of = order_links(ctx)
    index = {name: i for i, name in enumerate(order)}
    L = len(order)
    parent = np.array([-1] + [index[parent_of[x]] for x in order[1:]], dtype=int)
    joint_names = tuple(joint_of[x] for x in order[1:])
    if any(j.urdf_form for j in spec.joints.values()):
        consts, to_internal, bearing_shift = general_frames(ctx, order, n, joint_of, parent_of)
    else:
        consts, to_internal, bearing_shift = dh_frames(ctx, order, n, joint_of), None, 0.0
    theta_offset, rx, p_child, fixed_rot, fixed_origin = consts
    mass, com, inertia = mass_properties(ctx, order, n, to_internal)
    gravity = np.array(spec.gravity, dtype=float)
    if to_internal is not None:
        gravity = to_internal[0][:3, :3].T @ gravity
    T = reference_pose(parent, n, theta_offset, rx, p_child, fixed_rot, fixed_origin)
    check_reach(ctx, T, order, joint_of)
    scale = max(1.0, float(np.abs(T[:, :3, 3]).max()))
    jlines = reference_joint_lines(T, parent, n)
    labels = axis_labels(jlines, list(parent[1:]), list(range(1, L)), 1e-9 * scale)

    act_names = tuple(spec.actuators)
    act_joint = actuator_joints(ctx, joint_names, n)

    big_gears: list[str] = []
    gs, rows, mesh_points, mesh_frames = gear_set(ctx, order, parent, labels, jlines, T, scale,
                                                  joint_of, big_gears, to_internal)
    rs, reducer_rows = compile_reducers(ctx, order, parent, labels, jlines, T, scale)  # reducers
    edges, rows_all = reducer_edges(gs, rs), rows + reducer_rows   # gear pairs, then reducers
    B, G, A, warnings = structure_matrix(ctx, n, order, joint_names, edges, rows_all, act_joint,
                                         act_names)
    warnings += big_gears + _notes(ctx, gs)
    K, blocks, lines_, groups, step1_warnings = step1_plan(
        ctx, n, order, parent, jlines, gs, mesh_points, mesh_frames, act_joint, act_names, A,
        joint_names, scale, reducers=rs, edges=edges, T=T)
    warnings += step1_warnings
    topo = topology(n, parent, labels, edges, rows_all, act_joint, A, joint_names, lines_,
                    groups)
    load = spec.load
    bearing = np.array([(spec.joints[j].bearing.offset if spec.joints[j].bearing else 0.0)
                        for j in joint_names]) + bearing_shift
    mech = Mechanism(
        name=spec.name, description=spec.description, source=file,
        gravity=gravity, link_names=tuple(order),
        joint_names=joint_names, n_primary=n, parent=parent, theta_offset=theta_offset,
        rot_x_alpha=rx, p_in_child=p_child, fixed_rot=fixed_rot, fixed_origin=fixed_origin,
        mass=mass, com_in_link=com, inertia_in_link=inertia, bearing_offset=bearing,
        actuator_names=act_names, actuator_joint=act_joint, gears=gs, B=B, G=G, A=A,
        step1_matrix=K, step1_blocks=blocks,
        load_force=np.array(load.force if load else [0.0] * 3, dtype=float),
        load_moment=np.array(load.moment if load else [0.0] * 3, dtype=float),
        load_point=np.array(load.point if load else [0.0] * 3, dtype=float),
        topology=topo, warnings=tuple(warnings), frame_in_file=to_internal,
        reducers=rs, **compiled_parts(spec, lines, file),
        friction=build_friction(spec, joint_names, act_names, gs, ctx.fail))   # friction hook
    _freeze(mech)
    return mech


def _notes(ctx: CompileContext, gs) -> list[str]:
    """Warnings on a mechanism that compiles: an angle that looks in the wrong unit, a
    pitch radius below 1 mm."""
    out = []
    slip = angle_hint(ctx)
    if slip:
        out.append(slip.replace("likely cause: ", "an angle may be in the wrong unit: ", 1))
    for u in range(gs.count):
        r = min(gs.radius_j[u], gs.radius_k[u])
        if r < 1e-3:
            out.append(f"gear pair {gs.names[u]} has a pitch radius of {r * 1e3:.3g} mm")
    return out


def _freeze(obj) -> None:
    """Make every numpy array reachable from the model read-only."""
    from dataclasses import fields, is_dataclass
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
        elif is_dataclass(v):
            _freeze(v)
        elif isinstance(v, tuple):
            for item in v:
                if is_dataclass(item):
                    _freeze(item)
                elif isinstance(item, np.ndarray):
                    item.setflags(write=False)
