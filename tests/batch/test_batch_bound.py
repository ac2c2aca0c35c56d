"""SPEC's lower bound on hand-made graphs, against a brute-force cover, and against real runs."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from _batch_support import kb_for

from curiobot.core.bound import CoverGraph, lower_bound


def edge_cover_bound(left: set[int], right: set[int], edges: list[tuple[int, int]]) -> int:
    return CoverGraph(frozenset(left), frozenset(right), frozenset(edges)).bound


def brute_force(
    edges: list[tuple[int, int]], known_colors: set[int], known_shapes: set[int]
) -> int:
    """The fewest objects whose unknown instances cover every unknown instance.

    One successful question teaches at most its target's two instances, and an
    object question teaches exactly the unknown ones, so this is the bound.
    """
    need = {("c", c) for c, _ in edges if c not in known_colors}
    need |= {("s", s) for _, s in edges if s not in known_shapes}
    if not need:
        return 0
    teach = []
    for c, s in set(edges):
        t = set()
        if c not in known_colors:
            t.add(("c", c))
        if s not in known_shapes:
            t.add(("s", s))
        teach.append(frozenset(t))
    for size in range(1, len(teach) + 1):
        for pick in combinations(teach, size):
            if set().union(*pick) >= need:
                return size
    raise AssertionError("every instance belongs to an object")


@pytest.mark.parametrize(
    ("edges", "expected"),
    [
        ([(0, 0)], 1),  # one object: one question teaches both instances
        ([(0, 0), (1, 1)], 2),  # a perfect matching
        ([(0, 0), (1, 0), (1, 1)], 2),  # a path c0-s0-c1-s1
        ([(0, 0), (0, 1), (0, 2), (0, 3)], 4),  # a star: one color, four shapes
        ([(0, 0), (0, 0), (0, 0)], 1),  # three objects alike are one edge
        ([(0, 0), (1, 1), (2, 2), (0, 1), (1, 2)], 3),
        ([(0, 0), (1, 0), (2, 0), (3, 1), (3, 2)], 5),  # two stars: 3 + 2
    ],
)
def test_bound_by_hand(edges: list[tuple[int, int]], expected: int) -> None:
    kb = kb_for(edges)
    assert lower_bound(kb) == expected
    left = {c for c, _ in edges}
    right = {s for _, s in edges}
    assert edge_cover_bound(left, right, edges) == expected


def test_a_known_feature_leaves_the_other_to_cover_alone() -> None:
    # Object 0 is a "red <unknown shape>" once red is known; its shape needs one
    # question. Object 1 is fully known.
    edges = [(0, 0), (1, 1), (0, 2)]
    kb = kb_for(edges, {1: ("blue", "star")})
    assert lower_bound(kb) == 2  # c0 with s0 (one question), then s2 alone (one more)
    kb = kb_for(edges, {0: ("red", None)})
    # c0 is known now: s0 and s2 alone, plus c1-s1 together.
    assert lower_bound(kb) == 3
    kb = kb_for(edges, {0: ("red", "moon"), 1: ("blue", "star"), 2: ("red", "cross")})
    assert lower_bound(kb) == 0 and kb.complete


def test_the_cover_graph_matches_by_hand() -> None:
    assert edge_cover_bound(set(), set(), []) == 0
    assert edge_cover_bound({0, 1}, {0, 1}, [(0, 0), (0, 1), (1, 0)]) == 4 - 2
    # An augmenting path is needed for the last pair here: a matching of three.
    assert edge_cover_bound({0, 1, 2}, {0, 1, 2}, [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)]) == 3
    # Teaching an instance removes its vertex: c0 known leaves s0 alone.
    graph = CoverGraph(frozenset({0}), frozenset({0, 1}), frozenset({(0, 0), (0, 1)}))
    assert graph.bound == 2 and graph.without(0, None).bound == 2
    assert graph.without(0, 0).bound == 1


def test_bound_equals_brute_force_on_random_graphs() -> None:
    rng = np.random.default_rng(20240)
    for _ in range(150):
        n_objects = int(rng.integers(1, 8))
        colors, shapes = int(rng.integers(1, 5)), int(rng.integers(1, 6))
        edges = [(int(rng.integers(colors)), int(rng.integers(shapes))) for _ in range(n_objects)]
        # Know some instances through whole known objects, as batch mode does.
        known_ids = [k for k in range(n_objects) if rng.random() < 0.25]
        names_c = {c: f"c{c}" for c in range(colors)}
        names_s = {s: f"s{s}" for s in range(shapes)}
        known = {k: (names_c[edges[k][0]], names_s[edges[k][1]]) for k in known_ids}
        kb = kb_for(edges, known)
        kc = {edges[k][0] for k in known_ids}
        ks = {edges[k][1] for k in known_ids}
        expected = brute_force(edges, kc, ks)
        assert lower_bound(kb) == expected, (edges, known_ids)
        unknown_edges = [(c, s) for c, s in edges]
        left = {c for c, _ in edges} - kc
        right = {s for _, s in edges} - ks
        assert edge_cover_bound(left, right, unknown_edges) == expected
