"""The joint tree of a mechanism file: every link joined once, no cycles, the chain from
the base to the end effector (the primary links) and the secondary links pivoted on it;
the links in index order (base, primary, secondary).
"""
from __future__ import annotations

from .context import CompileContext



def order_links(ctx: CompileContext) -> tuple[list[str], int, dict[str, str], dict[str, str]]:
    """Check the joint tree; return (link names in index order, n_primary,
    child -> joint name, child -> parent name)."""
    spec = ctx.spec
    names = list(spec.links)
    for key in ("base", "end_effector"):
        if getattr(spec, key) not in spec.links:
            raise ctx.fail((key,), f"'{getattr(spec, key)}' is not a link; links are: "
                           + ", ".join(names))
    joint_of: dict[str, str] = {}
    parent_of: dict[str, str] = {}
    for jname, joint in spec.joints.items():
        for end in ("parent", "child"):
            if getattr(joint, end) not in spec.links:
                raise ctx.fail(("joints", jname, end),
                               f"'{getattr(joint, end)}' is not a link; links are: "
                               + ", ".join(names))
        if joint.parent == joint.child:
            raise ctx.fail(("joints", jname, "child"), "a joint cannot join a link to itself")
        if joint.child == spec.base:
            raise ctx.fail(("joints", jname, "child"),
                           f"the base '{spec.base}' is fixed; it cannot be a joint's child")
        if joint.child in joint_of:
            raise ctx.fail(("joints", jname, "child"),
                           f"link '{joint.child}' is already the child of joint"
                           f" '{joint_of[joint.child]}'; every link has one parent joint"
                           " (closed loops are gear pairs, not joints)")
        joint_of[joint.child] = jname
        parent_of[joint.child] = joint.parent
    for name in names:
        if name != spec.base and name not in joint_of:
            raise ctx.fail(("links", name), f"link '{name}' is joined to nothing: add a joint"
                           f" with child '{name}', or remove the link")
    # cycles and the chain
    for name in names:
        seen, x = [], name
        while x != spec.base:
            if x in seen:
                raise ctx.fail(("joints", joint_of[x]), "the joints form a cycle ("
                               + " -> ".join(seen[seen.index(x):] + [x]) + "); joints must form a"
                               f" tree rooted at the base '{spec.base}'")
            seen.append(x)
            x = parent_of[x]
    chain = [spec.end_effector]
    while chain[-1] != spec.base:
        chain.append(parent_of[chain[-1]])
    chain.reverse()
    n = len(chain) - 1
    if n == 0:
        raise ctx.fail(("end_effector",), "the end effector must be a moving link")
    primary = set(chain)
    secondary = [x for x in names if x not in primary]
    for x in secondary:
        if parent_of[x] not in primary:
            raise ctx.fail(("joints", joint_of[x], "parent"),
                           f"secondary link '{x}' is carried by secondary link '{parent_of[x]}';"
                           " a secondary link must be pivoted on a link of the chain"
                           f" {' -> '.join(chain)}")
    return chain + secondary, n, joint_of, parent_of
