"""Shape descriptor: what perception measures of one object's outline.

The descriptor is a tuple of SHAPE_FEATURES, all invariant to position, scale
and rotation. Its first ten entries (LEGACY_FEATURES) are the descriptor of
curiobot 0.1, computed exactly as before, so that knowledge files written then
keep working (see `perception.same_shape`). The entries after them measure
what a person names a shape by: corners, concavities and parallel sides (see
`categories`).

Each object's coverage map (the fraction of each pixel the shape covers) is
upsampled OUTLINE_UPSAMPLE times (bilinear) and traced at one half: a
sub-pixel outline that keeps the features tight even for small shapes.

Legacy features (typical values on the project's own shapes):
- `elongation`: minor/major axis of the coverage moments (1 for isotropic shapes).
- `solidity`: area / convex hull area; `defect`: deepest convexity defect /
  sqrt(hull area).
- `box_fill`: area / minimum-area rectangle; `disc_fill`: area / minimum
  enclosing circle; `roundness`: nearest / farthest hull point from the centroid.
- `harmonic5/6/8`: amplitudes of the hull's radius-against-angle profile.
- `fill`: coverage / area inside the outer outline (below 1 with holes).

Features added for categories:
- `concavities`: how many hull edges have a notch under them: a defect deeper
  than max(DEFECT_RELATIVE * sqrt(hull area), DEFECT_PIXELS) that is deeper
  than DENT_PIXELS or notch-shaped (NOTCH_SHARPNESS): a star has 5, a cross 4,
  an arrow 2, a heart or a moon 1. `notch_area`: the largest defect's area /
  hull area.
- `excess3` .. `excess8`: how much area a convex k-gon enclosing the hull must
  add, as a fraction of the hull area (OpenCV's approxPolyN, a greedy
  minimal-area contraction). A k-cornered shape has a near-zero excess from k
  on; a round one decreases smoothly (circle: 0.48, 0.17, 0.13, 0.10, 0.07 for
  k = 4..8).
- `parallel_min`, `parallel_max` (degrees): how far from parallel the two pairs
  of opposite sides of the enclosing 4-gon are, the better pair first;
  `corner_skew` (degrees): the 4-gon's largest corner deviation from 90.
- `ellipticity`: 1 / (16 pi^2 I1), I1 the first affine moment invariant of the
  outline polygon: 1 for an ellipse of any proportions, 0.91 for a square, less for
  shapes further from an ellipse.
- `size`: sqrt(hull area) in pixels, and `perimeter`: the hull's perimeter /
  size. They say how exact the outline can be: a tenth of a pixel of error
  along the outline adds 0.1 * perimeter / size to every excess.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import cv2
import numpy as np

#: Upsampling factor of the coverage before tracing the sub-pixel outline.
OUTLINE_UPSAMPLE = 4

#: The descriptor of curiobot 0.1, unchanged (knowledge files store these).
LEGACY_FEATURES: tuple[str, ...] = (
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
#: The k of the excess features: enough for octagons; a circle needs more.
CORNER_COUNTS: tuple[int, ...] = (3, 4, 5, 6, 7, 8)
#: Names of the descriptor's entries, in order.
SHAPE_FEATURES: tuple[str, ...] = (
    *LEGACY_FEATURES,
    "concavities",
    "notch_area",
    *(f"excess{k}" for k in CORNER_COUNTS),
    "parallel_min",
    "parallel_max",
    "corner_skew",
    "ellipticity",
    "size",
    "perimeter",
)
#: Harmonics of the hull's radius profile in the legacy descriptor.
HARMONICS: tuple[int, ...] = (5, 6, 8)

#: The largest excess recorded (a triangle around a square adds 1).
MAX_EXCESS = 10.0
#: An enclosing k-gon whose excess is below this is checked to hold the hull (a
#: failed contraction can have the hull's area); above it, no category reads it.
ENCLOSE_CHECK = 0.25
#: Outlines are simplified to within this many pixels before notches are counted.
SMOOTH_PIXELS = 0.6
#: A notch is deeper than this fraction of sqrt(hull area)...
DEFECT_RELATIVE = 0.03
#: ...and than this many pixels: rasterisers and compressors dent outlines by
#: up to about a pixel...
DEFECT_PIXELS = 1.0
#: ...so a defect less deep than this must also be notch-shaped: depth^2 / area
#: at least NOTCH_SHARPNESS (a V notch of width w and depth d has 2d/w; a dent
#: along an edge is far wider than deep).
DENT_PIXELS = 2.0
NOTCH_SHARPNESS = 0.15
#: Where a shape touches another, its outline there is a seam between two
#: colors, which the seam's blended pixels can bite into by a pixel or two: a
#: defect whose deepest point lies there is a notch only when deeper than this
#: (px). A star's notch that another shape's tip pokes into stays a notch.
CONTACT_PIXELS = 3.0


def notch_features(
    outline: Outline, contact: np.ndarray | None = None, dent: float = 0.0
) -> tuple[float, float]:
    """(concavities, notch_area) of an outline (see the module docstring).

    Measured on the outline simplified to within SMOOTH_PIXELS: a staircase
    or a wavy anti-aliased edge becomes straight, a notch stays. Where the
    shape touches another (`contact`, a ROI mask), its outline is the other's
    edge: a dip whose deepest point is there is a notch of this shape only when
    deeper than CONTACT_PIXELS.
    `dent` (px) is how much more than a pixel the picture's compression may
    dent an outline (see perception.RINGING_DENT).
    """
    f = OUTLINE_UPSAMPLE
    # Simplified in the traced (upsampled, integer) pixels, so that OpenCV's
    # convexity defects apply; the tolerance scales with the upsampling.
    simple = cv2.approxPolyDP(outline.contour, SMOOTH_PIXELS * f, True)
    if len(simple) < 4:
        return 0.0, 0.0
    idx = cv2.convexHull(simple, returnPoints=False)
    try:
        d = cv2.convexityDefects(simple, idx)
    except cv2.error:  # hull indices not monotonic: polygon_defects computes them itself
        d = None
    else:
        if d is None:  # convex: no defects
            return 0.0, 0.0
        return _notches_of_defects(simple, d, outline.hull_area, contact, dent)
    depths, areas, deepest = polygon_defects(simple, idx)
    depths, areas = depths / f, areas / (f * f)
    if contact is not None and len(depths):
        # Deepest points back to ROI pixels: (u + 1/2) / f - 1/2.
        r = np.clip(np.rint((deepest[:, 1] + 0.5) / f - 0.5).astype(int), 0, contact.shape[0] - 1)
        c = np.clip(np.rint((deepest[:, 0] + 0.5) / f - 0.5).astype(int), 0, contact.shape[1] - 1)
        shallow = depths < CONTACT_PIXELS + dent
        depths = np.where((contact[r, c] > 0) & shallow, 0.0, depths)
    hull_area = outline.hull_area
    count = notches(depths, areas, hull_area, dent)
    return float(count), float(areas.max(initial=0.0)) / hull_area


def _notches_of_defects(
    contour: np.ndarray,
    defects: np.ndarray,
    hull_area: float,
    contact: np.ndarray | None,
    dent: float,
) -> tuple[float, float]:
    """notch_features from OpenCV's convexity defects of the simplified outline.

    The same arithmetic as polygon_defects and notches, in plain Python: the
    simplified outline has a few dozen points and a few defects, where numpy's
    per-call cost is most of the work. The shoelace sums are of integer
    coordinates, so exact (as they are in float64), and every other step is
    the same float operation in the same order.
    """
    f = OUTLINE_UPSAMPLE
    pts = contour.reshape(-1, 2).tolist()
    cum = [0]
    acc = 0
    x0, y0 = pts[0]
    for x1, y1 in pts[1:]:
        acc += x0 * y1 - x1 * y0
        cum.append(acc)
        x0, y0 = x1, y1
    cum.append(acc + x0 * pts[0][1] - pts[0][0] * y0)  # the closing step
    limit = max(DEFECT_RELATIVE * math.sqrt(hull_area), DEFECT_PIXELS + dent)
    count = 0
    largest = 0.0
    for s, e, deepest, fixed in defects.reshape(-1, 4).tolist():
        run = cum[e] - cum[s] if e >= s else cum[-1] - cum[s] + cum[e]
        (xs, ys), (xe, ye) = pts[s], pts[e]
        area = float(abs(run + (xe * ys - xs * ye))) / 2 / (f * f)
        depth = fixed / 256.0 / f
        largest = max(largest, area)
        if contact is not None and depth < CONTACT_PIXELS + dent:
            # The deepest point back in ROI pixels: (u + 1/2) / f - 1/2.
            px, py = pts[deepest]
            r = min(max(round((py + 0.5) / f - 0.5), 0), contact.shape[0] - 1)
            c = min(max(round((px + 0.5) / f - 0.5), 0), contact.shape[1] - 1)
            if contact[r, c] > 0:
                depth = 0.0
        sharp = depth * depth >= NOTCH_SHARPNESS * max(area, 1e-9)
        count += depth >= limit and (depth >= DENT_PIXELS + dent or sharp)
    return float(count), largest / hull_area


def polygon_defects(
    contour: np.ndarray, hull_idx: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(depths, areas, deepest points) of the convexity defects of an integer contour.

    OpenCV's convexityDefects (depths to 1/256 px) with the area between each
    hull edge and the outline under it from a cumulative shoelace sum; where
    OpenCV refuses the hull (indices not monotonic: an outline that touches
    itself), the same is computed with numpy.
    """
    pts = contour.reshape(-1, 2)
    try:
        d = cv2.convexityDefects(contour, hull_idx)
    except cv2.error:
        return _defects(pts, hull_idx)
    if d is None:
        return np.zeros(0), np.zeros(0), np.zeros((0, 2))
    d = d.reshape(-1, 4)
    p = pts.astype(np.float64)
    x, y = p[:, 0], p[:, 1]
    # cum[i]: the shoelace sum of the outline's steps from point 0 to point i
    # (the last step closes the outline).
    cum = np.empty(len(p) + 1)
    cum[0] = 0.0
    np.cumsum(x[:-1] * y[1:] - x[1:] * y[:-1], out=cum[1:-1])
    cum[-1] = cum[-2] + x[-1] * y[0] - x[0] * y[-1]
    s, e = d[:, 0], d[:, 1]
    run = np.where(e >= s, cum[e] - cum[s], cum[-1] - cum[s] + cum[e])
    closing = p[e, 0] * p[s, 1] - p[s, 0] * p[e, 1]
    return d[:, 3] / 256.0, np.abs(run + closing) / 2, p[d[:, 2]]


