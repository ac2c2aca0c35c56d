"""The human reading: strict readings for the target, lenient ones for every other object."""

from __future__ import annotations

import numpy as np
import pytest
from _core_support import TFEATURES, Truth, build
from hypothesis import given, settings
from hypothesis import strategies as st

from curiobot.core.answer import Answer
from curiobot.core.engine import Engine
from curiobot.core.errors import KnowledgeError
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.readings import READINGS, candidate_index, check_reading
from curiobot.core.readings.geometry import (
    DEFAULT_THRESHOLDS,
    between_masks,
    direction_reading,
    order_ranks,
    proximity_target,
    region_readings,
)
from curiobot.core.readings.human import HumanIndex, describable_objects

TH = DEFAULT_THRESHOLDS


def _xy(*points: tuple[float, float]) -> np.ndarray:
    return np.array(points, dtype=float)


def _all(m: int) -> np.ndarray:
    return np.ones(m, dtype=bool)


# --- geometry ------------------------------------------------------------------


def test_direction_target_is_the_nearest_object_of_the_wide_cone_within_the_strict_cone() -> None:
    # Landmark 0; object 1 straight left, object 2 farther left and a little up.
    xy = _xy((200, 200), (150, 200), (60, 180))
    reading = direction_reading(xy, 0, "left of", _all(3), TH)
    assert reading is not None and reading.target == 1
    paper, wide, graded, filtering = reading.masks
    assert not paper[0] and not wide[0] and not graded[0]  # the landmark is never a match
    # Object 2 is 2.9 x farther: beyond the wide-cone ratio, and scores low for the graded reader.
    assert wide.tolist() == [False, True, False]
    assert graded.tolist() == [False, True, False]
    # As a filter beside other items, the wide cone takes every object in it, however far.
    assert filtering.tolist() == [False, True, True]


def test_a_competitor_not_much_farther_in_the_wide_cone_fits_leniently() -> None:
    xy = _xy((200, 200), (150, 200), (130, 165))  # object 2: 1.6 x farther, 27 degrees up
    reading = direction_reading(xy, 0, "left of", _all(3), TH)
    assert reading is not None and reading.target == 1
    assert reading.masks[1][2]  # the wide-cone reader could mean object 2 too


def test_no_strict_target_when_the_nearest_in_the_wide_cone_is_off_axis() -> None:
    # Object 2 is nearer and 60 degrees off the axis: a reader may well take it.
    xy = _xy((200, 200), (120, 200), (180, 165))
    assert direction_reading(xy, 0, "left of", _all(3), TH) is None
    # A target 30 degrees off the axis is not strictly "left of".
    xy = _xy((200, 200), (113, 150))
    assert direction_reading(xy, 0, "left of", _all(2), TH) is None


def test_the_target_must_fit_the_paper_reading_too() -> None:
    xy = _xy((200, 200), (150, 200))
    paper = np.array([False, False])
    assert direction_reading(xy, 0, "left of", paper, TH) is None


def test_a_diagonal_is_read_as_its_quadrant() -> None:
    xy = _xy((100, 100), (150, 152), (190, 100))
    reading = direction_reading(xy, 0, "below right of", _all(3), TH)
    assert reading is not None and reading.target == 1
    # Object 2, straight right, is 45 degrees off the diagonal: inside the quadrant,
    # which a wide-cone reader takes whole, however far.
    assert reading.masks[1].tolist() == [False, True, True]
    far = _xy((100, 100), (150, 152), (400, 390))
    reading = direction_reading(far, 0, "below right of", _all(3), TH)
    assert reading is not None and reading.masks[1].tolist() == [False, True, True]
    # And object 1, nearer and 46 degrees off the right axis, spoils "to the right of".
    assert direction_reading(xy, 0, "right of", _all(3), TH) is None


def test_regions_have_margins_inside_and_out() -> None:
    width, height = 300, 300
    margin = TH.region_margin * width
    xy = _xy((50, 50), (100 - margin / 2, 50), (100 + margin / 2, 50), (150, 150))
    strict, lenient = region_readings(xy, width, height, TH)
    assert strict.tolist() == [0, -1, -1, 4]
    # The top left cell grown by the margin holds the two objects near its edge.
    assert lenient[0].tolist() == [True, True, True, False]
    # The canvas border is not a boundary between cells.
    strict, _ = region_readings(_xy((2, 2), (298, 298)), width, height, TH)
    assert strict.tolist() == [0, 8]


