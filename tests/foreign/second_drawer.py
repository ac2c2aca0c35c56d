"""A second, independent drawer of test pictures of flat colored shapes.

Perception is measured on pictures from someone other than its own renderer,
so that a good score says something about pictures in general and not about
one way of drawing. This module was written without looking at the perception
code, its renderer or the first foreign drawer (only its two data containers,
Drawn and Picture, are shared, so that foreign_score.judge can score these
pictures too). Every class is drawn from a plain idea of what a person calls
it, at any rotation and mirrored at random, with proportions ranging over what
a person would still name by that class without hesitation.

    import second_drawer
    picture = second_drawer.draw("clean", 3)

Sizes: Drawn.size is the diameter of the circle with the polygon's area,
2 * sqrt(area / pi) (about 1.128 * sqrt(area)); the size ranges of the
conditions are ranges of this diameter.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import cv2
import numpy as np
from foreign_drawer import Drawn, Picture
from matplotlib.path import Path

#: The conditions, each with what makes it hard.
CONDITIONS: dict[str, str] = {
    "clean": "white paper, 640x480, 8-20 objects of 25-70 px, gaps of 6 px or more",
    "sizes": "sizes from 15 to 90 px in one picture",
    "jpeg": "as clean, then JPEG at quality 35-85",
    "paper": "grey or cream paper of values 200-250 with Gaussian noise of sigma 2",
    "gradient": "lighting falling off by 12-30% across the picture (linear or radial)",
    "pale": "pale shapes, 20-40 levels from the paper in their most different channel",
    "noise": "Gaussian noise of sigma 3-9",
    "gaps": "neighbours 0-6 px apart; touching neighbours always differ in color",
    "proportions": "proportions of every class as far apart as a person still accepts",
    "large": "1920x1080 with 60 objects",
}

#: The 15 class names.
CLASSES: tuple[str, ...] = (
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

#: sRGB colors, chosen so that any two are at least 34 CIELAB (CIE76) units
#: apart, and each is at least 31 units from every paper used here.
PALETTE: dict[str, tuple[int, int, int]] = {
    "red": (214, 39, 40),
    "orange": (247, 139, 22),
    "yellow": (245, 212, 26),
    "lime": (150, 205, 50),
    "green": (34, 139, 58),
    "teal": (0, 150, 150),
    "sky": (86, 180, 233),
    "blue": (25, 85, 205),
    "purple": (140, 40, 150),
    "pink": (236, 112, 184),
    "brown": (125, 75, 35),
    "black": (28, 28, 28),
    "grey": (118, 118, 118),
}

#: Pale colors as the paper minus contrast * weight per sRGB channel: the
#: channel with weight 1 differs most, by the contrast (20-40 levels). Hues
#: as far apart as such a small step allows (orange and violet would sit
#: between two of these).
PALE_TINTS: dict[str, tuple[float, float, float]] = {
    "pale red": (0.0, 1.0, 1.0),
    "pale yellow": (0.0, 0.0, 1.0),
    "pale green": (1.0, 0.0, 1.0),
    "pale cyan": (1.0, 0.0, 0.0),
    "pale blue": (1.0, 1.0, 0.0),
    "pale magenta": (0.0, 1.0, 0.0),
    "pale grey": (1.0, 1.0, 1.0),
}

#: Below these sizes (px) the corners of a class are too blunt for a person to
#: tell it from a circle at a glance; only 'sizes' goes that small.
MIN_SIZE: dict[str, float] = {"octagon": 24.0, "hexagon": 20.0}

#: Pale colors in one picture stay at least this far apart (CIELAB units).
PALE_MIN_DELTA_E = 9.0


@dataclass(frozen=True, slots=True)
class _Spec:
    """What a condition varies; the rest is shared by all conditions."""

    width: int = 640
    height: int = 480
    count: tuple[int, int] = (8, 20)
    sizes: tuple[float, float] = (25.0, 70.0)
    gap: tuple[float, float] = (6.0, 10.0)
    touching: bool = False
    wide: bool = False
    tinted_paper: bool = False
    noise: tuple[float, float] = (0.0, 0.0)
    jpeg: tuple[int, int] | None = None
    gradient: bool = False
    pale: bool = False
    both_ends: bool = False


_SPECS: dict[str, _Spec] = {
    "clean": _Spec(),
    "sizes": _Spec(count=(8, 16), sizes=(15.0, 90.0), both_ends=True),
    "jpeg": _Spec(jpeg=(35, 85)),
    "paper": _Spec(tinted_paper=True, noise=(2.0, 2.0)),
    "gradient": _Spec(gradient=True),
    "pale": _Spec(count=(6, 16), pale=True),
    "noise": _Spec(noise=(3.0, 9.0)),
    "gaps": _Spec(count=(8, 16), gap=(0.0, 6.0), touching=True),
    "proportions": _Spec(wide=True),
    "large": _Spec(width=1920, height=1080, count=(60, 60)),
}


# --- geometry: outlines in local coordinates, any scale -----------------------

#: Ranges of the proportions of each class: (usual, in 'proportions'). The
#: usual ranges stay well inside what a person names by the class at a glance;
#: the wide ones go as far as a person still accepts without hesitation.
_PROPORTIONS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "circle aspect": ((1.0, 1.0), (1.0, 1.04)),
    "oval aspect": ((1.45, 2.2), (1.3, 3.0)),
    "square aspect": ((1.0, 1.0), (1.0, 1.05)),
    "rectangle aspect": ((1.5, 2.6), (1.4, 3.6)),
    "polygon stretch": ((1.0, 1.06), (1.0, 1.15)),
    "star inner radius": ((0.36, 0.54), (0.28, 0.6)),
    "cross arm width": ((0.24, 0.4), (0.16, 0.45)),
    "cross height": ((1.0, 1.0), (0.85, 1.0)),
    "arrow shaft width": ((0.14, 0.26), (0.08, 0.32)),
    "arrow head width": ((0.42, 0.62), (0.3, 0.7)),
    "arrow head length": ((0.28, 0.42), (0.2, 0.5)),
    "moon thickness": ((0.24, 0.42), (0.16, 0.48)),
    "heart lobe offset": ((0.6, 0.78), (0.55, 0.85)),
    "heart tip": ((1.8, 2.4), (1.65, 2.8)),
    "trapezoid top": ((0.35, 0.65), (0.3, 0.75)),
    "trapezoid height": ((0.4, 0.65), (0.3, 0.8)),
    "parallelogram sides": ((1.45, 2.3), (1.35, 3.0)),
    "parallelogram slant": ((25.0, 45.0), (22.0, 52.0)),
}


def _pick(rng: np.random.Generator, key: str, wide: bool, low: float = -math.inf) -> float:
    """A proportion drawn uniformly from its range, raised to at least low."""
    lo, hi = _PROPORTIONS[key][wide]
    return float(rng.uniform(max(lo, low), max(hi, low)))


def _arc(cx: float, cy: float, r: float, a0: float, a1: float, n: int) -> np.ndarray:
    """n points on a circular arc from angle a0 to a1 (both included)."""
    a = np.linspace(a0, a1, n)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def _ellipse(aspect: float, n: int = 160) -> np.ndarray:
    """An ellipse with half-axes aspect and 1: many vertices, so it looks smooth."""
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.column_stack([aspect * np.cos(a), np.sin(a)])


def _box(aspect: float) -> np.ndarray:
    """A rectangle of sides aspect and 1."""
    w = aspect / 2
    return np.array([[-w, -0.5], [w, -0.5], [w, 0.5], [-w, 0.5]])


def _regular(n: int, rng: np.random.Generator, wide: bool) -> np.ndarray:
    """A near-regular n-gon: vertices jittered a little and a slight stretch.

    Drawn by hand such polygons are never exact; a jitter of a few percent and
    a stretch of up to 6% (15% in 'proportions') keep the count of corners and
    the even look that make a person name them.
    """
    jitter = 0.03 if wide else 0.015
    a = np.arange(n) * 2 * math.pi / n + rng.normal(0.0, jitter * 0.5, n)
    r = 1.0 + rng.normal(0.0, jitter, n).clip(-2 * jitter, 2 * jitter)
    pts = np.column_stack([r * np.cos(a), r * np.sin(a)])
    pts[:, 0] *= _pick(rng, "polygon stretch", wide)
    return pts


def _triangle(rng: np.random.Generator, wide: bool) -> np.ndarray:
    """Any triangle a person calls one: equilateral, isosceles, right or scalene.

    Its smallest angle stays at 30 degrees (18 in 'proportions') and its
    largest at 120 (135), so that it never reads as a sliver or a line.
    """
    low, high = (18.0, 135.0) if wide else (30.0, 120.0)
    kind = rng.choice(["equilateral", "isosceles", "right", "scalene"], p=[0.2, 0.3, 0.2, 0.3])
    while True:
        if kind == "equilateral":
            angles = 60.0 + rng.normal(0.0, 2.0, 3)
        elif kind == "isosceles":
            apex = rng.uniform(low + 5, min(high, 180 - 2 * low))
            angles = np.array([apex, (180 - apex) / 2, (180 - apex) / 2])
        elif kind == "right":
            other = rng.uniform(max(low, 25.0), 90 - max(low, 25.0))
            angles = np.array([90.0, other, 90 - other])
        else:
            angles = rng.dirichlet([3.0, 3.0, 3.0]) * 180
        angles = angles * 180 / angles.sum()
        if angles.min() >= low - 0.5 and angles.max() <= high + 0.5:
            break
    a, b, _ = np.radians(rng.permutation(angles))
    # Side c = 1 from (0, 0) to (1, 0); the third corner by the law of sines.
    side_b = math.sin(b) / math.sin(a + b)
    return np.array([[0.0, 0.0], [1.0, 0.0], [side_b * math.cos(a), side_b * math.sin(a)]])


def _star(ratio: float) -> np.ndarray:
    """A five-pointed star: inner radius ratio of the outer (0.38 is the classic one)."""
    a = np.arange(10) * math.pi / 5 - math.pi / 2
    r = np.where(np.arange(10) % 2 == 0, 1.0, ratio)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def _cross(width: float, height: float) -> np.ndarray:
    """A plus sign: arms of the given width, spanning 1 across and height down."""
    w, x, y = width / 2, 0.5, height / 2
    return np.array(
        [
            [-w, -y],
            [w, -y],
            [w, -w],
            [x, -w],
            [x, w],
            [w, w],
            [w, y],
            [-w, y],
            [-w, w],
            [-x, w],
            [-x, -w],
            [-w, -w],
        ]
    )


def _arrow(shaft: float, head_width: float, head_length: float) -> np.ndarray:
    """A shaft plus a triangular head, 1 long from tail to tip along x."""
    s, h, base = shaft / 2, head_width / 2, 1.0 - head_length
    return np.array([[0, -s], [base, -s], [base, -h], [1, 0], [base, h], [base, s], [0, s]])


def _moon(thickness: float, inner: float) -> np.ndarray:
    """A crescent: the unit disc minus a disc of radius inner, shifted right.

    thickness is the widest part as a fraction of the diameter; the shift that
    gives it follows (the bite always cuts through the disc, so both horns are
    sharp).
    """
    d = 2 * thickness - 1 + inner
    x = (1 - inner**2 + d**2) / (2 * d)
    y = math.sqrt(max(1 - x**2, 0.0))
    top = math.atan2(y, x)
    outer = _arc(0.0, 0.0, 1.0, top, 2 * math.pi - top, 110)
    lo, hi = math.atan2(-y, x - d), math.atan2(y, x - d)
    bite = _arc(d, 0.0, inner, lo + 2 * math.pi, hi, 90)[1:-1]
    return np.vstack([outer, bite])


def _heart(lobe_offset: float, tip: float) -> np.ndarray:
    """The usual heart: two overlapping unit circles and straight sides to a tip.

    The circles sit at x = +-lobe_offset (< 1, so they overlap and leave a cleft
    on top); the tip is at (0, tip) below them, joined to each circle by its
    outer tangent.
    """
    c = lobe_offset
    toward = math.atan2(tip, -c)  # from the right circle's centre to the tip
    spread = math.acos(1.0 / math.hypot(c, tip))
    touch = max(toward - spread, toward + spread, key=math.cos)  # the outer tangent point
    cleft = math.atan2(-math.sqrt(1 - c**2), -c)
    # From the tangent point up the right side and over the top to the cleft.
    right = _arc(c, 0.0, 1.0, touch, cleft, 80)
    left = right[::-1] * (-1.0, 1.0)
    return np.vstack([[[0.0, tip]], right, left[1:]])


def _trapezoid(rng: np.random.Generator, wide: bool) -> np.ndarray:
    """One pair of parallel sides, the top clearly shorter than the base.

    The top is at most 65% of the base (75% in 'proportions'), so that the
    legs visibly converge and it never looks like a rectangle or a
    parallelogram, and at least 35% (30%), so that it never looks like a
    triangle. Mostly isosceles, else a little lopsided: turned at random, a
    strongly lopsided one reads as just some quadrilateral. In 'proportions'
    also right trapezoids (one leg square to the bases), a common textbook one.
    """
    top = _pick(rng, "trapezoid top", wide)
    height = _pick(rng, "trapezoid height", wide)
    room = 1.0 - top
    kind = rng.random()
    if wide and kind < 0.2:
        shift = 0.0
    elif kind < 0.65:
        shift = room / 2
    else:
        shift = room * rng.uniform(0.35, 0.65)
    return np.array([[0.0, 0.0], [1.0, 0.0], [shift + top, height], [shift, height]])


def _parallelogram(rng: np.random.Generator, wide: bool) -> np.ndarray:
    """Long sides 1, short sides 1/k slanted by an angle from upright.

    k of 1.45 or more (1.35 in 'proportions') keeps it from being a rhombus (a
    'diamond'), a slant of 25 degrees or more (22) makes it clearly not a
    rectangle, and a height of at least 0.24 keeps it from being a thin bar.
    """
    while True:
        k = _pick(rng, "parallelogram sides", wide)
        slant = math.radians(_pick(rng, "parallelogram slant", wide))
        if math.cos(slant) / k >= 0.24:  # not a thin slanted bar
            break
    short = 1.0 / k
    dx, dy = short * math.sin(slant), short * math.cos(slant)
    return np.array([[0.0, 0.0], [1.0, 0.0], [1.0 + dx, dy], [dx, dy]])


def _outline(shape: str, rng: np.random.Generator, wide: bool) -> np.ndarray:
    """The outline of one object of a class, in local coordinates at any scale."""
    if shape in ("circle", "oval"):
        return _ellipse(_pick(rng, f"{shape} aspect", wide))
    if shape in ("square", "rectangle"):
        return _box(_pick(rng, f"{shape} aspect", wide))
    if shape == "triangle":
        return _triangle(rng, wide)
    if shape in ("pentagon", "hexagon", "octagon"):
        return _regular({"pentagon": 5, "hexagon": 6, "octagon": 8}[shape], rng, wide)
    if shape == "star":
        return _star(_pick(rng, "star inner radius", wide))
    if shape == "cross":
        return _cross(_pick(rng, "cross arm width", wide), _pick(rng, "cross height", wide))
    if shape == "arrow":
        shaft = _pick(rng, "arrow shaft width", wide)
        # The head at least 1.8 times as wide as the shaft, or it reads as a bar.
        head = _pick(rng, "arrow head width", wide, low=1.8 * shaft)
        return _arrow(shaft, head, _pick(rng, "arrow head length", wide))
    if shape == "moon":
        thickness = _pick(rng, "moon thickness", wide)
        # The bite's radius 0.75-1 of the disc's, and big enough to cut it in two horns.
        return _moon(thickness, rng.uniform(max(0.75, 1.05 - thickness), 1.0))
    if shape == "heart":
        return _heart(_pick(rng, "heart lobe offset", wide), _pick(rng, "heart tip", wide))
    if shape == "trapezoid":
        return _trapezoid(rng, wide)
    if shape == "parallelogram":
        return _parallelogram(rng, wide)
    raise ValueError(f"unknown class {shape!r}")


def _area_centroid(poly: np.ndarray) -> tuple[float, float, float]:
    """Area and area centroid (shoelace) of a simple polygon."""
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2
    cx = ((x + xn) * cross).sum() / (6 * area)
    cy = ((y + yn) * cross).sum() / (6 * area)
    return abs(float(area)), float(cx), float(cy)


def _size(poly: np.ndarray) -> float:
    """The diameter of the circle with the polygon's area (see the module docstring)."""
    return 2 * math.sqrt(_area_centroid(poly)[0] / math.pi)


