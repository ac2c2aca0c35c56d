"""Perception: from pixels to objects with centroids, color values, shape descriptors and instances.

Pipeline (no ground truth anywhere):

1. Foreground: pixels darker than the white background by more than
   FOREGROUND_THRESHOLD in some channel; 8-connected components are objects
   (specks under MIN_PIXELS are noise).
2. Color: the per-channel median of the component's eroded interior (anti-aliased
   edge pixels are blends with white and would pull it), converted to CIELAB.
3. Coverage: each pixel's darkness relative to the object's own color gives the
   fraction of the pixel the shape covers. The centroid and the second moments
   are coverage-weighted moments, which puts centroids within about 0.1 px of
   the true area centroid.
4. Outline: the coverage is upsampled 4x (bilinear) and traced at one half, a
   sub-pixel contour that keeps the geometric features tight even for small
   shapes.
5. Shape descriptor (SHAPE_FEATURES, all invariant to rotation, scale and
   position). Which features separate which of the 15 classes (typical values):
   - `elongation` (minor/major axis of the coverage moments) splits the classes
     into arrow (0.32), parallelogram (0.45), oval and rectangle (0.50), moon
     (0.56), trapezoid (0.62), heart (0.78), and the eight isotropic ones (1).
   - `solidity` (area / convex hull area) and `defect` (deepest convexity
     defect / sqrt(hull area)) set star (0.59, 0.22) and cross (0.72, 0.25)
     apart from the convex isotropic classes, and back up moon, heart, arrow.
   - `box_fill` (area / minimum-area rectangle) tells rectangle (0.97) from
     oval (0.78), and square (0.98) from the other isotropic classes.
   - `disc_fill` (area / minimum enclosing circle) orders the regular shapes:
     triangle 0.43, square 0.65, pentagon 0.77, hexagon 0.84, octagon 0.91,
     circle 0.98.
   - `roundness` (nearest / farthest hull point from the centroid) and the
     `harmonic5/6/8` amplitudes of the hull's radius-against-angle profile are
     the second, independent test for the close regular pairs: a regular n-gon
     has energy only at multiples of n, so pentagon (h5 0.08), hexagon (h6
     0.055) and octagon (h8 0.03) differ from each other and from the circle
     (all near 0) even where disc_fill is within a few hundredths.
   - `fill` (coverage / area inside the outer outline) is about 1 for every
     filled class and lower for shapes with holes (open-vocabulary rings).
   `cv2.matchShapes`/Hu moments are not used: they confused trapezoids and
   hearts with crosses in an earlier test. The vertex count of a polygon
   approximation is not used either: it is discrete, and round shapes (circle,
   oval, heart) get counts that vary with scale, which would split an instance.
6. Instances: objects whose colors pass `same_color` share a color instance,
   and likewise `same_shape` for shapes (connected components of the "same"
   graph, so the grouping does not depend on object order).

Objects are numbered 0..m-1 in reading order of their centroids: by y (top to
bottom), then by x. Instances are numbered in order of first appearance in that
object order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import cv2
import numpy as np

from curiobot.scenes.model import PerceivedObject, PerceivedScene, Scene, SceneError
from curiobot.scenes.palette import bgr_to_lab, color_bgr, delta_e
from curiobot.scenes.shapes import SHAPES, outline

#: A channel at least this much below 255 makes a pixel foreground.
FOREGROUND_THRESHOLD = 40
#: Components with fewer pixels are specks, not objects.
MIN_PIXELS = 20
#: Upsampling factor of the coverage before tracing the sub-pixel outline.
OUTLINE_UPSAMPLE = 4

#: Names of the shape descriptor's entries, in order.
SHAPE_FEATURES: tuple[str, ...] = (
    "elongation",
    "solidity",
    "defect",
    "box_fill",
    "disc_fill",
    "roundness",
    "harmonic5",
    "harmonic6",
    "harmonic8",
    "fill",
)
#: Harmonics of the hull's radius profile in the descriptor: 5 (pentagon, star), 6
#: (hexagon, triangle) and 8 (octagon, square, cross; a circle has none).
HARMONICS: tuple[int, ...] = (5, 6, 8)
#: Two descriptors describe the same shape when every feature differs by at most
#: its tolerance. Measured over the 15 classes at scales 14..44 px and all
#: rotations (tests/scenes/test_perception.py), each tolerance is above the
#: largest spread within a class and below the gap that separates every pair of
#: classes in at least one feature.
SHAPE_TOLERANCES: tuple[float, ...] = (
    0.03,
    0.06,
    0.08,
    0.05,
    0.04,
    0.045,
    0.03,
    0.02,
    0.018,
    0.06,
)
#: Colors within this CIE76 distance are the same color. Flat colors measure
#: exactly; palette colors are at least 29 apart.
COLOR_TOLERANCE = 10.0

#: Scale at which canonical descriptors are measured (mid-range of the generator).
CANONICAL_SCALE = 28.0


def perceive_file(path: str | Path) -> PerceivedScene:
    """Read an image file and perceive it (SceneError if it is not a readable image)."""
    image = read_image(path)
    try:
        return perceive(image)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc}") from None


def read_image(path: str | Path) -> np.ndarray:
    """An image file as the 8-bit BGR on white that perception sees (alpha over white).

    SceneError names the file: missing, not an image, or of a kind perception refuses.
    """
    p = Path(path)
    if not p.is_file():
        raise SceneError(f"image file not found: {p}")
    data = np.fromfile(str(p), dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    if image is None:
        raise SceneError(f"{p} is not an image OpenCV can read")
    try:
        return _as_bgr(image)
    except SceneError as exc:
        raise SceneError(f"{p}: {exc}") from None


def perceive(image: np.ndarray) -> PerceivedScene:
    """Find the objects of an image of flat-colored shapes on white (see the module docstring)."""
    bgr = _as_bgr(image)
    h, w = bgr.shape[:2]
    b, g, r = cv2.split(bgr)
    dark = cv2.subtract(255, cv2.min(cv2.min(b, g), r))  # numpy's min(axis=2) is 8x slower
    _, mask = cv2.threshold(dark, FOREGROUND_THRESHOLD, 1, cv2.THRESH_BINARY)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    measured: list[_Measured] = []
    for k in range(1, n):
        if stats[k, cv2.CC_STAT_AREA] < MIN_PIXELS:
            continue
        measured.append(_measure(bgr, dark, labels, k, stats[k]))
    if not measured:
        raise SceneError("the image has no objects (it is empty or all white)")
    measured.sort(key=lambda t: (t.y, t.x))  # reading order
    labs = bgr_to_lab(np.array([t.bgr for t in measured]))  # one conversion for all objects
    colors = [(float(v[0]), float(v[1]), float(v[2])) for v in labs]
    descs = [t.descriptor for t in measured]
    color_inst = _group(colors, "color")
    shape_inst = _group(descs, "shape")
    objects = tuple(
        PerceivedObject(
            id=i,
            x=t.x,
            y=t.y,
            color_value=colors[i],
            shape_descriptor=t.descriptor,
            color_instance=color_inst[i],
            shape_instance=shape_inst[i],
            area=t.area,
        )
        for i, t in enumerate(measured)
    )
    return PerceivedScene(w, h, objects)


def _as_bgr(image: np.ndarray) -> np.ndarray:
    if not isinstance(image, np.ndarray) or image.size == 0:
        raise SceneError("the image is empty")
    img = image
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    if img.dtype != np.uint8:
        raise SceneError(f"unsupported image type {img.dtype} (expected 8-bit)")
    if img.ndim == 2:
        return cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    if img.ndim == 3 and img.shape[2] == 4:
        # Transparent pixels count as the white background.
        alpha = img[:, :, 3:4].astype(np.float32) / 255.0
        rgb = img[:, :, :3].astype(np.float32)
        return np.rint(rgb * alpha + 255.0 * (1 - alpha)).astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 3:
        return img
    raise SceneError(f"unsupported image shape {img.shape}")


_KERNEL = np.ones((3, 3), dtype=np.uint8)


@dataclass(frozen=True, slots=True)
class _Measured:
    """One component's measurements, before objects are ordered and grouped."""

    x: float
    y: float
    bgr: tuple[float, float, float]
    descriptor: tuple[float, ...]
    area: float


