"""Seeded scene generation and the layout rules every truth scene obeys.

`generate(m, rng)` draws from the caller's generator, in this order, the m
shapes, the m colors, the m scales and the m rotations, then places the objects
one by one uniformly at random where each circumcircle keeps PLACEMENT_GAP
pixels from the others and from the canvas border. The same seed therefore
always gives the same scene, and batch mode's "scene seed S" is
`scene_for_seed(m, S)`.

The generator also keeps the geometry *unambiguous*: no centroid within
REGION_MARGIN of a grid line, no neighbor pair within ANGLE_MARGIN of a
67.5-degree cone edge, no Delaunay edge within EDGE_MARGIN of the twice-median
cut, and no nearly co-circular four points whose Delaunay diagonal could flip.
Perceived centroids are within about 0.1 px of the truth, so with these
margins the robot (perceived centroids) and the simulated human (truth
centroids) always compute the same regions and relations. Offending objects are
re-placed, with the same generator, until the scene is clean.
"""

from __future__ import annotations

import math

import numpy as np

from curiobot.scenes.model import (
    MAX_CANVAS_PIXELS,
    MAX_CANVAS_SIDE,
    Scene,
    SceneError,
    SceneObject,
)
from curiobot.scenes.palette import palette as palette_colors
from curiobot.scenes.relations import CONE_DEGREES, NEIGHBOR_EDGE_FACTOR, delaunay_edges
from curiobot.scenes.shapes import SHAPES, outline

#: The most objects one scene may have; canvas_for(MAX_OBJECTS) is about 3700 x 2770.
MAX_OBJECTS = 1000
#: Scenes of up to this many objects use the default 640 x 480 canvas.
BASE_OBJECTS = 30
BASE_CANVAS = (640, 480)

#: Largest circumradius (px); smaller ones come from the space each object has.
SCALE_MAX = 36.0
#: The top of the scale range is this fraction of sqrt(canvas area per object)...
SCALE_DENSITY = 0.3
#: ...and the bottom of the range is this fraction of the top.
SCALE_SPREAD = 0.6
#: Below this top scale, shapes are too small to tell apart (octagon from circle).
SCALE_FLOOR = 15.0

#: Free pixels between circumcircles, and between a circumcircle and the border.
PLACEMENT_GAP = 6.0
#: check_layout's hard rules: polygons at least this far apart (3 px > 2*sqrt(2),
#: so anti-aliased edge pixels of two shapes are never 8-adjacent) and this far
#: inside the image.
MIN_GAP = 3.0
BORDER = 1.0

#: Margins that keep regions and relations clear of their decision boundaries.
REGION_MARGIN = 2.0
ANGLE_MARGIN = 1.5
EDGE_MARGIN = 2.0
COCIRCULAR_MARGIN = 2.0

_ATTEMPTS = 400  # random positions tried per object before the canvas counts as full
_REPAIR_ROUNDS = 200


def canvas_for(m: int) -> tuple[int, int]:
    """Canvas size for m objects: 640 x 480 up to 30, then growing with the area needed."""
    if m <= BASE_OBJECTS:
        return BASE_CANVAS
    k = math.sqrt(m / BASE_OBJECTS)
    w, h = BASE_CANVAS
    return (int(math.ceil(w * k / 16) * 16), int(math.ceil(h * k / 16) * 16))


def scale_range(m: int, width: int, height: int) -> tuple[float, float]:
    """Circumradius range for m objects on a canvas: as large as the space allows."""
    top = min(SCALE_MAX, SCALE_DENSITY * math.sqrt(width * height / m))
    return (SCALE_SPREAD * top, top)


def scene_for_seed(
    m: int,
    seed: int,
    *,
    palette: str = "default",
    width: int | None = None,
    height: int | None = None,
) -> Scene:
    """The scene batch mode calls "scene seed S": generate() with default_rng(seed)."""
    scene = generate(m, np.random.default_rng(seed), width=width, height=height, palette=palette)
    return Scene(scene.width, scene.height, scene.objects, seed)


