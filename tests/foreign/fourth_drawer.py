"""A fourth, independent drawer: photographs of paper cut-outs lying on a sheet of paper.

Each picture imitates a camera looking down at coloured construction-paper shapes
scattered on a plain sheet (white, cream, light grey or slightly bluish) that fills
the frame. The scene is built physically, in linear light: the sheet and its
fibres, matte cut-outs with scissor-cut edges and a faint curl, soft drop shadows
that darken the paper (keeping its hue) on the side away from the light, then the
camera: an optional keystone homography, lens vignette, a global white-balance
cast, slight defocus, signal-dependent sensor noise, and for the phone conditions
sharpening and JPEG. Ground truth (class, paint name, area centroid, longest
extent and outline) is given in final image pixels, after any perspective.

It was written without seeing curiobot's perception or the other drawers, and
was never run through perception: it draws what a camera sees, not what a
detector copes with.

`python tests/foreign/fourth_drawer.py OUT_DIR [SEED]` writes one PNG per
condition and a debug PNG with the truth outlines drawn over it.
"""

from __future__ import annotations

import math
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from foreign_drawer import Drawn, Picture

CONDITIONS: dict[str, str] = {
    "photo": "clean photo of cut-outs on plain paper, 640 x 480",
    "shadows": "soft drop shadows on the paper, away from one light, 640 x 480",
    "perspective": "the sheet seen at an angle, 5-9% keystone, 640 x 480",
    "white_balance": "a tungsten (orange) or shade (blue) cast over the whole picture, 640 x 480",
    "texture": "paper fibres and mottling with a lens vignette, 640 x 480",
    "phone": "phone photo: shadows, slight keystone, cast, texture, vignette, JPEG, 1280 x 960",
    "phone_large": "the phone photo at 1920 x 1440",
    "seams": "same-colour pairs 0.5-2 px apart (a thin paper seam) among others, 640 x 480",
}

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

# Construction-paper colours (sRGB): matte and a little duller than screen
# primaries; every pair is at least ~30 CIELAB units apart so that two names
# never look like one paint.
PALETTE: dict[str, tuple[int, int, int]] = {
    "red": (196, 48, 52),
    "orange": (232, 122, 40),
    "yellow": (238, 202, 60),
    "light green": (128, 186, 76),
    "dark green": (34, 104, 64),
    "teal": (24, 138, 144),
    "light blue": (108, 172, 222),
    "dark blue": (34, 58, 136),
    "purple": (140, 72, 158),
    "pink": (234, 136, 176),
    "brown": (124, 78, 46),
    "black": (40, 40, 44),
}

# Sheets of paper (sRGB) as a camera exposes them: bright but not clipped.
PAPERS: dict[str, tuple[int, int, int]] = {
    "white": (236, 236, 232),
    "cream": (236, 228, 204),
    "light grey": (212, 212, 207),
    "bluish": (224, 230, 238),
}

# Shapes with long straight sides, which can be laid edge to edge along a seam.
_STRAIGHT = ("square", "rectangle", "triangle", "pentagon", "hexagon", "octagon")
_STRAIGHT += ("trapezoid", "parallelogram")


@dataclass(frozen=True, slots=True)
class _Setup:
    """How one condition photographs the scene (ranges are sampled per picture)."""

    width: int
    height: int
    shadow: bool = False
    keystone: tuple[float, float] = (0.0, 0.0)
    cast: tuple[float, float] = (0.0, 0.0)
    texture: float = 0.0  # 0 = plain paper grain only, 1 = clearly fibrous
    vignette: tuple[float, float] = (0.02, 0.05)
    shadow_offset: tuple[float, float] = (2.0, 5.0)  # in 640-wide pixels
    jpeg: tuple[int, int] | None = None
    noise: float = 1.0
    seams: bool = False


_SETUPS: dict[str, _Setup] = {
    "photo": _Setup(640, 480),
    "shadows": _Setup(640, 480, shadow=True),
    "perspective": _Setup(640, 480, keystone=(0.05, 0.09)),
    "white_balance": _Setup(640, 480, cast=(0.7, 1.0)),
    "texture": _Setup(640, 480, texture=1.0, vignette=(0.15, 0.25)),
    "phone": _Setup(
        1280,
        960,
        shadow=True,
        keystone=(0.02, 0.045),
        cast=(0.3, 0.5),
        texture=0.5,
        vignette=(0.08, 0.15),
        shadow_offset=(2.0, 4.0),
        jpeg=(70, 85),
        noise=1.1,
    ),
    "phone_large": _Setup(
        1920,
        1440,
        shadow=True,
        keystone=(0.02, 0.045),
        cast=(0.3, 0.5),
        texture=0.5,
        vignette=(0.08, 0.15),
        shadow_offset=(2.0, 4.0),
        jpeg=(70, 85),
        noise=1.1,
    ),
    "seams": _Setup(640, 480, seams=True),
}