def _shaped(shape: str, size: float, rng: np.random.Generator, wide: bool) -> np.ndarray:
    """An outline of the class with the given size, turned and maybe mirrored, centroid at 0."""
    poly = _outline(shape, rng, wide).astype(float)
    if rng.random() < 0.5:
        poly[:, 0] *= -1
    angle = rng.uniform(0, 2 * math.pi)
    c, s = math.cos(angle), math.sin(angle)
    poly = poly @ np.array([[c, s], [-s, c]])
    _, cx, cy = _area_centroid(poly)
    poly -= (cx, cy)
    return poly * (size / _size(poly))


# --- polygon distance, for gaps ---------------------------------------------


def _point_segment_distance(points: np.ndarray, poly: np.ndarray) -> float:
    """The smallest distance from any of the points to any edge of the polygon."""
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    ap = points[:, None, :] - a[None, :, :]
    t = ((ap * ab[None]).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12)[None]).clip(0, 1)
    d = ap - t[..., None] * ab[None]
    return float(np.sqrt((d * d).sum(-1).min()))


def _inside(point: np.ndarray, poly: np.ndarray) -> bool:
    """Even-odd test: is the point inside the polygon."""
    x, y = point
    a, b = poly, np.roll(poly, -1, axis=0)
    straddle = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return bool(np.count_nonzero(straddle & (xc > x)) % 2)


