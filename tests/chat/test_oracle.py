"""The simulated human reads questions from ground truth with SPEC's semantics.

Every expected match below was worked out by hand from the hand-built scenes
(their regions, and the neighbor relations listed in PLUS_RELATIONS), not by
running the oracle.
"""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from curiobot.chat.sim.oracle import Labels, Oracle, OracleError
from curiobot.scenes.model import Scene, SceneObject
from curiobot.scenes.relations import relations


def obj(i: int, x: float, y: float, color: str, shape: str) -> SceneObject:
    return SceneObject(i, x, y, color, shape, 1.0, 0.0)


def oracle(scene: Scene, seed: int = 0, **options: object) -> Oracle:
    return Oracle(scene, np.random.default_rng(seed), **options)  # type: ignore[arg-type]


# A 900 x 600 canvas (not square, so width and height cannot be swapped
# unnoticed) with one object at the middle of each 3 x 3 cell; object id = the
# region index row * 3 + col.
GRID_COLORS = ("blue", "brown", "grey", "green", "orange", "pink", "red", "yellow", "black")
GRID_SHAPES = ("arrow", "circle", "cross", "heart", "hexagon", "moon", "octagon", "oval", "star")
GRID = Scene(
    900,
    600,
    tuple(
        obj(r * 3 + c, 150 + 300 * c, 100 + 200 * r, GRID_COLORS[r * 3 + c], GRID_SHAPES[r * 3 + c])
        for r in range(3)
        for c in range(3)
    ),
)
REGION_PHRASES = (
    "in the top left corner of the scene",
    "at the top center of the scene",
    "in the top right corner of the scene",
    "at the center left of the scene",
    "in the center of the scene",
    "at the center right of the scene",
    "in the bottom left corner of the scene",
    "at the bottom center of the scene",
    "in the bottom right corner of the scene",
)

# A "plus": C in the middle, N, S, W, E around it at distance 100. The outer
# four are on a circle around C, so the Delaunay triangulation is the four
# triangles around C: spokes of 100 and outer edges of 141, all within twice
# the median (about 121). Outer edges are diagonals, which carry two relations.
C, N, S, W, E = 0, 1, 2, 3, 4
PLUS = Scene(
    300,
    300,
    (
        obj(C, 150, 150, "red", "circle"),
        obj(N, 150, 50, "green", "heart"),
        obj(S, 150, 250, "blue", "cross"),
        obj(W, 50, 150, "orange", "trapezoid"),
        obj(E, 250, 150, "red", "star"),
    ),
)
# "a REL b", by hand from the vectors b -> a (N and S, W and E are no neighbors).
PLUS_RELATIONS = {
    (N, "above", C), (C, "below", N), (S, "below", C), (C, "above", S),
    (W, "left of", C), (C, "right of", W), (E, "right of", C), (C, "left of", E),
    (N, "above", W), (N, "right of", W), (W, "below", N), (W, "left of", N),
    (N, "above", E), (N, "left of", E), (E, "below", N), (E, "right of", N),
    (S, "below", W), (S, "right of", W), (W, "above", S), (W, "left of", S),
    (S, "below", E), (S, "left of", E), (E, "above", S), (E, "right of", S),
}  # fmt: skip


def test_plus_scene_relations_are_the_hand_computed_ones() -> None:
    xy = np.array([(o.x, o.y) for o in PLUS.objects])
    assert set(relations(xy)) == PLUS_RELATIONS


# --------------------------------------------------------------------------- global context


@pytest.mark.parametrize("region", range(9))
def test_each_region_names_its_one_object(region: int) -> None:
    o = oracle(GRID)
    q = f"What is the label of the object {REGION_PHRASES[region]}?"
    reading = o.read(q)
    assert reading.type == "object"
    assert reading.matches == (region,)
    assert reading.context.global_items[0].region == region
    reply = o.answer(q)
    assert reply.outcome == "answered"
    assert reply.target == region
    assert reply.labels == Labels.of(color=GRID_COLORS[region], shape=GRID_SHAPES[region])