def test_order_ranks_need_clear_gaps() -> None:
    width = height = 300
    gap = TH.order_margin * width
    xy = _xy((10, 0), (10 + 1.5 * gap, 0), (10 + 3 * gap, 0), (10 + 3.5 * gap, 0))
    ranks = order_ranks(xy, np.arange(4), "left", width, height, TH)
    # Ranks 1 and 2 are clear; rank 3 is not (its successor is half a margin behind).
    assert ranks == {0: 1, 1: 2}
    assert order_ranks(xy, np.arange(4), "right", width, height, TH) == {}
    assert order_ranks(xy, np.array([2]), "left", width, height, TH) == {2: 1}


def test_closest_needs_a_clear_ratio_between_centres_and_between_outlines() -> None:
    radii = np.array([5.0, 5.0, 5.0])
    xy = _xy((100, 100), (130, 100), (100, 160))
    assert proximity_target(xy, radii, 0, TH) == 1
    xy = _xy((100, 100), (130, 100), (100, 135))
    assert proximity_target(xy, radii, 0, TH) == -1
    # Centres 1.5 x apart, but a big second object's outline is nearly as close.
    big = np.array([5.0, 5.0, 18.0])
    xy = _xy((100, 100), (130, 100), (100, 145))
    assert proximity_target(xy, radii, 0, TH) == 1
    assert proximity_target(xy, big, 0, TH) == -1


def test_between_is_a_band_about_the_segment() -> None:
    xy = _xy((0, 0), (200, 0), (100, 5), (100, 60), (230, 0), (100, 95))
    strict, lenient = between_masks(xy, 0, 1, TH)
    assert strict.tolist() == [False, False, True, False, False, False]
    assert lenient.tolist() == [False, False, True, True, False, False]


# --- the index -------------------------------------------------------------------


def _grid_truth() -> Truth:
    """Twelve objects with shared colors and shapes, spread over a 300 x 300 canvas."""
    return build(
        [
            (30, 30, "red", "circle"),
            (150, 40, "blue", "square"),
            (270, 30, "red", "square"),
            (40, 150, "green", "star"),
            (150, 150, "pink", "star"),
            (262, 158, "green", "circle"),
            (30, 270, "blue", "star"),
            (150, 262, "red", "circle"),
            (270, 270, "yellow", "cross"),
            (95, 95, "yellow", "heart"),
            (205, 205, "pink", "heart"),
            (95, 205, "grey", "moon"),
        ]
    )


def _kb(truth: Truth, knows: str = "") -> KnowledgeBase:
    return KnowledgeBase.from_scene(truth.scene, features=TFEATURES, knows=knows)


def _queries(index: HumanIndex):
    rows, types = index.candidate_rows()
    return [index.query(int(r), int(t)) for r, t in zip(rows, types, strict=True)]


def test_reading_names_are_checked() -> None:
    assert READINGS == ("paper", "human")
    assert check_reading("human") == "human"
    with pytest.raises(KnowledgeError, match="unknown reading 'people'"):
        check_reading("people")


def test_every_candidate_has_one_match_and_uses_definite_landmarks() -> None:
    truth = _grid_truth()
    kb = _kb(truth, knows="red circle, blue star, yellow cross")
    queries = _queries(HumanIndex(kb))
    assert queries
    fits = {oid: (truth.colors[oid], truth.shapes[oid]) for oid in kb.ids}
    for q in queries:
        assert q.matches == 1 and q.text.startswith("What is the ") and q.text.endswith("?")
        names = [li.neighbor for li in q.context.local]
        names += [li.other for li in q.context.local if li.other is not None]
        for name in names:
            labels = dict(name)
            hits = [
                oid
                for oid, (c, s) in fits.items()
                if labels.get("color", c) == c and labels.get("shape", s) == s
            ]
            assert len(hits) == 1, (q.text, name)


def test_candidates_are_minimal_descriptions() -> None:
    kb = _kb(_grid_truth(), knows="red circle, blue star, yellow cross, pink heart")
    index = HumanIndex(kb)
    rows, _ = index.candidate_rows()
    by_target: dict[int, list] = {}
    for r in sorted(set(rows.tolist())):
        c = index.context(r)
        items = {("self", p) for p in c.self_items}
        items |= {("local", li) for li in c.local}
        if c.region is not None:
            items.add(("region", c.region))
        if c.order is not None:
            items.add(("order", c.order))
        if c.band is not None:
            items.add(("band", c.band))
        by_target.setdefault(int(index.targets[r]), []).append(frozenset(items))
    for contexts in by_target.values():
        for a in contexts:
            assert not any(b < a for b in contexts), a


