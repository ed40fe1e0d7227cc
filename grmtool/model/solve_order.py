"""Step 1 of the two-step method as a constant linear system, and its solve order.

One equation per joint J: the moment balance, about J's axis, of everything outboard of J
(for a secondary joint, the secondary link alone; spec section 6). Unknowns: the
tangential force t of every gear pair, then the torque of every actuator. The radial and
axial mesh components lie in the plane of the pair's two axes, which contains J's axis
(coaxial condition), so they drop out and the coefficients are signed pitch radii, fixed
in the carriers: the matrix K is constant. Its solve order is the block-triangular
decomposition of K's incidence structure (maximum matching + strongly connected
components), not a special case per mechanism.
"""
from __future__ import annotations

import collections
import heapq

import numpy as np

from .mechanism import SolveBlock, TransmissionLine
from .topology import Line3, subtree_links

COEF_TOL = 1e-12


def step1_matrix(parent: np.ndarray, joint_lines: list[Line3], mesh_links: np.ndarray,
                 mesh_points: np.ndarray, mesh_frames: np.ndarray,
                 actuator_joint: np.ndarray, scale: float) -> np.ndarray:
    """K (J, m + n_act): row J is the axial moment balance of the subtree below joint J.

    All geometry in one frame (world at the reference pose). Column u < m: the moment
    about J's axis of pair u's contact force (tangential part, per unit t) on the gear
    inside the subtree. Column m + a: +1 if actuator a drives joint J.
    Raises ``AssertionError`` if a radial or axial component has a moment about the axis
    (that would mean the coaxial condition was not met).
    """
    n_joints = len(joint_lines)
    m = len(mesh_links)
    K = np.zeros((n_joints, m + len(actuator_joint)))
    for j in range(n_joints):
        inside = subtree_links(parent, j + 1)
        axis = joint_lines[j]
        for u in range(m):
            in_j, in_k = inside[mesh_links[u, 0]], inside[mesh_links[u, 1]]
            if in_j == in_k:
                continue
            sign = 1.0 if in_j else -1.0       # k's gear feels -g
            arm = mesh_points[u] - axis.point
            moments = sign * np.cross(arm, mesh_frames[u].T) @ axis.direction  # x, y, z parts
            if abs(moments[0]) > 1e-9 * scale or abs(moments[2]) > 1e-9 * scale:
                raise AssertionError(f"radial/axial mesh force has a moment about joint {j}")
            K[j, u] = moments[1] if abs(moments[1]) > COEF_TOL * scale else 0.0
        for a, ja in enumerate(actuator_joint):
            if ja == j:
                K[j, m + a] = 1.0
    return K


def block_decomposition(K: np.ndarray) -> tuple["Condensation", dict[int, int]]:
    """Block-triangular form of K's incidence structure: the strongly connected
    components of "equation e uses the unknown matched to e'", after equations are
    matched to unknowns by a maximum bipartite matching (Hopcroft–Karp). Returns the
    condensation and the matching (equation -> unknown). Raises ValueError with the
    unmatched equations if there is no complete matching.

    (Written here rather than with networkx, whose import alone is a quarter of
    ``grmtool graph``'s latency; tests/unit/test_solve_order.py checks both agree.)"""
    n_eq, n_unk = K.shape
    rows, cols = np.nonzero(K)
    uses: list[list[int]] = [[] for _ in range(n_eq)]          # equation -> unknowns
    for i, u in zip(rows.tolist(), cols.tolist()):
        uses[i].append(u)
    eq_of = _hopcroft_karp(uses, n_unk)
    unmatched = [i for i in range(n_eq) if eq_of[i] < 0]
    if unmatched:
        raise ValueError(unmatched)
    match = {i: eq_of[i] for i in range(n_eq)}
    solver = {u: i for i, u in match.items()}          # unknown -> its equation
    after: list[list[int]] = [[] for _ in range(n_eq)]  # solver[u] goes before i
    for i, u in zip(rows.tolist(), cols.tolist()):
        j = solver.get(u)
        if j is not None and j != i and i not in after[j]:
            after[j].append(i)
    return Condensation.of(after), match


