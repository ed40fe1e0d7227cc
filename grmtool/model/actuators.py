"""The actuators of a mechanism file and the structure matrix they see: one actuator per
primary joint, each on its own joint; B (secondary joint rates from the primary ones,
through the gear pairs), G = [I; B] and the structure matrix A, refused when singular
(naming the joints no actuator drives and the gear pairs whose rows are dependent).
"""
from __future__ import annotations

import numpy as np

from .context import SINGULAR_COND, WARN_COND, CompileContext




def actuator_joints(ctx: CompileContext, joint_names: tuple[str, ...], n: int) -> np.ndarray:
    """The joint index each actuator drives (in the file's order); one actuator per primary
    joint, none on a joint twice."""
    spec = ctx.spec
    act_joint = []
    used: dict[str, str] = {}
    for aname, act in spec.actuators.items():
        if act.joint not in spec.joints:
            raise ctx.fail(("actuators", aname, "joint"), f"'{act.joint}' is not a joint;"
                           " joints are: " + ", ".join(spec.joints))
        if act.joint in used:
            raise ctx.fail(("actuators", aname, "joint"), f"joint '{act.joint}' is already"
                           f" driven by actuator '{used[act.joint]}'")
        used[act.joint] = aname
        act_joint.append(joint_names.index(act.joint))
    n_act = len(spec.actuators)
    if n_act != n:
        raise ctx.fail(("actuators",), f"{n_act} actuators for {n} primary joints"
                       f" ({', '.join(joint_names[:n])}): a proper geared robotic mechanism"
                       " has one actuator per primary joint")
    return np.array(act_joint, dtype=int)


def null_names(M: np.ndarray, names: list[str]) -> str:
    _, _, vt = np.linalg.svd(M)
    v = vt[-1]
    return ", ".join(names[i] for i in np.nonzero(np.abs(v) > 1e-6 * np.abs(v).max())[0])


def dependent_pairs(C: np.ndarray, actuator_joint: np.ndarray, names) -> list[str]:
    """Gear pairs whose rows are dependent on the motion no motor sees: with the actuated
    joints held, [C; E] x = 0 has a solution x (E selects the actuated joints); the pairs
    whose rows involve the joints x turns are the ones that fail to fix it (their rows,
    restricted to those joints, are linearly dependent)."""
    E = np.zeros((len(actuator_joint), C.shape[1]))
    E[np.arange(len(actuator_joint)), actuator_joint] = 1.0
    M = np.vstack([C, E])
    if C.shape[0] == 0:
        return []
    _, _, vt = np.linalg.svd(M)
    x = vt[-1]
    moving = np.abs(x) > 1e-6 * np.abs(x).max()
    rows = np.abs(C[:, moving]).max(axis=1) > 1e-9 if moving.any() else np.zeros(len(C), bool)
    return [names[i] for i in np.nonzero(rows)[0]]


def structure_matrix(ctx, n, order, joint_names, gs, rows, actuator_joint, actuator_names):
    J = len(joint_names)
    s = J - n
    m = gs.count
    C = np.zeros((m, J))
    for u, (rel_j, rel_k) in enumerate(rows):
        for jn, c in rel_k.items():
            C[u, jn] += c
        for jn, c in rel_j.items():
            C[u, jn] -= gs.ratio[u] * c
    secondary = list(order[n + 1:])
    if m != s:
        what = "fewer" if m < s else "more"
        raise ctx.fail(("gears",), f"{m} gear pairs for {s} secondary links: every secondary"
                       " link's rotation must follow from the primary joints through exactly"
                       f" one gear pair per secondary link ({what} pairs than secondary links"
                       f" {', '.join(secondary) or '(none)'})")
    Cq, Ct = C[:, n:], C[:, :n]
    if s and np.linalg.cond(Cq) > SINGULAR_COND:
        raise ctx.fail(("gears",), "the gear pairs do not determine the rotation of secondary"
                       f" link(s) {null_names(Cq, secondary)} from the primary joints")
    B = -np.linalg.solve(Cq, Ct) if s else np.zeros((0, n))
    G = np.vstack([np.eye(n), B])
    A = G[actuator_joint, :].T.copy()
    warnings = []
    cond = np.linalg.cond(A)
    if not np.isfinite(cond) or cond > SINGULAR_COND:
        undriven = null_names(A.T, list(joint_names[:n]))
        pairs = dependent_pairs(C, actuator_joint, gs.names)
        cause = (f"; the rows of gear pairs {', '.join(pairs)} are dependent: a contact point"
                 " on the wrong side of its axes (both contact points of a differential on the"
                 " same side) is the usual cause; check their contact points, else"
                 if pairs else ";")
        raise ctx.fail(("actuators",), f"the structure matrix is singular: no actuator drives"
                       f" primary joint(s) {undriven} independently (a motion of them moves no"
                       f" motor){cause} move or add an actuator")
    if cond > WARN_COND:
        warnings.append(f"the structure matrix is nearly singular (condition number {cond:.3g})")
    return B, G, A, warnings
