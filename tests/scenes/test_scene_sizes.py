"""Sizes are relative: the clusters of a scene's areas, the same from pixels and from truth."""

from __future__ import annotations

import math

import pytest

from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.model import Scene, SceneObject
from curiobot.scenes.perception import match_truth, perceive
from curiobot.scenes.render import render
from curiobot.scenes.sizes import SIZE_GAP, SIZE_NAMES, perceived_sizes, size_classes, truth_sizes


def areas(*radii: float) -> list[float]:
    return [math.pi * r * r for r in radii]


def names(codes: tuple[int, ...]) -> list[str]:
    return [SIZE_NAMES[c] for c in codes]


def test_one_cluster_is_medium_two_are_small_and_large() -> None:
    assert names(size_classes(areas(20, 21, 22, 23))) == ["medium"] * 4
    assert names(size_classes(areas(10, 30, 11, 31))) == ["small", "large", "small", "large"]
    three = size_classes(areas(10, 20, 40, 11, 21, 41))
    assert names(three) == ["small", "medium", "large"] * 2


def test_only_the_two_widest_gaps_split() -> None:
    # Four clusters by the gap rule; the narrowest gap (20 -> 26, 1.3x) is no split.
    got = names(size_classes(areas(5, 20, 26, 80)))
    assert got == ["small", "medium", "medium", "large"]


def test_a_gap_just_below_the_threshold_is_no_split() -> None:
    r = 20.0
    assert set(size_classes(areas(r, r * SIZE_GAP * 0.99))) == {1}
    assert names(size_classes(areas(r, r * SIZE_GAP * 1.01))) == ["small", "large"]


def test_no_areas_means_one_size() -> None:
    assert size_classes([0.0, 0.0]) == (1, 1)
    assert size_classes([]) == ()


def sized_scene() -> Scene:
    rows = [
        ("red", "circle", 100, 100, 36), ("red", "circle", 300, 100, 16),
        ("blue", "octagon", 500, 100, 36), ("green", "square", 100, 350, 18),
        ("blue", "circle", 300, 350, 35), ("pink", "heart", 500, 350, 17),
    ]  # fmt: skip
    objs = tuple(
        SceneObject(i, float(x), float(y), c, s, float(r), 0.0)
        for i, (c, s, x, y, r) in enumerate(rows)
    )
    return Scene(640, 480, objs)


def test_sizes_from_pixels_are_the_sizes_of_the_true_outlines() -> None:
    truth = sized_scene()
    perceived = perceive(render(truth))
    to_truth = match_truth(perceived, truth)
    true = truth_sizes(truth)
    seen = names(perceived_sizes(perceived))
    assert sorted(set(true)) == ["large", "small"]
    for j, o in enumerate(perceived.objects):
        assert seen[j] == true[to_truth[o.id]]


@pytest.mark.parametrize("m", [12, 30])
def test_generated_scenes_agree_between_truth_and_perception(m: int) -> None:
    for seed in range(8):
        truth = scene_for_seed(m, seed)
        perceived = perceive(render(truth))
        to_truth = match_truth(perceived, truth)
        index = {o.id: k for k, o in enumerate(truth.objects)}
        true = truth_sizes(truth)
        seen = names(perceived_sizes(perceived))
        assert all(seen[j] == true[index[to_truth[o.id]]] for j, o in enumerate(perceived.objects))