def _edges_cross(p: np.ndarray, q: np.ndarray) -> bool:
    """Does any edge of p properly cross any edge of q."""
    p1, p2 = p[:, None, :], np.roll(p, -1, axis=0)[:, None, :]
    q1, q2 = q[None, :, :], np.roll(q, -1, axis=0)[None, :, :]

    def cross(o: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (
            v[..., 0] - o[..., 0]
        )

    d1, d2 = cross(q1, q2, p1), cross(q1, q2, p2)
    d3, d4 = cross(p1, p2, q1), cross(p1, p2, q2)
    return bool(np.any((d1 * d2 < 0) & (d3 * d4 < 0)))


def _gap(p: np.ndarray, q: np.ndarray) -> float:
    """The distance between two polygons' outlines, -1 when they overlap."""
    if _edges_cross(p, q) or _inside(p[0], q) or _inside(q[0], p):
        return -1.0
    return min(_point_segment_distance(p, q), _point_segment_distance(q, p))


# --- rasterisers: coverage of each pixel by a polygon -------------------------
# Pixel (i, j) has its centre at (i, j) and covers [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5].


def _coverage_exact(poly: np.ndarray, x0: int, y0: int, w: int, h: int) -> np.ndarray:
    """The exact area of each pixel inside the polygon, for the window at (x0, y0).

    Along a vertical line the polygon's part within one pixel row is a signed
    sum over the edges it crosses of how far each crossing lies into the row;
    integrating that over the pixel's column, edge by edge, gives the exact
    area. Only the columns an edge spans are visited.
    """
    a = poly - (x0 - 0.5, y0 - 0.5)  # pixel (i, j) now covers [i, i+1] x [j, j+1]
    b = np.roll(a, -1, axis=0)
    keep = a[:, 0] != b[:, 0]
    a, b = a[keep], b[keep]
    sign = np.where(b[:, 0] > a[:, 0], 1.0, -1.0)
    xl, xr = np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0])
    c0 = np.floor(xl).astype(int)
    c1 = np.ceil(xr).astype(int)
    n = c1 - c0
    edge = np.repeat(np.arange(len(a)), n)
    col = np.repeat(c0, n) + (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n))
    lo = np.maximum(xl[edge], col)
    hi = np.minimum(xr[edge], col + 1)
    ok = (hi > lo) & (col >= 0) & (col < w)
    edge, col, lo, hi = edge[ok], col[ok], lo[ok], hi[ok]
    slope = (b[edge, 1] - a[edge, 1]) / (b[edge, 0] - a[edge, 0])
    u1 = a[edge, 1] + (lo - a[edge, 0]) * slope
    u2 = a[edge, 1] + (hi - a[edge, 0]) * slope
    rows = np.arange(h, dtype=float)[None, :]
    u1r, u2r = u1[:, None] - rows, u2[:, None] - rows  # positions relative to each row top

    def primitive(u: np.ndarray) -> np.ndarray:
        """Integral from 0 to u of clamp(t, 0, 1)."""
        return np.where(u <= 0, 0.0, np.where(u >= 1, u - 0.5, 0.5 * u * u))

    du = u2r - u1r
    flat = np.abs(du) < 1e-9
    mean = np.where(
        flat,
        np.clip(u1r, 0, 1),
        (primitive(u2r) - primitive(u1r)) / np.where(flat, 1.0, du),
    )
    contrib = (sign[edge] * (hi - lo))[:, None] * mean
    acc = np.zeros((w, h))
    np.add.at(acc, col, contrib)
    return np.clip(np.abs(acc.T), 0.0, 1.0)


