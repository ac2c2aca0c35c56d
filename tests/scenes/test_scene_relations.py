"""Regions, directions, Delaunay neighbors and relations on hand-made layouts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curiobot.scenes.relations import (
    ABOVE,
    BELOW,
    LEFT_OF,
    RIGHT_OF,
    delaunay_edges,
    directions,
    neighbor_pairs,
    region_of,
    regions,
    relations,
    relations_by_id,
    unstable_edges,
)


@pytest.mark.parametrize(
    ("x", "y", "region"),
    [
        (10, 10, 0),
        (320, 10, 1),
        (630, 10, 2),
        (10, 240, 3),
        (320, 240, 4),
        (630, 240, 5),
        (10, 470, 6),
        (320, 470, 7),
        (630, 470, 8),
        (213.4, 159.9, 1),  # just right of the first column line, just above the first row line
        (640, 480, 8),  # the far edge belongs to the last cell
    ],
)
def test_region_of_each_cell(x: float, y: float, region: int) -> None:
    assert region_of(x, y, 640, 480) == region


def test_regions_vectorised_matches_region_of() -> None:
    rng = np.random.default_rng(4)
    xy = rng.uniform(0, 1, size=(200, 2)) * (640, 480)
    expected = [region_of(x, y, 640, 480) for x, y in xy]
    assert regions(xy, 640, 480).tolist() == expected


# A plus layout: C in the middle, one object straight out along each axis.
C, L, R, U, D = 0, 1, 2, 3, 4
PLUS = np.array([(100, 100), (40, 101), (161, 99), (99, 40), (101, 162)], dtype=float)


def test_each_direction_on_a_plus_layout() -> None:
    rel = set(relations(PLUS))
    assert (L, LEFT_OF, C) in rel
    assert (R, RIGHT_OF, C) in rel
    assert (U, ABOVE, C) in rel
    assert (D, BELOW, C) in rel
    # ...and the inverses, read the other way round.
    assert {(C, RIGHT_OF, L), (C, LEFT_OF, R), (C, BELOW, U), (C, ABOVE, D)} <= rel
    # Straight out along an axis gives exactly one relation.
    assert {r for a, r, b in rel if (a, b) == (L, C)} == {LEFT_OF}


def test_diagonal_neighbor_has_two_relations() -> None:
    rel = relations(PLUS)
    # L is down-left of U at 45 degrees: both "left of" and "below", never more.
    assert sorted(r for a, r, b in rel if (a, b) == (L, U)) == [BELOW, LEFT_OF]
    for a in range(len(PLUS)):
        for b in range(len(PLUS)):
            assert len([r for x, r, y in rel if (x, y) == (a, b)]) <= 2


def test_cone_edges_at_67_5_degrees() -> None:
    def at(deg: float) -> tuple[str, ...]:
        # a sits at `deg` degrees from the leftward axis, towards up (image y down).
        t = math.radians(deg)
        return directions(-math.cos(t), -math.sin(t), 0.0, 0.0)

    assert at(67.0) == (ABOVE, LEFT_OF)
    assert at(67.5) == (ABOVE, LEFT_OF)  # inclusive
    assert at(68.0) == (ABOVE,)
    assert at(22.0) == (LEFT_OF,)
    assert at(23.0) == (ABOVE, LEFT_OF)
    assert directions(5.0, 5.0, 5.0, 5.0) == ()


def test_far_object_has_no_relations() -> None:
    far = np.vstack([PLUS, [(900.0, 700.0)]])
    rel = relations(far)
    assert all(5 not in (a, b) for a, _, b in rel)
    # It is still in the triangulation; only the median rule drops its edges.
    assert any(5 in e for e in delaunay_edges(far))
    # The rest of the scene keeps its relations.
    assert (L, LEFT_OF, C) in rel


def test_long_hull_edge_is_dropped_by_the_median_rule() -> None:
    # Two tight clusters 300 px apart: the bridging hull edge 0-5 is Delaunay but
    # far longer than twice the median edge (~37 px).
    pts = np.array(
        [(0, 0), (30, 5), (5, 35), (33, 38), (300, 2), (332, 0), (298, 37), (335, 33)],
        dtype=float,
    )
    edges = delaunay_edges(pts)
    assert (0, 5) in edges
    pairs = neighbor_pairs(pts)
    assert (0, 5) not in pairs
    assert not [p for p in pairs if (p[0] < 4) != (p[1] < 4)]  # no bridge survives
    assert (0, 1) in pairs and (4, 5) in pairs  # the endpoints keep their near neighbors


def test_edge_exactly_at_twice_the_median_is_kept() -> None:
    # A path along a line: edges 10, 10, 20 -> median 10, so 20 is kept (<=).
    pts = np.array([(0, 0), (10, 0), (20, 0), (40, 0)], dtype=float)
    assert neighbor_pairs(pts) == [(0, 1), (1, 2), (2, 3)]
    pts = np.array([(0, 0), (10, 0), (20, 0), (41, 0)], dtype=float)
    assert neighbor_pairs(pts) == [(0, 1), (1, 2)]


def test_small_and_collinear_inputs() -> None:
    assert relations(np.zeros((0, 2))) == []
    assert relations(np.array([[5.0, 5.0]])) == []
    two = relations(np.array([(0.0, 0.0), (10.0, 0.0)]))
    assert two == [(0, LEFT_OF, 1), (1, RIGHT_OF, 0)]


def test_relations_by_id_uses_ids() -> None:
    ids = [10, 11, 12, 13, 14]
    out = relations_by_id(ids, PLUS)
    assert (11, LEFT_OF, 10) in out
    assert len(out) == len(relations(PLUS))


def test_edges_of_nearly_cocircular_centroids_are_not_neighbours() -> None:
    # A 2 x 3 grid: each square's two diagonals are equally Delaunay, so the
    # triangulation picks one by sub-pixel noise. Neither may join neighbours.
    grid = np.array([[50 + 100 * c, 50 + 100 * r] for r in range(2) for c in range(3)], float)
    pairs = neighbor_pairs(grid)
    assert pairs == [(0, 1), (0, 3), (1, 2), (1, 4), (2, 5), (3, 4), (4, 5)]
    assert {(0, 4), (1, 3), (1, 5), (2, 4)} <= unstable_edges(grid)
    rng = np.random.default_rng(0)
    for _ in range(100):
        # Perceived centroids are within about 0.1 px of the truth.
        angle = rng.uniform(0, 2 * math.pi, len(grid))
        moved = grid + 0.1 * np.c_[np.cos(angle), np.sin(angle)]
        assert neighbor_pairs(moved) == pairs


def test_a_grid_scene_relates_the_same_in_truth_and_in_its_perceived_picture() -> None:
    from curiobot.scenes.model import Scene, SceneObject
    from curiobot.scenes.perception import match_truth, perceive
    from curiobot.scenes.render import render

    shapes = ("circle", "square", "star", "heart", "cross", "moon", "hexagon", "arrow")
    colors = ("red", "blue", "green", "orange", "pink", "brown", "yellow", "grey")
    objects = tuple(
        SceneObject(
            k, 80.0 + 160 * (k % 4), 120.0 + 240 * (k // 4), colors[k], shapes[k], 30.0, 0.0
        )
        for k in range(8)
    )
    truth = Scene(640, 480, objects)
    perceived = perceive(render(truth))
    to_truth = match_truth(perceived, truth)
    seen = {
        (to_truth[a], rel, to_truth[b])
        for a, rel, b in relations_by_id(
            [o.id for o in perceived.objects], np.array([(o.x, o.y) for o in perceived.objects])
        )
    }
    true = set(relations_by_id([o.id for o in objects], np.array([(o.x, o.y) for o in objects])))
    assert seen == true


def test_generated_scenes_have_no_unstable_neighbour_edges() -> None:
    # The generator keeps centroids clear of co-circular flips, so the rule above
    # changes no relation of a generated scene (and no batch result).
    from curiobot.scenes.generator import scene_for_seed

    for m in (12, 20, 30):
        for seed in range(40):
            scene = scene_for_seed(m, seed)
            xy = np.array([(o.x, o.y) for o in scene.objects])
            assert not unstable_edges(xy), (m, seed)
