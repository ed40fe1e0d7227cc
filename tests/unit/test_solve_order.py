"""The step-1 block decomposition (grmtool.model.solve_order, written without networkx)
against networkx's Hopcroft–Karp matching, condensation and lexicographic topological
sort, on random sparse incidence structures."""
from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from grmtool.model import solve_order as so


def _random_structure(rng, n: int, extra: float, complete: bool = True) -> np.ndarray:
    """An n x n incidence matrix: a random permutation (a complete matching exists)
    unless ``complete`` is False, plus random extra entries."""
    K = (rng.random((n, n)) < extra).astype(float)
    if complete:
        K[np.arange(n), rng.permutation(n)] = 1.0
    return K * rng.uniform(0.5, 2.0, (n, n))


def _networkx_components(K, match):
    """networkx's condensation of "equation e uses the unknown matched to e'"."""
    solver = {u: e for e, u in match.items()}
    dep = nx.DiGraph()
    dep.add_nodes_from(range(K.shape[0]))
    for i, u in zip(*np.nonzero(K)):
        if solver[u] != i:
            dep.add_edge(solver[u], int(i))
    return nx.condensation(dep)


@pytest.mark.parametrize("seed", range(40))
def test_blocks_match_networkx(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 40))
    K = _random_structure(rng, n, extra=float(rng.uniform(0.0, 0.15)))
    cond, match = so.block_decomposition(K)
    # a complete matching on non-zero entries
    assert sorted(match) == list(range(n)) and len(set(match.values())) == n
    assert all(K[e, u] != 0 for e, u in match.items())
    # the blocks (unique for a complete matching, whichever one) are networkx's
    ref = _networkx_components(K, match)
    ours = {frozenset(m) for m in cond.members}
    theirs = {frozenset(ref.nodes[c]["members"]) for c in ref.nodes}
    assert ours == theirs
    # the order: every block after the blocks it needs; the same as networkx's
    # lexicographic topological sort with the same key
    key = {frozenset(m): (len(m) % 3, min(m)) for m in cond.members}
    order = cond.topological_order(lambda c: key[frozenset(cond.members[c])])
    pos = {v: i for i, c in enumerate(order) for v in cond.members[c]}
    for c, ws in enumerate(cond.successors):
        for w in ws:
            assert pos[cond.members[c][0]] < pos[cond.members[w][0]]
    ref_key = {c: key[frozenset(ref.nodes[c]["members"])] for c in ref.nodes}
    ref_order = [frozenset(ref.nodes[c]["members"])
                 for c in nx.lexicographical_topological_sort(ref, key=ref_key.get)]
    assert [frozenset(cond.members[c]) for c in order] == ref_order


@pytest.mark.parametrize("seed", range(20))
def test_matching_is_maximum(seed):
    rng = np.random.default_rng(100 + seed)
    n_eq, n_unk = int(rng.integers(1, 30)), int(rng.integers(1, 30))
    K = (rng.random((n_eq, n_unk)) < 0.08).astype(float)
    uses = [list(np.nonzero(K[i])[0]) for i in range(n_eq)]
    ours = so._hopcroft_karp(uses, n_unk)
    matched = [(e, u) for e, u in enumerate(ours) if u >= 0]
    assert all(K[e, u] != 0 for e, u in matched)
    assert len({u for _, u in matched}) == len(matched)
    g = nx.Graph()
    top = [("e", i) for i in range(n_eq)]
    g.add_nodes_from(top)
    g.add_nodes_from(("u", u) for u in range(n_unk))
    g.add_edges_from((("e", i), ("u", u)) for i, u in zip(*np.nonzero(K)))
    best = len(nx.bipartite.hopcroft_karp_matching(g, top_nodes=top)) // 2
    assert len(matched) == best


def test_no_complete_matching_names_the_equations():
    K = np.array([[1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError) as err:
        so.block_decomposition(K)
    assert err.value.args[0] == [1]


def test_a_long_cycle_is_one_block():
    n = 1500                                   # deeper than Python's recursion limit
    K = np.eye(n) + np.roll(np.eye(n), 1, axis=1)
    cond, _ = so.block_decomposition(K)
    assert len(cond.members) == 1 and cond.members[0] == list(range(n))
