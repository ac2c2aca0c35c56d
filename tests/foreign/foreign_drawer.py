"""An independent drawer of flat-shape pictures, for testing perception on pictures it did not make.

Nothing here comes from `curiobot.scenes.render` or `curiobot.scenes.shapes`: the
15 shape classes are built from their own geometry, with proportions drawn from
ranges a person would still call by the class name (any rectangle, any star
from fat to thin), and rasterised by one of several anti-aliasing methods that
differ from the project's renderer (Pillow supersampling at 2x to 6x with box,
bilinear or Lanczos reduction; OpenCV's LINE_AA rasteriser; no anti-aliasing at
all), with sRGB or linear-light blending. Colours come from a palette of its
own, jittered per picture.

`draw(condition, seed)` gives a `Picture` (BGR image plus the truth). The
conditions are those perception must handle (see CONDITIONS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from PIL import Image, ImageDraw

SHAPE_NAMES: tuple[str, ...] = (
    "arrow", "circle", "cross", "heart", "hexagon", "moon", "octagon", "oval",
    "parallelogram", "pentagon", "rectangle", "square", "star", "trapezoid", "triangle",
)  # fmt: skip

#: The drawer's own palette (sRGB), unrelated to the project's colours.json.
PALETTE: dict[str, tuple[int, int, int]] = {
    "crimson": (220, 20, 60),
    "royal": (65, 105, 225),
    "forest": (34, 139, 34),
    "gold": (255, 205, 0),
    "tangerine": (255, 140, 0),
    "plum": (128, 20, 128),
    "rose": (255, 105, 180),
    "umber": (139, 69, 19),
    "teal": (0, 128, 128),
    "ink": (25, 25, 35),
    "slate": (112, 128, 144),
    "navy": (10, 20, 120),
}

#: Every condition of the foreign set, with what it varies.
CONDITIONS: dict[str, str] = {
    "clean": "white paper, sizes 25-70 px, any anti-aliasing",
    "sizes": "sizes from 15 to 90 px in one picture",
    "jpeg": "JPEG at quality 35-85",
    "paper": "grey or cream paper, 200-250, noise sigma 2",
    "gradient": "lighting falling off by up to 30% across the picture",
    "pale": "pale shapes, contrast 20-40 levels to the paper",
    "noise": "Gaussian noise of sigma 3-9",
    "gaps": "neighbours 0-6 px apart; touching ones differ in colour",
    "proportions": "proportions varying widely within every class",
    "large": "1920 x 1080 with 60 objects",
}


@dataclass(frozen=True, slots=True)
class Drawn:
    """One object as drawn: its class, colour name, area centroid, size and outline."""

    shape: str
    color: str
    x: float
    y: float
    size: float
    polygon: np.ndarray


@dataclass(frozen=True, slots=True)
class Picture:
    """A drawn picture (BGR uint8) and what is in it."""

    image: np.ndarray
    objects: tuple[Drawn, ...]
    condition: str
    seed: int


# --- geometry: unit outlines, longest extent about 1 ------------------------


def _arc(cx: float, cy: float, r: float, t0: float, t1: float, n: int) -> np.ndarray:
    t = np.linspace(t0, t1, n)
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


def _ellipse(ax: float, ay: float, n: int) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([ax * np.cos(t), ay * np.sin(t)])


def _u(rng: np.random.Generator, typical: float, lo: float, hi: float, spread: float) -> float:
    """A proportion: near `typical` when spread is small, anywhere in [lo, hi] at spread 1."""
    a = typical + (lo - typical) * spread
    b = typical + (hi - typical) * spread
    return float(rng.uniform(min(a, b), max(a, b)))


def _geometry(shape: str, rng: np.random.Generator, spread: float, n_round: int) -> np.ndarray:
    """Unit outline of a class with proportions drawn from rng (math axes, y up)."""
    s = 0.12 + 0.88 * spread  # even "typical" pictures vary a little
    if shape == "circle":
        return _ellipse(0.5, 0.5, n_round)
    if shape == "oval":
        return _ellipse(0.5, 0.5 * _u(rng, 0.6, 0.4, 0.72, s), n_round)
    if shape == "square":
        return np.array([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])
    if shape == "rectangle":
        h = 0.5 * _u(rng, 0.55, 0.3, 0.72, s)
        return np.array([(-0.5, -h), (0.5, -h), (0.5, h), (-0.5, h)])
    if shape == "parallelogram":
        h = _u(rng, 0.45, 0.3, 0.7, s)
        shear = _u(rng, 0.3, 0.18, 0.45, s)  # top edge offset, as a fraction of the width
        w = 1.0 - shear
        return np.array([(-0.5, -h / 2), (-0.5 + w, -h / 2), (0.5, h / 2), (-0.5 + shear, h / 2)])
    if shape == "trapezoid":
        top = _u(rng, 0.55, 0.35, 0.72, s)
        h = _u(rng, 0.5, 0.35, 0.75, s)
        off = _u(rng, 0.0, -0.12, 0.12, s)
        return np.array(
            [(-0.5, -h / 2), (0.5, -h / 2), (off + top / 2, h / 2), (off - top / 2, h / 2)]
        )
    if shape == "triangle":
        h = _u(rng, 0.87, 0.6, 1.0, s)
        apex = _u(rng, 0.0, -0.2, 0.2, s)
        k = 1.0 / max(1.0, h)
        return np.array([(-0.5, -h / 2), (0.5, -h / 2), (apex, h / 2)]) * k
    if shape in ("pentagon", "hexagon", "octagon"):
        n = {"pentagon": 5, "hexagon": 6, "octagon": 8}[shape]
        t = np.pi / 2 + 2 * np.pi * np.arange(n) / n
        squash = _u(rng, 1.0, 0.82, 1.0, s)
        return np.column_stack([0.5 * np.cos(t), 0.5 * squash * np.sin(t)])
    if shape == "star":
        inner = _u(rng, 0.5, 0.36, 0.6, s)
        t = np.pi / 2 + np.pi * np.arange(10) / 5
        r = np.where(np.arange(10) % 2 == 0, 0.5, 0.5 * inner)
        return np.column_stack([r * np.cos(t), r * np.sin(t)])
    if shape == "cross":
        a = 0.5 * _u(rng, 0.38, 0.26, 0.5, s)  # half the arm width
        b = 0.5
        return np.array(
            [(a, -b), (a, -a), (b, -a), (b, a), (a, a), (a, b),
             (-a, b), (-a, a), (-b, a), (-b, -a), (-a, -a), (-a, -b)]
        )  # fmt: skip
    if shape == "arrow":
        head_len = _u(rng, 0.38, 0.28, 0.5, s)
        head_w = _u(rng, 0.55, 0.42, 0.75, s)
        shaft_w = head_w * _u(rng, 0.42, 0.3, 0.6, s)
        x0, xh, x1 = -0.5, 0.5 - head_len, 0.5
        hw, sw = head_w / 2, shaft_w / 2
        return np.array([(x0, -sw), (xh, -sw), (xh, -hw), (x1, 0), (xh, hw), (xh, sw), (x0, sw)])
    if shape == "heart":
        return _heart(_u(rng, 0.62, 0.5, 0.75, s), _u(rng, 2.0, 1.7, 2.4, s), n_round)
    if shape == "moon":
        return _moon(_u(rng, 0.8, 0.7, 0.88, s), _u(rng, 0.42, 0.3, 0.55, s), n_round)
    raise ValueError(shape)


def _heart(c: float, depth: float, n_round: int) -> np.ndarray:
    """Two overlapping discs of radius 1 at (+-c, 0), joined by tangents to a point (0, -depth)."""
    px, py = 0.0, -depth
    phi = math.atan2(py, px - c)  # from the right disc's centre towards the point
    off = math.acos(1.0 / math.hypot(px - c, py))
    t_tan = phi + off  # the tangent point on the outer (right) side
    t_top = math.acos(-c)  # where the discs cross on the axis: the notch
    k = max(12, n_round // 2)
    right = _arc(c, 0.0, 1.0, t_tan, t_top, k)
    left = _arc(-c, 0.0, 1.0, math.pi - t_top, math.pi - t_tan, k)[1:]
    return np.vstack([[(px, py)], right, left])


def _moon(ri: float, d: float, n_round: int) -> np.ndarray:
    """The unit disc less a disc of radius ri whose centre is d to the right: a crescent."""
    xi = (1 - ri * ri + d * d) / (2 * d)
    yi = math.sqrt(max(1 - xi * xi, 1e-9))
    to = math.atan2(yi, xi)
    ti = math.atan2(yi, xi - d)
    outer = _arc(0.0, 0.0, 1.0, to, 2 * np.pi - to, n_round)
    inner = _arc(d, 0.0, ri, 2 * np.pi - ti, ti, n_round)[1:-1]
    return np.vstack([outer, inner])


def area_centroid(poly: np.ndarray) -> tuple[float, float, float]:
    """Area and area centroid of a simple polygon (shoelace)."""
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    a = cr.sum() / 2
    return (
        float(abs(a)),
        float(((x + xn) * cr).sum() / (6 * a)),
        float(((y + yn) * cr).sum() / (6 * a)),
    )


def outline(
    shape: str,
    size: float,
    angle: float,
    cx: float,
    cy: float,
    rng: np.random.Generator,
    spread: float,
) -> np.ndarray:
    """Pixel outline (y down) of a class whose longest extent is `size`, turned by `angle`."""
    n_round = int(max(48, 2.5 * size))
    unit = _geometry(shape, rng, spread, n_round)
    ext = max(np.ptp(unit[:, 0]), np.ptp(unit[:, 1]))
    unit = unit / ext
    _, ux, uy = area_centroid(unit)
    unit = unit - (ux, uy)
    if rng.random() < 0.5 and shape not in ("circle",):
        unit = unit * (-1, 1)  # mirror image: a person names it the same
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    p = unit @ rot.T * size
    return np.column_stack([cx + p[:, 0], cy - p[:, 1]])


# --- rasterising: coverage masks by several methods ---------------------------

AA_METHODS: tuple[str, ...] = ("pil2", "pil3", "pil4", "pil6", "pil4-lanczos", "pil3-bilinear",
                               "cv-aa", "hard")  # fmt: skip


def coverage(poly: np.ndarray, method: str) -> tuple[int, int, np.ndarray]:
    """(x0, y0, alpha): the fraction of each pixel the polygon covers, over its box."""
    x0 = math.floor(poly[:, 0].min()) - 2
    y0 = math.floor(poly[:, 1].min()) - 2
    w = math.ceil(poly[:, 0].max()) + 3 - x0
    h = math.ceil(poly[:, 1].max()) + 3 - y0
    local = poly - (x0, y0)
    if method == "cv-aa":
        mask = np.zeros((h, w), np.uint8)
        pts = np.round(local * 256).astype(np.int32).reshape(-1, 1, 2)
        cv2.fillPoly(mask, [pts], 255, cv2.LINE_AA, 8)
        return x0, y0, mask.astype(np.float32) / 255.0
    if method == "hard":
        img = Image.new("L", (w, h), 0)
        # Pillow's pixel (i, j) covers [i, i+1): its centre is at i + 1/2.
        ImageDraw.Draw(img).polygon([(float(a) + 0.5, float(b) + 0.5) for a, b in local], fill=255)
        return x0, y0, np.asarray(img, np.float32) / 255.0
    k = int(method[3])
    img = Image.new("L", (w * k, h * k), 0)
    ImageDraw.Draw(img).polygon(
        [(float(a + 0.5) * k, float(b + 0.5) * k) for a, b in local], fill=255
    )
    if method.endswith("lanczos"):
        small = img.resize((w, h), Image.Resampling.LANCZOS)
    elif method.endswith("bilinear"):
        small = img.resize((w, h), Image.Resampling.BILINEAR, reducing_gap=None)
    else:
        small = img.reduce(k)
    return x0, y0, np.asarray(small, np.float32) / 255.0


def _to_linear(v: np.ndarray) -> np.ndarray:
    v = v / 255.0
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def _to_srgb(v: np.ndarray) -> np.ndarray:
    v = np.clip(v, 0.0, 1.0)
    return 255.0 * np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1 / 2.4) - 0.055)


def paint(
    canvas: np.ndarray, poly: np.ndarray, rgb: tuple[float, float, float], method: str, linear: bool
) -> None:
    """Blend one polygon into a float RGB canvas (0..255) in place."""
    x0, y0, a = coverage(poly, method)
    h, w = canvas.shape[:2]
    cx0, cy0 = max(x0, 0), max(y0, 0)
    cx1, cy1 = min(x0 + a.shape[1], w), min(y0 + a.shape[0], h)
    if cx0 >= cx1 or cy0 >= cy1:
        return
    al = a[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0, None]
    roi = canvas[cy0:cy1, cx0:cx1]
    col = np.array(rgb, np.float64)
    if linear:
        mixed = _to_linear(roi) * (1 - al) + _to_linear(col) * al
        canvas[cy0:cy1, cx0:cx1] = _to_srgb(mixed)
    else:
        canvas[cy0:cy1, cx0:cx1] = roi * (1 - al) + col * al


# --- colours ---------------------------------------------------------------------


def _lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB (D65) of sRGB rows, written out here rather than taken from the project."""
    lin = _to_linear(np.asarray(rgb, np.float64))
    m = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    xyz = lin @ m.T / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > 0.008856, np.cbrt(xyz), 7.787 * xyz + 16 / 116)
    return np.column_stack(
        [116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])]
    )