def notches(depths: np.ndarray, areas: np.ndarray, hull_area: float, dent: float = 0.0) -> int:
    """How many defects are notches (see DEFECT_RELATIVE, DEFECT_PIXELS, DENT_PIXELS)."""
    limit = max(DEFECT_RELATIVE * math.sqrt(hull_area), DEFECT_PIXELS + dent)
    sharp = depths * depths >= NOTCH_SHARPNESS * np.maximum(areas, 1e-9)
    return int(((depths >= limit) & ((depths >= DENT_PIXELS + dent) | sharp)).sum())


@dataclass(frozen=True, slots=True)
class Outline:
    """The traced outline of one object, in its ROI's pixel units."""

    points: np.ndarray  # (n, 2) float32, in outline order (the ends of straight pixel runs)
    contour: np.ndarray  # the same outline in traced (upsampled) pixels, int32 (n, 1, 2)
    hull_idx: np.ndarray  # indices of the convex hull's vertices into points
    mask: np.ndarray  # the upsampled coverage >= 1/2, uint8 (for splitting)
    area: float
    hull_area: float
    # Other outlines of the same coverage as large as a shape (traced pixels,
    # like `contour`): shapes a sub-pixel gap apart, which only the upsampled
    # coverage separates.
    others: tuple[np.ndarray, ...] = ()


