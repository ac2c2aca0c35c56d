"""Geometry of the 15 shape classes (SPEC section 2, paper Sec. 4.1).

Every class has fixed proportions, so that a class is one shape up to rotation
and scale and classes stay apart at any pose. The proportions, in the
canonical pose (math axes, y up, before normalisation):

- arrow: points right; shaft 1.2 long and 0.4 wide, head 0.8 long and 1.0 wide.
- circle: radius 1 (a 96-gon, finer than a pixel at every scale used).
- cross: a plus sign; arms span 2 and are 2/3 wide (one third of the span).
- heart: the classic parametric heart (x = 16 sin^3 t, y = 13 cos t - 5 cos 2t
  - 2 cos 3t - cos 4t), point down.
- hexagon, octagon, pentagon, square, triangle: regular; the triangle and the
  pentagon point up, the octagon and the square have a flat top.
- moon: a crescent, the unit circle less a circle of radius 0.82 whose center is
  0.5 to the right; it opens to the right.
- oval: an ellipse with axes 2 : 1.
- parallelogram: 2 wide and 1 high, top edge shifted 0.6 to the right
  (interior angle about 59 degrees).
- rectangle: 2 : 1.
- star: five points, inner radius 0.45 of the outer one.
- trapezoid: isosceles; base 2, top 1, height 1.

Each outline is then moved so that its area centroid is the origin and scaled
so that its farthest point is at distance 1. So for `outline(shape, scale, ...)`
`scale` is the circumradius in pixels about the area centroid, and (cx, cy) is
the area centroid: exactly the truth x, y of SPEC's scene file.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

SHAPES: tuple[str, ...] = (
    "arrow",
    "circle",
    "cross",
    "heart",
    "hexagon",
    "moon",
    "octagon",
    "oval",
    "parallelogram",
    "pentagon",
    "rectangle",
    "square",
    "star",
    "trapezoid",
    "triangle",
)

_ROUND_VERTICES = 96  # circle, oval and the moon's arcs: chords stay far below a pixel


def _regular(n: int, phase_deg: float) -> np.ndarray:
    t = np.radians(phase_deg) + 2 * np.pi * np.arange(n) / n
    return np.column_stack([np.cos(t), np.sin(t)])


def _ellipse(ax: float, ay: float) -> np.ndarray:
    t = 2 * np.pi * np.arange(_ROUND_VERTICES) / _ROUND_VERTICES
    return np.column_stack([ax * np.cos(t), ay * np.sin(t)])


def _star() -> np.ndarray:
    t = np.radians(90.0) + np.pi * np.arange(10) / 5
    r = np.where(np.arange(10) % 2 == 0, 1.0, 0.45)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _cross() -> np.ndarray:
    a = 1.0 / 3.0  # half the arm width, the span being 2
    return np.array(
        [
            (a, -1), (a, -a), (1, -a), (1, a), (a, a), (a, 1),
            (-a, 1), (-a, a), (-1, a), (-1, -a), (-a, -a), (-a, -1),
        ],
        dtype=float,
    )  # fmt: skip


def _arrow() -> np.ndarray:
    return np.array(
        [(-1, -0.2), (0.2, -0.2), (0.2, -0.5), (1, 0), (0.2, 0.5), (0.2, 0.2), (-1, 0.2)],
        dtype=float,
    )


def _heart() -> np.ndarray:
    t = 2 * np.pi * np.arange(120) / 120
    x = 16 * np.sin(t) ** 3
    y = 13 * np.cos(t) - 5 * np.cos(2 * t) - 2 * np.cos(3 * t) - np.cos(4 * t)
    return np.column_stack([x, y])


def _moon() -> np.ndarray:
    r, d = 0.82, 0.5  # inner circle radius and its center's offset to the right
    # Where the two circles cross: x^2 + y^2 = 1 and (x - d)^2 + y^2 = r^2.
    xi = (1 - r * r + d * d) / (2 * d)
    yi = math.sqrt(1 - xi * xi)
    t_outer = math.atan2(yi, xi)
    t_inner = math.atan2(yi, xi - d)
    k = _ROUND_VERTICES // 2
    # Outer arc the long way round (through the left), then the inner arc back.
    to = np.linspace(t_outer, 2 * np.pi - t_outer, k)
    ti = np.linspace(2 * np.pi - t_inner, t_inner, k)[1:-1]
    outer = np.column_stack([np.cos(to), np.sin(to)])
    inner = np.column_stack([d + r * np.cos(ti), r * np.sin(ti)])
    return np.vstack([outer, inner])


def _canonical_raw(shape: str) -> np.ndarray:
    builders = {
        "arrow": _arrow,
        "circle": lambda: _ellipse(1.0, 1.0),
        "cross": _cross,
        "heart": _heart,
        "hexagon": lambda: _regular(6, 90.0),
        "moon": _moon,
        "octagon": lambda: _regular(8, 22.5),
        "oval": lambda: _ellipse(1.0, 0.5),
        "parallelogram": lambda: np.array(
            [(-1.3, -0.5), (0.7, -0.5), (1.3, 0.5), (-0.7, 0.5)], dtype=float
        ),
        "pentagon": lambda: _regular(5, 90.0),
        "rectangle": lambda: np.array([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)], dtype=float),
        "square": lambda: _regular(4, 45.0),
        "star": _star,
        "trapezoid": lambda: np.array(
            [(-1, -0.5), (1, -0.5), (0.5, 0.5), (-0.5, 0.5)], dtype=float
        ),
        "triangle": lambda: _regular(3, 90.0),
    }
    try:
        return builders[shape]()
    except KeyError:
        raise ValueError(f"unknown shape {shape!r}") from None


def polygon_area_centroid(points: np.ndarray) -> tuple[float, tuple[float, float]]:
    """Signed area and area centroid of a simple polygon (shoelace formula)."""
    p = np.asarray(points, dtype=float)
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2.0
    cx = ((x + xn) * cross).sum() / (6.0 * area)
    cy = ((y + yn) * cross).sum() / (6.0 * area)
    return float(area), (float(cx), float(cy))


@cache
def canonical(shape: str) -> np.ndarray:
    """Unit outline in math axes (y up): area centroid at 0, circumradius 1, counter-clockwise."""
    pts = _canonical_raw(shape)
    area, (cx, cy) = polygon_area_centroid(pts)
    if area < 0:
        pts = pts[::-1]
    pts = pts - (cx, cy)
    pts = pts / np.hypot(pts[:, 0], pts[:, 1]).max()
    pts.setflags(write=False)
    return pts


def outline(shape: str, scale: float, rotation: float, cx: float, cy: float) -> np.ndarray:
    """Polygon of a shape in image pixels (y down), as a float (k, 2) array.

    `rotation` is in degrees, counter-clockwise as seen on the screen; `scale` is
    the circumradius about the area centroid (cx, cy).
    """
    unit = canonical(shape)
    t = math.radians(rotation)
    c, s = math.cos(t), math.sin(t)
    x = unit[:, 0] * c - unit[:, 1] * s
    y = unit[:, 0] * s + unit[:, 1] * c
    # Image rows grow downwards, so the math y axis flips.
    return np.column_stack([cx + scale * x, cy - scale * y])