#: The least CIELAB distance between two colours of one picture: clearly different to a person.
MIN_COLOR_DISTANCE = 20.0


def _palette(
    rng: np.random.Generator, k: int, paper: np.ndarray, pale: bool
) -> dict[str, np.ndarray]:
    """k jittered colours, pairwise at least MIN_COLOR_DISTANCE apart and far from the paper."""
    names = list(PALETTE)
    for attempt in range(1500):
        if attempt and attempt % 300 == 0 and k > 2:
            k -= 1  # too many colors for this paper and contrast: fewer, still distinct
        chosen = [names[i] for i in rng.choice(len(names), size=k, replace=False)]
        cols = []
        for n in chosen:
            c = np.array(PALETTE[n], np.float64) + rng.uniform(-12, 12, 3)
            c = np.clip(c, 0, 255)
            if pale:
                # Move towards the paper until the strongest channel contrast is 20-40 levels.
                target = rng.uniform(20, 40)
                c = paper + (c - paper) * target / np.abs(c - paper).max()
            cols.append(c)
        arr = np.array(cols)
        lab = _lab(np.vstack([arr, paper[None]]))
        d = np.linalg.norm(lab[:, None] - lab[None], axis=2)
        need = MIN_COLOR_DISTANCE * (0.6 if pale else 1.0)  # pale hues sit closer together
        if (d[np.triu_indices(k, 1)] >= need).all() and (pale or (d[-1, :-1] >= 30).all()):
            return dict(zip(chosen, arr, strict=True))
    raise RuntimeError("no palette found")