def test_region_boundaries_follow_the_floor_formula() -> None:
    # x = width/3 is already the middle column; x = width and y = height clamp to the last.
    scene = Scene(
        900,
        600,
        (
            obj(0, 300, 200, "red", "circle"),  # row 1, col 1: center
            obj(1, 899.9, 0, "blue", "star"),  # row 0, col 2: top right
            obj(2, 0, 599.99, "green", "heart"),  # row 2, col 0: bottom left
            obj(3, 900, 600, "pink", "moon"),  # clamped to row 2, col 2
            obj(4, 299.99, 199.99, "grey", "oval"),  # row 0, col 0: top left
        ),
    )
    o = oracle(scene)
    expected = {4: (0,), 2: (1,), 6: (2,), 8: (3,), 0: (4,), 1: (), 3: (), 5: (), 7: ()}
    for region, ids in expected.items():
        assert o.read(f"What is the label of the object {REGION_PHRASES[region]}?").matches == ids


def test_two_objects_in_a_cell_is_ambiguous_and_an_empty_cell_matches_none() -> None:
    scene = Scene(
        900,
        600,
        (
            obj(0, 100, 100, "red", "circle"),
            obj(1, 200, 150, "blue", "star"),
            obj(2, 750, 500, "green", "heart"),
        ),
    )
    o = oracle(scene, natural=False)
    amb = o.answer("What is the color of the object in the top left corner of the scene?")
    assert amb.outcome == "ambiguous"
    assert amb.reading.matches == (0, 1)
    assert amb.labels is None and amb.target is None
    assert amb.text == "which one?"
    assert amb.intent == "clarify"
    none = o.answer("What is the label of the object in the center of the scene?")
    assert none.outcome == "no_match"
    assert none.reading.x == 0
    assert none.labels is None and none.target is None
    assert none.intent == "none"


# --------------------------------------------------------------------------- self context


@pytest.mark.parametrize(
    ("question", "matches"),
    [
        ("What is the label of the red circle?", (C,)),
        ("What is the color of the star?", (E,)),
        ("What is the shape of the green object?", (N,)),
        ("What is the label of the red object?", (C, E)),
        ("What is the shape of the red object?", (C, E)),  # x counts objects, for features too
        ("What is the label of the object?", (C, N, S, W, E)),
        ("What is the label of the blue star?", ()),
        ("What is the label of the mug?", ()),  # a label no truth object has
        ("What is the label of the red mug?", ()),
    ],
)
def test_self_context(question: str, matches: tuple[int, ...]) -> None:
    assert oracle(PLUS).read(question).matches == matches


def test_head_words_are_parsed_into_colors_shape_and_label() -> None:
    o = oracle(PLUS)
    head = o.read("What is the label of the red circle?").context.head
    assert (head.colors, head.shape, head.label) == (("red",), "circle", None)
    head = o.read("What is the label of the object?").context.head
    assert (head.colors, head.shape, head.label) == ((), None, None)
    head = o.read("What is the label of the red coffee mug?").context.head
    assert (head.colors, head.shape, head.label) == (("red",), None, "coffee mug")


def test_multiword_and_extended_colors_are_one_adjective() -> None:
    scene = Scene(
        600,
        600,
        (
            obj(0, 100, 100, "light blue", "circle"),
            obj(1, 500, 100, "blue", "circle"),
            obj(2, 300, 500, "purple", "star"),
        ),
    )
    o = oracle(scene, natural=False)
    light = o.read("What is the label of the light blue object?")
    assert light.context.head.colors == ("light blue",)
    assert light.matches == (0,)
    assert o.read("What is the label of the blue circle?").matches == (1,)
    assert o.read("What is the shape of the purple object?").matches == (2,)
    assert o.answer("What is the label of the light blue object?").text == "light blue circle"


# --------------------------------------------------------------------------- local context


@pytest.mark.parametrize(
    ("question", "matches"),
    [
        # each relation, with a unique answer
        ("What is the label of the object to the left of the red circle?", (W,)),
        ("What is the label of the object to the right of the red circle?", (E,)),
        ("What is the label of the object above the red circle?", (N,)),
        ("What is the label of the object below the red circle?", (S,)),
        ("What is the label of the object above the orange trapezoid?", (N,)),
        # a neighbor named by color only, by shape only
        ("What is the label of the object below the green object?", (C, W, E)),
        ("What is the label of the object above the cross?", (C, W, E)),
        ("What is the color of the object to the right of the orange object?", (C, N, S)),
        ("What is the label of the object to the left of the red star?", (C, N, S)),
        # only neighbors count: N is not a neighbor of S
        ("What is the label of the green object above the blue cross?", ()),
        # the neighbor is another object than the target
        ("What is the label of the red object to the left of the red object?", (C,)),
        ("What is the label of the red object to the right of the red object?", (E,)),
        ("What is the label of the circle to the left of the circle?", ()),
        # "the object" fits any neighbor; E is left of nothing
        ("What is the label of the object to the left of the object?", (C, N, S, W)),
        ("What is the label of the object above the mug?", ()),
        # self context of the target and the neighbor together
        ("What is the shape of the red object to the left of the red star?", (C,)),
    ],
)
def test_local_context(question: str, matches: tuple[int, ...]) -> None:
    assert oracle(PLUS).read(question).matches == matches


