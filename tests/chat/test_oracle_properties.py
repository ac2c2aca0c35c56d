"""Properties of the oracle's reading on random scenes and random grammatical questions.

These do not restate the oracle's code: they check laws SPEC's semantics imply
(the nine regions partition the scene, AND is intersection, a self item filters
by truth labels, a local item needs a neighbor other than the target) against
the scenes module's scalar `region_of` and its relation triples.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from curiobot.chat.sim.oracle import Oracle
from curiobot.scenes.model import Scene, SceneObject
from curiobot.scenes.relations import region_of, relations_by_id

COLORS = ("red", "blue", "green")
SHAPES = ("circle", "star", "cross")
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
RELATION_PHRASES = {
    "to the left of": "left of",
    "to the right of": "right of",
    "above": "above",
    "below": "below",
}

# Few colors and shapes, so that descriptions often fit several objects.
objects = st.lists(
    st.tuples(
        st.integers(0, 400),
        st.integers(0, 300),
        st.sampled_from(COLORS),
        st.sampled_from(SHAPES),
    ),
    min_size=1,
    max_size=14,
)
heads = st.tuples(st.sampled_from((None, *COLORS)), st.sampled_from((None, *SHAPES)))


def make_scene(spec: list[tuple[int, int, str, str]]) -> Scene:
    return Scene(
        400, 300, tuple(SceneObject(i, x, y, c, s, 1.0, 0.0) for i, (x, y, c, s) in enumerate(spec))
    )


def head_text(head: tuple[str | None, str | None]) -> str:
    color, shape = head
    return " ".join(w for w in (color, shape or "object") if w)


def fits(o: SceneObject, head: tuple[str | None, str | None]) -> bool:
    color, shape = head
    return (color is None or o.color == color) and (shape is None or o.shape == shape)


def question(head: tuple[str | None, str | None], items: list[str], kind: str = "label") -> str:
    tail = "".join(f" {item}" if i == 0 else f" and {item}" for i, item in enumerate(items))
    return f"What is the {kind} of the {head_text(head)}{tail}?"


@settings(max_examples=150, deadline=None)
@given(objects)
def test_the_nine_regions_partition_the_scene(spec: list[tuple[int, int, str, str]]) -> None:
    scene = make_scene(spec)
    o = Oracle(scene, np.random.default_rng(0))
    seen: list[int] = []
    for r, phrase in enumerate(REGION_PHRASES):
        got = o.read(question((None, None), [phrase])).matches
        assert set(got) == {
            ob.id for ob in scene.objects if region_of(ob.x, ob.y, scene.width, scene.height) == r
        }
        seen += got
    assert sorted(seen) == [ob.id for ob in scene.objects]


@settings(max_examples=150, deadline=None)
@given(objects, heads)
def test_a_self_item_filters_by_truth_labels(
    spec: list[tuple[int, int, str, str]], head: tuple[str | None, str | None]
) -> None:
    scene = make_scene(spec)
    got = Oracle(scene, np.random.default_rng(0)).read(question(head, [])).matches
    assert set(got) == {ob.id for ob in scene.objects if fits(ob, head)}


@settings(max_examples=150, deadline=None)
@given(objects, st.sampled_from(sorted(RELATION_PHRASES)), heads)
def test_a_local_item_needs_another_object_that_fits_and_is_related(
    spec: list[tuple[int, int, str, str]], phrase: str, neighbor: tuple[str | None, str | None]
) -> None:
    scene = make_scene(spec)
    xy = np.array([(ob.x, ob.y) for ob in scene.objects], dtype=float)
    triples = relations_by_id([ob.id for ob in scene.objects], xy)
    rel = RELATION_PHRASES[phrase]
    item = f"{phrase} the {head_text(neighbor)}"
    got = Oracle(scene, np.random.default_rng(0)).read(question((None, None), [item])).matches
    expected = {a for a, r, b in triples if r == rel and a != b and fits(scene.object(b), neighbor)}
    assert set(got) == expected


@settings(max_examples=150, deadline=None)
@given(
    objects,
    heads,
    st.sampled_from(REGION_PHRASES),
    st.lists(st.tuples(st.sampled_from(sorted(RELATION_PHRASES)), heads), min_size=1, max_size=2),
    st.sampled_from(("label", "color", "shape")),
)
def test_and_is_the_intersection_of_its_items(
    spec: list[tuple[int, int, str, str]],
    head: tuple[str | None, str | None],
    region: str,
    locals_: list[tuple[str, tuple[str | None, str | None]]],
    kind: str,
) -> None:
    scene = make_scene(spec)
    o = Oracle(scene, np.random.default_rng(0))
    items = [region] + [f"{p} the {head_text(h)}" for p, h in locals_]
    whole = set(o.read(question(head, items, kind)).matches)
    parts = set(o.read(question(head, [], kind)).matches)
    for item in items:
        parts &= set(o.read(question((None, None), [item], kind)).matches)
    assert whole == parts
    reply = o.answer(question(head, items, kind))
    expected = {0: "no_match", 1: "answered"}.get(len(whole), "ambiguous")
    assert reply.outcome == expected
