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


def neighbor_pairs(xy: np.ndarray) -> list[tuple[int, int]]:
    """Index pairs (i < j) of neighbors: Delaunay edges no longer than twice the median."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    edges = delaunay_edges(pts)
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
