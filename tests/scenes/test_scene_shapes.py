"""Shape geometry: the 15 classes, their fixed proportions and the outline contract."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from curiobot.scenes.shapes import SHAPES, outline, polygon_area_centroid

# SPEC section 2's list, in its order.
SPEC_SHAPES = [
    "arrow", "circle", "cross", "heart", "hexagon", "moon", "octagon", "oval",
    "parallelogram", "pentagon", "rectangle", "square", "star", "trapezoid", "triangle",
]  # fmt: skip


def test_shapes_are_specs_fifteen_in_order() -> None:
    assert list(SHAPES) == SPEC_SHAPES


@pytest.mark.parametrize("shape", SHAPES)
def test_outline_centroid_and_circumradius(shape: str) -> None:
    pts = outline(shape, 30.0, 37.0, 200.0, 150.0)
    assert pts.dtype == float and pts.ndim == 2 and pts.shape[1] == 2
    area, (cx, cy) = polygon_area_centroid(pts)
    assert (cx, cy) == pytest.approx((200.0, 150.0), abs=1e-9)
    assert np.hypot(pts[:, 0] - 200, pts[:, 1] - 150).max() == pytest.approx(30.0)
    assert abs(area) > 0.2 * 30.0**2


def test_rotation_is_counter_clockwise_on_screen() -> None:
    # The triangle points up at rotation 0; a quarter turn counter-clockwise points it left.
    up = outline("triangle", 10.0, 0.0, 0.0, 0.0)
    left = outline("triangle", 10.0, 90.0, 0.0, 0.0)
    assert up[np.argmin(up[:, 1])] == pytest.approx([0.0, -10.0])
    assert left[np.argmin(left[:, 0])] == pytest.approx([-10.0, 0.0])


def _box_sides(shape: str) -> tuple[float, float]:
    (_, _), (w, h), _ = cv2.minAreaRect(outline(shape, 50.0, 21.0, 0.0, 0.0).astype(np.float32))
    return max(w, h), min(w, h)


@pytest.mark.parametrize(
    ("shape", "ratio"),
    [("rectangle", 2.0), ("oval", 2.0), ("square", 1.0), ("circle", 1.0), ("cross", 1.0)],
)
def test_fixed_proportions(shape: str, ratio: float) -> None:
    long, short = _box_sides(shape)
    assert long / short == pytest.approx(ratio, rel=0.02)


def test_regular_polygons_have_equal_sides() -> None:
    for shape, n in [
        ("triangle", 3),
        ("square", 4),
        ("pentagon", 5),
        ("hexagon", 6),
        ("octagon", 8),
    ]:
        pts = outline(shape, 40.0, 0.0, 0.0, 0.0)
        assert len(pts) == n
        sides = np.hypot(*(np.roll(pts, -1, axis=0) - pts).T)
        assert sides == pytest.approx(np.full(n, sides[0]))


def test_unknown_shape_raises() -> None:
    with pytest.raises(ValueError, match="unknown shape"):
        outline("blob", 10.0, 0.0, 0.0, 0.0)
