"""Candidate generation: a hand-enumerated scene, Algorithm 1's edge cases, the grammar,
and x checked against a brute-force reading of SPEC's semantics."""

from __future__ import annotations

import contextlib
import re

import numpy as np
import pytest
from _core_support import TFEATURES, build
from hypothesis import given, settings
from hypothesis import strategies as st

from curiobot.core import Answer, KnowledgeBase
from curiobot.core.queries import PAPER_KINDS, generate, templates
from curiobot.core.readings.paper import CandidateIndex
from curiobot.scenes.relations import relations

# Three objects in a row (collinear: the neighbours are A-B and B-C, and every
# relation is purely left/right). The robot knows "red" only.
#   A (0) red circle, center left   B (1) blue square, center   C (2) red square, center right
ROW = [(50, 150, "red", "circle"), (150, 150, "blue", "square"), (250, 150, "red", "square")]

CL, CR, CE = (
    f"{where} of the scene"
    for where in ("at the center left", "at the center right", "in the center")
)
LR = "to the left of the red object"
RR = "to the right of the red object"


def _c(level: int, kind: str, qtype: str, target: int, rest: str, x: int) -> tuple:
    word = "label" if qtype == "object" else qtype
    return (level, kind, qtype, target, f"What is the {word} of the {rest}?", x)


EXPECTED_ROW: set[tuple] = set()
for _t in ("object", "shape"):  # A and C: colour known
    for _s, _cell in ((0, CL), (2, CR)):
        EXPECTED_ROW |= {
            _c(1, "self", _t, _s, "red object", 2),
            _c(1, "global", _t, _s, f"object {_cell}", 1),
            _c(2, "self_global", _t, _s, f"red object {_cell}", 1),
        }
for _t in ("object", "color", "shape"):  # B: nothing known about it
    EXPECTED_ROW |= {
        _c(1, "global", _t, 1, f"object {CE}", 1),
        _c(1, "local", _t, 1, f"object {LR}", 1),
        _c(1, "local", _t, 1, f"object {RR}", 1),
        _c(2, "local_global", _t, 1, f"object {CE} and {LR}", 1),
        _c(2, "local_global", _t, 1, f"object {CE} and {RR}", 1),
        _c(2, "two_local", _t, 1, f"object {LR} and {RR}", 1),
        _c(3, "global_two_local", _t, 1, f"object {CE} and {LR} and {RR}", 1),
    }
L = "What is the label of the"


def _row_kb(knows: str = "red") -> KnowledgeBase:
    return KnowledgeBase.from_scene(build(ROW).scene, features=TFEATURES, knows=knows)


def _summary(queries) -> set[tuple]:
    return {(q.level, q.kind, q.type, q.target, q.text, q.matches) for q in queries}


def test_row_scene_relations_are_as_drawn() -> None:
    xy = np.array([(x, y) for x, y, _, _ in ROW], dtype=float)
    assert set(relations(xy)) == {
        (0, "left of", 1),
        (1, "right of", 0),
        (1, "left of", 2),
        (2, "right of", 1),
    }


def test_hand_enumerated_candidates_per_level() -> None:
    got = _summary(generate(_row_kb()))
    assert got == EXPECTED_ROW
    for level in (1, 2, 3):
        by_level = {c for c in got if c[0] == level}
        assert by_level == {c for c in EXPECTED_ROW if c[0] == level}
    assert len(got) == 17 + 13 + 3


@pytest.mark.parametrize("max_level", [1, 2])
def test_max_level_cuts_the_table(max_level: int) -> None:
    got = _summary(generate(_row_kb(), max_level=max_level))
    assert got == {c for c in EXPECTED_ROW if c[0] <= max_level}


def test_global_context_switched_off() -> None:
    got = _summary(generate(_row_kb(), use_global=False))
    assert got == {c for c in EXPECTED_ROW if "global" not in c[1]}


def test_no_describable_context_means_no_query() -> None:
    kb = _row_kb(knows="")
    assert generate(kb, use_global=False) == ()
    # With global context every object can still be described by its cell.
    assert {q.target for q in generate(kb)} == {0, 1, 2}
    assert {q.kind for q in generate(kb)} == {"global"}


def test_labeled_object_gets_no_object_query() -> None:
    truth = build(ROW)
    kb = KnowledgeBase.from_scene(
        truth.scene, features=TFEATURES, known_objects={0: truth.answer(0)}
    )
    queries = generate(kb)
    assert kb.label_of(0) == "red circle"
    assert not [q for q in queries if q.target == 0]  # every feature is known too
    # A non-compositional label: no object query, but its features can be asked about.
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="")
    kb.apply(1, Answer.of(object="mug"))
    about_b = [q for q in generate(kb) if q.target == 1]
    assert about_b and all(q.type in ("color", "shape") for q in about_b)
    assert "What is the color of the mug?" in {q.text for q in about_b}
    # Its neighbours can now be described through it.
    assert f"{L} object to the left of the mug?" in {q.text for q in generate(kb)}


def test_two_nouns_are_never_combined() -> None:
    truth = build(ROW)
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="square")
    kb.apply(1, Answer.of(object="box"))  # B: shape square known AND object label "box"
    texts = {q.text for q in generate(kb)}
    assert not [t for t in texts if "square box" in t or "box square" in t]
    assert "What is the color of the box?" in texts
    assert "What is the color of the square?" in texts


