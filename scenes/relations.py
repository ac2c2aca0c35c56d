"""Global context and spatial relations between centroids (SPEC section 2).

Everything here is a function of centroids and the canvas size only, so that
the robot (perceived centroids) and the simulated human (true centroids)
compute the same regions and relations from their own data.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

#: Relation names, read "a is REL of b". Phrases live in core's templates.
ABOVE, BELOW, LEFT_OF, RIGHT_OF = "above", "below", "left of", "right of"
RELATIONS: tuple[str, ...] = (ABOVE, BELOW, LEFT_OF, RIGHT_OF)
INVERSE: dict[str, str] = {ABOVE: BELOW, BELOW: ABOVE, LEFT_OF: RIGHT_OF, RIGHT_OF: LEFT_OF}

#: Short display names of the nine regions, by index (row * 3 + col). The question
#: phrases ("in the top left corner of the scene", ...) are core's templates.
REGION_NAMES: tuple[str, ...] = (
    "top left",
    "top center",
    "top right",
    "center left",
    "center",
    "center right",
    "bottom left",
    "bottom center",
    "bottom right",
)

#: Half-width of each direction's cone; two cones overlap on the diagonals,
#: which is why a pair can have two relations and never more.
CONE_DEGREES = 67.5
#: Delaunay edges longer than this many median edge lengths join no neighbors:
#: they are the long hull edges that span empty space.
NEIGHBOR_EDGE_FACTOR = 2.0
#: A neighbour edge must survive any one centroid moving this far (px): perceived
#: centroids are within about 0.1 px of the truth, so 0.5 px leaves a wide margin.
STABLE_MOVE = 0.5

#: Axis of each relation as the direction of the vector from b to a, in image
#: coordinates (y grows downwards, so "above" points to -y).
_AXES: dict[str, tuple[float, float]] = {
    ABOVE: (0.0, -1.0),
    BELOW: (0.0, 1.0),
    LEFT_OF: (-1.0, 0.0),
    RIGHT_OF: (1.0, 0.0),
}


def region_of(x: float, y: float, width: int, height: int) -> int:
    """The 3 x 3 grid cell of a point, as row * 3 + col (0 is top left)."""
    row = min(2, max(0, math.floor(3 * y / height)))
    col = min(2, max(0, math.floor(3 * x / width)))
    return row * 3 + col


def regions(xy: np.ndarray, width: int, height: int) -> np.ndarray:
    """Region index of every centroid in an (m, 2) array."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    rows = np.clip(np.floor(3 * xy[:, 1] / height), 0, 2).astype(int)
    cols = np.clip(np.floor(3 * xy[:, 0] / width), 0, 2).astype(int)
    return rows * 3 + cols


def directions(ax: float, ay: float, bx: float, by: float) -> tuple[str, ...]:
    """The relations that hold for "a REL b", from the vector b -> a.

    A relation holds when that vector lies within CONE_DEGREES of its axis
    (inclusive, with a small tolerance for rounding).
    """
    dx, dy = ax - bx, ay - by
    norm = math.hypot(dx, dy)
    if norm == 0.0:
        return ()
    limit = math.cos(math.radians(CONE_DEGREES)) - 1e-12
    out = []
    for name in RELATIONS:
        ux, uy = _AXES[name]
        if (dx * ux + dy * uy) / norm >= limit:
            out.append(name)
    return tuple(out)