def _coverage_supersampled(
    poly: np.ndarray, x0: int, y0: int, w: int, h: int, factor: int
) -> np.ndarray:
    """Coverage by filling at factor x factor resolution (sub-pixel shift) and averaging."""
    shift = 4
    hr = ((poly - (x0, y0)) + 0.5) * factor - 0.5
    pts = np.rint(hr * (1 << shift)).astype(np.int32)
    mask = np.zeros((h * factor, w * factor), np.uint8)
    cv2.fillPoly(mask, [pts], 255, lineType=cv2.LINE_8, shift=shift)
    small = cv2.resize(mask, (w, h), interpolation=cv2.INTER_AREA)
    return small.astype(float) / 255.0


def _coverage_binary(poly: np.ndarray, x0: int, y0: int, w: int, h: int) -> np.ndarray:
    """No anti-aliasing: a pixel is in when its centre is inside the polygon.

    (cv2.fillPoly without anti-aliasing also takes every pixel its outline
    passes through, which would fatten each shape by half a pixel all round.)
    """
    yy, xx = np.mgrid[y0 : y0 + h, x0 : x0 + w]
    centres = np.column_stack([xx.ravel(), yy.ravel()]).astype(float)
    inside = Path(poly).contains_points(centres)
    return inside.reshape(h, w).astype(float)