def generate(
    m: int,
    rng: np.random.Generator,
    *,
    width: int | None = None,
    height: int | None = None,
    palette: str = "default",
) -> Scene:
    """Draw a scene of m non-overlapping objects from `rng` (see the module docstring)."""
    if not 1 <= m <= MAX_OBJECTS:
        raise SceneError(f"the number of objects must be between 1 and {MAX_OBJECTS}, got {m}")
    if (width is None) != (height is None):
        raise SceneError("give both the width and the height, or neither")
    w, h = (width, height) if width is not None and height is not None else canvas_for(m)
    if w <= 0 or h <= 0:
        raise SceneError(f"the canvas size must be positive, got {w}x{h}")
    if max(w, h) > MAX_CANVAS_SIDE or w * h > MAX_CANVAS_PIXELS:
        raise SceneError(
            f"the canvas {w}x{h} is too large (at most {MAX_CANVAS_PIXELS:,} pixels, "
            f"{MAX_CANVAS_SIDE} a side)"
        )
    colors = palette_colors(palette)
    lo, hi = scale_range(m, w, h)
    if hi < SCALE_FLOOR:
        fit = int(w * h * (SCALE_DENSITY / SCALE_FLOOR) ** 2)
        raise SceneError(f"{m} objects do not fit on a {w}x{h} canvas (at most {fit} do)")

    shapes = [SHAPES[i] for i in rng.integers(0, len(SHAPES), size=m)]
    cols = [colors[i] for i in rng.integers(0, len(colors), size=m)]
    scales = np.round(rng.uniform(lo, hi, size=m), 3)
    rotations = np.round(rng.uniform(0.0, 360.0, size=m), 3)

    placer = _Placer(w, h, scales, rng)
    for i in range(m):
        if not placer.place(i):
            raise SceneError(f"{m} objects do not fit on a {w}x{h} canvas; try a larger one")
    placer.repair()
    xy = placer.xy
    objects = tuple(
        SceneObject(
            id=i,
            x=float(xy[i, 0]),
            y=float(xy[i, 1]),
            color=cols[i],
            shape=shapes[i],
            scale=float(scales[i]),
            rotation=float(rotations[i]),
        )
        for i in range(m)
    )
    return Scene(w, h, objects)