def delaunay_edges(xy: np.ndarray) -> list[tuple[int, int]]:
    """Edges (i < j) of the Delaunay triangulation of the points.

    Fewer than three points, or points all on one line, have no triangles; their
    triangulation is the path through the points in order along the line.
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    m = len(pts)
    if m < 2:
        return []
    centered = pts - pts.mean(axis=0)
    if m == 2 or np.linalg.matrix_rank(centered, tol=1e-9) < 2:
        _, _, vt = np.linalg.svd(centered, full_matrices=False)
        order = np.argsort(centered @ vt[0], kind="stable")
        return sorted(tuple(sorted((int(a), int(b)))) for a, b in itertools.pairwise(order))
    from scipy.spatial import Delaunay  # deferred: scipy is only needed here

    tri = Delaunay(pts)
    edges: set[tuple[int, int]] = set()
    for simplex in tri.simplices:
        a, b, c = (int(v) for v in simplex)
        for i, j in ((a, b), (b, c), (a, c)):
            edges.add((i, j) if i < j else (j, i))
    return sorted(edges)


def unstable_edges(xy: np.ndarray, move: float = STABLE_MOVE) -> set[tuple[int, int]]:
    """Delaunay edges (i < j) that moving one centroid by `move` pixels could flip or remove.

    Four nearly co-circular centroids (a grid of shapes, say) have two valid
    triangulations, and which one Delaunay picks depends on sub-pixel noise:
    the ground truth and the perceived centroids, 0.1 px apart, would then
    disagree about who neighbours whom. An interior edge (i, j) with opposite
    vertices k and l is Delaunay while the angles at k and l sum to at most
    180 degrees; moving one point by `move` changes that sum by at most
    move * (1/|pa| + 1/|pb|) radians for its two edges pa, pb in the quad
    (first order), so an edge whose slack is below the largest such change is
    unstable, and so is its flipped partner. A hull edge is unstable when its
    opposite vertex lies almost on it, and so is the edge that would close an
    almost straight corner of the boundary.
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(pts) < 4 or np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-9) < 2:
        return set()
    from scipy.spatial import Delaunay  # deferred, as in delaunay_edges

    tri = Delaunay(pts)
    out: set[tuple[int, int]] = set()

    def edge(a: int, b: int) -> tuple[int, int]:
        return (a, b) if a < b else (b, a)

    def dist(a: int, b: int) -> float:
        return max(float(np.hypot(*(pts[a] - pts[b]))), 1e-9)

    for t, simplex in enumerate(tri.simplices):
        for k in range(3):
            opp = int(simplex[k])
            a, b = int(simplex[(k + 1) % 3]), int(simplex[(k + 2) % 3])
            nb = int(tri.neighbors[t, k])
            slack_opp = move * (1 / dist(opp, a) + 1 / dist(opp, b))
            if nb < 0:
                if math.pi - _angle_at(pts, opp, a, b) <= slack_opp:
                    out.add(edge(a, b))
                continue
            if nb < t:
                continue  # each interior edge once
            other = int(next(v for v in tri.simplices[nb] if v not in (a, b)))
            slack = max(
                slack_opp,
                move * (1 / dist(other, a) + 1 / dist(other, b)),
                move * (1 / dist(a, opp) + 1 / dist(a, other)),
                move * (1 / dist(b, opp) + 1 / dist(b, other)),
            )
            total = _angle_at(pts, opp, a, b) + _angle_at(pts, other, a, b)
            if abs(math.pi - total) <= slack:
                out.add(edge(a, b))
                out.add(edge(opp, other))
    # The triangulation's boundary, collinear points included: at an almost
    # straight corner v, a small move inwards adds the edge between its two
    # boundary neighbours.
    around: dict[int, list[int]] = {}
    for t, simplex in enumerate(tri.simplices):
        for k in range(3):
            if tri.neighbors[t, k] < 0:
                a, b = int(simplex[(k + 1) % 3]), int(simplex[(k + 2) % 3])
                around.setdefault(a, []).append(b)
                around.setdefault(b, []).append(a)
    for v, (prev, nxt) in ((v, ends) for v, ends in around.items() if len(ends) == 2):
        slack = move * (1 / dist(v, prev) + 1 / dist(v, nxt))
        if math.pi - _angle_at(pts, v, prev, nxt) <= slack:
            out.add(edge(prev, nxt))
    return out


def _angle_at(pts: np.ndarray, apex: int, a: int, b: int) -> float:
    u, v = pts[a] - pts[apex], pts[b] - pts[apex]
    c = float(np.dot(u, v) / max(np.linalg.norm(u) * np.linalg.norm(v), 1e-18))
    return math.acos(max(-1.0, min(1.0, c)))


def neighbor_pairs(xy: np.ndarray) -> list[tuple[int, int]]:
    """Index pairs (i < j) of neighbors: stable Delaunay edges no longer than twice the median.

    Edges that a sub-pixel move could flip (`unstable_edges`) join no
    neighbours, and the median is taken over the stable edges, so that a
    scene's relations are the same for its true and its perceived centroids.
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    shaky = unstable_edges(pts)
    edges = [e for e in delaunay_edges(pts) if e not in shaky]
    if not edges:
        return []
    ij = np.array(edges)
    lengths = np.hypot(*(pts[ij[:, 0]] - pts[ij[:, 1]]).T)
    limit = NEIGHBOR_EDGE_FACTOR * float(np.median(lengths))
    return [e for e, length in zip(edges, lengths, strict=True) if length <= limit + 1e-9]


def relations(xy: np.ndarray) -> list[tuple[int, str, int]]:
    """Every relation "a REL b" between neighbors, as (a, REL, b) index triples.

    Both directions of a pair are listed ("a left of b" and "b right of a").
    """
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    out: list[tuple[int, str, int]] = []
    for i, j in neighbor_pairs(pts):
        for a, b in ((i, j), (j, i)):
            for rel in directions(pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1]):
                out.append((a, rel, b))
    out.sort(key=lambda t: (t[0], RELATIONS.index(t[1]), t[2]))
    return out


def relations_by_id(ids: Sequence[int], xy: np.ndarray) -> list[tuple[int, str, int]]:
    """`relations` with object ids in place of indices."""
    return [(ids[a], rel, ids[b]) for a, rel, b in relations(xy)]
