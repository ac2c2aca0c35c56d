"""SPEC's lower bound on the questions a scene needs, from the robot's own instances.

With compositional labels a successful question teaches at most one instance
of each feature. With two features, the fewest questions that teach every
unknown instance is a minimum edge cover of the bipartite graph whose vertices
are the unknown colour and shape instances and whose edges are the objects
(an object whose other feature is known, or that is the only way to reach a
vertex, covers one vertex alone). Every vertex has an edge (the objects it came
from), so the cover's size is |V| minus a maximum matching of the two-vertex
edges: matched edges cover two vertices each, and every other vertex needs one
question of its own.

Only what completion needs is counted: objects already in LS (a human-given
object label) need nothing, so only unknown instances of US objects are
vertices and only US objects are edges.

Other numbers of features: with one feature every unknown instance needs its
own question (exact). With three or more the cover problem is a hypergraph
one; `lower_bound` then returns the valid but weaker bound
max(max_i |U_i|, ceil(|V| / n)), since one question teaches at most one
instance per feature.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from curiobot.core.knowledge import KnowledgeBase


def lower_bound(kb: KnowledgeBase, objects: Sequence[int] | None = None) -> int:
    """The fewest questions that can teach every unknown instance of the US objects.

    With `objects` (ids), only those objects can be asked about: the edge cover
    of the graph restricted to them (instances that only other objects have
    drop out). The human reading's describable bound is this over the objects
    some clear question can name.
    """
    lab = kb.labeled_mask()
    us = ~kb.ls_mask()
    if objects is not None:
        allowed = np.zeros(kb.m, dtype=bool)
        allowed[[kb.index_of(oid) for oid in objects]] = True
        us = us & allowed
    n = kb.n
    unknown: list[np.ndarray] = []
    for i in range(n):
        codes = kb.instances[i][us & ~lab[i]]
        unknown.append(np.unique(codes))
    sizes = [len(u) for u in unknown]
    vertices = sum(sizes)
    if n == 1 or vertices == 0:
        return vertices
    if n > 2:
        return max(max(sizes), math.ceil(vertices / n))
    # Two features: edges are US objects with both features unknown.
    both = us & ~lab[0] & ~lab[1]
    if not both.any():
        return vertices
    # Deferred: scipy.sparse costs a quarter second, and the chat starts without it.
    from scipy import sparse
    from scipy.sparse.csgraph import maximum_bipartite_matching

    left = np.searchsorted(unknown[0], kb.instances[0][both])
    right = np.searchsorted(unknown[1], kb.instances[1][both])
    graph = sparse.csr_matrix(
        (np.ones(len(left), dtype=np.int32), (left, right)), shape=(sizes[0], sizes[1])
    )
    match = maximum_bipartite_matching(graph, perm_type="column")
    matched = int((match >= 0).sum())
    return vertices - matched