def _coverage(poly: np.ndarray, method: str, x0: int, y0: int, w: int, h: int) -> np.ndarray:
    """Coverage of the window by the polygon with the picture's rasteriser."""
    if method == "exact":
        return _coverage_exact(poly, x0, y0, w, h)
    if method == "binary":
        return _coverage_binary(poly, x0, y0, w, h)
    return _coverage_supersampled(poly, x0, y0, w, h, int(method.removeprefix("super")))


# --- colors ---------------------------------------------------------------------


def _to_linear(srgb: np.ndarray) -> np.ndarray:
    """sRGB values 0-255 to linear light 0-1."""
    c = np.asarray(srgb, float) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _to_srgb(linear: np.ndarray) -> np.ndarray:
    """Linear light 0-1 to sRGB values 0-255."""
    c = np.clip(linear, 0.0, 1.0)
    return 255.0 * np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def _lab(srgb: np.ndarray) -> np.ndarray:
    """CIELAB (D65) of sRGB values 0-255, to keep pale colors apart."""
    lin = _to_linear(srgb)
    m = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    xyz = lin @ m.T / np.array([0.95047, 1.0, 1.08883])
    e = 6 / 29
    f = np.where(xyz > e**3, np.cbrt(xyz), xyz / (3 * e * e) + 4 / 29)
    return np.stack(
        [116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], -1
    )


