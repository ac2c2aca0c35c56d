"""Perception of touching shapes of different colors: a small shape against a
large one, and a neighbour poking into a star's notch."""

from __future__ import annotations

import numpy as np

from curiobot.scenes.categories import category
from curiobot.scenes.perception import perceive
from curiobot.scenes.render import paint


def _regular(n: int, radius: float, angle: float, cx: float, cy: float) -> np.ndarray:
    t = np.radians(angle) + 2 * np.pi * np.arange(n) / n
    return np.stack([cx + radius * np.cos(t), cy + radius * np.sin(t)], axis=1)


def _star(radius: float, inner: float, cx: float, cy: float) -> np.ndarray:
    t = -np.pi / 2 + np.pi * np.arange(10) / 5
    r = np.where(np.arange(10) % 2 == 0, radius, inner * radius)
    return np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], axis=1)


def test_a_small_shape_against_a_large_one_of_another_color_is_found() -> None:
    # The small disc is under a tenth of the blob's interior: it must still be a color.
    image = np.full((200, 240, 3), 255, np.uint8)
    paint(image, _regular(4, 80.0, 45.0, 100.0, 100.0), (60, 40, 30))  # a dark square
    paint(image, _regular(40, 9.0, 0.0, 100.0 + 56.6 + 9.0, 100.0), (0, 200, 255))  # touching
    seen = perceive(image)
    assert len(seen.objects) == 2
    assert len({o.color_instance for o in seen.objects}) == 2
    small = min(seen.objects, key=lambda o: o.area)
    assert abs(small.x - 165.6) < 1.5 and abs(small.y - 100.0) < 1.5


def test_a_star_keeps_its_notches_where_a_neighbour_pokes_into_one() -> None:
    image = np.full((200, 200, 3), 255, np.uint8)
    star = _star(45.0, 0.45, 100.0, 100.0)
    paint(image, star, (40, 40, 200))
    # A triangle of another color whose tip sits in the notch between two points.
    notch = star[3]  # an inner vertex
    out = (notch - (100.0, 100.0)) / np.hypot(*(notch - (100.0, 100.0)))
    tip = notch + out * 1.0
    side = np.array([out[1], -out[0]])
    tri = np.array([tip, tip + out * 40 + side * 16, tip + out * 40 - side * 16])
    paint(image, tri, (40, 160, 40))
    seen = perceive(image)
    assert len(seen.objects) == 2
    big = max(seen.objects, key=lambda o: o.area)
    assert big.shape_descriptor[10] == 5  # concavities
    assert category(big.shape_descriptor) == "star"


def _rect(cx: float, cy: float, w: float, h: float) -> np.ndarray:
    return np.array(
        [
            (cx - w / 2, cy - h / 2),
            (cx + w / 2, cy - h / 2),
            (cx + w / 2, cy + h / 2),
            (cx - w / 2, cy + h / 2),
        ]
    )


def test_same_color_squares_a_fraction_of_a_pixel_apart_are_two() -> None:
    # Side by side, 0.6 px apart along a 40 px seam: at half coverage the gap's
    # pixels join them into one rectangle, but no pixel of the gap is full.
    image = np.full((120, 160, 3), 255, np.uint8)
    color = (150, 60, 20)
    paint(image, _rect(55.3, 60.2, 40.0, 40.0), color)
    paint(image, _rect(55.3 + 40.6, 60.2, 40.0, 40.0), color)
    seen = perceive(image)
    assert len(seen.objects) == 2
    assert [category(o.shape_descriptor) for o in seen.objects] == ["square", "square"]
    xs = sorted(o.x for o in seen.objects)
    assert abs(xs[0] - 55.3) < 1.0 and abs(xs[1] - 95.9) < 1.0


def test_one_shape_with_a_clean_interior_is_never_split_by_its_coverage() -> None:
    # A long thin bar and a star's points have no fully covered core apart from
    # the body: the valley split leaves single shapes whole.
    image = np.full((160, 220, 3), 255, np.uint8)
    paint(image, _rect(60.4, 80.3, 70.0, 3.2), (40, 40, 200))
    paint(image, _star(40.0, 0.3, 160.2, 80.7), (30, 120, 30))
    seen = perceive(image)
    assert len(seen.objects) == 2