def test_a_failed_question_bars_every_question_about_the_same_objects() -> None:
    kb = _kb(_grid_truth(), knows="red circle, blue star")
    engine = Engine(kb, "proposed", reading="human")
    first = engine.ask()
    assert first is not None
    target = first.query.target
    engine.fail("ambiguous")
    rows, _ = engine._index.candidate_rows(target=kb.index_of(target))
    assert len(rows) == 0
    # Knowledge changes lift the bar.
    other = next(o for o in kb.unlabeled_objects if o != target)
    engine.tell(Answer.of(color="grey", shape="moon"), target=other)
    rows, _ = engine._index.candidate_rows(target=kb.index_of(target))
    assert len(rows) > 0


def test_incremental_updates_match_a_fresh_index() -> None:
    truth = _grid_truth()
    kb = _kb(truth)
    engine = Engine(kb, "proposed", reading="human", seed=3)
    for _ in range(6):
        selection = engine.ask()
        if selection is None:
            break
        engine.tell(truth.answer(selection.query.target))
        fresh = sorted(q.text for q in _queries(HumanIndex(kb)))
        kept = sorted(q.text for q in _queries(engine._index))  # type: ignore[arg-type]
        assert kept == fresh


@settings(max_examples=25)
@given(st.lists(st.integers(0, 11), min_size=1, max_size=8), st.integers(0, 3))
def test_undo_and_forget_rebuild_to_the_same_candidates(order: list[int], forget: int) -> None:
    truth = _grid_truth()
    kb = _kb(truth)
    index = HumanIndex(kb)
    for oid in order:
        kb.apply(oid, truth.answer(oid))
        index.sync()
    if kb.can_undo:
        kb.undo()
    labels = [lab for lab in kb.known_labels() if lab not in ("white", "black")]
    single = [lab for lab in labels if " " not in lab]
    if single:
        kb.forget(single[forget % len(single)])
    assert sorted(q.text for q in _queries(index)) == sorted(
        q.text for q in _queries(HumanIndex(kb))
    )


def test_the_human_reading_completes_the_grid_scene_with_clear_questions() -> None:
    truth = _grid_truth()
    kb = _kb(truth)
    engine = Engine(kb, "proposed", reading="human")
    while (selection := engine.ask()) is not None:
        assert selection.x == 1
        engine.tell(truth.answer(selection.query.target))
    assert kb.complete, engine.indescribable()


def test_indescribable_objects_are_named() -> None:
    # Four alike objects in a tight square about the center of the scene: no region,
    # order, corner, edge, size, landmark or pair tells one from another.
    truth = build([(x, y, "red", "circle") for y in (142, 158) for x in (142, 158)])
    kb = _kb(truth)
    index = candidate_index("human", kb)
    assert set(index.indescribable()) == set(kb.ids)
    assert describable_objects(kb) == ()
    engine = Engine(kb, "proposed", reading="human")
    assert engine.ask() is None and engine.stop_reason == "no_candidates"
    assert set(engine.indescribable()) == set(kb.ids)


def test_describable_objects_assume_every_other_label_known() -> None:
    truth = _grid_truth()
    kb = _kb(truth)
    # With nothing known, landmarks are not definite yet, but every object can be named
    # once the others are: the grid has no pair that looks and sits alike.
    assert set(describable_objects(kb)) == set(kb.ids)


def _center_texts(below: tuple[float, float]) -> set[str]:
    """Question texts about the lower of two objects in the center, with another at `below`."""
    truth = build(
        [
            (150, 170, "red", "circle"),  # the target, low in the center cell
            (135, 115, "red", "circle"),
            (*below, "red", "circle"),
            (30, 30, "red", "circle"),
            (270, 40, "red", "circle"),
        ]
    )
    kb = _kb(truth)
    return {q.text for q in _queries(HumanIndex(kb)) if q.target == 0}


def test_an_extreme_in_the_center_holds_along_the_central_band() -> None:
    # "The bottommost object in the center": some people look down the whole
    # middle column; with an object straight below in the bottom center the
    # phrase is not clear, with that object in a corner it is.
    phrase = "What is the label of the bottommost object in the center of the scene?"
    assert phrase in _center_texts((30, 270))
    assert phrase not in _center_texts((150, 270))
