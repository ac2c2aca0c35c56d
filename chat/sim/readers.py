"""Models of how a person reads a question, for the simulated human.

People looking at the picture do not share one reading of "to the left of",
"in the top left corner" or "the leftmost". The simulated human's panel
(`chat.sim.oracle.Oracle(panel=...)`) reads every question with several of these
models and answers only when all of them resolve it to the same single object.

The models are the simulated human's own, written apart from core's readings
(`curiobot.core.readings`) and with parameters of their own, so that a
question core believes clear is tested against readers it does not know:

- `PaperReader`: the paper's semantics (Sec. 3.1), exact cells and Delaunay
  neighbours, and the literal reading of the phrases beyond it (the exact
  extreme, the exact nearest object, the exact biggest by area, the exact
  nearest to a corner by straight-line distance);
- `NearestReader`: takes "REL of X" as the object nearest to X within a cone
  of the direction, regions as the exact cells, and can measure by outlines
  instead of centroids (the left edge for "leftmost", the gap for "closest"),
  distances to a corner by another metric (city-block, or the larger offset:
  "most in the corner"), and size by extent (the smallest circle around the shape) not area;
- `GradedReader`: scores every object, angle against distance (spatial
  templates, Logan & Sadler 1996; the attention vector sum, Regier & Carlson
  2001), and is unsure when the runner-up scores close to the best.

Every reader works on truth geometry (`SceneGeometry`), never on what the
robot perceives.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import product
from types import MappingProxyType
from typing import TYPE_CHECKING, Protocol

import numpy as np

from curiobot.scenes.relations import regions, relations
from curiobot.scenes.sizes import truth_sizes

if TYPE_CHECKING:
    from curiobot.chat.sim.oracle import Context, Description, LocalItem
    from curiobot.scenes.model import Scene

#: Axis of each direction as the vector landmark -> object (y grows downwards).
_AXES = {"above": (0.0, -1.0), "below": (0.0, 1.0), "left of": (-1.0, 0.0), "right of": (1.0, 0.0)}
_DIAGONALS = {
    "above left of": ("above", "left of"),
    "above right of": ("above", "right of"),
    "below left of": ("below", "left of"),
    "below right of": ("below", "right of"),
}
CLOSEST, BETWEEN = "closest to", "between"
#: Coordinate and sign for each order direction: rank 1 has the smallest sign * coordinate.
_ORDER = {"left": (0, 1.0), "right": (0, -1.0), "top": (1, 1.0), "bottom": (1, -1.0)}
#: Orders by size, and by nearness to a corner, the center or an edge (extremes only).
_SIZES = ("biggest", "smallest")
_CORNERS = {
    "top left corner": (0.0, 0.0),
    "top right corner": (1.0, 0.0),
    "bottom left corner": (0.0, 1.0),
    "bottom right corner": (1.0, 1.0),
    "center": (0.5, 0.5),
}
_EDGES = {"top edge": "top", "bottom edge": "bottom", "left edge": "left", "right edge": "right"}


def _axis(relation: str) -> tuple[float, float]:
    if relation in _AXES:
        return _AXES[relation]
    a, b = _DIAGONALS[relation]
    x, y = _AXES[a][0] + _AXES[b][0], _AXES[a][1] + _AXES[b][1]
    n = math.hypot(x, y)
    return (x / n, y / n)


@dataclass(frozen=True)
class SceneGeometry:
    """What a person sees: every object's place, size, color and shape (truth).

    `labels` are each object's true feature labels ({"color": "red", "shape":
    "circle", "size": "large"}); `radius` its drawn circumradius.
    """

    ids: tuple[int, ...]
    xy: np.ndarray
    radius: np.ndarray
    labels: tuple[Mapping[str, str], ...]
    width: int
    height: int
    cells: np.ndarray
    #: (object index, relation) -> indices n with "object REL n" (the paper's relations).
    related: dict[tuple[int, str], frozenset[int]] = field(default_factory=dict)
    #: Each object's area, and the radius of the smallest circle around it (its
    #: extent), from its true outline: what "the biggest" compares.
    area: np.ndarray = field(default_factory=lambda: np.zeros(0))
    extent: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: Answers of `fitting` and `related_to`, kept for the life of this geometry: the
    #: panel asks them again for every question and landmark choice of a conversation,
    #: and they depend only on the (immutable) scene, so they never go stale.
    _fitting: dict[Description, tuple[int, ...]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _related_to: dict[tuple[int, str], frozenset[int]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    @classmethod
    def of(cls, scene: Scene) -> SceneGeometry:
        import cv2

        from curiobot.scenes.shapes import outline, polygon_area_centroid

        xy = np.array([(o.x, o.y) for o in scene.objects], dtype=float).reshape(-1, 2)
        outlines = [outline(o.shape, o.scale, o.rotation, o.x, o.y) for o in scene.objects]
        area = np.array([abs(polygon_area_centroid(p)[0]) for p in outlines], dtype=float)
        extent = np.array(
            [cv2.minEnclosingCircle(np.asarray(p, dtype=np.float32))[1] for p in outlines],
            dtype=float,
        )
        related: dict[tuple[int, str], set[int]] = {}
        for a, rel, b in relations(xy):
            related.setdefault((a, rel), set()).add(b)
        return cls(
            ids=tuple(o.id for o in scene.objects),
            xy=xy,
            radius=np.array([o.scale for o in scene.objects], dtype=float),
            labels=tuple(
                MappingProxyType({"color": o.color, "shape": o.shape, "size": size})
                for o, size in zip(scene.objects, truth_sizes(scene), strict=True)
            ),
            width=scene.width,
            height=scene.height,
            cells=regions(xy, scene.width, scene.height),
            related={k: frozenset(v) for k, v in related.items()},
            area=area,
            extent=extent,
        )

    @property
    def m(self) -> int:
        return len(self.ids)

    def fitting(self, description: Description) -> tuple[int, ...]:
        """Indices of the objects a description fits, in ascending order."""
        found = self._fitting.get(description)
        if found is None:
            found = tuple(i for i in range(self.m) if description.fits(self.labels[i]))
            self._fitting[description] = found
        return found

    def related_to(self, landmark: int, relation: str) -> frozenset[int]:
        """Indices i with "i REL landmark" (the paper's relations): `related` read backwards,
        so that a reader filters a pool by one set lookup per object."""
        key = (landmark, relation)
        found = self._related_to.get(key)
        if found is None:
            found = frozenset(
                i for i in range(self.m) if landmark in self.related.get((i, relation), ())
            )
            self._related_to[key] = found
        return found

    def in_band(self, i: int, band: int) -> bool:
        """Whether object i's cell is in a row (band 0-2) or a column (3-5) of the grid."""
        row, col = divmod(int(self.cells[i]), 3)
        return row == band if band < 3 else col == band - 3

    def distances(self, i: int) -> np.ndarray:
        d = np.hypot(*(self.xy - self.xy[i]).T)
        d[i] = np.inf
        return d

    def angles(self, landmark: int, relation: str) -> np.ndarray:
        """Degrees between each object's direction from the landmark and the relation's axis."""
        ax, ay = _axis(relation)
        v = self.xy - self.xy[landmark]
        d = np.hypot(v[:, 0], v[:, 1])
        cos = (v[:, 0] * ax + v[:, 1] * ay) / np.where(d > 0, d, 1.0)
        theta = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        theta[landmark] = 180.0
        return theta


class PersonModel(Protocol):
    """A way of reading a question: which objects a person takes it to mean."""

    name: str

    def resolve(self, context: Context, geo: SceneGeometry) -> tuple[int, ...]:
        """Indices of the objects this reader could mean (one when sure)."""


def _landmark_choices(context: Context, geo: SceneGeometry) -> list[tuple[tuple[int, ...], ...]]:
    """Every way of picking the landmarks of the local items (one per description)."""
    per_item: list[list[tuple[int, ...]]] = []
    for item in context.local_items:
        firsts = geo.fitting(item.neighbor)
        if item.other is None:
            per_item.append([(n,) for n in firsts])
        else:
            seconds = geo.fitting(item.other)
            per_item.append([(a, b) for a in firsts for b in seconds if a != b])
    return [tuple(choice) for choice in product(*per_item)]


def _between(geo: SceneGeometry, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
    """(position along a -> b, offset from the line as a fraction of |ab|) of every object."""
    ab = geo.xy[b] - geo.xy[a]
    length2 = max(float(ab @ ab), 1e-12)
    rel = geo.xy - geo.xy[a]
    u = (rel @ ab) / length2
    offset = np.abs(rel[:, 0] * ab[1] - rel[:, 1] * ab[0]) / length2
    return u, offset


def _base(context: Context, geo: SceneGeometry, in_region: Callable[[int, int], bool]) -> list[int]:
    """Objects that fit the head and every global item (regions, and bands read as
    the exact rows and columns of cells)."""
    regions = [g.region for g in context.global_items]
    bands = [b.band for b in context.band_items]
    return [
        i
        for i in geo.fitting(context.head)
        if all(in_region(i, r) for r in regions) and all(geo.in_band(i, b) for b in bands)
    ]


def _exact_pools(
    context: Context, geo: SceneGeometry
) -> Iterator[tuple[tuple[tuple[int, ...], ...], list[int]]]:
    """For every way of picking the landmarks, the objects that fit the head and the exact
    cells of the global items, landmarks left out."""
    base = _base(context, geo, lambda i, r: int(geo.cells[i]) == r)
    for choice in _landmark_choices(context, geo):
        used = {n for pick in choice for n in pick}
        yield choice, [i for i in base if i not in used]


def _size(geo: SceneGeometry, size_by: str) -> np.ndarray:
    """What a reader compares for "the biggest": the area, or the extent (the area of
    the smallest circle around the shape)."""
    return geo.area if size_by == "area" else np.pi * geo.extent**2


def _near_distance(
    geo: SceneGeometry, order: str, metric: str = "euclid", outline: bool = False
) -> np.ndarray:
    """Every object's distance to a corner, the center or an edge of the scene:
    straight-line ("euclid"), city-block ("city") or the larger offset ("max")
    from a point; across an edge; from the outline (less the radius) if `outline`."""
    x, y = geo.xy[:, 0], geo.xy[:, 1]
    if order in _EDGES:
        side = _EDGES[order]
        d = {"top": y, "bottom": geo.height - y, "left": x, "right": geo.width - x}[side]
    else:
        fx, fy = _CORNERS[order]
        dx, dy = np.abs(x - fx * geo.width), np.abs(y - fy * geo.height)
        d = {"euclid": np.hypot(dx, dy), "city": dx + dy, "max": np.maximum(dx, dy)}[metric]
    return np.maximum(d - geo.radius, 0.0) if outline else d


def _rank(
    pool: Sequence[int],
    geo: SceneGeometry,
    direction: str,
    rank: int,
    outline: bool = False,
    *,
    metric: str = "euclid",
    size_by: str = "area",
) -> list[int]:
    """The object(s) of `pool` at `rank` of an order (exact; ties kept): from a side
    of the scene, by size, or by nearness to a corner, the center or an edge."""
    if len(pool) < rank:
        return []
    if direction in _ORDER:
        coord, sign = _ORDER[direction]
        values = {i: sign * geo.xy[i, coord] - (geo.radius[i] if outline else 0.0) for i in pool}
    elif direction in _SIZES:
        size = _size(geo, size_by)
        sign = -1.0 if direction == "biggest" else 1.0
        values = {i: sign * float(size[i]) for i in pool}
    else:
        d = _near_distance(geo, direction, metric, outline)
        values = {i: float(d[i]) for i in pool}
    ordered = sorted(pool, key=lambda i: values[i])
    chosen = values[ordered[rank - 1]]
    return [i for i in pool if math.isclose(values[i], chosen)]


@dataclass(frozen=True)
class PaperReader:
    """The paper's reading: regions are exact cells, relations Delaunay neighbours within
    67.5 degrees; a diagonal is both of its relations; superlatives ("closest to",
    "leftmost") are exact; "between" is a band of `between_band` |AB| about the segment."""

    name: str = "paper"
    between_band: float = 0.3

    def resolve(self, context: Context, geo: SceneGeometry) -> tuple[int, ...]:
        out: set[int] = set()
        for choice, pool in _exact_pools(context, geo):
            closest: list[tuple[int, ...]] = []
            for item, pick in zip(context.local_items, choice, strict=True):
                if item.relation == CLOSEST:
                    closest.append(pick)
                else:
                    fits = self._fits(item, pick, geo)
                    pool = [i for i in pool if fits(i)]
            for (landmark,) in closest:
                if pool:
                    d = geo.distances(landmark)
                    best = min(d[i] for i in pool)
                    pool = [i for i in pool if math.isclose(d[i], best)]
            if context.order is not None:
                pool = _rank(pool, geo, context.order.direction, context.order.rank)
            out.update(pool)
        return tuple(sorted(out))

    def _fits(
        self, item: LocalItem, pick: tuple[int, ...], geo: SceneGeometry
    ) -> Callable[[int], bool]:
        """Whether an object is "REL pick" for one local item, as a test of its index.

        The band of "between" is measured once per landmark pair, not once per
        object; a relation is "i REL n" for each of its relations (both of a
        diagonal's), looked up in `related_to`.
        """
        if item.relation == BETWEEN:
            u, offset = _between(geo, *pick)
            band = self.between_band
            return lambda i: bool(0.0 < u[i] < 1.0 and offset[i] <= band)
        rels = _DIAGONALS.get(item.relation, (item.relation,))
        sets = [geo.related_to(pick[0], rel) for rel in rels]
        return frozenset.intersection(*sets).__contains__


@dataclass(frozen=True)
class NearestReader:
    """Reads "REL of X" as the object nearest to X within `cone` degrees of the axis
    (`diagonal_cone` of a diagonal); regions as the exact cells; "between" as the object
    nearest to the segment's line within a band. With `outline`, extremes and
    distances are measured by the shapes' outlines (circumradius), not their middles."""

    name: str = "nearest"
    cone: float = 55.0
    diagonal_cone: float = 40.0
    outline: bool = False
    between_band: float = 0.35
    #: Distances to a corner or the center: "euclid", "city" or "max" (see _near_distance).
    metric: str = "euclid"
    #: "the biggest" by "area" or by "extent" (the smallest circle around the shape).
    size_by: str = "area"

    def resolve(self, context: Context, geo: SceneGeometry) -> tuple[int, ...]:
        out: set[int] = set()
        for choice, pool in _exact_pools(context, geo):
            cost = dict.fromkeys(pool, 0.0)
            superlative = False
            for item, pick in zip(context.local_items, choice, strict=True):
                if item.relation == BETWEEN:
                    u, offset = _between(geo, *pick)
                    pool = [i for i in pool if 0.0 < u[i] < 1.0 and offset[i] <= self.between_band]
                    for i in pool:
                        cost[i] += float(offset[i])
                    superlative = True
                    continue
                d = self._gaps(geo, pick[0])
                if item.relation != CLOSEST:
                    limit = self.diagonal_cone if item.relation in _DIAGONALS else self.cone
                    theta = geo.angles(pick[0], item.relation)
                    pool = [i for i in pool if theta[i] <= limit]
                for i in pool:
                    cost[i] += float(d[i])
                superlative = True
            if context.order is not None:
                order = context.order
                pool = _rank(pool, geo, order.direction, order.rank, self.outline,
                             metric=self.metric, size_by=self.size_by)  # fmt: skip
            elif superlative and pool:
                best = min(cost[i] for i in pool)
                pool = [i for i in pool if math.isclose(cost[i], best)]
            out.update(pool)
        return tuple(sorted(out))

    def _gaps(self, geo: SceneGeometry, landmark: int) -> np.ndarray:
        d = geo.distances(landmark)
        if self.outline:
            d = np.maximum(d - geo.radius - geo.radius[landmark], 0.0)
        return d


@dataclass(frozen=True)
class GradedReader:
    """Scores every object and takes the best, unsure when the runner-up scores at
    least `unsure` of the best.

    Directions: the angular acceptability, linear from 1 on the axis to 0 at
    90 degrees, times (d_nearest / d) ** `distance_power`, d_nearest the
    distance of the nearest object within 90 degrees. Regions: 1 inside the
    cell, falling to 0 at `region_soft` of the canvas side outside it (a row or
    a column likewise, across its edges). "closest to": (d_nearest / d) ** 2.
    "between": falls from 1 on the segment to 0 at `between_band` |AB| from it.
    Extremes: exp(-lag / (`order_soft` side)), lag the distance behind the
    extreme object; ordinals are counted exactly. "The biggest": size / the
    largest size (by `size_by`); "the smallest" the inverse. "Nearest the top
    left corner" (a corner, the center, an edge): (d_nearest / d) ** 2.
    """

    name: str = "graded"
    distance_power: float = 0.5
    unsure: float = 0.8
    region_soft: float = 0.05
    between_band: float = 0.4
    order_soft: float = 0.03
    size_by: str = "area"

    def resolve(self, context: Context, geo: SceneGeometry) -> tuple[int, ...]:
        head = geo.fitting(context.head)
        best_of: dict[int, float] = {}
        for choice in _landmark_choices(context, geo):
            used = {n for pick in choice for n in pick}
            pool = [i for i in head if i not in used]
            score = dict.fromkeys(pool, 1.0)
            for g in context.global_items:
                for i in pool:
                    score[i] *= self._region(geo, i, g.region)
            for b in context.band_items:
                for i in pool:
                    score[i] *= self._band(geo, i, b.band)
            for item, pick in zip(context.local_items, choice, strict=True):
                part = self._local(geo, item, pick, pool)
                for i in pool:
                    score[i] *= part[i]
            if context.order is not None:
                # Order among the objects this reader takes to fit the rest.
                top = max(score.values(), default=0.0)
                scope = [i for i in pool if top > 0 and score[i] >= 0.5 * top]
                self._order(geo, context.order.direction, context.order.rank, scope, score)
            for i, s in score.items():
                best_of[i] = max(best_of.get(i, 0.0), s)
        if not best_of:
            return ()
        best = max(best_of.values())
        if best <= 0.0:
            return ()
        return tuple(sorted(i for i, s in best_of.items() if s >= self.unsure * best))

    def _region(self, geo: SceneGeometry, i: int, region: int) -> float:
        row, col = divmod(region, 3)
        x, y = geo.xy[i]
        dx = max(col * geo.width / 3 - x, x - (col + 1) * geo.width / 3, 0.0) / geo.width
        dy = max(row * geo.height / 3 - y, y - (row + 1) * geo.height / 3, 0.0) / geo.height
        return max(0.0, 1.0 - max(dx, dy) / self.region_soft)

    def _band(self, geo: SceneGeometry, i: int, band: int) -> float:
        coord, side, k = (1, geo.height, band) if band < 3 else (0, geo.width, band - 3)
        v = geo.xy[i, coord]
        d = max(k * side / 3 - v, v - (k + 1) * side / 3, 0.0) / side
        return max(0.0, 1.0 - d / self.region_soft)

    def _local(
        self, geo: SceneGeometry, item: LocalItem, pick: tuple[int, ...], pool: list[int]
    ) -> np.ndarray:
        if item.relation == BETWEEN:
            u, offset = _between(geo, *pick)
            inside = (u >= 0.0) & (u <= 1.0)
            return np.where(inside, np.clip(1.0 - offset / self.between_band, 0.0, None), 0.0)
        d = geo.distances(pick[0])
        if item.relation == CLOSEST:
            near = min((d[i] for i in pool), default=np.inf)
            return (near / d) ** 2
        theta = geo.angles(pick[0], item.relation)
        accept = np.clip(1.0 - theta / 90.0, 0.0, None)
        near = min((d[i] for i in range(geo.m) if accept[i] > 0), default=np.inf)
        return accept * (near / d) ** self.distance_power

    def _order(
        self, geo: SceneGeometry, direction: str, rank: int, scope: list[int], score: dict
    ) -> None:
        """Weigh each object by its place in the order among `scope`; objects outside
        the scope drop out."""
        if rank > 1:
            keep = set(_rank(scope, geo, direction, rank))
            for i in score:
                score[i] *= 1.0 if i in keep else 0.0
            return
        inside = set(scope)
        if direction not in _ORDER:
            if direction in _SIZES:
                size = _size(geo, self.size_by)
                best = max((size[i] for i in scope), default=0.0)
                low = min((size[i] for i in scope), default=0.0)
                weight = {
                    i: (size[i] / best if direction == "biggest" else low / size[i])
                    if size[i] > 0 and best > 0
                    else 0.0
                    for i in scope
                }
            else:
                d = _near_distance(geo, direction)
                near = min((d[i] for i in scope), default=0.0)
                weight = {i: (near / d[i]) ** 2 if d[i] > 0 else 1.0 for i in scope}
            for i in score:
                score[i] *= weight.get(i, 0.0)
            return
        coord, sign = _ORDER[direction]
        side = geo.width if coord == 0 else geo.height
        extreme = min((sign * geo.xy[i, coord] for i in scope), default=0.0)
        for i in score:
            lag = max(0.0, sign * geo.xy[i, coord] - extreme)
            score[i] *= math.exp(-lag / (self.order_soft * side)) if i in inside else 0.0


#: The simulated human's default panel: the paper's reading, a nearest-in-direction
#: reader and a graded reader.
DEFAULT_PANEL: tuple[PersonModel, ...] = (PaperReader(), NearestReader(), GradedReader())