def test_local_item_is_parsed_with_its_relation_and_neighbor() -> None:
    reading = oracle(PLUS).read("What is the shape of the red object to the left of the red star?")
    (item,) = reading.context.local_items
    assert item.relation == "left of"
    assert (item.neighbor.colors, item.neighbor.shape) == (("red",), "star")
    assert item.phrase == "to the left of the red star"
    assert reading.context.head.colors == ("red",)


# --------------------------------------------------------------------------- combined items


@pytest.mark.parametrize(
    ("question", "matches"),
    [
        # two local items: {C, N, S} and {N}
        ("What is the label of the object to the left of the red star and above the red circle?",
         (N,)),
        # global then local; the target is never its own neighbor
        ("What is the label of the object at the top center of the scene and above the red circle?",
         (N,)),
        ("What is the label of the object in the center of the scene and above the red circle?",
         ()),
        ("What is the label of the object in the center of the scene and above the blue object?",
         (C,)),
        # self and global
        ("What is the label of the red object in the center of the scene?", (C,)),
        ("What is the label of the red object at the center right of the scene?", (E,)),
        # self, global and local (level 3)
        ("What is the color of the red object at the center right of the scene and to the right "
         "of the red circle?", (E,)),
        # two local items that no object satisfies together
        ("What is the label of the object above the cross and to the left of the red circle?",
         (W,)),
        ("What is the label of the object above the cross and below the cross?", ()),
    ],
)  # fmt: skip
def test_combined_items(question: str, matches: tuple[int, ...]) -> None:
    assert oracle(PLUS).read(question).matches == matches


# --------------------------------------------------------------------------- replies


def test_answers_only_what_is_asked() -> None:
    o = oracle(PLUS, natural=False)
    full = o.answer("What is the label of the object to the left of the red circle?")
    assert full.labels == Labels.of(color="orange", shape="trapezoid")
    assert full.labels.object == "orange trapezoid"
    assert full.text == "orange trapezoid"
    assert full.intent == "answer"
    color = o.answer("What is the color of the object to the left of the red circle?")
    assert color.labels == Labels.of(color="orange")
    assert color.labels.object is None
    assert color.text == "orange"
    shape = o.answer("What is the shape of the object to the left of the red circle?")
    assert shape.labels == Labels.of(shape="trapezoid")
    assert shape.text == "trapezoid"
    assert full.target == color.target == shape.target == W


def test_natural_ambiguous_reply_asks_which_and_gives_no_label() -> None:
    said: set[str] = set()
    for seed in range(30):
        reply = oracle(PLUS, seed).answer("What is the label of the object below the green heart?")
        assert reply.outcome == "ambiguous"
        assert "which" in reply.text.lower()
        assert reply.labels is None
        said.add(reply.text)
        words = set(re.findall(r"[a-z]+", reply.text.lower()))
        assert not words & {"two", "four", "five", "2", "3", "4"}  # the count, if said, is three
    assert any("three" in text for text in said)
    assert len(said) > 1


def test_dont_know_keeps_the_target_but_gives_no_label() -> None:
    reply = oracle(PLUS, dont_know=1.0).answer("What is the label of the red circle?")
    assert reply.outcome == "dont_know"
    assert reply.target == C
    assert reply.labels is None
    assert reply.intent == "dont_know"


# --------------------------------------------------------------------------- grammar errors