# --- layout -----------------------------------------------------------------------


def _close(a: np.ndarray, b: np.ndarray, within: float) -> bool:
    """Whether two outlines come within `within` px (circumcircles first, for speed)."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    ra = float(np.hypot(*(a - ca).T).max())
    rb = float(np.hypot(*(b - cb).T).max())
    if np.hypot(*(ca - cb)) > ra + rb + within:
        return False
    return polygon_distance(a, b) < within


def polygon_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between two polygons' outlines; when they overlap, minus how deep.

    The depth is the farthest any vertex of one lies inside the other: where
    outlines cross, the nearest vertex can be a hundredth of a pixel from the
    other's edge while the overlap is pixels deep.
    """

    def seg_dist(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
        q0, q1 = poly, np.roll(poly, -1, axis=0)
        e = q1 - q0
        rel = p[:, None, :] - q0[None]
        t = np.clip((rel * e).sum(-1) / np.maximum((e * e).sum(-1), 1e-12), 0, 1)
        return np.sqrt(((rel - t[..., None] * e) ** 2).sum(-1)).min(axis=1)

    def depth(a: np.ndarray, b: np.ndarray) -> float | None:
        """How deep a vertex of one lies inside the other, or None if none does."""
        da, db = seg_dist(a, b), seg_dist(b, a)
        pa = a.astype(np.float32).reshape(-1, 1, 2)
        pb = b.astype(np.float32).reshape(-1, 1, 2)
        in_b = np.array([cv2.pointPolygonTest(pb, (float(x), float(y)), False) > 0 for x, y in a])
        in_a = np.array([cv2.pointPolygonTest(pa, (float(x), float(y)), False) > 0 for x, y in b])
        if in_b.any() or in_a.any():
            return float(max(da[in_b].max(initial=0.0), db[in_a].max(initial=0.0)))
        return None

    inside = depth(a, b)
    if inside is not None:
        return -inside
    if _edges_cross(a, b):
        # Outlines that cross with no vertex inside the other (a triangle's
        # edge across a rectangle): the depth is found among points along the edges.
        return -max(depth(_densify(a), _densify(b)) or 0.0, 0.05)
    return float(min(seg_dist(a, b).min(), seg_dist(b, a).min()))


def _edges_cross(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether an edge of one closed polygon crosses an edge of the other."""
    r, s = np.roll(a, -1, axis=0) - a, np.roll(b, -1, axis=0) - b
    qp = b[None] - a[:, None]

    def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    rxs = cross(r[:, None], s[None])
    ok = np.abs(rxs) > 1e-12
    safe = np.where(ok, rxs, 1.0)
    t, u = cross(qp, s[None]) / safe, cross(qp, r[:, None]) / safe
    return bool((ok & (t > 0) & (t < 1) & (u > 0) & (u < 1)).any())


def _densify(poly: np.ndarray, step: float = 0.5) -> np.ndarray:
    """The outline with points at most `step` px apart along every edge."""
    out = []
    for p, q in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        n = max(1, math.ceil(float(np.hypot(*(q - p))) / step))
        out.append(p + (q - p) * (np.arange(n)[:, None] / n))
    return np.concatenate(out)


@dataclass(frozen=True, slots=True)
class _Spec:
    width: int
    height: int
    count: tuple[int, int]
    sizes: tuple[float, float]
    spread: float
    gap: float


def _spec(condition: str) -> _Spec:
    if condition == "large":
        return _Spec(1920, 1080, (60, 60), (30.0, 80.0), 0.4, 5.0)
    if condition == "sizes":
        return _Spec(640, 480, (10, 18), (15.0, 90.0), 0.4, 5.0)
    if condition == "proportions":
        return _Spec(640, 480, (12, 20), (30.0, 70.0), 1.0, 5.0)
    if condition == "gaps":
        return _Spec(640, 480, (12, 18), (28.0, 60.0), 0.4, 6.0)
    return _Spec(640, 480, (10, 20), (25.0, 70.0), 0.4, 5.0)


def _place(
    rng: np.random.Generator, spec: _Spec, condition: str
) -> list[tuple[str, float, np.ndarray]]:
    """(shape, size, outline) of every object: apart by the gap, inside the picture."""
    n = int(rng.integers(spec.count[0], spec.count[1] + 1))
    placed: list[tuple[str, float, np.ndarray]] = []
    margin = 4.0
    attempts = 0
    while len(placed) < n and attempts < 4000:
        attempts += 1
        shape = SHAPE_NAMES[int(rng.integers(len(SHAPE_NAMES)))]
        lo, hi = spec.sizes
        size = float(np.exp(rng.uniform(np.log(lo), np.log(hi))))
        angle = float(rng.uniform(0, 2 * np.pi))
        touching = condition == "gaps" and placed and rng.random() < 0.6
        if touching:
            gap = float(rng.choice([0.0, 0.0, 0.6, 1.0, 1.6, 2.5, 4.0, 6.0]))
            poly = _next_to(
                rng, placed[int(rng.integers(len(placed)))][2], shape, size, angle, gap, spec.spread
            )
            if poly is None:
                continue
        else:
            gap = spec.gap
            cx = rng.uniform(margin + size, spec.width - margin - size)
            cy = rng.uniform(margin + size, spec.height - margin - size)
            poly = outline(shape, size, angle, cx, cy, rng, spec.spread)
        if (
            poly[:, 0].min() < margin
            or poly[:, 1].min() < margin
            or poly[:, 0].max() > spec.width - margin
            or poly[:, 1].max() > spec.height - margin
        ):
            continue
        ok = True
        centre, radius = poly.mean(axis=0), float(np.hypot(*(poly - poly.mean(axis=0)).T).max())
        for _, _, other in placed:
            oc = other.mean(axis=0)
            orad = float(np.hypot(*(other - oc).T).max())
            if np.hypot(*(centre - oc)) > radius + orad + spec.gap + 1:
                continue  # circumcircles far apart
            d = polygon_distance(poly, other)
            if d < gap - 0.05 or d < -0.01:
                ok = False
                break
            if touching and d < spec.gap - 0.05 and d > gap + 0.3:
                ok = False  # only the chosen neighbour may be that close
                break
        if ok:
            placed.append((shape, size, poly))
    return placed


def _next_to(
    rng: np.random.Generator,
    other: np.ndarray,
    shape: str,
    size: float,
    angle: float,
    gap: float,
    spread: float,
) -> np.ndarray | None:
    """An outline `gap` px from `other` (0: touching), found by bisection along a direction."""
    d = rng.uniform(0, 2 * np.pi)
    u = np.array([math.cos(d), math.sin(d)])
    centre = other.mean(axis=0)
    state = rng.bit_generator.state

    def at(t: float) -> np.ndarray:
        rng.bit_generator.state = state  # the same proportions at every trial distance
        c = centre + t * u
        return outline(shape, size, angle, float(c[0]), float(c[1]), rng, spread)

    lo, hi = 0.0, 3.0 * (size + np.ptp(other, axis=0).max())
    if polygon_distance(at(hi), other) < gap:
        return None
    for _ in range(40):
        mid = (lo + hi) / 2
        if polygon_distance(at(mid), other) < gap:
            lo = mid
        else:
            hi = mid
    return at(hi)


# --- pictures ------------------------------------------------------------------------


def draw(condition: str, seed: int) -> Picture:
    """One picture of a condition; the same (condition, seed) always gives the same picture."""
    if condition not in CONDITIONS:
        raise ValueError(condition)
    # Seeded by the condition's name and the seed (str hashes vary between runs).
    rng = np.random.default_rng([sum(map(ord, condition)), seed])
    spec = _spec(condition)
    paper = np.array([255.0, 255.0, 255.0])
    paper_noise = 0.0
    if condition == "paper":
        v = rng.uniform(200, 250)
        paper = (
            np.array([v, v, v])
            if rng.random() < 0.5
            else np.array([v, v - rng.uniform(4, 10), v - rng.uniform(14, 30)])
        )
        paper_noise = 2.0
    method = AA_METHODS[int(rng.integers(len(AA_METHODS)))]
    linear = bool(rng.random() < 0.4)
    placed = _place(rng, spec, condition)
    k = int(rng.integers(3, 5)) if condition == "pale" else int(rng.integers(4, 9))
    colors = _palette(rng, k, paper, condition == "pale")
    names = list(colors)
    canvas = np.empty((spec.height, spec.width, 3), np.float64)
    canvas[:] = paper
    objects = []
    # Touching neighbours differ in colour: the drawer gives each object a colour
    # unlike every object within 1 px of it.
    assigned: list[str] = []
    for i, (shape, size, poly) in enumerate(placed):
        near = {assigned[j] for j in range(i) if _close(poly, placed[j][2], 0.3)}
        choices = [n for n in names if n not in near] or names
        name = choices[int(rng.integers(len(choices)))]
        assigned.append(name)
        paint(canvas, poly, tuple(colors[name]), method, linear)
        _, cx, cy = area_centroid(poly)
        objects.append(Drawn(shape, name, cx, cy, size, poly))
    if paper_noise:
        canvas += rng.normal(0, paper_noise, canvas.shape)
    if condition == "gradient":
        yy, xx = np.mgrid[0 : spec.height, 0 : spec.width].astype(np.float64)
        depth = rng.uniform(0.1, 0.3)
        if rng.random() < 0.5:
            t = rng.uniform(0, 2 * np.pi)
            ramp = xx * math.cos(t) + yy * math.sin(t)
            ramp = (ramp - ramp.min()) / np.ptp(ramp)
        else:
            cx, cy = rng.uniform(0, spec.width), rng.uniform(0, spec.height)
            r = np.hypot(xx - cx, yy - cy)
            ramp = r / r.max()
        canvas *= (1 - depth * ramp)[..., None]
    if condition == "noise":
        canvas += rng.normal(0, rng.uniform(3, 9), canvas.shape)
    image = np.clip(np.rint(canvas), 0, 255).astype(np.uint8)[:, :, ::-1].copy()  # to BGR
    if condition == "jpeg":
        q = int(rng.integers(35, 86))
        _, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, q])
        image = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return Picture(image, tuple(objects), condition, seed)