def _measure(
    bgr: np.ndarray, dark: np.ndarray, labels: np.ndarray, k: int, stat: np.ndarray
) -> _Measured:
    """Centroid, median BGR color, descriptor and area of component k."""
    h, w = dark.shape
    x0 = max(int(stat[cv2.CC_STAT_LEFT]) - 2, 0)
    y0 = max(int(stat[cv2.CC_STAT_TOP]) - 2, 0)
    x1 = min(int(stat[cv2.CC_STAT_LEFT] + stat[cv2.CC_STAT_WIDTH]) + 2, w)
    y1 = min(int(stat[cv2.CC_STAT_TOP] + stat[cv2.CC_STAT_HEIGHT]) + 2, h)
    lab_roi = labels[y0:y1, x0:x1]
    own = (lab_roi == k).astype(np.uint8)
    pix = bgr[y0:y1, x0:x1]

    interior = cv2.erode(own, _KERNEL, iterations=2)
    if not interior.any():
        interior = cv2.erode(own, _KERNEL, iterations=1)
    if interior.any():
        samples = pix[interior.astype(bool)]
    else:  # a sliver: its darkest pixels are the least blended with white
        d = dark[y0:y1, x0:x1][own.astype(bool)]
        samples = pix[own.astype(bool)][d >= np.percentile(d, 75)]
    color = np.median(samples, axis=0)

    # Coverage: own pixels plus the faint rim just below the threshold, never a
    # pixel of another object.
    depth = max(255.0 - float(color.min()), 1.0)
    region = cv2.dilate(own, _KERNEL) & ((lab_roi == 0) | (lab_roi == k)).astype(np.uint8)
    alpha = np.clip(dark[y0:y1, x0:x1].astype(np.float32) / depth, 0.0, 1.0) * region
    m = cv2.moments(alpha)
    area = m["m00"]
    cx, cy = m["m10"] / area, m["m01"] / area
    desc = _descriptor(alpha, m, cx, cy)
    bgr_median = (float(color[0]), float(color[1]), float(color[2]))
    return _Measured(cx + x0, cy + y0, bgr_median, desc, float(area))