@pytest.mark.parametrize(
    "question",
    [
        "How big is the red circle?",
        "What is the weight of the red circle?",
        "What is the label of the red circle",  # no question mark
        "What is the label the red circle?",
        "What is the label of the object at the top of the scene?",  # SPEC never says this
        "What is the label of the object to the left of?",
        "What is the label of the object above red circle?",  # the neighbor lacks "the"
        "What is the label of the object and above the cross?",
        "What is the label of the object above the cross above the circle?",  # no "and"
        "What is the label of the object in the center of the scene and?",
        "What is the label of the red?",
        "What is the label of the big red circle?",  # "big" is no color
        "What is the label of the object, above the cross?",
        "What is the label of the object\nabove the cross and\nbelow the circle?!",
        "What is the label of?",
        "",
    ],
)
def test_grammar_errors_are_one_line_oracle_errors(question: str) -> None:
    o = oracle(PLUS)
    with pytest.raises(OracleError) as info:
        o.read(question)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("question outside the grammar")
    with pytest.raises(ValueError):  # OracleError is a ValueError
        o.answer(question)


def test_whitespace_and_capitals_do_not_matter() -> None:
    o = oracle(PLUS)
    q = "  what IS the label of the  object\tto the left of the Red Circle ?"
    assert o.read(q).matches == (W,)


@pytest.mark.parametrize(
    "options",
    [{"noise": 1.5}, {"noise": -0.1}, {"dont_know": 2.0}, {"noise": 0.5, "palette": ["red"]}],
)
def test_bad_settings_are_refused(options: dict[str, object]) -> None:
    with pytest.raises(OracleError):
        oracle(PLUS, **options)


# --------------------------------------------------------------------------- independence


def test_oracle_never_imports_core() -> None:
    """Not even indirectly: the layer contract (tests/test_layers.py) checks the imports
    of chat/sim; this checks what running the oracle loads."""
    code = (
        "import sys, numpy as np\n"
        "from curiobot.chat.sim.oracle import Oracle\n"
        "from curiobot.scenes.model import Scene, SceneObject\n"
        "s = Scene(90, 90, (SceneObject(0, 10, 10, 'red', 'circle', 1, 0),"
        " SceneObject(1, 80, 80, 'blue', 'star', 1, 0)))\n"
        "Oracle(s, np.random.default_rng(0)).answer('What is the label of the red object?')\n"
        "print(sorted(m for m in sys.modules if m.startswith('curiobot.core')))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


# --------------------------------------------------------------------------- yes/no questions


@pytest.mark.parametrize(
    ("question", "open_question"),
    [
        (
            "Is the color of the object in the center of the scene orange?",
            "What is the color of the object in the center of the scene?",
        ),
        (
            "Is the shape of the green object a heart?",
            "What is the shape of the green object?",
        ),
        (
            "Is the label of the object to the left of the red circle an orange trapezoid?",
            "What is the label of the object to the left of the red circle?",
        ),
        (
            "Is the label of the object to the right of the red circle a red object?",
            "What is the label of the object to the right of the red circle?",
        ),
    ],
)
def test_a_yes_no_question_draws_and_means_what_its_open_question_does(
    question: str, open_question: str
) -> None:
    """The noise policy's results rest on this: a verification question's reply
    names the same labels, from the same random numbers, as the open question's."""
    scene = PLUS if "circle" in question else GRID
    said = set()
    for seed in range(30):
        yes_no = oracle(scene, seed, noise=0.4).answer(question)
        plain = oracle(scene, seed, noise=0.4).answer(open_question)
        assert yes_no.outcome == plain.outcome == "answered"
        assert yes_no.labels == plain.labels
        assert yes_no.reading.question == open_question.lower()
        assert (
            yes_no.text == "Yes." or yes_no.text == "No, " + plain.text[:1].lower() + plain.text[1:]
        )
        said.add(yes_no.text == "Yes.")
    assert said == {True, False}  # noise 0.4 over 30 seeds gives both


def test_a_yes_no_question_is_answered_yes_only_for_the_true_label() -> None:
    q = "Is the color of the object in the center of the scene {}?"
    assert oracle(GRID).answer(q.format("orange")).text == "Yes."
    assert oracle(GRID).answer(q.format("red")).text.startswith("No, ")
    assert "orange" in oracle(GRID).answer(q.format("red")).text.lower()
    assert (
        oracle(GRID).answer("Is the shape of the green object an octagon?").text.startswith("No, ")
    )
    assert (
        oracle(PLUS)
        .answer("Is the label of the object in the center of the scene a red circle?")
        .text
        == "Yes."
    )