class _Placer:
    """Random sequential placement of circumcircles, with a grid for fast rejection."""

    def __init__(self, width: int, height: int, radii: np.ndarray, rng: np.random.Generator):
        self.w, self.h, self.r, self.rng = width, height, radii, rng
        self.xy = np.full((len(radii), 2), np.nan)
        self.cell = 2 * float(radii.max()) + PLACEMENT_GAP
        self.grid: dict[tuple[int, int], set[int]] = {}

    def _key(self, x: float, y: float) -> tuple[int, int]:
        return (int(x // self.cell), int(y // self.cell))

    def _free(self, i: int, x: float, y: float) -> bool:
        gx, gy = self._key(x, y)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for j in self.grid.get((gx + dx, gy + dy), ()):
                    need = self.r[i] + self.r[j] + PLACEMENT_GAP
                    if (x - self.xy[j, 0]) ** 2 + (y - self.xy[j, 1]) ** 2 < need * need:
                        return False
        return True

    def place(self, i: int) -> bool:
        pad = self.r[i] + PLACEMENT_GAP
        if 2 * pad >= min(self.w, self.h):
            return False
        for _ in range(_ATTEMPTS):
            # Positions are rounded as the scene file stores them, so that a saved
            # and reloaded scene has exactly the geometry that was checked.
            x = round(float(self.rng.uniform(pad, self.w - pad)), 3)
            y = round(float(self.rng.uniform(pad, self.h - pad)), 3)
            if self._free(i, x, y):
                self.xy[i] = (x, y)
                self.grid.setdefault(self._key(x, y), set()).add(i)
                return True
        return False

    def remove(self, i: int) -> None:
        self.grid[self._key(*self.xy[i])].discard(i)
        self.xy[i] = np.nan

    def repair(self) -> None:
        for _ in range(_REPAIR_ROUNDS):
            bad = ambiguous_objects(self.xy, self.w, self.h)
            if not bad:
                return
            for i in bad:
                self.remove(i)
            for i in bad:
                if not self.place(i):
                    raise SceneError(
                        f"{len(self.r)} objects do not fit on a {self.w}x{self.h} canvas; "
                        "try a larger one"
                    )
        raise SceneError("could not lay out an unambiguous scene; try another seed")


def ambiguous_objects(xy: np.ndarray, width: int, height: int) -> list[int]:
    """Objects whose region, neighbors or relations sit too near a decision boundary.

    For a borderline pair or triangle, the highest index is returned (it was
    placed last, so re-placing it disturbs the least).
    """
    pts = np.asarray(xy, dtype=float)
    bad: set[int] = set()
    for k in (1, 2):
        bad.update(np.flatnonzero(np.abs(pts[:, 0] - k * width / 3) < REGION_MARGIN).tolist())
        bad.update(np.flatnonzero(np.abs(pts[:, 1] - k * height / 3) < REGION_MARGIN).tolist())
    if len(pts) >= 3:
        edges = delaunay_edges(pts)
        ij = np.array(edges)
        d = pts[ij[:, 0]] - pts[ij[:, 1]]
        lengths = np.hypot(d[:, 0], d[:, 1])
        cut = NEIGHBOR_EDGE_FACTOR * float(np.median(lengths))
        near_cut = np.abs(lengths - cut) < EDGE_MARGIN
        bad.update(ij[near_cut].max(axis=1).tolist())
        kept = lengths <= cut
        ang = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 45.0
        # The cone edges sit at 22.5 + 45k degrees (67.5 from each axis).
        off = np.abs(ang - (CONE_DEGREES - 45.0))
        bad.update(ij[kept & (off < ANGLE_MARGIN)].max(axis=1).tolist())
        bad.update(_cocircular(pts))
    return sorted(bad)


def _cocircular(pts: np.ndarray) -> set[int]:
    """Vertices of Delaunay edges that a small move could flip or remove.

    An interior edge flips when the two angles opposite it sum to 180 degrees
    (its four points are co-circular); a hull edge appears or disappears when
    three hull points come into line (the angle opposite a hull edge, or a
    hull corner, near 180 degrees).
    """
    from scipy.spatial import ConvexHull, Delaunay

    if np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-9) < 2:
        return set(range(len(pts)))
    tri = Delaunay(pts)
    out: set[int] = set()
    limit = math.radians(180.0 - COCIRCULAR_MARGIN)
    for t, simplex in enumerate(tri.simplices):
        for k in range(3):
            opp = simplex[k]
            a, b = simplex[(k + 1) % 3], simplex[(k + 2) % 3]
            angle = _angle(pts[a], pts[opp], pts[b])
            nb = tri.neighbors[t, k]
            if nb < 0:
                # A hull edge whose opposite vertex lies almost on it: a small move of
                # that vertex across the edge would change the hull and its edges.
                if angle > limit:
                    out.add(int(max(a, b, opp)))
                continue
            other = next(v for v in tri.simplices[nb] if v not in (a, b))
            if angle + _angle(pts[a], pts[other], pts[b]) > limit:
                out.add(int(max(a, b, opp, other)))
    # A hull vertex whose corner is almost straight: a small move inwards would
    # take it off the hull and add the edge between its two hull neighbors.
    ring = ConvexHull(pts).vertices
    for k, v in enumerate(ring):
        prev, nxt = ring[k - 1], ring[(k + 1) % len(ring)]
        if _angle(pts[prev], pts[v], pts[nxt]) > limit:
            out.add(int(max(prev, v, nxt)))
    return out


def _angle(p: np.ndarray, apex: np.ndarray, q: np.ndarray) -> float:
    u, v = p - apex, q - apex
    c = float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v)))
    return math.acos(max(-1.0, min(1.0, c)))