def _descriptor(alpha: np.ndarray, m: dict[str, float], cx: float, cy: float) -> tuple[float, ...]:
    """The shape features of one object's coverage map (see SHAPE_FEATURES)."""
    f = OUTLINE_UPSAMPLE
    up = cv2.resize(alpha, None, fx=f, fy=f, interpolation=cv2.INTER_LINEAR)
    contours, _ = cv2.findContours(
        (up >= 0.5).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE
    )
    if not contours:
        return (1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    c = max(contours, key=cv2.contourArea)
    # Back to ROI pixel units: upsampled pixel u has its center at (u + 1/2) / f - 1/2.
    pts = (c.reshape(-1, 2).astype(np.float32) + 0.5) / f - 0.5
    area = abs(cv2.contourArea(pts))
    idx = cv2.convexHull(c, returnPoints=False)
    hull = pts[idx.ravel()]
    hull_area = max(abs(cv2.contourArea(hull)), 1e-9)

    mu20, mu02, mu11 = m["mu20"], m["mu02"], m["mu11"]
    spread = math.sqrt((mu20 - mu02) ** 2 + 4 * mu11 * mu11)
    major, minor = (mu20 + mu02 + spread) / 2, (mu20 + mu02 - spread) / 2
    elongation = math.sqrt(max(minor, 0.0) / major) if major > 0 else 1.0

    defect = _deepest_defect(pts, idx) / math.sqrt(hull_area)

    (_, _), (bw, bh), _ = cv2.minAreaRect(hull)  # the hull gives the same, faster
    box_fill = area / max(bw * bh, 1e-9)
    _, radius = cv2.minEnclosingCircle(hull)
    disc_fill = area / max(math.pi * radius * radius, 1e-9)
    hull64 = hull.reshape(-1, 2).astype(np.float64)
    roundness = _hull_roundness(hull64, cx, cy)
    h = _hull_harmonics(hull64, cx, cy)
    # Coverage over the outer outline's area: 1 for a filled shape, less with holes.
    fill = float(m["m00"]) / max(area, 1e-9)
    values = (elongation, area / hull_area, defect, box_fill, disc_fill, roundness, *h, fill)
    return tuple(round(v, 6) for v in values)


def _deepest_defect(outline_pts: np.ndarray, hull_idx: np.ndarray) -> float:
    """Depth of the deepest convexity defect: the farthest any outline point lies
    inside the hull edge that spans it (cv2.convexityDefects' depth).

    Computed here rather than with cv2.convexityDefects, which raises when the
    hull indices are not monotonic (a traced outline that touches itself, as
    small moons' tips can) and so lost the moon's main feature.
    """
    n = len(outline_pts)
    h = np.unique(hull_idx.ravel())  # sorted: hull vertices in outline order
    if len(h) < 3:
        return 0.0
    seg = (np.searchsorted(h, np.arange(n), side="right") - 1) % len(h)
    a = outline_pts[h[seg]].astype(np.float64)
    b = outline_pts[h[(seg + 1) % len(h)]].astype(np.float64)
    p = outline_pts.astype(np.float64)
    e = b - a
    cross = np.abs(e[:, 0] * (p[:, 1] - a[:, 1]) - e[:, 1] * (p[:, 0] - a[:, 0]))
    length = np.hypot(e[:, 0], e[:, 1])
    return float((cross / np.maximum(length, 1e-12)).max())


def _hull_roundness(hull: np.ndarray, cx: float, cy: float) -> float:
    """Nearest over farthest distance from the centroid to the convex hull.

    The hull, not the outline, so that notches (heart, moon) do not make it
    jitter; for convex shapes the two are the same.
    """
    p0 = hull - (cx, cy)
    seg = np.concatenate([p0[1:], p0[:1]]) - p0
    t = np.clip(-(p0 * seg).sum(1) / np.maximum((seg * seg).sum(1), 1e-12), 0.0, 1.0)
    nearest = np.hypot(*(p0 + t[:, None] * seg).T).min()
    farthest = np.hypot(p0[:, 0], p0[:, 1]).max()
    return float(nearest / farthest) if farthest > 0 else 1.0


_RAYS = 128  # 16 samples per period of the 8th harmonic
_RAY_ANGLES = 2 * np.pi * np.arange(_RAYS) / _RAYS


def _hull_harmonics(hull: np.ndarray, cx: float, cy: float) -> tuple[float, ...]:
    """Amplitudes of HARMONICS in the hull's radius-against-angle profile.

    The profile is sampled on _RAYS equal angles and divided by its mean, so
    the amplitudes are invariant to scale, and (being magnitudes) to rotation.
    A regular n-gon has energy only at multiples of n.
    """
    p = hull - (cx, cy)
    ang = np.arctan2(p[:, 1], p[:, 0]) % (2 * np.pi)
    order = np.argsort(ang, kind="stable")
    p, ang = p[order], ang[order]
    # The centroid is inside the hull, so the hull is star-shaped about it and each
    # ray crosses the edge between the two vertices whose angles bracket it.
    j = np.searchsorted(ang, _RAY_ANGLES, side="right") % len(p)
    a, b = p[j - 1], p[j]
    e = b - a
    dx, dy = np.cos(_RAY_ANGLES), np.sin(_RAY_ANGLES)
    den = dx * e[:, 1] - dy * e[:, 0]
    num = a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]
    safe = np.abs(den) > 1e-12
    r = np.where(safe, num / np.where(safe, den, 1.0), np.hypot(a[:, 0], a[:, 1]))
    r = r / r.mean()
    spectrum = np.abs(np.fft.rfft(r)) * (2.0 / _RAYS)
    return tuple(float(spectrum[k]) for k in HARMONICS)