GRAMMAR = re.compile(
    r"^What is the (label|color|shape) of the (?P<head>[a-z]+( [a-z]+)*?)"
    r"(?P<items>( (in|at) the [a-z ]+ of the scene)?"
    r"(( and)? (to the left of|to the right of|above|below) the [a-z]+( [a-z]+)*?)*)\?$"
)


def test_every_text_follows_the_grammar_and_uses_spec_phrases() -> None:
    phrases = templates()
    assert phrases.regions[0] == "in the top left corner of the scene"
    assert phrases.regions[1] == "at the top center of the scene"
    assert phrases.regions[8] == "in the bottom right corner of the scene"
    truth = build(
        [
            (40, 40, "red", "circle"),
            (150, 45, "blue", "square"),
            (260, 40, "red", "square"),
            (45, 150, "green", "star"),
            (150, 150, "pink", "star"),
            (255, 155, "green", "circle"),
            (40, 260, "blue", "star"),
            (150, 255, "red", "circle"),
            (260, 260, "yellow", "cross"),
        ]
    )
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows="red star, green square")
    queries = generate(kb)
    assert {q.kind for q in queries} >= {k.name for k in PAPER_KINDS if k.n_self < 2}
    for q in queries:
        assert GRAMMAR.match(q.text), q.text
        assert q.text.count(" of the scene") == (q.context.region is not None)
        n_items = len(q.context.local) + (q.context.region is not None)
        assert q.text.count(" and ") == max(0, n_items - 1)
        assert q.matches >= 1  # the target always fits its own description


# --- x against a brute-force reading of SPEC's semantics ------------------


def _fits(kb: KnowledgeBase, j: int, parts) -> bool:
    for name, label in parts:
        have = (
            kb.label_of(kb.ids[j])
            if name == "object"
            else kb.feature_label_at(kb.feature_index(name), j)
        )
        if have != label:
            return False
    return True


def _brute_x(kb: KnowledgeBase, q) -> int:
    rel = set(kb.relations)
    regions = kb.regions
    count = 0
    for o in range(kb.m):
        if not _fits(kb, o, q.context.self_items):
            continue
        if q.context.region is not None and regions[o] != q.context.region:
            continue
        ok = all(
            any(
                (o, li.relation, nb) in rel and _fits(kb, nb, li.neighbor)
                for nb in range(kb.m)
                if nb != o
            )
            for li in q.context.local
        )
        count += ok
    return count


COLORS = ("red", "blue", "green", "pink")
SHAPES = ("circle", "square", "star", "cross")


@st.composite
def scenes(draw):
    m = draw(st.integers(2, 9))
    cells = draw(
        st.lists(
            st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=m, max_size=m, unique=True
        )
    )
    rows = [
        (25 + 50 * cx, 25 + 50 * cy, draw(st.sampled_from(COLORS)), draw(st.sampled_from(SHAPES)))
        for cx, cy in cells
    ]
    return build(rows)


def _signature(index: CandidateIndex) -> set[tuple]:
    rows, types = index.candidate_rows()
    return {
        (q.type, q.target, q.context, q.matches, q.level, q.kind, q.text)
        for q in (index.query(int(r), int(t)) for r, t in zip(rows, types, strict=True))
    }


@settings(max_examples=60)
@given(
    truth=scenes(),
    knows=st.sampled_from(["", "red", "square", "red circle, blue star", "green cross"]),
)
def test_matches_equal_brute_force(truth, knows) -> None:
    kb = KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows=knows)
    for q in generate(kb):
        assert q.matches == _brute_x(kb, q), q.text


@settings(max_examples=120)
@given(truth=scenes(), data=st.data())
def test_incremental_index_equals_a_fresh_one(truth, data) -> None:
    """After every update (including undo, forget, non-compositional labels and
    a second instance reusing a label), the kept index equals one built anew."""
    kb = KnowledgeBase.from_scene(
        truth.scene, features=TFEATURES, knows=data.draw(st.sampled_from(["", "red"]))
    )
    index = CandidateIndex(kb)
    for _ in range(data.draw(st.integers(1, 6))):
        op = data.draw(
            st.sampled_from(
                ["answer", "answer", "answer", "object", "reuse", "relabel", "undo", "forget"]
            )
        )
        oid = data.draw(st.sampled_from(kb.ids))
        if op == "answer":
            kb.apply(oid, truth.answer(oid))
        elif op == "object":
            kb.apply(oid, Answer.of(object=data.draw(st.sampled_from(["mug", "box"]))))
        elif op == "reuse":
            kb.apply(oid, Answer.of(color="red"))
        elif op == "relabel":
            j = kb.index_of(oid)
            kb.relabel(
                "color", int(kb.instances[0, j]), data.draw(st.sampled_from(["red", "teal"]))
            )
        elif op == "undo":
            kb.undo()
        elif kb.known_labels():
            label = data.draw(st.sampled_from(kb.known_labels()))
            with contextlib.suppress(ValueError):
                kb.forget(label)
        index.sync()
        assert _signature(index) == _signature(CandidateIndex(kb))


def test_a_name_of_its_own_takes_the_nouns_place_in_a_description() -> None:
    """An object labeled "mug" whose shape is known too is "the black mug", not an error
    (a knowledge file holding both once stopped every session at its first question)."""
    from curiobot.core.features import DEFAULT_FEATURES
    from curiobot.core.queries import templates

    parts = (("color", "black"), ("shape", "oval"), ("object", "mug"))
    assert templates().head(DEFAULT_FEATURES, parts) == "black mug"
    assert templates().head(DEFAULT_FEATURES, (("object", "mug"),)) == "mug"