class Condensation:
    """The strongly connected components of a digraph on 0..n-1 and the DAG between
    them: ``members[c]`` (sorted), ``successors[c]``."""

    def __init__(self, members: list[list[int]], successors: list[set[int]]):
        self.members = members
        self.successors = successors

    @classmethod
    def of(cls, succ: list[list[int]]) -> "Condensation":
        comps = _strong_components(succ)
        comp_of = {v: c for c, members in enumerate(comps) for v in members}
        nxt: list[set[int]] = [set() for _ in comps]
        for v, ws in enumerate(succ):
            for w in ws:
                if comp_of[v] != comp_of[w]:
                    nxt[comp_of[v]].add(comp_of[w])
        return cls([sorted(c) for c in comps], nxt)

    def topological_order(self, key) -> list[int]:
        """Components in an order where each comes after those it depends on, taking
        among the ready ones the smallest ``key(c)`` first."""
        indeg = [0] * len(self.members)
        for ws in self.successors:
            for w in ws:
                indeg[w] += 1
        ready = [(key(c), c) for c in range(len(indeg)) if indeg[c] == 0]
        heapq.heapify(ready)
        order = []
        while ready:
            _, c = heapq.heappop(ready)
            order.append(c)
            for w in self.successors[c]:
                indeg[w] -= 1
                if indeg[w] == 0:
                    heapq.heappush(ready, (key(w), w))
        return order


def _hopcroft_karp(uses: list[list[int]], n_unk: int) -> list[int]:
    """Maximum bipartite matching: for each equation its unknown, or -1."""
    n = len(uses)
    nil = n                                   # the free end of an augmenting path
    eq_unk = [-1] * n
    unk_eq = [nil] * n_unk
    dist = [0.0] * (n + 1)
    inf = float("inf")

    def layers() -> bool:
        queue = collections.deque()
        for v in range(n):
            if eq_unk[v] < 0:
                dist[v] = 0.0
                queue.append(v)
            else:
                dist[v] = inf
        dist[nil] = inf
        while queue:
            v = queue.popleft()
            if dist[v] < dist[nil]:
                for u in uses[v]:
                    w = unk_eq[u]
                    if dist[w] == inf:
                        dist[w] = dist[v] + 1
                        queue.append(w)
        return dist[nil] != inf

    def augment(v: int) -> bool:
        if v == nil:
            return True
        for u in uses[v]:
            w = unk_eq[u]
            if dist[w] == dist[v] + 1 and augment(w):
                unk_eq[u], eq_unk[v] = v, u
                return True
        dist[v] = inf
        return False

    while layers():
        for v in range(n):
            if eq_unk[v] < 0:
                augment(v)
    return eq_unk


def _strong_components(succ: list[list[int]]) -> list[list[int]]:
    """Tarjan's strongly connected components (iterative), in the order they complete."""
    n = len(succ)
    index: list[int | None] = [None] * n
    low = [0] * n
    on_stack = [False] * n
    stack: list[int] = []
    comps: list[list[int]] = []
    counter = 0
    for root in range(n):
        if index[root] is not None:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack[v] = True
            descended = False
            for j in range(i, len(succ[v])):
                w = succ[v][j]
                if index[w] is None:
                    work.append((v, j + 1))
                    work.append((w, 0))
                    descended = True
                    break
                if on_stack[w]:
                    low[v] = min(low[v], index[w])
            if descended:
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp.append(w)
                    if w == v:
                        break
                comps.append(comp)
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[v])
    return comps


def solve_blocks(K: np.ndarray, order: list[list[int]], match: dict[int, int]) -> tuple[SolveBlock, ...]:
    """Constant per-block data for step 1 (the inverses are computed here, once)."""
    blocks = []
    solved: set[int] = set()
    for eqs in order:
        unk = [match[e] for e in eqs]
        used = sorted({int(u) for e in eqs for u in np.nonzero(K[e])[0]} - set(unk))
        assert set(used) <= solved, "solve order violates a dependency"
        sub = K[np.ix_(eqs, unk)]
        blocks.append(SolveBlock(tuple(eqs), tuple(unk), np.linalg.inv(sub), tuple(used),
                                 K[np.ix_(eqs, used)] if used else np.zeros((len(eqs), 0))))
        solved.update(unk)
    return tuple(blocks)


