"""SPEC's lower bound: minimum edge cover of unknown colour and shape instances."""

from __future__ import annotations

from itertools import combinations

import pytest
from _core_support import TFEATURES, build
from hypothesis import given, settings
from hypothesis import strategies as st

from curiobot.core import Answer, KnowledgeBase, lower_bound


def _kb(pairs, knows: str = "") -> KnowledgeBase:
    rows = [(20 + 30 * k, 40 + 25 * (k % 3), c, s) for k, (c, s) in enumerate(pairs)]
    return KnowledgeBase.from_scene(build(rows).scene, features=TFEATURES, knows=knows)


@pytest.mark.parametrize(
    ("pairs", "knows", "bound"),
    [
        ([("red", "circle"), ("blue", "square")], "", 2),  # a perfect matching
        ([("red", "circle"), ("red", "square"), ("blue", "circle")], "", 2),  # path r-c, r-s, b-c
        ([("red", "circle"), ("red", "square"), ("red", "star")], "", 3),  # a star: matching 1
        ([("red", "circle"), ("red", "square"), ("red", "star")], "red", 3),  # singletons only
        ([("red", "circle"), ("red", "circle"), ("blue", "circle")], "", 2),
        ([("red", "circle"), ("blue", "square")], "red circle, blue square", 0),
        ([("red", "circle"), ("blue", "square"), ("green", "star"), ("green", "circle")], "", 3),
    ],
)
def test_lower_bound_on_hand_made_graphs(pairs, knows, bound) -> None:
    assert lower_bound(_kb(pairs, knows)) == bound


def test_objects_labeled_by_name_need_nothing() -> None:
    kb = _kb([("red", "circle"), ("blue", "square")])
    kb.apply(1, Answer.of(object="mug"))
    assert lower_bound(kb) == 1  # the red circle: one object question teaches both instances
    kb2 = _kb([("red", "circle"), ("blue", "square"), ("blue", "star")])
    kb2.apply(2, Answer.of(object="mug"))
    # The blue star is a "mug": left are red, circle, blue and square: two questions.
    assert lower_bound(kb2) == 2


def _brute(kb: KnowledgeBase) -> int:
    """Fewest US objects whose unknown instances cover all unknown instances of US objects."""
    lab, us = kb.labeled_mask(), ~kb.ls_mask()
    need = {
        (i, int(kb.instances[i, j]))
        for j in range(kb.m)
        if us[j]
        for i in range(2)
        if not lab[i, j]
    }
    covers = [
        {(i, int(kb.instances[i, j])) for i in range(2) if not lab[i, j]}
        for j in range(kb.m)
        if us[j]
    ]
    for size in range(len(covers) + 1):
        for pick in combinations(covers, size):
            if set().union(*pick) >= need:
                return size
    raise AssertionError


@settings(max_examples=150)
@given(
    pairs=st.lists(
        st.tuples(
            st.sampled_from(["red", "blue", "green", "pink"]),
            st.sampled_from(["circle", "square", "star"]),
        ),
        min_size=1,
        max_size=8,
    ),
    knows=st.sampled_from(["", "red", "circle", "blue star"]),
)
def test_lower_bound_equals_brute_force(pairs, knows) -> None:
    kb = _kb(pairs, knows)
    assert lower_bound(kb) == _brute(kb)


def test_the_bound_is_an_exact_cover_with_three_features() -> None:
    """Size makes the cover a hypergraph one; the bound is still the fewest questions."""
    import numpy as np
    from test_core_size import SIZE

    from curiobot.core.features import ObjectField

    rng = np.random.default_rng(7)
    area = {"small": 100.0, "large": 1000.0}
    for _ in range(60):
        n_objects = int(rng.integers(1, 8))
        rows = [
            (str(rng.choice(["red", "blue", "green"])), str(rng.choice(["circle", "star"])),
             str(rng.choice(["small", "large"])))
            for _ in range(n_objects)
        ]  # fmt: skip
        truth = build([(20 + 30 * k, 40 + 25 * (k % 3), c, s) for k, (c, s, _) in enumerate(rows)])
        objs = tuple(
            type(o)(**{**{f: getattr(o, f) for f in o.__slots__}, "area": area[rows[k][2]]})
            for k, o in enumerate(truth.scene.objects)
        )
        scene = type(truth.scene)(truth.scene.width, truth.scene.height, objs)
        kb = KnowledgeBase.from_scene(scene, features=(*TFEATURES, SIZE))
        assert isinstance(TFEATURES[0].instances, ObjectField)
        need = {(i, k) for row in rows for i, k in enumerate(row)}
        teach = {frozenset(enumerate(row)) for row in rows}
        best = next(
            size
            for size in range(1, len(teach) + 1)
            for pick in combinations(teach, size)
            if set().union(*pick) >= need
        )
        assert lower_bound(kb) == best, rows
