"""The human reading's ways to point without pointing beyond its first phrases.

Orders within a row or a column of the grid, by size and by nearness to a
corner, the center or an edge of the scene; sizes said where the robot
perceives them; two relations read together as filters. Each has a strict
reading for the target and a lenient one for every other object; the
expected readings were worked out by hand from the coordinates.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from _core_support import TFEATURES, Truth, build

from curiobot.core.features import FEATURES
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.queries import KINDS, Context, OrderItem, templates
from curiobot.core.readings.geometry import (
    DEFAULT_THRESHOLDS,
    graded_scores,
    grown_bands,
    near_leader,
    near_measures,
    size_extreme,
    strict_bands,
)
from curiobot.core.readings.human import HumanIndex
from curiobot.scenes.model import PerceivedScene

TH = DEFAULT_THRESHOLDS


def _kb(truth: Truth | PerceivedScene, knows: str = "", features=TFEATURES) -> KnowledgeBase:
    scene = truth.scene if isinstance(truth, Truth) else truth
    return KnowledgeBase.from_scene(scene, features=features, knows=knows)


def _texts(kb: KnowledgeBase, target: int) -> set[str]:
    index = HumanIndex(kb)
    rows, types = index.candidate_rows()
    out = set()
    for r, t in zip(rows.tolist(), types.tolist(), strict=True):
        query = index.query(r, t)
        assert query.matches == 1
        if query.target == target and query.type == "object":
            out.add(query.text)
    return out


def _sized(truth: Truth, areas: dict[int, float]) -> PerceivedScene:
    """The scene with some objects' areas changed (the rest keep 100 px)."""
    objects = tuple(replace(o, area=areas.get(o.id, o.area)) for o in truth.scene.objects)
    return replace(truth.scene, objects=objects)


# --- geometry ------------------------------------------------------------------


def test_bands_are_rows_and_columns_with_margins() -> None:
    xy = np.array([(50.0, 50.0), (150.0, 95.0), (250.0, 290.0)])
    rows, cols = strict_bands(xy, 300, 300, 0.06)
    # Object 1 is 5 px above the line between the top and middle rows: in no row strictly.
    assert rows.tolist() == [0, -1, 2]
    assert cols.tolist() == [3, 4, 5]
    grown = grown_bands(xy, 300, 300, 0.06)
    assert grown[0].tolist() == [True, True, False]  # the top row grown by 18 px
    assert grown[1].tolist() == [False, True, False]  # ... and the middle row
    assert grown[5].tolist() == [False, False, True]  # the right column


def test_the_biggest_leads_by_area_and_by_extent() -> None:
    members = np.arange(3)
    sizes = np.array([[400.0, 200.0, 100.0], [400.0, 220.0, 110.0]])
    assert size_extreme(sizes, members, "biggest", TH) == 0  # 2 x, 1.8 x
    assert size_extreme(sizes, members, "smallest", TH) == 2
    # A reader who goes by extent sees object 1 nearly as big as object 0.
    sizes[1, 1] = 300.0
    assert size_extreme(sizes, members, "biggest", TH) == -1
    # ...or even bigger: the measures disagree on the biggest.
    sizes[1, 1] = 500.0
    assert size_extreme(sizes, members, "biggest", TH) == -1
    assert size_extreme(sizes, np.arange(1), "biggest", TH) == -1  # a lone object
    assert size_extreme(np.full((2, 3), np.nan), members, "biggest", TH) == -1  # unmeasured


def test_nearness_to_a_corner_holds_under_every_measure() -> None:
    radii = np.full(3, 5.0)
    # Object 1 is 2.4 x nearer the top left corner than object 0.
    xy = np.array([(100.0, 100.0), (40.0, 40.0), (200.0, 200.0)])
    measures, side = near_measures(xy, radii, "top left corner", 300, 300)
    assert measures.shape == (6, 3) and side == 300
    assert near_leader(measures, side, np.arange(3), TH) == 1
    # Only 1.3 x nearer in a straight line: not clearly nearer.
    xy[0] = (52.0, 52.0)
    measures, side = near_measures(xy, radii, "top left corner", 300, 300)
    assert near_leader(measures, side, np.arange(3), TH) == -1
    # 1.5 x nearer in a straight line, but object 0 lies along the left edge and
    # object 1 deep in the corner: by the larger of the two offsets (40 against 44
    # px) a reader who looks for the one "most in the corner" may take either.
    xy = np.array([(5.0, 40.0), (44.0, 44.0), (200.0, 200.0)])
    measures, side = near_measures(xy, radii, "top left corner", 300, 300)
    assert measures[0, 1] > 1.5 * measures[0, 0]
    assert near_leader(measures, side, np.arange(3), TH) == -1


