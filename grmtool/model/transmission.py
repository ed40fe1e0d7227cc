"""How torque is transmitted, compiled once: the step-1 matrix of the two-step method (the
tangential mesh forces and the motor torques from the inertia wrenches), its block
decomposition into the solve order, the transmission lines, and the canonical graph
(:class:`~.mechanism.Topology`: axis labels, canonical parents, the symbolic structure
matrix, each gear pair's circuit).
"""
from __future__ import annotations

import numpy as np

from . import solve_order as so
from .context import SINGULAR_COND, WARN_COND, CompileContext
from .mechanism import GearSet, Topology
from .symbolic import evaluate, render, symbolic_structure
from .topology import Line3, canonical_parents, label_name, tree_path


def step1_plan(ctx: CompileContext, n: int, order: list[str], parent: np.ndarray,
               jlines: list[Line3], gs: GearSet, mesh_points: np.ndarray,
               mesh_frames: np.ndarray, act_joint: np.ndarray, act_names: tuple[str, ...],
               A: np.ndarray, joint_names: tuple[str, ...], scale: float, *,
               reducers, edges, T: np.ndarray):
    """(K, its solve blocks, the transmission lines, the solve groups, warnings); refused
    when the torque-transmission equations are singular. ``edges``: the gear pairs, then
    the reducers (their torque columns follow the motor torques in K: [t, xi, tau])."""
    from .reducers import step1_columns
    warnings = []
    mesh_links = np.column_stack([gs.link_j, gs.link_k]).reshape(-1, 2)
    K = so.step1_matrix(parent, jlines, mesh_links, mesh_points, mesh_frames, act_joint, scale)
    K = np.hstack([K, step1_columns(parent, jlines, reducers, T)])     # reducers: [t, xi, tau]
    cond_k = np.linalg.cond(K)
    if not np.isfinite(cond_k) or cond_k > SINGULAR_COND:
        raise ctx.fail(("gears",), "the torque-transmission equations are singular")
    if cond_k > WARN_COND:
        warnings.append("the torque-transmission equations (step 1) are nearly singular"
                        f" (condition number {cond_k:.3g})")
    cond, match = so.block_decomposition(K)
    lines_ = so.transmission_lines(n, tuple(order), np.column_stack([edges.link_j, edges.link_k]),
                                   edges.names, act_names, act_joint, A, joint_names)
    keys = so.line_positions(lines_, tuple(order))
    eq_names = list(order[1:])
    blocks_order, block_keys = so.ordered_blocks(cond, eq_names, keys, n)
    blocks = so.solve_blocks(K, blocks_order, match)
    groups = so.solve_groups(blocks_order, block_keys, eq_names)
    return K, blocks, lines_, groups, warnings


def topology(n: int, parent: np.ndarray, labels, gs: GearSet, rows, act_joint: np.ndarray,
             A: np.ndarray, joint_names: tuple[str, ...], lines_, groups) -> Topology:
    """The canonical graph and what `grmtool graph` prints of the structure."""
    L = len(parent)
    n_act = len(act_joint)
    # symbolic structure matrix (display), checked against the numbers
    sym = symbolic_structure(n, rows, act_joint)
    if sym is not None:
        values = np.array([[evaluate(p, gs.ratio) for p in col] for col in sym]).T
        if not np.allclose(values, A, rtol=1e-9, atol=1e-12):
            sym = None
    structure_symbolic = (tuple(tuple(render(sym[a][i], gs.names) for a in range(n_act))
                                for i in range(n)) if sym is not None else
                          tuple(tuple(f"{A[i, a]:.6g}" for a in range(n_act)) for i in range(n)))
    circuits = []
    for u in range(gs.count):
        up_j, down_j = tree_path(parent, gs.carrier[u], gs.link_j[u])
        up_k, down_k = tree_path(parent, gs.carrier[u], gs.link_k[u])
        circuits.append(tuple(dict.fromkeys(joint_names[x] for x in
                                            up_j[::-1] + down_j + up_k[::-1] + down_k)))
    role = tuple("base" if i == 0 else "primary" if i <= n else "secondary" for i in range(L))
    return Topology(axis_label=tuple(label_name(x) for x in labels),
                    canonical_parent=tuple(canonical_parents(parent, labels, n)), role=role,
                    lines=lines_, pseudo_triangular=set(l.level for l in lines_) == set(range(1, n + 1)),
                    solve_groups=groups, structure_symbolic=structure_symbolic,
                    circuits=tuple(circuits))