def _group(values: list[tuple[float, ...]], kind: str) -> list[int]:
    """Instance number of each value: connected components of `same_color`/`same_shape`.

    Candidate pairs come from a k-d tree (Euclidean for colors; Chebyshev on
    tolerance-scaled features for shapes), so memory stays linear for 1,000
    objects; each candidate is then confirmed with exactly the public test.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    arr = np.array(values, dtype=float)
    n = len(arr)
    if kind == "color":
        pairs = cKDTree(arr).query_pairs(COLOR_TOLERANCE * (1 + 1e-9), output_type="ndarray")
        ok = np.sqrt(((arr[pairs[:, 0]] - arr[pairs[:, 1]]) ** 2).sum(axis=1)) <= COLOR_TOLERANCE
    else:
        tol = np.array(SHAPE_TOLERANCES)
        tree = cKDTree(arr / tol)
        pairs = tree.query_pairs(1 + 1e-9, p=np.inf, output_type="ndarray")
        ok = (np.abs(arr[pairs[:, 0]] - arr[pairs[:, 1]]) <= tol).all(axis=1)
    pairs = pairs[ok]
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    numbers: dict[int, int] = {}
    return [numbers.setdefault(int(label), len(numbers)) for label in labels]


def same_color(lab_a: tuple[float, ...], lab_b: tuple[float, ...]) -> bool:
    """Whether two Lab values are one color (the test perception groups instances by)."""
    return delta_e(lab_a, lab_b) <= COLOR_TOLERANCE


def same_shape(desc_a: tuple[float, ...], desc_b: tuple[float, ...]) -> bool:
    """Whether two shape descriptors are one shape (the test perception groups instances by)."""
    if len(desc_a) != len(SHAPE_TOLERANCES) or len(desc_b) != len(SHAPE_TOLERANCES):
        return False
    return all(abs(a - b) <= t for a, b, t in zip(desc_a, desc_b, SHAPE_TOLERANCES, strict=True))


def canonical_color_value(name: str) -> tuple[float, float, float]:
    """Lab value perception measures for a palette color (SceneError if unknown)."""
    from curiobot.scenes.palette import color_lab

    return color_lab(name)


@cache
def canonical_shape_descriptor(name: str) -> tuple[float, ...]:
    """Descriptor of a shape class drawn at CANONICAL_SCALE, unrotated, in black."""
    if name not in SHAPES:
        raise SceneError(f"unknown shape {name!r}")
    from curiobot.scenes.render import paint

    size = int(2 * CANONICAL_SCALE + 16)
    image = np.full((size, size, 3), 255, dtype=np.uint8)
    paint(image, outline(name, CANONICAL_SCALE, 0.0, size / 2, size / 2), color_bgr("black"))
    objects = perceive(image).objects
    return objects[0].shape_descriptor


def match_truth(perceived: PerceivedScene, truth: Scene) -> dict[int, int]:
    """Perceived object id -> id of the truth object with the nearest centroid."""
    if not perceived.objects or not truth.objects:
        return {}
    p = np.array([(o.x, o.y) for o in perceived.objects])
    t = np.array([(o.x, o.y) for o in truth.objects])
    d = ((p[:, None, :] - t[None, :, :]) ** 2).sum(-1)
    nearest = d.argmin(axis=1)
    return {o.id: truth.objects[int(j)].id for o, j in zip(perceived.objects, nearest, strict=True)}
