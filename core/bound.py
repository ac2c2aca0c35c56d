"""SPEC's lower bound on the questions a scene needs, from the robot's own instances.

With compositional labels a successful question teaches at most one instance
of each feature: an object question all of its target's unknown instances, a
feature question one. So the fewest questions that teach every unknown
instance is the smallest set of objects whose instances cover them all (a
question about each). With two features this is a minimum edge cover of the
bipartite graph whose vertices are the unknown colour and shape instances and
whose edges are the objects (an object whose other feature is known, or that
is the only way to reach a vertex, covers one vertex alone). Every vertex has
an edge (the objects it came from), so the cover's size is |V| minus a
maximum matching of the two-vertex edges: matched edges cover two vertices
each, and every other vertex needs one question of its own.

Only what completion needs is counted: objects already in LS (a human-given
object label) need nothing, so only unknown instances of US objects are
vertices and only US objects are edges.

Other numbers of features: with one feature every unknown instance needs its
own question. With three or more (size) the cover is a hypergraph one, NP-hard
in general; scenes are small enough that it is solved exactly as an integer
program (scipy's HiGHS), so the bound is exact for any number of features.

`CoverGraph` is the two-feature graph itself, for strategies that ask how an
answer would lower the bound (core.ours).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from curiobot.core.knowledge import KnowledgeBase


@dataclass(frozen=True, slots=True)
class CoverGraph:
    """The bound's graph with two features: unknown instances and the objects joining them."""

    left: frozenset[int]
    right: frozenset[int]
    #: (left instance, right instance) of every US object with both unknown.
    edges: frozenset[tuple[int, int]]

    @property
    def bound(self) -> int:
        """|V| minus a maximum matching: the fewest questions that teach every vertex."""
        live = [(a, b) for a, b in self.edges if a in self.left and b in self.right]
        return len(self.left) + len(self.right) - _matching(live)

    def without(self, left: int | None, right: int | None) -> CoverGraph:
        """The graph once these instances (None: not taught) are labeled."""
        return CoverGraph(
            self.left - {left} if left is not None else self.left,
            self.right - {right} if right is not None else self.right,
            self.edges,
        )


def _us_mask(kb: KnowledgeBase, objects: Sequence[int] | None) -> np.ndarray:
    us = ~kb.ls_mask()
    if objects is not None:
        allowed = np.zeros(kb.m, dtype=bool)
        allowed[[kb.index_of(oid) for oid in objects]] = True
        us = us & allowed
    return us


def cover_graph(kb: KnowledgeBase, objects: Sequence[int] | None = None) -> CoverGraph:
    """The two-feature graph of the knowledge base now (over `objects` ids, if given)."""
    if kb.n != 2:
        raise ValueError(f"the cover graph is for two features, not {kb.n}")
    lab = kb.labeled_mask()
    us = _us_mask(kb, objects)
    inst = kb.instances
    both = us & ~lab[0] & ~lab[1]
    return CoverGraph(
        frozenset(int(v) for v in inst[0][us & ~lab[0]]),
        frozenset(int(v) for v in inst[1][us & ~lab[1]]),
        frozenset((int(a), int(b)) for a, b in zip(inst[0][both], inst[1][both], strict=True)),
    )


def lower_bound(kb: KnowledgeBase, objects: Sequence[int] | None = None) -> int:
    """The fewest questions that can teach every unknown instance of the US objects.

    With `objects` (ids), only those objects can be asked about: the cover
    over them (instances that only other objects have drop out). The human
    reading's describable bound is this over the objects some clear question
    can name.
    """
    lab = kb.labeled_mask()
    us = _us_mask(kb, objects)
    vertices = sum(len(np.unique(kb.instances[i][us & ~lab[i]])) for i in range(kb.n))
    if kb.n == 1 or vertices == 0:
        return vertices
    if kb.n == 2:
        return cover_graph(kb, objects).bound
    return _set_cover(kb, us, lab)


def _matching(edges: Iterable[tuple[int, int]]) -> int:
    """The size of a maximum matching of a bipartite graph given as (left, right) edges."""
    pairs = sorted(set(edges))
    if not pairs:
        return 0
    # Deferred: scipy.sparse costs a quarter second, and the chat starts without it.
    from scipy import sparse
    from scipy.sparse.csgraph import maximum_bipartite_matching

    lefts = sorted({a for a, _ in pairs})
    rights = sorted({b for _, b in pairs})
    row = np.searchsorted(lefts, [a for a, _ in pairs])
    col = np.searchsorted(rights, [b for _, b in pairs])
    graph = sparse.csr_matrix(
        (np.ones(len(pairs), dtype=np.int32), (row, col)), shape=(len(lefts), len(rights))
    )
    match = maximum_bipartite_matching(graph, perm_type="column")
    return int((match >= 0).sum())


def _set_cover(kb: KnowledgeBase, us: np.ndarray, lab: np.ndarray) -> int:
    """The fewest US objects whose unknown instances cover every unknown instance (exact)."""
    from scipy.optimize import Bounds, LinearConstraint, milp

    objects = np.flatnonzero(us)
    rows = []
    for i in range(kb.n):
        codes = kb.instances[i]
        for k in np.unique(codes[us & ~lab[i]]):
            rows.append((codes[objects] == k) & ~lab[i][objects])
    covers = np.array(rows, dtype=float)
    result = milp(
        c=np.ones(len(objects)),
        constraints=LinearConstraint(covers, lb=1.0, ub=np.inf),
        integrality=np.ones(len(objects)),
        bounds=Bounds(0.0, 1.0),
    )
    if not result.success:  # never for a feasible cover: every vertex has its objects
        raise RuntimeError(f"the set-cover bound failed: {result.message}")
    return round(result.fun)