def test_nearness_to_an_edge_needs_a_ratio_and_a_margin() -> None:
    radii = np.array([5.0, 5.0, 5.0])
    xy = np.array([(100.0, 10.0), (200.0, 40.0), (150.0, 150.0)])
    measures, side = near_measures(xy, radii, "top edge", 300, 300)
    assert measures.shape == (2, 3) and side == 300
    assert near_leader(measures, side, np.arange(3), TH) == 0
    # 4 x as far from the edge, but only 6 px farther: no reader sees it at a glance.
    xy[1] = (200.0, 16.0)
    measures, side = near_measures(xy, radii, "top edge", 300, 300)
    assert near_leader(measures, side, np.arange(3), TH) == -1


def test_two_relations_are_graded_by_the_product_of_their_scores() -> None:
    xy = np.array([(100.0, 100.0), (100.0, 160.0), (160.0, 100.0)])
    below = graded_scores(xy, 0, "below", 1.0)
    assert below[0] == 0.0  # the landmark itself
    assert below[1] > 0.0 and below[2] == 0.0  # straight below; 90 degrees off
    farther = graded_scores(xy, 0, "below", 2.0)
    assert farther[1] == pytest.approx(below[1] / 60.0)


# --- the index ---------------------------------------------------------------------

# Seven alike objects: one deep in the top left corner, one nearer the corner's
# edges than it on each side (so it is neither leftmost nor topmost), another in
# its cell (so the cell alone does not name it), the rest far off.
CORNER = [
    (45, 45, "red", "circle"),
    (30, 150, "red", "circle"),
    (150, 30, "red", "circle"),
    (85, 85, "red", "circle"),
    (250, 250, "red", "circle"),
    (270, 160, "red", "circle"),
    (160, 270, "red", "circle"),
]


def test_the_object_nearest_a_corner_is_named_by_it() -> None:
    texts = _texts(_kb(build(CORNER)), 0)
    assert "What is the label of the object nearest the top left corner of the scene?" in texts
    assert "What is the label of the leftmost object?" not in texts
    assert "What is the label of the object in the top left corner of the scene?" not in texts
    # With the cell's other object 1.3 x as far from the corner, it is not clear.
    near = [*CORNER[:3], (60, 60, "red", "circle"), *CORNER[4:]]
    texts = _texts(_kb(build(near)), 0)
    assert "What is the label of the object nearest the top left corner of the scene?" not in texts


def test_an_order_counts_within_a_row() -> None:
    # The top row: object 1 first from the left; object 0 behind it, object 2 far
    # right, each of them sharing its cell with another (so no cell names them).
    objects = [
        (60, 40, "red", "circle"),
        (20, 70, "red", "circle"),
        (250, 30, "red", "circle"),
        (270, 70, "red", "circle"),
        (20, 200, "red", "circle"),
        (150, 150, "red", "circle"),
        (150, 260, "red", "circle"),
    ]
    texts = _texts(_kb(build(objects)), 0)
    assert "What is the label of the second object from the left in the top row?" in texts
    # An object just below the row's line and between them: some readers count it.
    crowded = [*objects, (40, 110, "red", "circle")]
    texts = _texts(_kb(build(crowded)), 0)
    assert "What is the label of the second object from the left in the top row?" not in texts


def test_perceived_sizes_are_said_where_the_scene_has_two() -> None:
    objects = [
        (50, 50, "red", "hexagon"),
        (250, 50, "red", "hexagon"),
        (150, 150, "blue", "hexagon"),
        (50, 250, "green", "hexagon"),
        (250, 250, "green", "hexagon"),
    ]
    truth = build(objects)
    knows = "red hexagon"
    # All alike in size: no size words.
    assert not any("small" in t or "large" in t for t in _texts(_kb(truth, knows), 2))
    # One large object and the rest small (radii 2 x apart): "the large object".
    scene = _sized(truth, {0: 400.0, 2: 400.0})
    texts = _texts(_kb(scene, knows), 2)
    assert "What is the label of the large object?" not in texts  # object 0 is large too
    scene = _sized(truth, {2: 400.0})
    texts = _texts(_kb(scene, knows), 2)
    assert "What is the label of the large object?" in texts
    # A third, middle size: "the large object" may be taken for the medium one.
    scene = _sized(truth, {2: 400.0, 3: 200.0})
    texts = _texts(_kb(scene, knows), 2)
    assert "What is the label of the large object?" not in texts
    assert not any("medium" in t for t in texts)