_MIN_SIZE, _MAX_SIZE = 30.0, 90.0  # longest extent at 640 x 480
_GAP = 6.0  # least distance between objects that are not a seam pair, at 640
_MARGIN = 12.0  # least distance from the picture edge, at 640
_SEAM_GAP = (0.55, 1.9)  # sampled inside 0.5-2 px so that the result stays inside


# --- colour: sRGB <-> linear light -------------------------------------------------


def _to_linear(srgb: np.ndarray) -> np.ndarray:
    c = np.asarray(srgb, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _to_srgb(lin: np.ndarray) -> np.ndarray:
    c = np.clip(lin, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055) * 255.0


def _bgr_linear(rgb: tuple[int, int, int] | np.ndarray) -> np.ndarray:
    return _to_linear(np.asarray(rgb, dtype=np.float64)[::-1])


# --- geometry: unit outlines (area centroid at 0, longest extent 1) ----------------


def _regular(n: int, phase: float = -math.pi / 2) -> np.ndarray:
    t = phase + 2 * math.pi * np.arange(n) / n
    return np.column_stack([np.cos(t), np.sin(t)])


def _unit_outline(shape: str, rng: np.random.Generator) -> np.ndarray:
    """A vertex outline of the class, with proportions a person calls by its name."""
    if shape == "circle":
        pts = _regular(160)
    elif shape == "oval":
        pts = _regular(160) * [1.0, rng.uniform(0.55, 0.7)]
    elif shape == "square":
        pts = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64)
    elif shape == "rectangle":
        h = rng.uniform(0.45, 0.64)
        pts = np.array([[-1, -h], [1, -h], [1, h], [-1, h]], dtype=np.float64)
    elif shape == "triangle":
        apex = math.radians(rng.uniform(52.0, 68.0))  # near equilateral, isosceles
        h = 0.5 / math.tan(apex / 2)
        pts = np.array([[0.0, -h], [0.5, 0.0], [-0.5, 0.0]])
    elif shape in ("pentagon", "hexagon", "octagon"):
        pts = _regular({"pentagon": 5, "hexagon": 6, "octagon": 8}[shape])
    elif shape == "star":
        inner = rng.uniform(0.38, 0.46)
        t = -math.pi / 2 + math.pi * np.arange(10) / 5
        r = np.where(np.arange(10) % 2 == 0, 1.0, inner)
        pts = np.column_stack([r * np.cos(t), r * np.sin(t)])
    elif shape == "cross":
        a = rng.uniform(0.16, 0.2)  # half the arm width; arms of length 1
        b = 0.5
        pts = np.array(
            [
                *([-a, -b], [a, -b], [a, -a], [b, -a], [b, a], [a, a]),
                *([a, b], [-a, b], [-a, a], [-b, a], [-b, -a], [-a, -a]),
            ]
        )
    elif shape == "heart":
        t = np.linspace(0, 2 * math.pi, 200, endpoint=False)
        x = 16 * np.sin(t) ** 3
        y = 13 * np.cos(t) - 5 * np.cos(2 * t) - 2 * np.cos(3 * t) - np.cos(4 * t)
        pts = np.column_stack([x, -y])  # image y grows downwards: lobes on top
    elif shape == "moon":
        r, d = rng.uniform(0.8, 0.9), rng.uniform(0.38, 0.5)
        xi = (d * d + 1 - r * r) / (2 * d)
        yi = math.sqrt(max(1 - xi * xi, 1e-9))
        alpha, beta = math.atan2(yi, xi), math.atan2(yi, xi - d)
        outer = np.linspace(alpha, 2 * math.pi - alpha, 120)
        inner = np.linspace(2 * math.pi - beta, beta, 100)[1:-1]
        pts = np.vstack(
            [
                np.column_stack([np.cos(outer), np.sin(outer)]),
                np.column_stack([d + r * np.cos(inner), r * np.sin(inner)]),
            ]
        )
    elif shape == "arrow":
        head, shaft, wing = rng.uniform(0.34, 0.44), rng.uniform(0.13, 0.17), rng.uniform(0.3, 0.36)
        x0 = 0.5 - head
        pts = np.array(
            [
                *([-0.5, -shaft], [x0, -shaft], [x0, -wing], [0.5, 0.0]),
                *([x0, wing], [x0, shaft], [-0.5, shaft]),
            ]
        )
    elif shape == "parallelogram":
        h, o = rng.uniform(0.21, 0.28), rng.uniform(0.12, 0.18)  # half height, half slant
        pts = np.array([[-0.5 + o, -h], [0.5 + o, -h], [0.5 - o, h], [-0.5 - o, h]])
    elif shape == "trapezoid":
        top, h = rng.uniform(0.45, 0.64), rng.uniform(0.42, 0.56)
        pts = np.array([[-top / 2, -h / 2], [top / 2, -h / 2], [0.5, h / 2], [-0.5, h / 2]])
    else:
        raise ValueError(f"unknown shape {shape!r}")
    pts = pts - _centroid(pts)
    return pts / _extent(pts)