def trace(alpha: np.ndarray, separate: float = math.inf) -> Outline | None:
    """The outer outline of a coverage map at half coverage (None if there is none).

    The largest outline is the object's; other outlines of at least
    `separate` ROI pixels are kept in `Outline.others`.
    """
    f = OUTLINE_UPSAMPLE
    up = cv2.resize(alpha, None, fx=f, fy=f, interpolation=cv2.INTER_LINEAR)
    mask = cv2.compare(up, 0.5, cv2.CMP_GE)  # 255 where covered at least half
    # Runs of boundary pixels along a row, column or diagonal kept by their ends
    # only: the same polygon (its areas, moments, hull and defects are the
    # same), in about half the points.
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return None
    if len(contours) == 1:
        c, others = contours[0], ()
    else:
        areas = [cv2.contourArea(k) for k in contours]
        best = int(np.argmax(areas))
        c = contours[best]
        others = tuple(
            k for j, k in enumerate(contours) if j != best and areas[j] >= separate * f * f
        )
    if len(c) < 3:
        return None
    # Back to ROI pixel units: upsampled pixel u has its center at (u + 1/2) / f - 1/2,
    # that is u / f - (f - 1) / (2 f): for f = 4, exact in float32 as that is.
    pts = c.reshape(-1, 2).astype(np.float32)
    pts *= 1.0 / f
    pts -= (f - 1) / (2 * f)
    hull = cv2.convexHull(c, returnPoints=False)
    idx = hull.ravel()
    area = abs(cv2.contourArea(pts))
    hull_area = max(abs(cv2.contourArea(pts.take(idx, axis=0))), 1e-9)
    return Outline(pts, c, idx, mask, area, hull_area, others)


