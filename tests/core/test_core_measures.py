"""The measures of Sec. 3.2: hand-computed beta and gamma, delta ties broken by alpha,
and the vectorised beta table checked against applying each answer for real."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _core_support import TFEATURES, build
from hypothesis import given, settings
from hypothesis import strategies as st

from curiobot.core import Answer, Engine, KnowledgeBase
from curiobot.core.measures import beta_table, current_beta, gain_table, gamma
from curiobot.core.strategies import choose

# A red circle, B red square, C blue square, D green star; the robot knows "red circle".
FOUR = [(50, 50, "red", "circle"), (250, 50, "red", "square"), (50, 250, "blue", "square"),
        (250, 250, "green", "star")]  # fmt: skip
A, B, C, D = 0, 1, 2, 3
OBJ, COLOR, SHAPE = 0, 1, 2


def _four() -> tuple[KnowledgeBase, object]:
    truth = build(FOUR)
    return KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red circle"), truth


def test_gamma_hand_values() -> None:
    assert gamma(0) == 0.0
    assert gamma(1) == 0.5
    assert gamma(2) == pytest.approx(0.5 * math.exp(-0.5))
    assert gamma(5) == pytest.approx(0.5 * math.exp(-2.0))
    assert gamma(5) == pytest.approx(0.0676676416, rel=1e-9)
    arr = gamma(np.array([0, 1, 2, 5]))
    assert arr == pytest.approx([0.0, 0.5, 0.30326532985, 0.06766764161])


def test_beta_on_four_objects_before_and_after_an_answer() -> None:
    kb, truth = _four()
    # |LF_color| = 2 (A, B are red), |LF_shape| = 1 (A), |LS| = 1 (A): 2 * 1 * 1.
    assert (kb.lf_counts(), kb.ls_count(), current_beta(kb)) == ((2, 1), 1, 2)
    t = beta_table(kb)
    # Object question about C ("blue square"): blue labels C, square labels B and C;
    # then |LF| = (3, 3) and LS = {A, B, C}: 3 * 3 * 3 = 27.
    assert t[C, OBJ] == 27
    assert t[C, COLOR] == 3 * 1 * 1  # blue only: no object completes
    assert t[C, SHAPE] == 2 * 3 * 2  # square labels B and C; B becomes "red square"
    assert t[B, OBJ] == t[B, SHAPE] == 2 * 3 * 2
    assert t[D, OBJ] == 3 * 2 * 2
    assert (t[D, COLOR], t[D, SHAPE]) == (3 * 1 * 1, 2 * 2 * 1)
    # The paper's value divides by m^(n+1) = 64.
    kb.apply(C, truth.answer(C))
    assert (kb.lf_counts(), kb.ls_count(), current_beta(kb)) == ((3, 3), 3, 27)
    t = beta_table(kb)
    assert t[D, OBJ] == 64  # everything known: beta = 1
    assert (t[D, COLOR], t[D, SHAPE]) == (4 * 3 * 3, 3 * 4 * 3)
    gains = gain_table(kb)
    assert gains[D, OBJ] == 3  # D's colour, shape and object label


def test_delta_ties_are_broken_by_alpha() -> None:
    # Pure chain: equal scores, different alpha -> the lower alpha wins.
    assert choose(np.array([1.0, 1.0, 0.5]), np.array([2, 1, 1]), seed=0) == 1
    assert choose(np.array([1.0, 2.0, 2.0]), np.array([1, 3, 2]), seed=0) == 2
    # In a scene: the object question about B (blue square, in the middle of
    # two red objects) has the best beta; all its contexts match only B, so
    # levels 1, 2 and 3 tie on delta, and a level-1 question is chosen.
    truth = build([(50, 150, "red", "circle"), (150, 150, "blue", "square"),
                   (250, 150, "red", "square")])  # fmt: skip
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red")
    for seed in range(5):
        engine = Engine(kb, "proposed", seed=seed, top=7)
        sel = engine.ask()
        assert sel is not None
        assert (sel.query.type, sel.query.target, sel.alpha, sel.x) == ("object", 1, 1, 1)
        assert sel.beta == pytest.approx(12 / 27)
        assert sel.delta == pytest.approx(12 / 27 * 0.5)
        tied = [s for s in sel.ranking if s.delta == sel.delta]
        assert [s.alpha for s in tied] == sorted(s.alpha for s in tied)
        assert {s.alpha for s in tied} == {1, 2, 3}


COLORS = ("red", "blue", "green")
SHAPES = ("circle", "square", "star")


@settings(max_examples=80)
@given(data=st.data())
def test_beta_table_equals_applying_the_answer(data) -> None:
    m = data.draw(st.integers(1, 8))
    rows = [
        (20 + 37 * k, 30 + 29 * (k % 3), data.draw(st.sampled_from(COLORS)),
         data.draw(st.sampled_from(SHAPES)))
        for k in range(m)
    ]  # fmt: skip
    truth = build(rows)
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="")
    for oid in data.draw(st.lists(st.sampled_from(kb.ids), max_size=3)):
        kb.apply(oid, Answer.of(**{data.draw(st.sampled_from(["color", "shape"])): "known"}))
    table = beta_table(kb)
    gains = gain_table(kb)
    before = kb.ls_count() + sum(kb.lf_counts())
    lab, ls = kb.labeled_mask().copy(), kb.ls_mask().copy()
    for j, oid in enumerate(kb.ids):
        asks = ([(0, Answer.of(color="new-c", shape="new-s"))] if not ls[j] else []) + [
            (i + 1, Answer.of(**{f.name: "new"}))
            for i, f in enumerate(kb.features)
            if not lab[i, j]
        ]
        for col, answer in asks:
            kb.apply(oid, answer)
            assert table[j, col] == current_beta(kb)
            assert gains[j, col] == kb.ls_count() + sum(kb.lf_counts()) - before
            assert kb.undo()
