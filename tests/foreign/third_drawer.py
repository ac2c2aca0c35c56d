"""A third independent drawer of flat colored shapes, a held-out test of perception.

Written without looking at perception, the renderer or the other two drawers
(only their `Drawn` and `Picture`): its own geometry (hearts of two discs and
tangents, moons as a disc minus a disc, 7-point arrows), its own palette of 15
colors and 5 tints, and its own rasterisers, one per picture: 3x or 5x
supersampled fills averaged down, a 6x fill blurred and averaged, or point
sampling without anti-aliasing. The same ten conditions as the others.
`draw(condition, seed)` returns a `Picture`; `python tests/foreign/sweep.py
--drawer third` measures perception on it.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from foreign_drawer import Drawn, Picture
from matplotlib.path import Path as MPath

CONDITIONS = {
    "clean": "white paper, 8-20 objects of 25-70 px, gaps >= 6 px",
    "sizes": "sizes from 15 to 90 px in one picture",
    "jpeg": "as clean, then JPEG at quality 35-85",
    "paper": "grey or cream paper 200-250 with Gaussian noise sigma 2",
    "gradient": "lighting falling off by 12-30% across the picture (linear or radial)",
    "pale": "pale shapes, 20-40 levels from the paper in their most different channel",
    "noise": "Gaussian noise of sigma 3-9",
    "gaps": "neighbours 0-6 px apart; touching neighbours differ in colour",
    "proportions": "proportions of every class at the ends of what people accept",
    "large": "1920 x 1080 with 60 objects",
}

SHAPES = (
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

# own palette, RGB
PALETTE = {
    "red": (204, 34, 41),
    "orange": (243, 128, 18),
    "yellow": (246, 208, 30),
    "green": (38, 142, 62),
    "lime": (150, 205, 50),
    "teal": (0, 128, 128),
    "sky": (70, 170, 230),
    "blue": (30, 66, 190),
    "navy": (22, 28, 96),
    "purple": (118, 46, 150),
    "magenta": (214, 40, 150),
    "pink": (244, 120, 170),
    "brown": (118, 70, 34),
    "black": (28, 26, 26),
    "grey": (126, 128, 130),
    # pale tints
    "light blue": (168, 200, 244),
    "light pink": (248, 188, 210),
    "light green": (176, 226, 170),
    "lavender": (200, 180, 236),
    "peach": (252, 196, 150),
}
# hue directions for the pale condition
PALE_BASES = {
    "pale red": (220, 40, 40),
    "pale orange": (240, 140, 20),
    "pale yellow": (235, 215, 0),
    "pale green": (30, 170, 50),
    "pale teal": (0, 160, 160),
    "pale blue": (40, 80, 230),
    "pale purple": (140, 50, 200),
    "pale pink": (240, 60, 160),
    "pale grey": (90, 90, 90),
    "pale brown": (130, 80, 30),
}


def _lab(rgb: object) -> np.ndarray:
    a = np.asarray(rgb, np.float32).reshape(1, -1, 3) / 255.0
    return cv2.cvtColor(a, cv2.COLOR_RGB2Lab).reshape(-1, 3).astype(float)


def _de(a: object, b: object) -> float:
    return float(np.linalg.norm(_lab(a)[0] - _lab(b)[0]))


# ---------------------------------------------------------------- geometry
# every function returns an (n, 2) outline, roughly centred, arbitrary scale


def _arc(cx: float, cy: float, r: float, a0: float, a1: float, n: int) -> np.ndarray:
    t = np.linspace(a0, a1, n)
    return np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], 1)


def g_circle(rng: np.random.Generator, ext: bool) -> np.ndarray:
    return _arc(0, 0, 1, 0, 2 * math.pi, 160)[:-1]


def g_oval(rng: np.random.Generator, ext: bool) -> np.ndarray:
    a = (
        rng.choice([rng.uniform(1.3, 1.38), rng.uniform(2.3, 2.5)])
        if ext
        else rng.uniform(1.4, 2.2)
    )
    p = _arc(0, 0, 1, 0, 2 * math.pi, 160)[:-1]
    return p * [a, 1]


def g_square(rng: np.random.Generator, ext: bool) -> np.ndarray:
    return np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)


def g_rectangle(rng: np.random.Generator, ext: bool) -> np.ndarray:
    a = rng.choice([rng.uniform(1.3, 1.4), rng.uniform(2.7, 3.0)]) if ext else rng.uniform(1.5, 2.5)
    return np.array([[-a, -1], [a, -1], [a, 1], [-a, 1]], float)


def _angles_ok(p: np.ndarray, lo: float) -> bool:
    for i in range(3):
        u = p[i - 1] - p[i]
        v = p[(i + 1) % 3] - p[i]
        c = np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))
        if math.degrees(math.acos(np.clip(c, -1, 1))) < lo:
            return False
    return True


def g_triangle(rng: np.random.Generator, ext: bool) -> np.ndarray:
    while True:
        if ext:
            kind = rng.integers(3)
            if kind == 0:  # tall isosceles, apex ~ 30 deg
                apex = math.radians(rng.uniform(30, 34))
                h = 1 / math.tan(apex / 2)
                p = np.array([[-1, 0], [1, 0], [0, h]], float)
            elif kind == 1:  # obtuse, ~ 115 deg
                ob = math.radians(rng.uniform(110, 118))
                p = np.array([[0, 0], [1.6, 0], [math.cos(ob), math.sin(ob)]], float)
            else:  # right triangle with legs 1 : 2.3
                p = np.array([[0, 0], [2.3, 0], [0, 1]], float)
        else:
            p = rng.uniform(-1, 1, (3, 2))
        if _angles_ok(p, 26 if not ext else 24):
            return p


def g_trapezoid(rng: np.random.Generator, ext: bool) -> np.ndarray:
    if ext:
        top = rng.choice([rng.uniform(0.3, 0.36), rng.uniform(0.68, 0.72)])
        h = rng.choice([rng.uniform(0.3, 0.34), rng.uniform(0.75, 0.85)])
    else:
        top = rng.uniform(0.38, 0.66)
        h = rng.uniform(0.38, 0.7)
    # horizontal offset of the top edge: from right-angled to symmetric
    slack = (1 - top) / 2
    u = rng.random()
    off = (
        0.0
        if u < 0.5
        else (slack * rng.choice([-1, 1]) if u < 0.75 else rng.uniform(-0.4, 0.4) * slack)
    )
    return np.array([[-0.5, 0], [0.5, 0], [top / 2 + off, h], [-top / 2 + off, h]], float)


def g_parallelogram(rng: np.random.Generator, ext: bool) -> np.ndarray:
    if ext:
        ang = rng.choice([rng.uniform(22, 25), rng.uniform(46, 50)])
        w, h = rng.choice([(1.0, 0.4), (1.0, 0.7)])
    else:
        ang = rng.uniform(27, 48)
        w, h = 1.0, rng.uniform(0.4, 0.7)
    s = h * math.tan(math.radians(ang))
    return np.array([[0, 0], [w, 0], [w + s, h], [s, h]], float)


def _regular(n: int, rng: np.random.Generator, jitter: float) -> np.ndarray:
    t = 2 * math.pi * np.arange(n) / n
    r = 1 + rng.uniform(-jitter, jitter, n)
    return np.stack([r * np.cos(t), r * np.sin(t)], 1)


def g_pentagon(rng: np.random.Generator, ext: bool) -> np.ndarray:
    return _regular(5, rng, 0.03)


def g_hexagon(rng: np.random.Generator, ext: bool) -> np.ndarray:
    return _regular(6, rng, 0.03)


def g_octagon(rng: np.random.Generator, ext: bool) -> np.ndarray:
    return _regular(8, rng, 0.02)


def g_star(rng: np.random.Generator, ext: bool) -> np.ndarray:
    if ext:
        n = int(rng.choice([5, 8]))
        inner = {5: rng.choice([0.33, 0.55]), 8: rng.choice([0.45, 0.62])}[n]
    else:
        n = int(rng.integers(5, 9))
        inner = rng.uniform(0.38, 0.5) if n <= 6 else rng.uniform(0.45, 0.58)
    k = np.arange(2 * n)
    t = math.pi * k / n
    r = np.where(k % 2 == 0, 1.0, inner)
    return np.stack([r * np.cos(t), r * np.sin(t)], 1)


def g_cross(rng: np.random.Generator, ext: bool) -> np.ndarray:
    w = (
        rng.choice([rng.uniform(0.2, 0.22), rng.uniform(0.37, 0.4)])
        if ext
        else rng.uniform(0.24, 0.36)
    )
    a = w / 2  # half arm width, half span = 0.5
    b = 0.5
    return np.array(
        [
            [-a, -b],
            [a, -b],
            [a, -a],
            [b, -a],
            [b, a],
            [a, a],
            [a, b],
            [-a, b],
            [-a, a],
            [-b, a],
            [-b, -a],
            [-a, -a],
        ],
        float,
    )


def g_arrow(rng: np.random.Generator, ext: bool) -> np.ndarray:
    # along +x, total length 1
    if ext:
        shaft_w = rng.choice([0.13, 0.3])
        head_w = rng.choice([0.42, 0.65])
        head_l = rng.choice([0.25, 0.5])
    else:
        shaft_w = rng.uniform(0.16, 0.26)
        head_w = rng.uniform(0.45, 0.6)
        head_l = rng.uniform(0.3, 0.42)
    head_w = max(head_w, shaft_w * 1.9)
    x0, x1 = -0.5, 0.5 - head_l
    return np.array(
        [
            [x0, -shaft_w / 2],
            [x1, -shaft_w / 2],
            [x1, -head_w / 2],
            [0.5, 0],
            [x1, head_w / 2],
            [x1, shaft_w / 2],
            [x0, shaft_w / 2],
        ],
        float,
    )


def g_heart(rng: np.random.Generator, ext: bool) -> np.ndarray:
    # two overlapping lobes (discs) and tangents down to a point
    r = 1.0
    c = rng.uniform(0.6, 0.8) if not ext else rng.choice([0.55, 0.85])
    d = rng.uniform(1.9, 2.4) if not ext else rng.choice([1.7, 2.6])
    P = np.array([0.0, -d])
    C = np.array([c, 0.0])
    L = np.linalg.norm(C - P)
    phi = math.atan2(P[1] - C[1], P[0] - C[0])
    beta = math.acos(r / L)
    cands = [phi + beta, phi - beta]
    ta = max(cands, key=lambda a: C[0] + r * math.cos(a))  # outer tangent point
    cleft = math.atan2(math.sqrt(r * r - c * c), -c)
    while cleft < ta:
        cleft += 2 * math.pi
    right = _arc(c, 0, r, ta, cleft, 70)  # from tangent point over the top to the cleft
    left = right[::-1] * [-1, 1]  # mirrored: from cleft over the left lobe to its tangent
    return np.vstack([P[None], right, left[1:]])


def g_moon(rng: np.random.Generator, ext: bool) -> np.ndarray:
    if ext:
        r2, dd = rng.choice([(0.95, 0.5), (0.8, 0.55), (0.9, 0.35)])
    else:
        r2 = rng.uniform(0.8, 0.92)
        dd = rng.uniform(0.4, 0.55)
    # outer disc radius 1 at origin, cut disc radius r2 at (dd, 0)
    xi = (1 + dd * dd - r2 * r2) / (2 * dd)
    yi = math.sqrt(max(1 - xi * xi, 0))
    a_out = math.atan2(yi, xi)
    outer = _arc(0, 0, 1, a_out, 2 * math.pi - a_out, 120)
    a_in = math.atan2(yi, xi - dd)
    inner = _arc(dd, 0, r2, 2 * math.pi - a_in, a_in, 100)  # back along the cut, clockwise
    return np.vstack([outer, inner[1:-1]])


GEOM = {
    "arrow": g_arrow,
    "circle": g_circle,
    "cross": g_cross,
    "heart": g_heart,
    "hexagon": g_hexagon,
    "moon": g_moon,
    "octagon": g_octagon,
    "oval": g_oval,
    "parallelogram": g_parallelogram,
    "pentagon": g_pentagon,
    "rectangle": g_rectangle,
    "square": g_square,
    "star": g_star,
    "trapezoid": g_trapezoid,
    "triangle": g_triangle,
}


def _area_centroid(p: np.ndarray) -> tuple[float, float, float]:
    x, y = p[:, 0], p[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cr = x * y1 - x1 * y
    a = cr.sum() / 2
    cx = ((x + x1) * cr).sum() / (6 * a)
    cy = ((y + y1) * cr).sum() / (6 * a)
    return abs(a), cx, cy


def outline(shape: str, rng: np.random.Generator, ext: bool, size: float) -> np.ndarray:
    """Unit geometry -> random rotation/mirror, scaled to equal-area diameter `size`, centred."""
    p = GEOM[shape](rng, ext).astype(float)
    if rng.random() < 0.5:
        p = p * [-1, 1]
    th = rng.uniform(0, 2 * math.pi)
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    p = p @ R.T
    a, cx, cy = _area_centroid(p)
    p = (p - [cx, cy]) * (size / (2 * math.sqrt(a / math.pi)))
    return p


# ---------------------------------------------------------------- rasterising


def _hard_mask(poly: np.ndarray, h: int, w: int) -> np.ndarray:
    m = np.zeros((h, w), np.uint8)
    pts = np.round(poly * 16).astype(np.int32)
    cv2.fillPoly(m, [pts], 1, lineType=cv2.LINE_8, shift=4)
    return m.astype(bool)


def coverage(poly: np.ndarray, h: int, w: int, mode: str) -> np.ndarray:
    """Coverage in [0,1] of a polygon; pixel (i, j) is centred on (x=j, y=i)."""
    x0 = max(math.floor(poly[:, 0].min()) - 3, 0)
    y0 = max(math.floor(poly[:, 1].min()) - 3, 0)
    x1 = min(math.ceil(poly[:, 0].max()) + 4, w)
    y1 = min(math.ceil(poly[:, 1].max()) + 4, h)
    bw, bh = x1 - x0, y1 - y0
    out = np.zeros((h, w), np.float32)
    if mode == "point":  # no anti-aliasing, point sampled at pixel centres
        yy, xx = np.mgrid[y0:y1, x0:x1]
        inside = MPath(poly).contains_points(np.stack([xx.ravel(), yy.ravel()], 1))
        out[y0:y1, x0:x1] = inside.reshape(bh, bw)
        return out
    k = {"box3": 3, "box5": 5, "gauss": 6}[mode]
    sub = np.zeros((bh * k, bw * k), np.uint8)
    q = ((poly - [x0, y0] + 0.5) * k - 0.5) * 256
    cv2.fillPoly(sub, [np.round(q).astype(np.int32)], 255, lineType=cv2.LINE_8, shift=8)
    s = sub.astype(np.float32) / 255
    if mode == "gauss":
        s = cv2.GaussianBlur(s, (0, 0), 0.5 * k)
    out[y0:y1, x0:x1] = s.reshape(bh, k, bw, k).mean(axis=(1, 3))
    return out


# ---------------------------------------------------------------- layout


def _pick_colors(
    rng: np.random.Generator, paper: tuple[float, ...], n: int, min_paper_de: float = 22.0
) -> dict[str, tuple[int, int, int]]:
    names = [c for c in PALETTE if _de(PALETTE[c], paper) >= min_paper_de]
    rng.shuffle(names)
    chosen = []
    for c in names:
        if all(_de(PALETTE[c], PALETTE[o]) >= 14 for o in chosen):
            chosen.append(c)
        if len(chosen) == n:
            break
    return {c: PALETTE[c] for c in chosen}


def _pale_colors(
    rng: np.random.Generator, paper: tuple[float, ...], n: int
) -> dict[str, tuple[int, ...]]:
    names = list(PALE_BASES)
    rng.shuffle(names)
    chosen = {}
    paper = np.asarray(paper, float)
    for c in names:
        base = np.asarray(PALE_BASES[c], float)
        d = base - paper
        dist = rng.uniform(20, 40)
        col = tuple(int(v) for v in np.clip(np.round(paper + d / np.abs(d).max() * dist), 0, 255))
        if all(_de(col, o) >= 12 for o in chosen.values()) and _de(col, paper) >= 8:
            chosen[c] = col
        if len(chosen) == n:
            break
    return chosen


def draw(condition: str, seed: int) -> Picture:
    if condition not in CONDITIONS:
        raise ValueError(condition)
    rng = np.random.default_rng([hash_cond(condition), seed])
    W, H = (1920, 1080) if condition == "large" else (640, 480)
    # paper
    if condition == "paper":
        v = rng.uniform(200, 250)
        paper = (v, v, v) if rng.random() < 0.5 else (v, v * 0.965, v * 0.86)
    elif condition == "pale":
        v = rng.uniform(238, 255)
        paper = (v, v, v)
    else:
        v = rng.uniform(247, 255)
        paper = (v, v, v)
    paper = tuple(float(round(c)) for c in paper)

    n = 60 if condition == "large" else int(rng.integers(8, 21))
    ncol = int(rng.integers(3, 9))
    colors = (
        _pale_colors(rng, paper, ncol) if condition == "pale" else _pick_colors(rng, paper, ncol)
    )
    cnames = list(colors)
    shapes_here = list(rng.choice(SHAPES, size=int(rng.integers(5, 16)), replace=False))
    ext = condition == "proportions"
    gap_mode = condition == "gaps"

    occupied = np.zeros((H, W), bool)
    label = np.full((H, W), -1, np.int32)
    objs: list[tuple[str, str, np.ndarray]] = []
    margin = 4
    tries = 0
    while len(objs) < n and tries < n * 400:
        tries += 1
        if condition == "sizes":
            size = float(np.exp(rng.uniform(math.log(15), math.log(90))))
        else:
            size = rng.uniform(25, 70)
        shape = str(rng.choice(shapes_here))
        color = str(rng.choice(cnames))
        p0 = outline(shape, rng, ext, size)
        rx0, ry0 = p0.min(0)
        rx1, ry1 = p0.max(0)
        if gap_mode and objs and rng.random() < 0.85:
            # slide in towards a neighbour until the gap is small
            j = int(rng.integers(len(objs)))
            nb = objs[j][2]
            nc = nb.mean(0)
            th = rng.uniform(0, 2 * math.pi)
            dirv = np.array([math.cos(th), math.sin(th)])
            target = rng.uniform(0, 6)
            dist_map = cv2.distanceTransform((~occupied).astype(np.uint8), cv2.DIST_L2, 5)
            placed = None
            t = np.ptp(nb, 0).max() / 2 + np.ptp(p0, 0).max() / 2 + 8
            while t > 0:
                c = nc + dirv * t
                p = p0 + c
                if (
                    p[:, 0].min() < margin
                    or p[:, 1].min() < margin
                    or p[:, 0].max() > W - 1 - margin
                    or p[:, 1].max() > H - 1 - margin
                ):
                    break
                m = _hard_mask(p, H, W)
                if not m.any():
                    break
                if (m & occupied).any():
                    break
                mind = float(dist_map[m].min())
                placed = (p, m, mind)
                if mind <= target + 1:
                    break
                t -= 0.7
            if placed is None:
                continue
            p, m, mind = placed
            if mind > 7.5:
                continue
        else:
            cx = rng.uniform(margin - rx0, W - 1 - margin - rx1)
            cy = rng.uniform(margin - ry0, H - 1 - margin - ry1)
            p = p0 + np.array([cx, cy])
            m = _hard_mask(p, H, W)
            need = 1 if gap_mode else 8
            if objs:
                grown = cv2.dilate(
                    occupied.astype(np.uint8),
                    cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * need + 1, 2 * need + 1)),
                ).astype(bool)
                if (m & grown).any():
                    continue
        if gap_mode:
            near = cv2.dilate(m.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
            touching = {int(v) for v in np.unique(label[near]) if v >= 0}
            bad = {objs[t][1] for t in touching}
            if color in bad:
                ok = [c for c in cnames if c not in bad]
                if not ok:
                    continue
                color = str(rng.choice(ok))
        occupied |= m
        label[m] = len(objs)
        objs.append((shape, color, p))

    # render
    img = np.empty((H, W, 3), np.float32)
    img[:] = paper  # RGB
    mode = str(rng.choice(["box3", "box5", "gauss", "point"], p=[0.3, 0.3, 0.25, 0.15]))
    drawn = []
    for shape, color, p in objs:
        cov = coverage(p, H, W, mode)[..., None]
        img = img * (1 - cov) + np.asarray(colors[color], np.float32) * cov
        a, cx, cy = _area_centroid(p)
        drawn.append(
            Drawn(shape, color, float(cx), float(cy), float(2 * math.sqrt(a / math.pi)), p.copy())
        )

    if condition == "gradient":
        f = rng.uniform(0.12, 0.30)
        yy, xx = np.mgrid[0:H, 0:W].astype(np.float32)
        if rng.random() < 0.5:
            th = rng.uniform(0, 2 * math.pi)
            s = xx * math.cos(th) + yy * math.sin(th)
            s = (s - s.min()) / (s.max() - s.min())
        else:
            cx, cy = rng.uniform(0, W), rng.uniform(0, H)
            s = np.hypot(xx - cx, yy - cy)
            s = s / s.max()
        img = img * (1 - f * s)[..., None]
    if condition == "paper":
        img = img + rng.normal(0, 2, img.shape)
    if condition == "noise":
        img = img + rng.normal(0, rng.uniform(3, 9), img.shape)
    img = np.clip(np.round(img), 0, 255).astype(np.uint8)
    bgr = np.ascontiguousarray(img[..., ::-1])
    if condition == "jpeg":
        q = int(rng.integers(35, 86))
        ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, q])
        bgr = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return Picture(bgr, tuple(drawn), condition, seed)


def hash_cond(condition: str) -> int:
    return sum((i + 1) * ord(ch) for i, ch in enumerate(condition)) * 7919