#: The descriptor of an object without an outline (nothing to trace).
_EMPTY: tuple[float, ...] = (
    (1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0) + (0.0,) * 9 + (1.0, 0.0, 4.0)
)

#: One object to describe: its outline, coverage moments, centroid and notches.
Item = tuple["Outline | None", dict[str, float], float, float, "tuple[float, float] | None"]


def describe(
    outline: Outline | None,
    m: dict[str, float],
    cx: float,
    cy: float,
    notch: tuple[float, float] | None = None,
) -> tuple[float, ...]:
    """The descriptor (SHAPE_FEATURES) of an outline and its coverage moments.

    `notch` is what `notch_features` gives for the outline, when the caller
    has it already (it may know where the shape touches others).
    """
    return describe_all([(outline, m, cx, cy, notch)])[0]


def describe_all(items: Sequence[Item]) -> list[tuple[float, ...]]:
    """The descriptors of many objects at once (see `describe`).

    The features computed with numpy (the hull's roundness and harmonics) are
    computed for all objects in one pass: a picture's objects are many and
    small, and per-object numpy calls would cost more than the arithmetic.
    """
    out: list[tuple[float, ...]] = [_EMPTY] * len(items)
    live = [i for i, item in enumerate(items) if item[0] is not None]
    if not live:
        return out
    hulls = []
    for i in live:
        o = items[i][0]
        assert o is not None
        hulls.append(o.points.take(o.hull_idx, axis=0))  # the method: less call overhead
    centers = np.array([(items[i][2], items[i][3]) for i in live], dtype=np.float64)
    segments = _segments(hulls, centers)
    rounds = _hull_roundness_all(segments)
    harmonics = _hull_harmonics_all(segments)
    fits = _corner_fits_all(hulls)
    rows = []
    for n, i in enumerate(live):
        outline, m, _, _, notch = items[i]
        assert outline is not None
        rows.append(_describe_one(outline, m, hulls[n], notch, rounds[n], harmonics[n], fits[n]))
    for i, row in zip(live, _round6(rows), strict=True):
        out[i] = tuple(row)
    return out


def _round6(rows: list[tuple[float, ...]]) -> list[list[float]]:
    """Python's round(v, 6) of every value, in one numpy pass for all objects.

    Per value, Python's round costs more than the rest of a descriptor's
    arithmetic. numpy rounds the scaled value, rint(v * 1e6) / 1e6, which is
    Python's (correctly rounded) result unless v * 1e6 is within its own
    rounding error of a half: the few values within 1e-3 of one are rounded
    by Python.
    """
    values = np.array(rows, dtype=np.float64)
    scaled = values * 1e6
    out = (np.rint(scaled) / 1e6).tolist()
    near_half = np.abs(scaled - np.floor(scaled) - 0.5) < 1e-3
    for r, c in zip(*np.nonzero(near_half), strict=True):
        out[r][c] = round(float(values[r, c]), 6)
    return out


