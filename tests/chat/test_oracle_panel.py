"""The simulated human's panel: several person models, one answer only when all agree.

Expected readings below were worked out by hand from the coordinates, not by
running the readers.
"""

from __future__ import annotations

import numpy as np
import pytest

from curiobot.chat.sim.oracle import Oracle, OracleError, Order
from curiobot.chat.sim.readers import (
    DEFAULT_PANEL,
    GradedReader,
    NearestReader,
    PaperReader,
    SceneGeometry,
)
from curiobot.scenes.model import Scene, SceneObject


def obj(i: int, x: float, y: float, color: str, shape: str, scale: float = 10.0) -> SceneObject:
    return SceneObject(i, x, y, color, shape, scale, 0.0)


def panel_oracle(scene: Scene, panel=DEFAULT_PANEL) -> Oracle:
    return Oracle(scene, np.random.default_rng(0), panel=panel, natural=False)


# A red circle at the middle; a blue star straight to its left and close; a green heart
# up and to the left, farther; a yellow cross far to the right.
ROW = Scene(
    600,
    400,
    (
        obj(0, 300, 200, "red", "circle"),
        obj(1, 230, 205, "blue", "star"),
        obj(2, 170, 110, "green", "heart"),
        obj(3, 520, 190, "yellow", "cross"),
        obj(4, 300, 330, "pink", "moon"),
    ),
)


def test_the_grammar_reads_order_words_diagonals_closest_and_between() -> None:
    o = panel_oracle(ROW)
    r = o.read("What is the label of the leftmost red object?")
    assert r.context.order == Order("left", 1) and r.context.head.colors == ("red",)
    r = o.read("What is the color of the second object from the top?")
    assert r.context.order == Order("top", 2) and r.context.head.shape is None
    r = o.read("What is the shape of the third circle from the right in the center of the scene?")
    assert r.context.order == Order("right", 3) and r.context.global_items[0].region == 4
    r = o.read("What is the label of the object below and to the right of the green heart?")
    assert r.context.local_items[0].relation == "below right of"
    r = o.read("What is the label of the object closest to the red circle?")
    assert r.context.local_items[0].relation == "closest to"
    r = o.read("What is the label of the object between the blue star and the yellow cross?")
    item = r.context.local_items[0]
    assert item.relation == "between" and item.neighbor.shape == "star"
    assert item.other is not None and item.other.shape == "cross"
    r = o.read(
        "What is the label of the object between the green heart and the yellow cross "
        "and above the pink moon?"
    )
    assert [i.relation for i in r.context.local_items] == ["between", "above"]


@pytest.mark.parametrize(
    "question",
    [
        "What is the label of the second object?",
        "What is the label of the object between the red circle?",
        "What is the label of the object between the and the red circle?",
    ],
)
def test_malformed_new_phrases_are_refused(question: str) -> None:
    with pytest.raises(OracleError, match="outside the grammar"):
        panel_oracle(ROW).read(question)


def test_each_reader_reads_left_of_in_its_own_way() -> None:
    geo = SceneGeometry.of(ROW)
    reading = panel_oracle(ROW).read(
        "What is the label of the object to the left of the red circle?"
    )
    ctx = reading.context
    # Delaunay neighbours of the circle within 67.5 degrees of "left": the star (4 degrees
    # off the axis, 70 px away) and the heart (35 degrees, 158 px).
    assert PaperReader().resolve(ctx, geo) == (1, 2)
    # The star is the nearest object within 55 degrees.
    assert NearestReader().resolve(ctx, geo) == (1,)
    # Graded: the star scores 1 - 4/90 = 0.95; the heart (1 - 35/90) * sqrt(70/158) = 0.41.
    assert GradedReader().resolve(ctx, geo) == (1,)
    # Together the panel cannot agree, so the simulated human asks which one.
    assert panel_oracle(ROW).answer(reading.question).outcome == "ambiguous"


def test_the_panel_answers_when_every_reader_picks_the_same_object() -> None:
    o = panel_oracle(ROW)
    reply = o.answer("What is the label of the object closest to the red circle?")
    # The star is 70 px from the circle, the moon 130: every reader picks the star.
    assert reply.outcome == "answered" and reply.target == 1
    assert reply.text == "blue star"
    reply = o.answer("What is the label of the rightmost object?")
    assert reply.outcome == "answered" and reply.target == 3


def test_the_paper_only_oracle_keeps_the_papers_reading() -> None:
    o = Oracle(ROW, np.random.default_rng(0), natural=False)
    reading = o.read("What is the label of the object to the left of the red circle?")
    assert reading.matches == (1, 2) and reading.readers == ((1, 2),)
    assert o.answer(reading.question).outcome == "ambiguous"


def test_outline_readers_measure_extremes_by_the_edge_of_a_shape() -> None:
    # A big shape whose centre is right of a small one, but whose left edge is further left.
    scene = Scene(
        600,
        400,
        (obj(0, 100, 100, "red", "circle", 10.0), obj(1, 120, 300, "blue", "star", 40.0)),
    )
    geo = SceneGeometry.of(scene)
    ctx = panel_oracle(scene).read("What is the label of the leftmost object?").context
    assert NearestReader().resolve(ctx, geo) == (0,)
    assert NearestReader(outline=True).resolve(ctx, geo) == (1,)


def test_graded_readers_are_unsure_between_close_scores() -> None:
    # Two objects below the landmark, 10 degrees either side of the axis, equally far.
    scene = Scene(
        600,
        400,
        (
            obj(0, 300, 100, "red", "circle"),
            obj(1, 283, 198, "blue", "star"),
            obj(2, 317, 198, "green", "heart"),
        ),
    )
    geo = SceneGeometry.of(scene)
    ctx = panel_oracle(scene).read("What is the label of the object below the red circle?").context
    assert GradedReader().resolve(ctx, geo) == (1, 2)