def check_layout(scene: Scene) -> None:
    """Raise SceneError if objects overlap, come closer than MIN_GAP, or leave the canvas."""
    if not scene.objects:
        return
    polys = [outline(o.shape, o.scale, o.rotation, o.x, o.y) for o in scene.objects]
    for o, p in zip(scene.objects, polys, strict=True):
        if (
            p[:, 0].min() < BORDER
            or p[:, 1].min() < BORDER
            or p[:, 0].max() > scene.width - 1 - BORDER
            or p[:, 1].max() > scene.height - 1 - BORDER
        ):
            raise SceneError(
                f"object {o.id} ({o.shape}) lies partly outside the "
                f"{scene.width}x{scene.height} canvas"
            )
    xy = np.array([(o.x, o.y) for o in scene.objects])
    r = np.array([o.scale for o in scene.objects])
    from scipy.spatial import cKDTree

    pairs = cKDTree(xy).query_pairs(2 * float(r.max()) + MIN_GAP, output_type="ndarray")
    for i, j in sorted(map(tuple, pairs)):
        if np.hypot(*(xy[i] - xy[j])) >= r[i] + r[j] + MIN_GAP:
            continue  # circumcircles already far enough apart
        if polygon_gap(polys[i], polys[j]) < MIN_GAP:
            a, b = scene.objects[i], scene.objects[j]
            raise SceneError(
                f"objects {a.id} ({a.shape}) and {b.id} ({b.shape}) overlap or are "
                f"closer than {MIN_GAP:g} px"
            )


def polygon_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between two simple polygons; 0 when they intersect or one holds the other."""
    import cv2

    if _edges_cross(a, b):
        return 0.0
    if cv2.pointPolygonTest(b.astype(np.float32), tuple(map(float, a[0])), False) >= 0:
        return 0.0
    if cv2.pointPolygonTest(a.astype(np.float32), tuple(map(float, b[0])), False) >= 0:
        return 0.0
    return min(_point_edge_distance(a, b), _point_edge_distance(b, a))


def _point_edge_distance(points: np.ndarray, poly: np.ndarray) -> float:
    """Smallest distance from any of `points` to any edge of `poly`."""
    p0 = poly
    p1 = np.roll(poly, -1, axis=0)
    seg = p1 - p0
    rel = points[:, None, :] - p0[None, :, :]
    t = np.clip((rel * seg).sum(-1) / np.maximum((seg * seg).sum(-1), 1e-12), 0.0, 1.0)
    closest = p0[None] + t[..., None] * seg[None]
    return float(np.sqrt(((points[:, None, :] - closest) ** 2).sum(-1)).min())


def _edges_cross(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether any edge of polygon a touches or crosses any edge of polygon b."""
    A0, A1 = a[:, None], np.roll(a, -1, axis=0)[:, None]
    B0, B1 = b[None], np.roll(b, -1, axis=0)[None]

    def orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (
            r[..., 0] - p[..., 0]
        )

    def on_segment(p: np.ndarray, q: np.ndarray, r: np.ndarray, o: np.ndarray) -> np.ndarray:
        # r lies on segment p-q: collinear and inside its bounding box.
        inside = (np.minimum(p[..., 0], q[..., 0]) <= r[..., 0]) & (
            r[..., 0] <= np.maximum(p[..., 0], q[..., 0])
        )
        inside &= (np.minimum(p[..., 1], q[..., 1]) <= r[..., 1]) & (
            r[..., 1] <= np.maximum(p[..., 1], q[..., 1])
        )
        return (o == 0) & inside

    d1, d2 = orient(A0, A1, B0), orient(A0, A1, B1)
    d3, d4 = orient(B0, B1, A0), orient(B0, B1, A1)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    touch = (
        on_segment(A0, A1, B0, d1)
        | on_segment(A0, A1, B1, d2)
        | on_segment(B0, B1, A0, d3)
        | on_segment(B0, B1, A1, d4)
    )
    return bool(np.any(proper | touch))