def _describe_one(
    outline: Outline,
    m: dict[str, float],
    hull: np.ndarray,
    notch: tuple[float, float] | None,
    roundness: float,
    h: Sequence[float],
    fits: tuple[list[float], np.ndarray | None],
) -> tuple[float, ...]:
    pts = outline.points
    area, hull_area = outline.area, outline.hull_area

    mu20, mu02, mu11 = m["mu20"], m["mu02"], m["mu11"]
    spread = math.sqrt((mu20 - mu02) ** 2 + 4 * mu11 * mu11)
    major, minor = (mu20 + mu02 + spread) / 2, (mu20 + mu02 - spread) / 2
    elongation = math.sqrt(max(minor, 0.0) / major) if major > 0 else 1.0

    defect = _deepest(outline) / math.sqrt(hull_area)
    concavities, notch_area = notch if notch is not None else notch_features(outline)

    (_, _), (bw, bh), _ = cv2.minAreaRect(hull)  # the hull gives the same, faster
    box_fill = area / max(bw * bh, 1e-9)
    _, radius = cv2.minEnclosingCircle(hull)
    disc_fill = area / max(math.pi * radius * radius, 1e-9)
    # Coverage over the outer outline's area: 1 for a filled shape, less with holes.
    fill = float(m["m00"]) / max(area, 1e-9)
    excess, quad = fits
    # 1 for an ellipse of any proportions, less for anything else: the affine
    # moment invariant (mu20 mu02 - mu11^2) / m00^4 is smallest, 1 / (16 pi^2),
    # for ellipses.
    # Of the traced outline's polygon, not the coverage: a faint rim of ringing
    # or noise outside the outline would spread the coverage's moments.
    pm = cv2.moments(pts.reshape(-1, 1, 2))
    invariant = (pm["mu20"] * pm["mu02"] - pm["mu11"] ** 2) / max(pm["m00"] ** 4, 1e-12)
    ellipticity = 1.0 / (16 * math.pi**2 * invariant) if invariant > 0 else 0.0
    size = math.sqrt(hull_area)
    perimeter = float(cv2.arcLength(hull.reshape(-1, 1, 2), True)) / size
    values = (
        elongation,
        area / hull_area,
        defect,
        box_fill,
        disc_fill,
        roundness,
        *h,
        fill,
        concavities,
        notch_area,
        *excess,
        *_quad_angles(quad),
        min(ellipticity, 1.5),
        size,
        perimeter,
    )
    return values


def _deepest(outline: Outline) -> float:
    """The deepest convexity defect of the whole outline, in ROI pixels."""
    try:
        d = cv2.convexityDefects(outline.contour, outline.hull_idx.reshape(-1, 1))
    except cv2.error:  # hull indices not monotonic: an outline that touches itself
        depths = defect_depths(outline.points, outline.hull_idx)
        return float(depths.max()) if depths.size else 0.0
    if d is None or not d.size:  # a convex outline: OpenCV gives no defects, or none of them
        return 0.0
    return max(d.ravel()[3::4].tolist()) / (256.0 * OUTLINE_UPSAMPLE)


def defect_depths(outline_pts: np.ndarray, hull_idx: np.ndarray) -> np.ndarray:
    """Per hull edge, how far the outline it spans dips inside it (convexity defect depths).

    Computed here rather than with cv2.convexityDefects, which raises when the
    hull indices are not monotonic (a traced outline that touches itself, as
    small moons' tips can).
    """
    return _defects(outline_pts, hull_idx, areas=False)[0]


