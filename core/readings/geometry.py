"""The human reading's geometry: strict readings for the target, lenient ones for the rest.

A person looking at the picture cannot see the paper's neighbour graph or its
3 x 3 grid, and people differ in how they read "to the left of" or "in the
top left corner". So every phrase here has two readings (SPEC's human
reading):

- a **strict** one, which the target of a question must satisfy: it lies
  well inside the phrase's meaning, where no reasonable reader would doubt it;
- a family of **lenient** ones, which every *other* object is tested against:
  an object that some plausible reader could take the phrase to mean.

A question is clear when its target fits strictly and no other object fits
any lenient reading (`core.readings.human`). The thresholds are `Thresholds`;
docs/human-reading.md gives the evidence behind each.

Directions (after Logan & Sadler 1996 and Regier & Carlson 2001). People
accept "left of" best along the axis, and acceptability falls off with the
angle from it, to nothing near 90 degrees; they weigh a closer object against
a better-aligned one. Three lenient readers cover that spread:
- the **paper** reader: Delaunay neighbours within 67.5 degrees (the paper's
  reading, which some people will share because the robot uses it);
- a **wide-cone** reader: every object within `wide_cone` degrees of the axis
  that is not much farther from the landmark than the target
  (`distance_ratio` times the target's distance). When the question says
  more (a head, a region, another relation), "to the left of X" works as a
  filter, and the reader takes every object of the cone, however far: people
  then look for "the red one of those left of X", not for the nearest;
- a **graded** reader: scores each object by its angular acceptability
  (linear, 1 on the axis, 0 at 90 degrees) times (d_target / d) ** power,
  and takes every object within `graded_fraction` of the best score; one such
  reader for each power of `graded_distance_powers`.
The target strictly lies within `strict_cone` degrees of the axis and is the
nearest object of the wide cone. A diagonal ("below and to the right of") is
read as its quadrant: its axis is the diagonal, and the wide-cone reader
takes every object of the quadrant (grown by a few degrees), however far.

Orders beyond the paper's axes, each an extreme only ("the biggest ...",
"... nearest the top left corner of the scene"): by **size**, where the
target leads every other object by `size_ratio`, both by area and by the area
of its enclosing circle (people judge size by extent as much as by area: a
star looks bigger than its area); by **nearness to a
point** (a corner, the center) or **an edge** of the scene, where every other
object is `point_ratio` times farther and `point_margin` of the canvas side
farther, under every measure a reader may take (between centres and between
outlines; for a point, straight-line, city-block and the larger of the two
offsets, since "nearest the top left corner" is read by some as "most in the
corner").

Everything here is a function of centroids, sizes and the canvas only, in
plain numpy arrays, so that it can be tested on its own.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

ABOVE, BELOW, LEFT_OF, RIGHT_OF = "above", "below", "left of", "right of"

#: Direction of the vector landmark -> target for each relation, in image
#: coordinates (y grows downwards).
AXES: Mapping[str, tuple[float, float]] = {
    ABOVE: (0.0, -1.0),
    BELOW: (0.0, 1.0),
    LEFT_OF: (-1.0, 0.0),
    RIGHT_OF: (1.0, 0.0),
}
#: The diagonals, and the two paper relations whose conjunction is each one.
DIAGONALS: Mapping[str, tuple[str, str]] = {
    "above left of": (ABOVE, LEFT_OF),
    "above right of": (ABOVE, RIGHT_OF),
    "below left of": (BELOW, LEFT_OF),
    "below right of": (BELOW, RIGHT_OF),
}
DIRECTIONS: tuple[str, ...] = (*AXES, *DIAGONALS)
CLOSEST, BETWEEN = "closest to", "between"

#: Readers of the lenient family, in the order their masks are kept; "filter" is the
#: wide-cone reader of a relation that works as a filter (see the module docstring).
READERS: tuple[str, ...] = ("paper", "wide", "graded", "filter")


def direction_vector(name: str) -> tuple[float, float]:
    """Unit vector of a direction (an axis or a diagonal)."""
    if name in AXES:
        return AXES[name]
    a, b = DIAGONALS[name]
    x = AXES[a][0] + AXES[b][0]
    y = AXES[a][1] + AXES[b][1]
    n = math.hypot(x, y)
    return (x / n, y / n)


@dataclass(frozen=True, slots=True)
class Thresholds:
    """The human reading's thresholds; docs/human-reading.md justifies each.

    Angles are in degrees, margins in fractions of the canvas side (width for
    x, height for y), ratios are distance ratios.
    """

    #: Strict: the target lies within this angle of the direction's axis.
    strict_cone: float = 22.5
    #: Lenient wide-cone reader: objects within this angle of an axis...
    wide_cone: float = 70.0
    #: ...or of a diagonal (its quadrant, grown by 5 degrees on each side, at any distance)...
    wide_cone_diagonal: float = 50.0
    #: ...and no farther than this many times the target's distance.
    distance_ratio: float = 1.75
    #: Lenient graded reader: objects scoring at least this fraction of the best...
    graded_fraction: float = 0.5
    #: ...where the score is the angular acceptability times (d_target / d) ** power,
    #: for each of these powers (a reader who weighs distance more, or less, than angle).
    graded_distance_powers: tuple[float, ...] = (1.0, 2.0)
    #: Regions: strict, the centroid is this far inside its cell; lenient, the
    #: cell grown by as much.
    region_margin: float = 0.06
    #: An order item within a region counts among the objects of the cell grown
    #: by this much: when people count "the second ... in the bottom left corner",
    #: their corner reaches further than the cell (seen in people's answers).
    region_scope_margin: float = 0.12
    #: Extremes and ordinals: the target leads the next object by this much
    #: along the axis (and each earlier rank leads the next, for ordinals).
    order_margin: float = 0.06
    #: "closest to": every other object is at least this many times farther,
    #: between centroids and between outlines.
    proximity_ratio: float = 1.4
    #: "between A and B": strictly, the target projects into this middle part
    #: of the segment AB...
    between_span: tuple[float, float] = (0.25, 0.75)
    #: ...within this fraction of |AB| of it; leniently, any object that
    #: projects onto the segment within `between_lenient` of |AB|.
    between_offset: float = 0.15
    between_lenient: float = 0.45
    #: "between" looks for landmark pairs among this many nearest objects.
    between_pool: int = 6
    #: "the biggest" / "the smallest": the target's area is this many times every
    #: other's in the scope (or theirs this many times its own).
    size_ratio: float = 1.6
    #: "nearest the top left corner / the center / the top edge of the scene":
    #: every other object is this many times farther under every measure...
    point_ratio: float = 1.4
    #: ...(this many times under the measures fewer readers take: city-block, and
    #: the larger of the two offsets)...
    point_ratio_other: float = 1.15
    #: ...and farther by this fraction of the canvas side (the shorter side for a
    #: point, the side across an edge), under every measure.
    point_margin: float = 0.03


DEFAULT_THRESHOLDS = Thresholds()


@dataclass(frozen=True, slots=True)
class DirectionReading:
    """The readings of "REL of the landmark": its strict target, and each lenient reader's
    objects (bool masks over the scene, the landmark never included)."""

    target: int
    masks: tuple[np.ndarray, ...]


@dataclass(frozen=True, slots=True)
class DirectionTable:
    """`direction_reading` for many landmarks at once: row k is landmark `landmarks[k]`.

    `targets[k]` is the strict target or -1; `masks[r, k]` reader r's objects,
    for the readers of `READERS`.
    """

    landmarks: np.ndarray
    targets: np.ndarray
    masks: np.ndarray  # (4, len(landmarks), m) bool


def direction_table(
    xy: np.ndarray,
    relation: str,
    paper: np.ndarray,
    th: Thresholds = DEFAULT_THRESHOLDS,
    landmarks: np.ndarray | None = None,
) -> DirectionTable:
    """The strict targets of "REL of L" and the lenient readers' objects, for landmarks L.

    `paper[k, o]` is True when "o REL landmarks[k]" holds in the paper reading
    (for a diagonal, both of its relations). A landmark has no strict target
    unless the nearest object of its wide cone lies within the strict cone,
    fits the paper reading, and scores within the graded reader's fraction of
    the best.
    """
    m = len(xy)
    rows = np.arange(m) if landmarks is None else np.asarray(landmarks, dtype=np.int64)
    k = len(rows)
    if k == 0 or m < 2:
        return DirectionTable(rows, np.full(k, -1), np.zeros((4, k, m), dtype=bool))
    ax, ay = direction_vector(relation)
    v = xy[None, :, :] - xy[rows][:, None, :]
    d = np.hypot(v[..., 0], v[..., 1])
    self_mask = np.zeros((k, m), dtype=bool)
    self_mask[np.arange(k), rows] = True
    safe = np.where(d > 0, d, 1.0)
    theta = np.degrees(np.arccos(np.clip((v[..., 0] * ax + v[..., 1] * ay) / safe, -1.0, 1.0)))
    theta[self_mask] = 180.0
    cone = th.wide_cone_diagonal if relation in DIAGONALS else th.wide_cone  # degrees
    wide = (theta <= cone) & ~self_mask
    d_wide = np.where(wide, d, np.inf)
    target = np.argmin(d_wide, axis=1)
    lane = np.arange(k)
    d_t = d_wide[lane, target]
    has = np.isfinite(d_t)
    d_t = np.where(has, d_t, 1.0)[:, None]
    diagonal = relation in DIAGONALS
    wide_mask = wide if diagonal else wide & (d <= th.distance_ratio * d_t + 1e-9)
    accept = np.clip(1.0 - theta / 90.0, 0.0, None)
    ratio = d_t / np.where(d > 0, d, np.inf)
    graded = np.zeros((k, m), dtype=bool)
    graded_target = np.ones(k, dtype=bool)
    for power in th.graded_distance_powers:
        score = accept * ratio**power
        score[self_mask] = 0.0
        best = score.max(axis=1, keepdims=True)
        mask = (score >= th.graded_fraction * best - 1e-12) & (score > 0)
        graded |= mask
        graded_target &= mask[lane, target]
    paper_mask = np.asarray(paper, dtype=bool) & ~self_mask
    ok = has & (theta[lane, target] <= th.strict_cone) & paper_mask[lane, target] & graded_target
    targets = np.where(ok, target, -1)
    return DirectionTable(rows, targets, np.stack([paper_mask, wide_mask, graded, wide]))


def direction_reading(
    xy: np.ndarray,
    landmark: int,
    relation: str,
    paper: np.ndarray,
    th: Thresholds = DEFAULT_THRESHOLDS,
) -> DirectionReading | None:
    """The strict target of "REL of the landmark" and the lenient readers' objects.

    `paper` is the bool mask of objects o with "o REL landmark" in the paper
    reading. None when no object strictly fits (see `direction_table`).
    """
    table = direction_table(xy, relation, np.asarray(paper)[None, :], th, np.array([landmark]))
    target = int(table.targets[0])
    if target < 0:
        return None
    return DirectionReading(target, tuple(table.masks[:, 0]))


def region_readings(
    xy: np.ndarray, width: int, height: int, th: Thresholds = DEFAULT_THRESHOLDS
) -> tuple[np.ndarray, np.ndarray]:
    """(strict cell per object or -1, lenient masks (9, m): each cell grown by the margin).

    A centroid within the margin of a grid line is in no cell strictly: one
    reader puts it on one side, another on the other.
    """
    mx, my = th.region_margin * width, th.region_margin * height
    x, y = xy[:, 0], xy[:, 1]
    col = np.clip(np.floor(3 * x / width), 0, 2).astype(int)
    row = np.clip(np.floor(3 * y / height), 0, 2).astype(int)
    fx = x - col * width / 3
    fy = y - row * height / 3
    # The canvas border is no boundary between cells: only inner grid lines count.
    ok_x = ((fx >= mx) | (col == 0)) & ((width / 3 - fx >= mx) | (col == 2))
    ok_y = ((fy >= my) | (row == 0)) & ((height / 3 - fy >= my) | (row == 2))
    strict = np.where(ok_x & ok_y, row * 3 + col, -1)
    return strict, grown_cells(xy, width, height, th.region_margin)


def grown_cells(xy: np.ndarray, width: int, height: int, margin: float) -> np.ndarray:
    """(9, m) bool: the objects in each cell grown by `margin` of the canvas side."""
    mx, my = margin * width, margin * height
    x, y = xy[:, 0], xy[:, 1]
    out = np.zeros((9, len(xy)), dtype=bool)
    for r in range(3):
        for c in range(3):
            x0, x1 = c * width / 3 - mx, (c + 1) * width / 3 + mx
            y0, y1 = r * height / 3 - my, (r + 1) * height / 3 + my
            out[r * 3 + c] = (x >= x0) & (x < x1) & (y >= y0) & (y < y1)
    return out


#: Coordinate that grows towards each order direction's far end (rank 1 is smallest).
_ORDER_AXIS = {"left": (0, 1.0), "right": (0, -1.0), "top": (1, 1.0), "bottom": (1, -1.0)}


def order_ranks(
    xy: np.ndarray,
    members: np.ndarray,
    direction: str,
    width: int,
    height: int,
    th: Thresholds = DEFAULT_THRESHOLDS,
    max_rank: int = 3,
    counted: np.ndarray | None = None,
) -> dict[int, int]:
    """Objects of `members` (indices) with a clear rank from `direction`: {object: rank}.

    Rank k is clear when the first k + 1 objects (fewer if the scope is
    smaller) follow each other by at least the order margin along the axis:
    then every reader counts the same k-th object, and no other object could
    be taken for it. Rank 1 is the extreme ("the leftmost").

    `members` may be a lenient scope (a region grown by its margin); then
    `counted` (a bool mask over the scene) marks the objects that every
    reader includes, and the objects counted before rank k must all be
    among them: a reader who left one out would count the target one earlier.
    """
    if len(members) == 0:
        return {}
    coord, sign = _ORDER_AXIS[direction]
    side = width if coord == 0 else height
    values = sign * xy[members, coord]
    order = np.argsort(values, kind="stable")
    ranked = members[order]
    sorted_values = values[order]
    gaps = np.diff(sorted_values)
    margin = th.order_margin * side
    out: dict[int, int] = {}
    for k in range(1, min(max_rank, len(ranked)) + 1):
        # The gaps around ranks 1..k must all be clear (gap k is between rank k and k + 1).
        needed = gaps[: min(k, len(gaps))]
        if (needed < margin).any():
            break
        if counted is not None and k >= 2 and not counted[ranked[k - 2]]:
            break
        out[int(ranked[k - 1])] = k
    return out


def proximity_targets(
    xy: np.ndarray, radii: np.ndarray, th: Thresholds = DEFAULT_THRESHOLDS
) -> np.ndarray:
    """For every landmark, the object clearly closest to it, or -1.

    Clear: every other object is at least `proximity_ratio` times farther,
    both between centroids and between outlines (a person judges the gap
    between shapes as much as the distance between their middles).
    """
    m = len(xy)
    if m < 2:
        return np.full(m, -1)
    d = np.hypot(*(xy[None, :, :] - xy[:, None, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    gap = np.maximum(d - radii[None, :] - radii[:, None], 0.0)
    np.fill_diagonal(gap, np.inf)
    lane = np.arange(m)
    nearest = np.argmin(d, axis=1)
    if m < 3:
        return nearest  # the landmark and one other object
    d_t = d[lane, nearest][:, None]
    gap_t = gap[lane, nearest][:, None]
    others = np.ones((m, m), dtype=bool)
    others[lane, lane] = False
    others[lane, nearest] = False
    centre_ok = ((d >= th.proximity_ratio * d_t) | ~others).all(axis=1)
    gap_ok = ((gap >= th.proximity_ratio * gap_t) | ~others).all(axis=1)
    return np.where(centre_ok & gap_ok, nearest, -1)


def proximity_target(
    xy: np.ndarray, radii: np.ndarray, landmark: int, th: Thresholds = DEFAULT_THRESHOLDS
) -> int:
    """The object clearly closest to one landmark, or -1 (see `proximity_targets`)."""
    return int(proximity_targets(xy, radii, th)[landmark])


def between_masks(
    xy: np.ndarray, a: int, b: int, th: Thresholds = DEFAULT_THRESHOLDS
) -> tuple[np.ndarray, np.ndarray]:
    """(strict, lenient) bool masks of the objects between objects a and b."""
    ab = xy[b] - xy[a]
    length2 = float(ab @ ab)
    if length2 == 0:
        empty = np.zeros(len(xy), dtype=bool)
        return empty, empty
    rel = xy - xy[a]
    u = (rel @ ab) / length2
    offset = np.abs(rel[:, 0] * ab[1] - rel[:, 1] * ab[0]) / math.sqrt(length2)
    length = math.sqrt(length2)
    lo, hi = th.between_span
    strict = (u >= lo) & (u <= hi) & (offset <= th.between_offset * length)
    lenient = (u >= 0.0) & (u <= 1.0) & (offset <= th.between_lenient * length)
    for k in (a, b):
        strict[k] = lenient[k] = False
    return strict, lenient


def strict_bands(
    xy: np.ndarray, width: int, height: int, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """(row band 0-2 or -1, column band 3-5 or -1) of every object: the band of the
    grid it lies in by at least `margin` of the canvas side from an inner line."""
    out = []
    for coord, side, first in ((1, height, 0), (0, width, 3)):
        v = xy[:, coord]
        band = np.clip(np.floor(3 * v / side), 0, 2).astype(int)
        f = v - band * side / 3
        ok = ((f >= margin * side) | (band == 0)) & ((side / 3 - f >= margin * side) | (band == 2))
        out.append(np.where(ok, band + first, -1))
    return out[0], out[1]


def grown_bands(xy: np.ndarray, width: int, height: int, margin: float) -> np.ndarray:
    """(6, m) bool: the objects in each band (rows, then columns) grown by `margin`."""
    out = np.zeros((6, len(xy)), dtype=bool)
    for k in range(3):
        for coord, side, row in ((1, height, k), (0, width, 3 + k)):
            lo, hi = k * side / 3 - margin * side, (k + 1) * side / 3 + margin * side
            out[row] = (xy[:, coord] >= lo) & (xy[:, coord] < hi)
    return out


def size_extreme(
    sizes: np.ndarray, members: np.ndarray, order: str, th: Thresholds = DEFAULT_THRESHOLDS
) -> int:
    """The object of `members` (indices) clearly the biggest or the smallest, or -1.

    `sizes` is (k, m): each row one measure of size a reader may judge by (the
    area; the area of the enclosing circle, for a reader who goes by extent).
    Clear: the same object leads under every measure, by at least `size_ratio`
    times every other member (for the smallest, every other is that many times
    it). A lone member is the extreme of nothing: -1.
    """
    if len(members) < 2:
        return -1
    a = sizes[:, members]
    if not np.isfinite(a).all() or (a <= 0).any():
        return -1
    ranked = np.argsort(-a if order == "biggest" else a, axis=1, kind="stable")
    if not (ranked[:, 0] == ranked[0, 0]).all():
        return -1
    lane = np.arange(len(a))
    first, second = a[lane, ranked[:, 0]], a[lane, ranked[:, 1]]
    big, small = (first, second) if order == "biggest" else (second, first)
    if (big < th.size_ratio * small).any():
        return -1
    return int(members[ranked[0, 0]])


def near_measures(
    xy: np.ndarray, radii: np.ndarray, order: str, width: int, height: int
) -> tuple[np.ndarray, float]:
    """(k, m) distances of every object to a corner, the center or an edge under each
    measure a reader may take, and the canvas side its margin is a fraction of.

    A point (a corner, the center): straight-line, city-block and the larger
    offset, each between centres and from the outline (the distance less the
    radius), straight-line first. An edge: the distance across it, from the centre
    and from the outline.
    """
    x, y = xy[:, 0], xy[:, 1]
    if order.endswith("edge"):
        side = order.split()[0]
        d = {"top": y, "bottom": height - y, "left": x, "right": width - x}[side]
        across = height if side in ("top", "bottom") else width
        return np.stack([d, np.maximum(d - radii, 0.0)]), float(across)
    if order == "center":
        px, py = width / 2, height / 2
    else:
        vertical, horizontal = order.split()[:2]
        px = 0.0 if horizontal == "left" else float(width)
        py = 0.0 if vertical == "top" else float(height)
    dx, dy = np.abs(x - px), np.abs(y - py)
    rows = []
    for d in (np.hypot(dx, dy), dx + dy, np.maximum(dx, dy)):
        rows += [d, np.maximum(d - radii, 0.0)]
    return np.stack(rows), float(min(width, height))


def near_leader(
    measures: np.ndarray, side: float, members: np.ndarray, th: Thresholds = DEFAULT_THRESHOLDS
) -> int:
    """The object of `members` clearly nearest, under every row of `measures`, or -1.

    Clear: the same object is nearest under every measure, and under each the
    runner-up is at least `point_margin` * `side` farther and `point_ratio`
    times farther: straight-line distances (the first two rows), or
    `point_ratio_other` times under the other measures of a point (city-block,
    the larger offset), which fewer readers take.
    """
    if len(members) < 2:
        return -1
    d = measures[:, members]
    part = np.argsort(d, axis=1, kind="stable")[:, :2]
    lane = np.arange(len(d))
    best, second = d[lane, part[:, 0]], d[lane, part[:, 1]]
    if not (part[:, 0] == part[0, 0]).all():
        return -1
    ratio = np.full(len(d), th.point_ratio_other)
    ratio[:2] = th.point_ratio
    if (second < ratio * best).any() or (second - best < th.point_margin * side).any():
        return -1
    return int(members[part[0, 0]])


def graded_scores(xy: np.ndarray, landmark: int, relation: str, power: float) -> np.ndarray:
    """The graded reader's score of every object for "REL of the landmark", up to a
    constant factor: angular acceptability times (1 / d) ** power (0 for the landmark).

    Two relations in one question ("below the red cross and to the left of the
    blue star") are read together by their product: the constant cancels in its
    ratio to the best.
    """
    ax, ay = direction_vector(relation)
    v = xy - xy[landmark]
    d = np.hypot(v[:, 0], v[:, 1])
    safe = np.where(d > 0, d, 1.0)
    theta = np.degrees(np.arccos(np.clip((v[:, 0] * ax + v[:, 1] * ay) / safe, -1.0, 1.0)))
    accept = np.clip(1.0 - theta / 90.0, 0.0, None)
    score = accept / safe**power
    score[landmark] = 0.0
    return score


def axis_angle(xy: np.ndarray, landmark: int, target: int, relation: str) -> float:
    """Degrees between the direction landmark -> target and the relation's axis."""
    ax, ay = direction_vector(relation)
    vx, vy = xy[target] - xy[landmark]
    d = math.hypot(vx, vy)
    if d == 0:
        return 180.0
    return math.degrees(math.acos(max(-1.0, min(1.0, (vx * ax + vy * ay) / d))))