# --------------------------------------------------------------------------- new phrases


def test_the_grammar_reads_bands_sizes_and_nearness() -> None:
    o = panel_oracle(ROW)
    r = o.read("What is the label of the leftmost red object in the top row?")
    assert r.context.order == Order("left", 1) and r.context.head.colors == ("red",)
    assert [b.band for b in r.context.band_items] == [0] and not r.context.global_items
    r = o.read("What is the color of the second object from the top in the left column?")
    assert r.context.order == Order("top", 2) and r.context.band_items[0].band == 3
    r = o.read("What is the shape of the red object nearest the top left corner of the scene?")
    assert r.context.order == Order("top left corner", 1) and r.context.head.colors == ("red",)
    r = o.read("What is the label of the object nearest the right edge of the scene?")
    assert r.context.order == Order("right edge", 1) and not r.context.items
    r = o.read("What is the label of the biggest circle in the center of the scene?")
    assert r.context.order == Order("biggest", 1) and r.context.head.shape == "circle"
    assert r.context.global_items[0].region == 4
    r = o.read("What is the label of the object to the right of the small red circle?")
    assert r.context.local_items[0].neighbor.adjectives == (("size", "small"), ("color", "red"))


@pytest.mark.parametrize(
    "question",
    [
        "What is the label of the object nearest the top of the scene?",
        "What is the label of the object in the top band?",
        "What is the label of the leftmost object in the top row of the scene?",
    ],
)
def test_malformed_bands_and_nearness_are_refused(question: str) -> None:
    with pytest.raises(OracleError, match="outside the grammar"):
        panel_oracle(ROW).read(question)


# A star of circumradius 30 (area 1,190 px), a circle of radius 22 (1,519 px), a small square.
SIZES = Scene(
    600,
    400,
    (
        obj(0, 100, 100, "red", "star", 30.0),
        obj(1, 300, 100, "blue", "circle", 22.0),
        obj(2, 500, 300, "green", "square", 10.0),
    ),
)


def test_readers_judge_size_by_area_or_by_extent() -> None:
    geo = SceneGeometry.of(SIZES)
    ctx = panel_oracle(SIZES).read("What is the label of the biggest object?").context
    assert PaperReader().resolve(ctx, geo) == (1,)  # the circle covers more
    assert NearestReader().resolve(ctx, geo) == (1,)
    # The star reaches further: 30 px against 22.
    assert NearestReader(size_by="extent").resolve(ctx, geo) == (0,)
    assert GradedReader(size_by="extent").resolve(ctx, geo) == (0,)
    # By area the star scores 1,190 / 1,519 = 0.78 of the circle: just below unsure.
    assert GradedReader().resolve(ctx, geo) == (1,)
    assert GradedReader(unsure=0.7).resolve(ctx, geo) == (0, 1)
    ctx = panel_oracle(SIZES).read("What is the label of the smallest object?").context
    assert all(
        r.resolve(ctx, geo) == (2,) for r in (PaperReader(), NearestReader(size_by="extent"))
    )


def test_readers_measure_nearness_to_a_corner_in_their_own_way() -> None:
    # Object 0 on the left edge, object 1 deep in the corner: 60.8 against 63.6 px in
    # a straight line, 70 against 90 city-block, but 60 against 45 by the larger offset.
    scene = Scene(
        600,
        400,
        (
            obj(0, 10, 60, "red", "circle", 5.0),
            obj(1, 45, 45, "blue", "star", 5.0),
            obj(2, 400, 300, "green", "heart", 5.0),
        ),
    )
    geo = SceneGeometry.of(scene)
    question = "What is the label of the object nearest the top left corner of the scene?"
    ctx = panel_oracle(scene).read(question).context
    assert PaperReader().resolve(ctx, geo) == (0,)
    assert NearestReader(metric="city").resolve(ctx, geo) == (0,)
    assert NearestReader(metric="max").resolve(ctx, geo) == (1,)
    # (60.8 / 63.6) ** 2 = 0.91 of the best: the graded reader is unsure.
    assert GradedReader().resolve(ctx, geo) == (0, 1)
    assert panel_oracle(scene).answer(question).outcome == "ambiguous"


def test_bands_are_exact_rows_for_some_readers_and_soft_for_others() -> None:
    # The top row ends at y = 160: object 1 lies 10 px below it, and further left.
    scene = Scene(
        600,
        480,
        (
            obj(0, 100, 150, "red", "circle"),
            obj(1, 50, 170, "blue", "star"),
            obj(2, 300, 100, "green", "heart"),
            obj(3, 300, 400, "pink", "moon"),
        ),
    )
    geo = SceneGeometry.of(scene)
    question = "What is the label of the leftmost object in the top row?"
    ctx = panel_oracle(scene).read(question).context
    assert PaperReader().resolve(ctx, geo) == (0,)
    assert NearestReader().resolve(ctx, geo) == (0,)
    # Softly, object 1 is still in the top row (0.58), and 50 px ahead of object 0.
    assert GradedReader().resolve(ctx, geo) == (1,)
    assert panel_oracle(scene).answer(question).outcome == "ambiguous"


def test_a_question_about_a_marked_object_is_answered_about_that_object() -> None:
    o = panel_oracle(ROW)
    reply = o.answer_marked("What is the label of the object I marked?", 3)
    assert reply.outcome == "answered" and reply.target == 3 and reply.text == "yellow cross"
    reply = o.answer_marked("What is the color of the object I marked?", 4)
    assert reply.labels is not None and reply.labels.features == (("color", "pink"),)
    with pytest.raises(OracleError):
        o.answer_marked("What is the label of the object I marked?", 99)