def transmission_lines(n_primary: int, link_names: tuple[str, ...], mesh_links: np.ndarray,
                       mesh_names: tuple[str, ...], actuator_names: tuple[str, ...],
                       actuator_joint: np.ndarray, A: np.ndarray,
                       joint_names: tuple[str, ...]) -> tuple[TransmissionLine, ...]:
    """For each actuator: the heavy-edged path from its input link through secondary
    links to the primary link(s) it ends at (breadth first; stops at primary links)."""
    adjacency: dict[int, list[tuple[int, int]]] = {}
    for u, (a, b) in enumerate(mesh_links):
        adjacency.setdefault(int(a), []).append((int(b), u))
        adjacency.setdefault(int(b), []).append((int(a), u))
    lines = []
    for a, name in enumerate(actuator_names):
        start = int(actuator_joint[a]) + 1
        seen, pairs, ends, frontier = [start], [], [], [start]
        if start <= n_primary:
            ends.append(start)
            frontier = []
        while frontier:
            nxt = []
            for x in frontier:
                for y, u in adjacency.get(x, []):
                    if y in seen or y == 0:
                        continue
                    seen.append(y)
                    pairs.append(mesh_names[u])
                    if y <= n_primary:
                        ends.append(y)
                    else:
                        nxt.append(y)
            frontier = nxt
        drives = tuple(joint_names[i] for i in range(n_primary) if abs(A[i, a]) > 1e-12)
        lines.append(TransmissionLine(name, tuple(link_names[x] for x in seen), tuple(pairs),
                                      max(ends) if ends else 0, drives))
    return tuple(lines)


def line_positions(lines: tuple[TransmissionLine, ...], link_names: tuple[str, ...]
                   ) -> dict[str, tuple[int, int, int]]:
    """Sort key per link for the solve order: (-level, line index, distance from the
    primary end). A link on several lines takes its smallest key."""
    keys: dict[str, tuple[int, int, int]] = {}
    for idx, line in enumerate(lines):
        chain = list(line.links)
        end = chain[-1] if line.level else None
        for pos, link in enumerate(reversed(chain)):
            key = (-line.level, idx, pos)
            keys[link] = min(keys.get(link, key), key)
        if end is not None:
            keys[end] = min(keys.get(end, (0, 0, 0)), (-line.level, idx, 0))
    return keys


def ordered_blocks(cond: Condensation, joint_link_names: list[str], keys: dict[str, tuple],
                   n_primary: int) -> tuple[list[list[int]], list[tuple]]:
    """Topological order of the condensation, preferring the highest level first and
    following each transmission line from its primary end to its input link (ties: the
    block with the smallest equation index first)."""
    def eq_key(e: int) -> tuple:
        name = joint_link_names[e]
        if name in keys:
            return keys[name]
        return (-(e + 1) if e < n_primary else 0, 10**6, 0)

    block_key = [min(eq_key(e) for e in members) + (members[0],) for members in cond.members]
    order = cond.topological_order(lambda c: block_key[c])
    out = [sorted(cond.members[c], key=lambda e: (eq_key(e), e)) for c in order]
    return out, [block_key[c] for c in order]


def solve_groups(order: list[list[int]], block_keys: list[tuple],
                 joint_link_names: list[str]) -> tuple[tuple[tuple[str, ...], ...], ...]:
    """Group consecutive blocks of one transmission line for display."""
    groups: list[list[tuple[str, ...]]] = []
    last_line = None
    for eqs, key in zip(order, block_keys):
        names = tuple(joint_link_names[e] for e in eqs)
        if key[1] != last_line or not groups:
            groups.append([])
        groups[-1].append(names)
        last_line = key[1]
    return tuple(tuple(g) for g in groups)
