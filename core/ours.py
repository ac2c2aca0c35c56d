"""Strategies of our own, beside the paper's four (batch's `--strategies all`).

`cover` (ours, the batch engineer's) aims at SPEC's lower bound itself. The
bound (core.bound) is the size of a minimum edge cover of the bipartite graph
whose vertices are the unknown color and shape instances and whose edges are
the objects; no run can do better, and a question can lower it by at most one.
So `cover` asks, among the unambiguous questions (x = 1, which the oracle
always answers), one whose answer lowers the remaining bound, which the robot
computes from its own perceived instances; among those, the one that teaches
the most labels now (so that it also learns fast in the intermediate stages,
the paper's Fig. 4 criterion); then the common tie-break chain (lower alpha,
then chance). Only when no unambiguous question is left does it pose an
ambiguous one, the least ambiguous first. Scores are tiers encoded in one
float (see `cover`).

With other than two features the bound is no longer an exact edge cover;
`cover` then uses the number of unknown instances the answer labels instead
of the bound's drop (the same quantity whenever the graph has no choice).

`progress` (the core engineer's): gain * gamma, with gain the labels the
answer would add to |LS| + sum_i |LF_i| (what knowledge % counts). Unlike
the paper's beta it is not stuck at 0 before the first object is labeled.
"""

from __future__ import annotations

import numpy as np

from curiobot.core.bound import cover_graph
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.measures import gamma
from curiobot.core.strategies import Candidates, Strategy

#: Score tiers of `cover`: unambiguous questions score in [UNAMBIGUOUS, UNAMBIGUOUS + 2),
#: ambiguous ones below AMBIGUOUS_CAP; within a tier, the bound's drop counts first
#: and the labels taught break its ties.
UNAMBIGUOUS = 2.0
AMBIGUOUS_CAP = 2.0


def progress(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
    """gain * gamma: expected labels gained (|LS| + sum_i |LF_i|) times unambiguity."""
    return c.gain.astype(float) * c.gamma


class _Graph:
    """The bound's graph for the knowledge base's current state (two features), with
    the bound after each answer cached: candidates share the instances they teach."""

    def __init__(self, kb: KnowledgeBase) -> None:
        self.inst = kb.instances
        self.graph = cover_graph(kb)
        self.bound = self.graph.bound
        self._cache: dict[tuple[int | None, int | None], int] = {}

    def after(self, color: int | None, shape: int | None) -> int:
        """The bound once these instances (None: not taught) are labeled."""
        key = (color, shape)
        if key not in self._cache:
            self._cache[key] = self.graph.without(color, shape).bound
        return self._cache[key]

    def taught(self, type_code: int, j: int) -> tuple[int | None, int | None]:
        """The unknown instances that the answer to a (type, target index) question labels."""
        c, s = int(self.inst[0][j]), int(self.inst[1][j])
        color = c if c in self.graph.left and type_code in (0, 1) else None
        shape = s if s in self.graph.right and type_code in (0, 2) else None
        return color, shape


def bound_drop(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
    """How much each candidate's answer would lower the remaining bound (0 or 1).

    With other than two features: the number of unknown instances it labels.
    """
    if kb.n != 2:
        unknown = ~kb.labeled_mask()
        per_object = unknown.sum(axis=0)[c.target]
        own = unknown[np.maximum(c.type.astype(np.int64) - 1, 0), c.target]
        return np.where(c.type == 0, per_object, own).astype(float)
    graph = _Graph(kb)
    drops = np.empty(len(c), dtype=float)
    memo: dict[tuple[int, int], float] = {}
    for k, (t, j) in enumerate(zip(c.type.tolist(), c.target.tolist(), strict=True)):
        key = (t, j)
        if key not in memo:
            memo[key] = float(graph.bound - graph.after(*graph.taught(t, j)))
        drops[k] = memo[key]
    return drops


def cover(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
    """Unambiguous questions that lower the lower bound first (see the module docstring).

    x = 1: UNAMBIGUOUS + drop + 0.9 * gain / ((n + 1) * m), so a drop of 1
    always beats a drop of 0 and the labels taught only break ties.
    x > 1: gamma * (1 + drop) / 2, below every unambiguous question.
    """
    if len(c) == 0:
        return np.zeros(0)
    drop = bound_drop(c, kb)
    scale = float((c.n + 1) * max(c.m, 1))
    clear = UNAMBIGUOUS + drop + 0.9 * c.gain.astype(float) / scale
    vague = np.asarray(gamma(c.x), dtype=float) * (1.0 + drop) / 2.0
    return np.where(c.x == 1, clear, np.minimum(vague, AMBIGUOUS_CAP - 1e-9))


OURS: dict[str, Strategy] = {"progress": progress, "cover": cover}