def _defects(
    outline_pts: np.ndarray, hull_idx: np.ndarray, areas: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(depths, areas, deepest points) of the convexity defect under each hull edge."""
    h = np.sort(hull_idx.ravel())  # hull vertices in outline order
    if len(h) < 3:
        return np.zeros(0), np.zeros(0), np.zeros((0, 2))
    # Start the outline at the first hull vertex, so that each hull edge spans
    # one run of consecutive points (reduceat instead of scattered updates).
    p = np.roll(outline_pts.astype(np.float64), -int(h[0]), axis=0)
    starts = h - h[0]
    a = p[starts]
    e = np.roll(a, -1, axis=0) - a
    n = len(p)
    seg = np.repeat(np.arange(len(h)), np.diff(np.append(starts, n)))
    ea, aa = e[seg], a[seg]
    cross = np.abs(ea[:, 0] * (p[:, 1] - aa[:, 1]) - ea[:, 1] * (p[:, 0] - aa[:, 0]))
    depth = cross / np.maximum(np.hypot(ea[:, 0], ea[:, 1]), 1e-12)
    depths = np.maximum.reduceat(depth, starts)
    if not areas:
        return depths, np.zeros(0), np.zeros((0, 2))
    # The deepest point of each run: where the run's depth equals its maximum.
    hit = np.nonzero(depth == depths[seg])[0]
    first = np.unique(seg[hit], return_index=True)[1]
    deepest = p[hit[first]]
    # The area between each hull edge and the outline under it: the shoelace sum
    # of the outline's steps from one hull vertex to the next, closed by the edge.
    q = np.roll(p, -1, axis=0)
    step = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    sums = np.add.reduceat(step, starts)
    b = np.roll(a, -1, axis=0)
    closing = b[:, 0] * a[:, 1] - a[:, 0] * b[:, 1]
    return depths, np.abs(sums + closing) / 2, deepest


def _corner_fits(hull: np.ndarray) -> tuple[list[float], np.ndarray | None]:
    """Area excess of the enclosing k-gons (CORNER_COUNTS), and the 4-gon itself."""
    return _corner_fits_all([hull])[0]


def _corner_fits_all(
    hulls: Sequence[np.ndarray],
) -> list[tuple[list[float], np.ndarray | None]]:
    """Per hull, `_corner_fits`: the fits one by one, their enclosure checks in one pass."""
    polys, fits_of, grown_of = [], [], []
    checked: list[tuple[int, int]] = []
    for o, hull in enumerate(hulls):
        # A light simplification first: approxPolyN is quadratic in the vertex
        # count, and hull vertices closer than a tenth of a pixel to a chord
        # change nothing.
        poly = cv2.approxPolyDP(hull.reshape(-1, 1, 2), 0.1, True)
        base = max(abs(cv2.contourArea(poly)), 1e-9)
        fits = [
            (poly if len(poly) <= k else cv2.approxPolyN(poly, k)).reshape(-1, 2)
            for k in CORNER_COUNTS
        ]
        grown = [abs(cv2.contourArea(fit)) / base - 1.0 for fit in fits]
        polys.append(poly)
        fits_of.append(fits)
        grown_of.append(grown)
        # Only fits whose area would pass for a close one are checked for
        # enclosure (the test costs).
        checked += [
            (o, i)
            for i, (fit, g) in enumerate(zip(fits, grown, strict=True))
            if -0.01 <= g < ENCLOSE_CHECK and len(fit) != len(poly)
        ]
    held = _encloses_each([fits_of[o][i] for o, i in checked], [polys[o] for o, _ in checked])
    left_out = {key for key, ok in zip(checked, held, strict=True) if not ok}
    out = []
    for o, (fits, grown) in enumerate(zip(fits_of, grown_of, strict=True)):
        excess: list[float] = []
        quad = None
        for i, (fit, g) in enumerate(zip(fits, grown, strict=True)):
            # A k-gon smaller than the hull, or one that leaves a hull vertex
            # out, is a failed contraction (parallel sides never meet: OpenCV
            # then returns a polygon through (-1, -1), whose area can by chance
            # be the hull's): no such k-gon. The cap: near-parallel sides that
            # do meet can shoot a vertex far away.
            failed = g < -0.01 or (o, i) in left_out
            excess.append(MAX_EXCESS if failed else min(MAX_EXCESS, max(0.0, g)))
            if CORNER_COUNTS[i] == 4 and len(fit) == 4:
                quad = fit
        out.append((excess, quad))
    return out


def _encloses_each(
    polygons: Sequence[np.ndarray], points: Sequence[np.ndarray], slack: float = 0.01
) -> list[bool]:
    """Per convex polygon (k, 2), whether it holds every one of its points, to within `slack` px.

    All polygons' edges against their points in one numpy pass: a picture's
    objects are many and small, and per-polygon calls would cost more in
    overhead than in arithmetic. Point sets passed for several polygons (one
    hull's fits) are gathered once.
    """
    if not polygons:
        return []
    counts = [len(poly) for poly in polygons]
    starts = np.cumsum([0, *counts[:-1]])
    a = np.concatenate(polygons).reshape(-1, 2).astype(np.float64)
    # Each vertex's successor within its own polygon (the last one's is the first).
    succ = np.arange(1, len(a) + 1)
    succ[starts + np.array(counts) - 1] = starts
    b = a.take(succ, axis=0)
    e = b - a
    owner = np.repeat(np.arange(len(polygons)), counts)  # each edge's polygon
    # Each distinct point set once; per polygon, where its set starts and its size.
    where: dict[int, tuple[int, int]] = {}
    sets, firsts, sizes, at = [], [], [], 0
    for pts in points:
        got = where.get(id(pts))  # the sequence holds every set: ids are not reused
        if got is None:
            flat = pts.reshape(-1, 2)
            got = where[id(pts)] = (at, len(flat))
            sets.append(flat)
            at += len(flat)
        firsts.append(got[0])
        sizes.append(got[1])
    first_of, size_of = np.array(firsts), np.array(sizes)
    p = np.concatenate(sets).astype(np.float64)
    shoelace = np.add.reduceat(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1], starts)
    orientation = np.where(shoelace >= 0, 1.0, -1.0)[owner]
    length = np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-12)
    # Every (edge, point of the edge's polygon) pair, edge after edge: an edge's
    # values repeated for its points, the points gathered as complex numbers
    # (numpy gathers rows of a 2-D array many times slower than single values).
    per_edge = size_of[owner]
    pair_start = np.cumsum(np.concatenate(([0], per_edge[:-1])))
    point = np.repeat(first_of[owner] - pair_start, per_edge) + np.arange(per_edge.sum())
    q = p.view(np.complex128).ravel().take(point)
    ax, ay, ex, ey = (np.repeat(v, per_edge) for v in (a[:, 0], a[:, 1], e[:, 0], e[:, 1]))
    # Signed distance of each point from its edge's line, inside positive.
    cross = (q.imag - ay) * ex - (q.real - ax) * ey
    inside = np.repeat(orientation, per_edge) * cross / np.repeat(length, per_edge) >= -slack
    edge_ok = np.logical_and.reduceat(inside, pair_start)
    return np.logical_and.reduceat(edge_ok, starts).tolist()


def _quad_angles(quad: np.ndarray | None) -> tuple[float, float, float]:
    """(parallel_min, parallel_max, corner_skew) of a 4-gon, in degrees."""
    if quad is None or len(quad) != 4:
        return (90.0, 90.0, 90.0)
    # Four points: plain floats, and no loops, are faster than numpy here.
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = quad.tolist()  # float32 to float: exact
    deg, atan2 = math.degrees, math.atan2
    a0, a1 = deg(atan2(y1 - y0, x1 - x0)), deg(atan2(y2 - y1, x2 - x1))
    a2, a3 = deg(atan2(y3 - y2, x3 - x2)), deg(atan2(y0 - y3, x0 - x3))
    pa, pb = _between(a0, a2), _between(a1, a3)
    skew = max(
        abs(90.0 - _between(a0, a1)),
        abs(90.0 - _between(a1, a2)),
        abs(90.0 - _between(a2, a3)),
        abs(90.0 - _between(a3, a0)),
    )
    return (min(pa, pb), max(pa, pb), skew)


def _between(a: float, b: float) -> float:
    """The angle between two lines of directions a and b (degrees), 0..90."""
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)  # lines, not directions


class _Segments(NamedTuple):
    """All hulls' vertices relative to their centroids, one hull after another."""

    p: np.ndarray  # (n, 2) float64
    obj: np.ndarray  # each vertex's object number
    starts: np.ndarray  # each object's first vertex
    counts: np.ndarray  # each object's vertex count


def _segments(hulls: Sequence[np.ndarray], centers: np.ndarray) -> _Segments:
    """The hulls' vertices relative to their centroids (see _Segments)."""
    counts = np.array([len(h) for h in hulls])
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    obj = np.repeat(np.arange(len(hulls)), counts)
    # (take and repeat along rows: numpy's row indexing is many times slower.)
    p0 = np.concatenate(hulls).reshape(-1, 2).astype(np.float64) - np.repeat(
        centers, counts, axis=0
    )
    return _Segments(p0, obj, starts, counts)


def _hull_roundness_all(segments: _Segments) -> list[float]:
    """Per hull, nearest over farthest distance from the centroid to the hull.

    The hull, not the outline, so that notches (heart, moon) do not make it
    jitter; for convex shapes the two are the same.
    """
    p0, starts = segments.p, segments.starts
    ends = np.append(starts[1:], len(p0))
    # Each vertex's successor within its own hull (the last one's is the first).
    succ = np.arange(1, len(p0) + 1)
    succ[ends - 1] = starts
    seg = p0.take(succ, axis=0) - p0
    t = np.clip(-(p0 * seg).sum(1) / np.maximum((seg * seg).sum(1), 1e-12), 0.0, 1.0)
    near = np.hypot(*(p0 + t[:, None] * seg).T)
    nearest = np.minimum.reduceat(near, starts)
    farthest = np.maximum.reduceat(np.hypot(p0[:, 0], p0[:, 1]), starts)
    ratio = nearest / np.where(farthest > 0, farthest, 1.0)
    return [float(v) if f > 0 else 1.0 for v, f in zip(ratio, farthest, strict=True)]


_RAYS = 128  # 16 samples per period of the 8th harmonic
_RAY_ANGLES = 2 * np.pi * np.arange(_RAYS) / _RAYS
_RAY_DX, _RAY_DY = np.cos(_RAY_ANGLES), np.sin(_RAY_ANGLES)


def _hull_harmonics_all(segments: _Segments) -> np.ndarray:
    """Per hull, the amplitudes of HARMONICS in its radius-against-angle profile.

    The profile is sampled on _RAYS equal angles and divided by its mean, so
    the amplitudes are invariant to scale, and (being magnitudes) to rotation.
    A regular n-gon has energy only at multiples of n.
    """
    p, obj, starts, counts = segments
    ang = np.arctan2(p[:, 1], p[:, 0]) % (2 * np.pi)
    order = np.lexsort((ang, obj))  # by angle within each hull (stable)
    p, ang = p.take(order, axis=0), ang[order]
    # The centroid is inside the hull, so the hull is star-shaped about it and each
    # ray crosses the edge between the two vertices whose angles bracket it.
    # One search for all hulls: keys offset by 8 (> 2 pi) per hull.
    key = obj * 8.0 + ang
    n_obj = len(starts)
    rays = (np.arange(n_obj)[:, None] * 8.0 + _RAY_ANGLES[None]).ravel()
    first = np.repeat(starts, _RAYS)
    count = np.repeat(counts, _RAYS)
    j = (np.searchsorted(key, rays, side="right") - first) % count
    a, b = p.take(first + (j - 1) % count, axis=0), p.take(first + j, axis=0)
    e = (b - a).reshape(n_obj, _RAYS, 2)
    den = (_RAY_DX * e[..., 1] - _RAY_DY * e[..., 0]).ravel()
    e = e.reshape(-1, 2)
    num = a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]
    safe = np.abs(den) > 1e-12
    r = np.where(safe, num / np.where(safe, den, 1.0), np.hypot(a[:, 0], a[:, 1]))
    r = r.reshape(n_obj, _RAYS)
    r = r / r.mean(axis=1, keepdims=True)
    spectrum = np.abs(np.fft.rfft(r, axis=1)) * (2.0 / _RAYS)
    return spectrum[:, list(HARMONICS)]