def _paper(rng: np.random.Generator, spec: _Spec) -> np.ndarray:
    """The paper's sRGB color: white, or grey or cream with values 200-250."""
    if spec.tinted_paper or (spec.pale and rng.random() < 0.4):
        v = rng.uniform(200, 250)
        if rng.random() < 0.5:
            return np.array([v, v, v])
        return np.array([v, v - rng.uniform(4, 12), v - rng.uniform(14, 30)]).clip(200, 250)
    return np.array([255.0, 255.0, 255.0])


def _colors(rng: np.random.Generator, spec: _Spec, paper: np.ndarray) -> dict[str, np.ndarray]:
    """The 4-8 colors (4-6 when pale) of one picture, by name, as sRGB."""
    if not spec.pale:
        names = rng.choice(list(PALETTE), int(rng.integers(4, 9)), replace=False)
        return {str(k): np.array(PALETTE[str(k)], float) for k in names}
    k = int(rng.integers(4, 7))
    while True:
        names = rng.choice(list(PALE_TINTS), k, replace=False)
        out = {str(n): paper - rng.uniform(20, 40) * np.array(PALE_TINTS[str(n)]) for n in names}
        labs = [_lab(np.rint(c)) for c in out.values()]
        if all(
            np.linalg.norm(labs[i] - labs[j]) >= PALE_MIN_DELTA_E
            for i in range(k)
            for j in range(i)
        ):
            return {n: np.rint(c) for n, c in out.items()}


# --- layout -----------------------------------------------------------------------


@dataclass(slots=True)
class _Object:
    """One object while the picture is laid out."""

    shape: str
    color: str
    poly: np.ndarray  # centred on its centroid at (0, 0)
    radius: float
    at: np.ndarray | None = None

    @property
    def placed(self) -> np.ndarray:
        """The outline at its place."""
        assert self.at is not None
        return self.poly + self.at