def test_a_landmark_is_named_by_its_size_when_its_labels_fit_two() -> None:
    objects = [
        (150, 60, "red", "hexagon"),  # the large red hexagon
        (150, 150, "blue", "hexagon"),  # the target, straight below it
        (30, 90, "red", "hexagon"),  # far off to the side of "below"
        (270, 90, "green", "hexagon"),
    ]
    scene = _sized(build(objects), {0: 400.0})
    texts = _texts(_kb(scene, "red hexagon"), 1)
    assert "What is the label of the object below the large red hexagon?" in texts
    # Of the same size, the two red hexagons are no landmark.
    texts = _texts(_kb(build(objects), "red hexagon"), 1)
    assert not any("red hexagon" in t for t in texts)


def test_size_words_come_from_knowledge_when_size_is_learned() -> None:
    objects = [
        (50, 50, "red", "hexagon"),
        (150, 150, "blue", "hexagon"),
        (250, 250, "red", "circle"),
    ]
    scene = _sized(build(objects), {1: 400.0})
    assert "What is the label of the large object?" in _texts(_kb(scene), 1)
    # Where size is a feature to learn, the robot does not know the word for it yet.
    features = (*TFEATURES, FEATURES["size"])
    assert not any("large" in t for t in _texts(_kb(scene, features=features), 1))


def test_the_biggest_object_within_a_cell() -> None:
    objects = [
        (130, 130, "red", "hexagon"),  # in the center, biggest of the two there
        (170, 170, "red", "hexagon"),
        (40, 40, "red", "hexagon"),  # bigger still, but in a corner
        (260, 40, "red", "hexagon"),
        (40, 260, "red", "hexagon"),
        (260, 260, "red", "hexagon"),
    ]
    scene = _sized(build(objects), {0: 400.0, 2: 900.0})
    texts = _texts(_kb(scene), 0)
    assert "What is the label of the biggest object in the center of the scene?" in texts
    assert "What is the label of the biggest object?" not in texts
    assert "What is the label of the biggest object?" in _texts(_kb(scene), 2)


# A generated scene of 12 objects (seed 2), its centroids kept and its labels given:
# the blue hexagon is below the black star, but so is the brown rectangle, which is
# nearer; it is below and to the left of the grey moon, but so is the black star.
SEED2 = [
    (329, 279, "black", "star"),
    (525, 215, "brown", "heart"),
    (545, 287, "yellow", "circle"),
    (322, 418, "blue", "hexagon"),
    (333, 127, "pink", "octagon"),
    (94, 53, "grey", "star"),
    (548, 379, "brown", "octagon"),
    (38, 155, "pink", "circle"),
    (464, 271, "grey", "moon"),
    (133, 109, "pink", "pentagon"),
    (580, 131, "grey", "star"),
    (386, 243, "brown", "rectangle"),
]


def test_two_relations_name_what_neither_names_alone() -> None:
    kb = _kb(build(SEED2, 640, 480), "pink pentagon, grey star, pink circle, grey moon")
    texts = _texts(kb, 3)
    both = (
        "What is the label of the object below the black star and below and to the left "
        "of the grey moon?"
    )
    assert both in texts
    assert "What is the label of the object below the black star?" not in texts
    assert "What is the label of the object below and to the left of the grey moon?" not in texts
    # Said alone, each relation names another object, or none clearly.
    index = HumanIndex(kb)
    rows, types = index.candidate_rows()
    named = [index.query(r, t) for r, t in zip(rows.tolist(), types.tolist(), strict=True)]
    alone = {q.text: q.target for q in named}
    assert alone.get("What is the label of the object below the black star?", -1) != 3


def test_new_kinds_are_phrased_from_the_templates() -> None:
    t = templates()
    assert {k.name for k in KINDS if k.band} == {"order_band", "self_order_band"}
    features = TFEATURES
    band = Context((("color", "red"),), (), None, OrderItem("left", 1), 0)
    assert (
        t.question(features, "self_order_band", "object", band)
        == "What is the label of the leftmost red object in the top row?"
    )
    near = Context((), (), None, OrderItem("bottom right corner", 1))
    assert (
        t.question(features, "order", "color", near)
        == "What is the color of the object nearest the bottom right corner of the scene?"
    )
    sized = Context((("color", "red"), ("size", "small")), (), None, OrderItem("biggest", 1))
    assert (
        t.question(features, "order", "shape", sized)
        == "What is the shape of the biggest small red object?"
    )
    assert band.to_json()["band"] == "top row" and band.size == 3
