"""Topology from the file: joint tree, chain, roles, axis labels, canonical graph.

Pure functions on small lists; no per-sample work.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Line3:
    """An oriented line: a point and a unit direction, in one frame."""

    point: np.ndarray
    direction: np.ndarray


def lines_coincide(a: Line3, b: Line3, tol: float) -> bool:
    """Whether two lines are the same line (directions parallel or antiparallel)."""
    if np.linalg.norm(np.cross(a.direction, b.direction)) > 1e-9:
        return False
    d = b.point - a.point
    return float(np.linalg.norm(d - np.dot(d, a.direction) * a.direction)) <= tol


def axis_labels(joint_lines: list[Line3], joint_parent: list[int], joint_child: list[int],
                tol: float) -> list[int]:
    """Label joints so that structurally coaxial joints share a label.

    Two joint axes are coaxial when both are fixed in one link (each joint's axis is fixed
    in its parent and in its child) and coincide there, or through a chain of such pairs.
    Lines are compared at one reference pose; since both are fixed in the shared link, a
    coincidence there holds at every pose. Returns a label number per joint, numbered in
    order of first appearance.
    """
    n = len(joint_lines)
    root = list(range(n))

    def find(i: int) -> int:
        while root[i] != i:
            root[i] = root[root[i]]
            i = root[i]
        return i

    by_link: dict[int, list[int]] = {}
    for j in range(n):
        by_link.setdefault(joint_parent[j], []).append(j)
        by_link.setdefault(joint_child[j], []).append(j)
    for joints in by_link.values():
        for x in range(len(joints)):
            for y in range(x + 1, len(joints)):
                a, b = joints[x], joints[y]
                if lines_coincide(joint_lines[a], joint_lines[b], tol):
                    root[find(a)] = find(b)
    labels: dict[int, int] = {}
    return [labels.setdefault(find(j), len(labels)) for j in range(n)]


def label_name(k: int) -> str:
    """0 -> 'a', 25 -> 'z', 26 -> 'a1', ..."""
    letter = chr(ord("a") + k % 26)
    return letter if k < 26 else f"{letter}{k // 26}"


def tree_path(parent: list[int] | np.ndarray, src: int, dst: int) -> tuple[list[int], list[int]]:
    """Joints on the tree path from link ``src`` to link ``dst``.

    Returns (up, down): ``up`` are the joints (indexed by child link - 1) climbed from
    ``src`` to the lowest common ancestor, ``down`` those descended from it to ``dst``.
    """
    def ancestors(x: int) -> list[int]:
        out = [x]
        while parent[x] >= 0:
            x = int(parent[x])
            out.append(x)
        return out

    a_src, a_dst = ancestors(src), ancestors(dst)
    common = next(x for x in a_src if x in set(a_dst))
    up = [x - 1 for x in a_src[: a_src.index(common)]]
    down = [x - 1 for x in a_dst[: a_dst.index(common)]]
    return up, down[::-1]


def relative_axis(parent, labels, joint_lines, frame: int, link: int
                  ) -> tuple[Line3, dict[int, float], int | None]:
    """The axis about which ``link`` turns relative to the link ``frame`` (a gear's
    carrier, a reducer's housing): the line of ``link``'s own joint on the tree path
    between them; the ±1 coefficients of the joint rates on that path that give the
    rotation; and the first joint on the path that turns about another axis (its axis
    label differs), ``None`` when every one is coaxial. Needs a path of one joint or more.
    """
    up, down = tree_path(parent, frame, link)
    own = link - 1 if (link - 1) in down else up[-1]
    axis = joint_lines[own]
    off = next((j for j in up + down if labels[j] != labels[own]), None)
    coefs: dict[int, float] = {}
    for j, sign in [(j, 1.0) for j in down] + [(j, -1.0) for j in up]:
        turn = float(np.sign(np.dot(joint_lines[j].direction, axis.direction)))
        coefs[j] = coefs.get(j, 0.0) + sign * turn
    return axis, coefs, off


def subtree_links(parent: np.ndarray, root: int) -> np.ndarray:
    """Boolean mask (L,) of ``root`` and every link below it (needs parent[i] < i)."""
    inside = np.zeros(len(parent), dtype=bool)
    inside[root] = True
    for i in range(root + 1, len(parent)):
        if parent[i] >= 0 and inside[parent[i]]:
            inside[i] = True
    return inside


def canonical_parents(parent: np.ndarray, labels: list[int], n_primary: int) -> list[int]:
    """Tsai's edge re-configuration: move each secondary link's thin edge towards the base
    while the joint it would merge with has the same axis label, so that labels on every
    thin path from the base differ. Returns the canonical parent of every link (-1 for the
    base); the secondary link's carrier in the paper's sense."""
    out = [int(p) for p in parent]
    for link in range(n_primary + 1, len(parent)):
        p = out[link]
        label = labels[link - 1]
        while p > 0 and labels[p - 1] == label:
            p = out[p]
        out[link] = p
    return out