def _area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _centroid(poly: np.ndarray) -> np.ndarray:
    """Area centroid (shoelace), not the vertex mean: outlines are sampled unevenly."""
    x, y = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    a = cross.sum() / 2
    return np.array([((x + x1) * cross).sum() / (6 * a), ((y + y1) * cross).sum() / (6 * a)])


def _extent(poly: np.ndarray) -> float:
    """Longest extent: the largest distance between two outline points."""
    hull = cv2.convexHull(poly.astype(np.float32)).reshape(-1, 2).astype(np.float64)
    d = hull[:, None, :] - hull[None, :, :]
    return float(np.sqrt((d**2).sum(-1)).max())


def _resample(poly: np.ndarray, step: float) -> np.ndarray:
    """Vertices at most `step` apart, keeping the corners (so a corner stays sharp)."""
    out = []
    for p, q in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        n = max(1, math.ceil(float(np.hypot(*(q - p))) / step))
        out.append(p + (q - p) * (np.arange(n)[:, None] / n))
    return np.vstack(out)


def _wobble(poly: np.ndarray, scale: float, rng: np.random.Generator) -> np.ndarray:
    """Scissor-cut edges: a smooth sub-pixel wander along the outline's normal
    (a few tenths of a pixel over 20 px or more, so that curves stay round)."""
    seg = np.roll(poly, -1, axis=0) - poly
    s = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
    perim, s = s[-1], s[:-1]
    wander = np.zeros(len(poly))
    for _ in range(4):
        cycles = rng.integers(2, max(3, int(perim / (20 * scale))))
        wander += rng.normal() * np.sin(2 * math.pi * cycles * s / perim + rng.uniform(0, 6.3))
    wander *= 0.15 * scale / 2.0
    tangent = np.roll(poly, -1, axis=0) - np.roll(poly, 1, axis=0)
    normal = np.column_stack([tangent[:, 1], -tangent[:, 0]])
    normal /= np.maximum(np.hypot(normal[:, 0], normal[:, 1]), 1e-12)[:, None]
    return poly + normal * wander[:, None]