def _assign(rng: np.random.Generator, n: int, colors: list[str]) -> list[tuple[str, str]]:
    """Classes and colors of n objects: at least two classes and two colors repeat.

    Grouping is only scored when some objects share a class or a color, and a
    single shared pair would let one lucky guess decide a picture.
    """

    def spread(names: list[str]) -> list[str]:
        """Each name once, two of them twice, the rest of the n at random."""
        extra = list(rng.choice(names, 2, replace=False))
        return names + extra + list(rng.choice(names, n - len(names) - 2))

    most = min(len(CLASSES), n - 2)
    m = int(rng.integers(min(max(3, math.ceil(n / 3)), most), most + 1))
    shapes = spread([str(c) for c in rng.choice(CLASSES, m, replace=False)])
    hues = spread(colors[: min(len(colors), n - 2)])
    order = rng.permutation(n)
    return [(shapes[i], hues[j]) for i, j in enumerate(order)]


def _fits(obj: _Object, at: np.ndarray, spec: _Spec, margin: float) -> bool:
    """Does the outline lie inside the picture with the margin."""
    pts = obj.poly + at
    return bool(
        pts[:, 0].min() >= margin
        and pts[:, 1].min() >= margin
        and pts[:, 0].max() <= spec.width - 1 - margin
        and pts[:, 1].max() <= spec.height - 1 - margin
    )


def _clear(obj: _Object, at: np.ndarray, others: list[_Object], need: float) -> bool:
    """Is the object at least `need` px from every other placed one.

    need 0 is the rule of 'gaps': any two may touch, but none overlap, and two
    of one color stay 2 px apart, so that a person still sees two objects.
    """
    pts = obj.poly + at
    for other in others:
        assert other.at is not None
        far = float(np.hypot(*(other.at - at))) - obj.radius - other.radius
        want = need if need > 0 else (2.0 if other.color == obj.color else 0.0)
        if far > want + 0.5:
            continue
        g = _gap(pts, other.placed)
        if g < want:
            return False
    return True


def _beside(
    rng: np.random.Generator, obj: _Object, other: _Object, gap: float
) -> np.ndarray | None:
    """A place for obj at the given gap from other, in a random direction."""
    assert other.at is not None
    angle = rng.uniform(0, 2 * math.pi)
    direction = np.array([math.cos(angle), math.sin(angle)])
    target = other.placed
    lo, hi = 0.0, obj.radius + other.radius + gap + 1.0
    if _gap(obj.poly + other.at, target) >= gap:
        return None  # the bite of a moon, say: no clean way to slide out
    for _ in range(28):
        mid = (lo + hi) / 2
        if _gap(obj.poly + other.at + mid * direction, target) >= gap:
            hi = mid
        else:
            lo = mid
    return other.at + hi * direction


def _layout(rng: np.random.Generator, spec: _Spec, colors: list[str]) -> list[_Object]:
    """Classes, colors, sizes and places of all objects of a picture."""
    while True:
        n = int(rng.integers(spec.count[0], spec.count[1] + 1))
        lo, hi = spec.sizes
        sizes = np.exp(rng.uniform(math.log(lo), math.log(hi), n))
        if spec.both_ends:  # 'sizes': both ends of the range in every picture
            sizes[0] = rng.uniform(hi * 0.9, hi)
            sizes[1] = rng.uniform(lo, lo * 1.2)
        kinds = _assign(rng, n, colors)
        _fit_sizes(rng, [shape for shape, _ in kinds], sizes)
        objects = []
        for (shape, color), size in zip(kinds, sizes, strict=True):
            poly = _shaped(shape, float(size), rng, spec.wide)
            objects.append(_Object(shape, color, poly, float(np.hypot(*poly.T).max())))
        if _place(rng, spec, sorted(objects, key=lambda o: -o.radius)):
            return [objects[i] for i in rng.permutation(n)]


def _fit_sizes(rng: np.random.Generator, shapes: list[str], sizes: np.ndarray) -> None:
    """Give each class at least its MIN_SIZE, by swapping sizes where possible.

    Swapping rather than enlarging keeps the picture's range of sizes (the
    smallest object of 'sizes' is then of another class).
    """
    for i, shape in enumerate(shapes):
        least = MIN_SIZE.get(shape, 0.0)
        if sizes[i] >= least:
            continue
        donors = [
            j
            for j, other in enumerate(shapes)
            if sizes[j] >= least and sizes[i] >= MIN_SIZE.get(other, 0.0)
        ]
        if donors:
            j = donors[int(rng.integers(len(donors)))]
            sizes[i], sizes[j] = sizes[j], sizes[i]
        else:
            sizes[i] = least


def _place(rng: np.random.Generator, spec: _Spec, objects: list[_Object]) -> bool:
    """Place the objects one by one, in the given order; False when one finds no room.

    In 'gaps' all but the first 1-3 objects are put beside one already placed,
    at a gap of 0-6 px (under 1 px, touching, only between different colors),
    so that the picture holds clusters of close neighbours.
    """
    margin = rng.uniform(6, 14)
    need = rng.uniform(*spec.gap) if not spec.touching else 0.0
    seeds = int(rng.integers(1, 4))
    done: list[_Object] = []
    for obj in objects:
        for _ in range(400):
            if spec.touching and len(done) >= seeds:
                other = done[int(rng.integers(len(done)))]
                touch = rng.random() < 0.35 and other.color != obj.color
                if touch:
                    gap = rng.uniform(0.0, 1.0)
                else:
                    gap = rng.uniform(2.0 if other.color == obj.color else 1.0, 6.0)
                at = _beside(rng, obj, other, gap)
            else:
                at = np.array([rng.uniform(0, spec.width - 1), rng.uniform(0, spec.height - 1)])
            if at is not None and _fits(obj, at, spec, margin) and _clear(obj, at, done, need):
                obj.at = at
                done.append(obj)
                break
        else:
            return False
    return True


# --- rendering ----------------------------------------------------------------------


def _lighting(rng: np.random.Generator, width: int, height: int) -> np.ndarray:
    """A factor per pixel falling from 1 to 0.70-0.88, linearly or radially.

    It multiplies the final sRGB values, so that a 30% fall-off is a 30% drop
    of the pixel values (in linear light it would be a much larger one).
    """
    fall = rng.uniform(0.12, 0.30)
    yy, xx = np.mgrid[0:height, 0:width].astype(float)
    if rng.random() < 0.5:
        angle = rng.uniform(0, 2 * math.pi)
        t = xx * math.cos(angle) + yy * math.sin(angle)
        t = (t - t.min()) / (t.max() - t.min())
    else:
        cx, cy = rng.uniform(0, width), rng.uniform(0, height)
        r = np.hypot(xx - cx, yy - cy)
        t = (r / r.max()) ** rng.uniform(1.0, 2.0)
    return 1.0 - fall * t


def draw(condition: str, seed: int) -> Picture:
    """Draw one picture of a condition; the same (condition, seed) gives the same picture."""
    if condition not in _SPECS:
        raise ValueError(f"unknown condition {condition!r}; known: {', '.join(CONDITIONS)}")
    spec = _SPECS[condition]
    rng = np.random.default_rng([zlib.crc32(condition.encode()), seed])
    paper = _paper(rng, spec)
    palette = _colors(rng, spec, paper)
    objects = _layout(rng, spec, list(palette))
    method = str(rng.choice(["exact", "super8", "super16", "binary"], p=[0.35, 0.25, 0.2, 0.2]))
    linear = bool(rng.random() < 0.5)

    def space(srgb: np.ndarray) -> np.ndarray:
        return _to_linear(srgb) if linear else np.asarray(srgb, float)

    canvas = np.empty((spec.height, spec.width, 3))
    canvas[:] = space(paper)
    drawn = []
    for obj in objects:
        poly = obj.placed
        x0, y0 = (np.floor(poly.min(axis=0)) - 1).astype(int)
        x1, y1 = (np.ceil(poly.max(axis=0)) + 2).astype(int)
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, spec.width), min(y1, spec.height)
        alpha = _coverage(poly, method, x0, y0, x1 - x0, y1 - y0)[..., None]
        window = canvas[y0:y1, x0:x1]
        window[:] = window * (1 - alpha) + space(palette[obj.color]) * alpha
        _, cx, cy = _area_centroid(poly)
        drawn.append(Drawn(obj.shape, obj.color, cx, cy, _size(poly), poly))
    image = _to_srgb(canvas) if linear else canvas
    if spec.gradient:
        image = image * _lighting(rng, spec.width, spec.height)[..., None]
    sigma = rng.uniform(*spec.noise)
    if sigma > 0:
        image = image + rng.normal(0.0, sigma, image.shape)
    bgr = np.ascontiguousarray(np.clip(np.rint(image), 0, 255).astype(np.uint8)[..., ::-1])
    if spec.jpeg is not None:
        quality = int(rng.integers(spec.jpeg[0], spec.jpeg[1] + 1))
        ok, data = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, quality])
        assert ok
        bgr = cv2.imdecode(data, cv2.IMREAD_COLOR)
    return Picture(bgr, tuple(drawn), condition, seed)