def _rotate(pts: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return pts @ np.array([[c, s], [-s, c]])


def _turn(shape: str, rng: np.random.Generator) -> float:
    """How a cut-out lies: any way round, but a heart upside down reads as a spade."""
    if shape == "heart":
        return float(rng.uniform(-math.pi / 2, math.pi / 2))
    return float(rng.uniform(0, 2 * math.pi))


def _outline(
    unit: np.ndarray, size: float, angle: float, scale: float, rng: np.random.Generator
) -> np.ndarray:
    """The unit outline sized, turned and cut out (centred on 0)."""
    pts = _rotate(unit * size, angle)
    pts = _wobble(_resample(pts, 2.0 * scale), scale, rng)
    return pts - _centroid(pts)


# --- exact distances between outlines ------------------------------------------------


def _point_segment(p: np.ndarray, poly: np.ndarray) -> float:
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = ((p[:, None, :] - a[None]) * ab[None]).sum(-1) / np.maximum((ab**2).sum(-1), 1e-18)
    closest = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
    return float(np.sqrt(((p[:, None, :] - closest) ** 2).sum(-1)).min())


def _inside(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd test of each point against a closed outline."""
    a, b = poly[None], np.roll(poly, -1, axis=0)[None]
    px, py = p[:, None, 0], p[:, None, 1]
    straddle = (a[..., 1] > py) != (b[..., 1] > py)
    dy = np.where(straddle, b[..., 1] - a[..., 1], 1.0)
    xcross = a[..., 0] + (py - a[..., 1]) * (b[..., 0] - a[..., 0]) / dy
    return ((straddle & (px < xcross)).sum(1) % 2) == 1


def _edges_cross(p: np.ndarray, q: np.ndarray) -> bool:
    a1, a2 = p[:, None], np.roll(p, -1, axis=0)[:, None]
    b1, b2 = q[None], np.roll(q, -1, axis=0)[None]

    def orient(u: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - (v[..., 1] - u[..., 1]) * (
            w[..., 0] - u[..., 0]
        )

    d1, d2 = orient(a1, a2, b1), orient(a1, a2, b2)
    d3, d4 = orient(b1, b2, a1), orient(b1, b2, a2)
    return bool(((d1 * d2 < 0) & (d3 * d4 < 0)).any())


def _gap(p: np.ndarray, q: np.ndarray) -> float:
    """Least distance between two outlines' regions (0 when they overlap)."""
    if _inside(p[:1], q).any() or _inside(q[:1], p).any() or _edges_cross(p, q):
        return 0.0
    return min(_point_segment(p, q), _point_segment(q, p))


# --- layout -------------------------------------------------------------------------------


@dataclass(slots=True)
class _Item:
    shape: str
    color: str
    flat: np.ndarray  # outline on the sheet (rendering frame)
    image: np.ndarray  # outline in the picture (after the homography)
    centre: np.ndarray
    radius: float


def _warp(pts: np.ndarray, hom: np.ndarray) -> np.ndarray:
    h = np.column_stack([pts, np.ones(len(pts))]) @ hom.T
    return h[:, :2] / h[:, 2:]


def _keystone(rng: np.random.Generator, k: float, w: int, h: int) -> np.ndarray:
    """Homography sheet -> picture: one side of the sheet k narrower, a slight turn,
    and enlarged just enough that the sheet still fills the whole frame."""
    c = np.array([(w - 1) / 2, (h - 1) / 2])
    rect = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=np.float64) - 0.5
    quad = rect - c
    side = rng.choice(["top", "top", "top", "bottom", "left", "right"])
    pairs = {"top": (0, 1), "bottom": (3, 2), "left": (0, 3), "right": (1, 2)}[side]
    i, j = pairs
    mid = (quad[i] + quad[j]) / 2
    quad[[i, j]] = mid + (quad[[i, j]] - mid) * (1 - k)
    quad = _rotate(quad, math.radians(rng.uniform(-2.5, 2.5)))
    frame = rect - c

    def covers(f: float) -> bool:
        return bool(_inside(frame * 0.999, quad * f).all())

    lo, hi = 1.0, 2.0
    for _ in range(40):
        mid_f = (lo + hi) / 2
        lo, hi = (lo, mid_f) if covers(mid_f) else (mid_f, hi)
    quad = quad * hi * 1.004 + c
    return cv2.getPerspectiveTransform(rect.astype(np.float32), quad.astype(np.float32)).astype(
        np.float64
    )


class _Layout:
    """Non-overlapping placement, checked exactly on the outlines as pictured."""

    def __init__(self, w: int, h: int, scale: float, hom: np.ndarray) -> None:
        self.w, self.h, self.scale, self.hom = w, h, scale, hom
        self.items: list[_Item] = []

    def item(self, shape: str, color: str, flat: np.ndarray) -> _Item:
        image = _warp(flat, self.hom)
        centre = _centroid(image)
        radius = float(np.hypot(*(image - centre).T).max())
        return _Item(shape, color, flat, image, centre, radius)

    def fits(self, it: _Item, gap: float) -> bool:
        m = _MARGIN * self.scale
        lo, hi = it.image.min(0), it.image.max(0)
        if lo[0] < m or lo[1] < m or hi[0] > self.w - 1 - m or hi[1] > self.h - 1 - m:
            return False
        size = _extent(it.image) / self.scale
        if not _MIN_SIZE <= size <= _MAX_SIZE:
            return False
        for other in self.items:
            if np.hypot(*(it.centre - other.centre)) > it.radius + other.radius + gap + 1:
                continue
            if _gap(it.image, other.image) < gap:
                return False
        return True


def _random_size(rng: np.random.Generator) -> float:
    return float(rng.uniform(_MIN_SIZE + 2, _MAX_SIZE - 6))


def _seam_pair(
    rng: np.random.Generator, color: str, scale: float
) -> tuple[str, np.ndarray, str, np.ndarray] | None:
    """Two same-paint cut-outs laid 0.5-2 px apart, centred on 0 (no perspective)."""
    target = float(rng.uniform(*_SEAM_GAP))
    if rng.random() < 0.75:  # side by side along a straight cut
        sa, sb = rng.choice(_STRAIGHT), rng.choice(_STRAIGHT)
        ua, ub = _unit_outline(sa, rng), _unit_outline(sb, rng)
        size_a, size_b = _random_size(rng) * scale, _random_size(rng) * scale
        ang_a = rng.uniform(0, 2 * math.pi)
        va, vb = _rotate(ua * size_a, ang_a), ub * size_b

        def long_edge(v: np.ndarray) -> int:
            lens = np.hypot(*(np.roll(v, -1, axis=0) - v).T)
            ok = np.flatnonzero(lens >= 0.6 * lens.max())
            return int(rng.choice(ok))

        ea, eb = long_edge(va), long_edge(vb)
        pa, qa = va[ea], va[(ea + 1) % len(va)]
        pb, qb = vb[eb], vb[(eb + 1) % len(vb)]
        # Turn B so that its edge runs against A's (opposite direction, facing it).
        turn = math.atan2(*(pa - qa)[::-1]) - math.atan2(*(qb - pb)[::-1])
        vb = _rotate(vb, turn)
        pb, qb = vb[eb], vb[(eb + 1) % len(vb)]
        tangent = (qa - pa) / np.hypot(*(qa - pa))
        normal = np.array([tangent[1], -tangent[0]])
        if np.dot(normal, (pa + qa) / 2 - _centroid(va)) < 0:
            normal = -normal
        room = 0.5 * (np.hypot(*(qa - pa)) - np.hypot(*(qb - pb)))
        slide = rng.uniform(-abs(room), abs(room)) if abs(room) > 1 else 0.0
        vb = vb + ((pa + qa) / 2 - (pb + qb) / 2) + tangent * slide
        a = _wobble(_resample(va, 2.0 * scale), scale, rng)
        b = _wobble(_resample(vb, 2.0 * scale), scale, rng)
        direction, lo, hi = normal, -3.0 * scale, 9.0 * scale
    else:  # any two cut-outs, one nudged against the other until nearly touching
        sa, sb = rng.choice(SHAPES), rng.choice(SHAPES)
        a = _outline(_unit_outline(sa, rng), _random_size(rng) * scale, _turn(sa, rng), scale, rng)
        b = _outline(_unit_outline(sb, rng), _random_size(rng) * scale, _turn(sb, rng), scale, rng)
        direction = _rotate(np.array([1.0, 0.0]), rng.uniform(0, 2 * math.pi))
        far = float(np.hypot(*a.T).max() + np.hypot(*b.T).max()) + 2 * scale
        b = b + direction * far
        # March B in from afar until the seam is reached (the first contact, which
        # also holds for concave outlines), then refine within that step.
        step, hi = 2.0 * scale, 0.0
        while _gap(a, b + direction * (hi - step)) > target and hi > -far:
            hi -= step
        lo = hi - step
    # Bisect the offset along `direction` (the gap grows with it) to the target.
    if _gap(a, b + direction * lo) >= target or _gap(a, b + direction * hi) <= target:
        return None
    for _ in range(40):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if _gap(a, b + direction * mid) < target else (lo, mid)
    b = b + direction * hi
    g = _gap(a, b)
    if not _SEAM_GAP[0] - 0.05 <= g <= _SEAM_GAP[1] + 0.05 or _extent(np.vstack([a, b])) > 190:
        return None
    centre = _centroid(np.vstack([a, b]))
    return str(sa), a - centre, str(sb), b - centre


def _layout(
    rng: np.random.Generator, setup: _Setup, hom: np.ndarray, colors: list[str]
) -> list[_Item]:
    scale = setup.width / 640.0
    lay = _Layout(setup.width, setup.height, scale, hom)
    want = int(rng.integers(8, 31))
    gap = _GAP * scale
    area = np.array([setup.width, setup.height], dtype=np.float64)
    if setup.seams:
        pairs = int(rng.integers(3, 6))
        tries = 0
        while pairs and tries < 60:
            tries += 1
            color = str(rng.choice(colors))
            pair = _seam_pair(rng, color, scale)
            if pair is None:
                continue
            sa, a, sb, b = pair
            for _ in range(80):
                at = rng.uniform(0.1, 0.9, 2) * area
                ia, ib = lay.item(sa, color, a + at), lay.item(sb, color, b + at)
                if lay.fits(ia, gap) and lay.fits(ib, gap):
                    lay.items += [ia, ib]
                    pairs -= 1
                    break
        want = max(want, len(lay.items) + 2)
    failures = 0
    while len(lay.items) < want and failures < 400:
        shape = str(rng.choice(SHAPES))
        unit = _unit_outline(shape, rng)
        size = _random_size(rng) * scale * (0.97 ** (failures // 40))  # crowded: smaller
        outline = _outline(unit, size, _turn(shape, rng), scale, rng)
        placed = False
        for _ in range(40):
            # Sample where the cut-out lands in the picture, then find it on the sheet.
            at_image = rng.uniform(0.05, 0.95, 2) * area
            at = _warp(at_image[None], np.linalg.inv(hom))[0]
            it = lay.item(shape, str(rng.choice(colors)), outline + at)
            if lay.fits(it, gap):
                lay.items.append(it)
                placed = True
                break
        failures += 0 if placed else 1
    return lay.items


# --- rendering ---------------------------------------------------------------------------


def _smooth_noise(rng: np.random.Generator, w: int, h: int, cell: float) -> np.ndarray:
    """Zero-mean, unit-deviation noise varying over about `cell` pixels."""
    gw, gh = max(2, int(w / cell) + 3), max(2, int(h / cell) + 3)
    small = rng.standard_normal((gh, gw), dtype=np.float32)
    big = cv2.resize(small, (int(gw * cell), int(gh * cell)), interpolation=cv2.INTER_CUBIC)
    ox, oy = rng.integers(0, int(cell) + 1, 2)
    field = big[oy : oy + h, ox : ox + w]
    return (field - field.mean()) / max(float(field.std()), 1e-6)


def _paper_grain(
    rng: np.random.Generator, w: int, h: int, scale: float, strength: float
) -> np.ndarray:
    """Relative brightness of a sheet: mottling, fibres and fine tooth (mean about 1)."""
    mottle = 0.6 * _smooth_noise(rng, w, h, 90 * scale) + 0.4 * _smooth_noise(rng, w, h, 25 * scale)
    fibres = np.zeros((h, w), np.float32)
    count = int(1500 * (w * h) / (640 * 480) * (0.3 + strength))
    # Short, gently bent strokes, some lighter and some darker than the sheet.
    starts = rng.uniform(0, 1, (count, 1, 2)) * [w, h]
    t = np.linspace(0, 1, 5)[None, :]
    heading = rng.uniform(0, math.pi, (count, 1)) + rng.normal(0, 0.45, (count, 1)) * (t - 0.5)
    reach = rng.uniform(3, 14, (count, 1)) * scale * t
    pts = starts + np.stack([np.cos(heading) * reach, np.sin(heading) * reach], axis=-1)
    pts = np.round(pts * 16).astype(np.int32)
    light = rng.random(count) < 0.6
    cv2.polylines(fibres, list(pts[light]), False, 1.0, 1, cv2.LINE_AA, 4)
    cv2.polylines(fibres, list(pts[~light]), False, -1.0, 1, cv2.LINE_AA, 4)
    fibres = cv2.GaussianBlur(fibres, (0, 0), 0.45 * scale)
    tooth = cv2.GaussianBlur(rng.standard_normal((h, w), dtype=np.float32), (0, 0), 0.7 * scale)
    tooth /= max(float(tooth.std()), 1e-6)
    a_mottle = 0.005 + 0.03 * strength
    a_fibre = 0.004 + 0.11 * strength
    a_tooth = 0.003 + 0.006 * strength
    return 1.0 + a_mottle * mottle + a_fibre * fibres + a_tooth * tooth


def _coverage(poly: np.ndarray, w: int, h: int, ss: int) -> tuple[np.ndarray, int, int]:
    """Exact-ish area coverage of the outline per pixel (pixel centres at integers),
    by supersampling its bounding box; returns the patch and its top-left pixel."""
    x0 = max(0, math.floor(poly[:, 0].min()) - 1)
    y0 = max(0, math.floor(poly[:, 1].min()) - 1)
    x1 = min(w, math.ceil(poly[:, 0].max()) + 2)
    y1 = min(h, math.ceil(poly[:, 1].max()) + 2)
    pw, ph = x1 - x0, y1 - y0
    fine = np.zeros((ph * ss, pw * ss), np.uint8)
    pts = ((poly - [x0, y0]) + 0.5) * ss - 0.5
    cv2.fillPoly(fine, [np.round(pts * 256).astype(np.int32)], 1, cv2.LINE_8, 8)
    cover = fine.reshape(ph, ss, pw, ss).mean(axis=(1, 3), dtype=np.float32)
    return cover, x0, y0


def _render(
    rng: np.random.Generator,
    setup: _Setup,
    items: list[_Item],
    paints: dict[str, np.ndarray],
    paper: np.ndarray,
    hom: np.ndarray,
) -> np.ndarray:
    w, h = setup.width, setup.height
    scale = w / 640.0
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    grain = _paper_grain(rng, w, h, scale, setup.texture)

    # Light: one direction per picture; the sheet is a little brighter towards it.
    light = rng.uniform(0, 2 * math.pi)
    lx, ly = math.cos(light), math.sin(light)
    slope = rng.uniform(0.01, 0.035)
    illum = 1.0 + slope * (lx * (xx - w / 2) / w + ly * (yy - h / 2) / h) * 2

    color = np.zeros((h, w, 3), np.float32)
    cover = np.zeros((h, w), np.float32)
    ss = 8 if setup.seams else (4 if scale > 1.5 else 6)
    for it in items:
        patch, x0, y0 = _coverage(it.flat, w, h, ss)
        ph, pw = patch.shape
        # A cut-out is not perfectly flat: a faint tilt and its own paper grain.
        cx, cy = _centroid(it.flat)
        tilt = rng.normal(0, 0.01, 2) / max(it.radius, 1.0)
        gx = xx[y0 : y0 + ph, x0 : x0 + pw] - cx
        gy = yy[y0 : y0 + ph, x0 : x0 + pw] - cy
        shade = 1.0 + rng.normal(0, 0.006) + tilt[0] * gx + tilt[1] * gy
        own = grain[::-1, ::-1][y0 : y0 + ph, x0 : x0 + pw]  # another bit of paper
        tone = (shade * (1.0 + 0.6 * (own - 1.0)))[..., None] * paints[it.color].astype(np.float32)
        color[y0 : y0 + ph, x0 : x0 + pw] += patch[..., None] * tone
        cover[y0 : y0 + ph, x0 : x0 + pw] += patch
    cover = np.minimum(cover, 1.0)

    sheet = grain[..., None] * paper.astype(np.float32)
    if setup.shadow:
        # Cast away from the light, soft, and a darker copy of the paper's own hue;
        # a thin contact shadow hugs each cut-out where it lies on the sheet.
        off = rng.uniform(*setup.shadow_offset) * scale
        # 15-30% darker as seen (sRGB), i.e. a larger cut of light in linear terms.
        depth = 1.0 - (1.0 - rng.uniform(0.15, 0.3)) ** 2.2
        shift = np.float32([[1, 0, -lx * off], [0, 1, -ly * off]])
        cast = cv2.warpAffine(cover, shift, (w, h), flags=cv2.INTER_LINEAR)
        cast = cv2.GaussianBlur(cast, (0, 0), rng.uniform(1.5, 3.0) * scale)
        contact = cv2.GaussianBlur(cover, (0, 0), 0.9 * scale)
        dark = 1.0 - depth * cast - 0.06 * contact
        sheet *= np.clip(dark, 0.0, 1.0)[..., None]
    scene = (color + (1.0 - cover)[..., None] * sheet) * illum[..., None]

    if not np.allclose(hom, np.eye(3)):
        scene = cv2.warpPerspective(
            scene, hom, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT
        )

    # Lens: vignette (about the optical centre) and slight defocus, in linear light.
    r2 = ((xx - w / 2) ** 2 + (yy - h / 2) ** 2) / ((w / 2) ** 2 + (h / 2) ** 2)
    scene *= (1.0 - rng.uniform(*setup.vignette) * r2)[..., None]
    scene = cv2.GaussianBlur(scene, (0, 0), rng.uniform(0.55, 0.9) * scale)

    # Illuminant the camera's white balance did not fully remove.
    if setup.cast[1] > 0:
        strength = rng.uniform(*setup.cast)
        tungsten = rng.random() < 0.5
        # B, G, R gains: tungsten leaves it orange, shade (blue sky light) blue.
        full = np.array([0.4, 0.7, 1.0]) if tungsten else np.array([1.0, 0.8, 0.62])
        gains = 1.0 + strength * (full - 1.0)
        scene *= (gains / gains.max()).astype(np.float32)
    scene *= rng.uniform(0.96, 1.03)  # auto-exposure

    # Sensor: shot noise grows with the signal, read noise does not; demosaicking
    # and (on a phone) denoising make it a little blotchy.
    var = 3.1e-4 * np.clip(scene, 0, None) + 5.3e-6
    noise = rng.standard_normal(scene.shape, dtype=np.float32)
    blotch = 0.5 * scale if setup.jpeg else 0.45
    noise = cv2.GaussianBlur(noise, (0, 0), blotch)
    noise /= max(float(noise.std()), 1e-6)
    scene = scene + noise * np.sqrt(var) * setup.noise * rng.uniform(0.8, 1.2)
    out = _to_srgb(scene)
    if setup.jpeg:
        # Phone processing: a mild unsharp mask, then JPEG.
        soft = cv2.GaussianBlur(out, (0, 0), 1.0 * scale)
        out = out + rng.uniform(0.3, 0.6) * (out - soft)
    img = np.clip(np.round(out), 0, 255).astype(np.uint8)
    if setup.jpeg:
        quality = int(rng.integers(setup.jpeg[0], setup.jpeg[1] + 1))
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, quality])
        if not ok:
            raise RuntimeError("JPEG encoding failed")
        img = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return img


# --- the drawer ---------------------------------------------------------------------------


def _rng(condition: str, seed: int) -> np.random.Generator:
    return np.random.default_rng([zlib.crc32(condition.encode()), seed & (2**64 - 1)])


def draw(condition: str, seed: int) -> Picture:
    """A photo-like picture of paper cut-outs for `condition`, the same for each seed."""
    if condition not in _SETUPS:
        raise ValueError(f"unknown condition {condition!r}; one of {sorted(_SETUPS)}")
    setup = _SETUPS[condition]
    rng = _rng(condition, seed)
    paper_name = str(rng.choice(list(PAPERS)))
    paper = _bgr_linear(np.array(PAPERS[paper_name]) + rng.uniform(-3, 3, 3))
    names = list(PALETTE)
    colors = [
        str(c) for c in rng.choice(names, int(rng.integers(4, len(names) + 1)), replace=False)
    ]
    # One paint per name in a picture: a small batch-to-batch shift, shared by all.
    paints = {c: _bgr_linear(np.array(PALETTE[c]) + rng.uniform(-4, 4, 3)) for c in colors}
    hom = np.eye(3)
    if setup.keystone[1] > 0:
        hom = _keystone(rng, float(rng.uniform(*setup.keystone)), setup.width, setup.height)
    items = _layout(rng, setup, hom, colors)
    image = _render(rng, setup, items, paints, paper, hom)
    objects = tuple(
        Drawn(
            shape=it.shape,
            color=it.color,
            x=float(it.centre[0]),
            y=float(it.centre[1]),
            size=_extent(it.image),
            polygon=it.image.copy(),
        )
        for it in items
    )
    return Picture(image=image, objects=objects, condition=condition, seed=seed)


def _debug(pic: Picture) -> np.ndarray:
    """The picture with each truth outline, centroid and name drawn over it."""
    img = pic.image.copy()
    for o in pic.objects:
        pts = np.round(o.polygon * 16).astype(np.int32)
        cv2.polylines(img, [pts], True, (255, 0, 255), 1, cv2.LINE_AA, 4)
        cv2.drawMarker(img, (round(o.x), round(o.y)), (0, 255, 0), cv2.MARKER_CROSS, 6, 1)
        label = f"{o.shape[:4]} {o.color.split()[-1][:4]}"
        cv2.putText(
            img, label, (round(o.x) - 18, round(o.y) - 4), 0, 0.3, (0, 0, 0), 1, cv2.LINE_AA
        )
    return img


if __name__ == "__main__":
    out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/drawer4")
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in CONDITIONS:
        picture = draw(name, seed)
        cv2.imwrite(str(out_dir / f"{name}_{seed}.png"), picture.image)
        cv2.imwrite(str(out_dir / f"{name}_{seed}_truth.png"), _debug(picture))
        print(name, picture.image.shape, len(picture.objects), "objects")
