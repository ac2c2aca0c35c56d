"""What a reply says, as claims about referents, and which objects each referent may mean.

A person answering "What is the label of the topmost object?" may say more
than its answer, or something else: "no, the last one was green" (the
previous question's object), "a pink heart, and the trapezoid itself is
orange" (a landmark of the question), "orange, and the one beside it is
pink" (another object), "my favourite colour is blue" (no object). The
reader of the reply (curiobot's nlu, through chat) hands core a tuple of
`Claim`s, each about one `Referent`; `resolve` says which objects of the
scene a referent may mean, and a claim is learned only when that is exactly
one object (SPEC: nothing the person did not assert about an object is ever
stored for it).

Resolution is the human reading's (core.readings.geometry), in reverse: a
question is clear when no reader could take it for another object; here a
description names an object only when every reader would take it for the
same one. So a description's labels must be labels the robot holds for that
object (judged by its perceived instances, as a landmark is); its place is
read as a grid cell grown by the region margin, its relation by the union of
the lenient readers, its extreme by the order margin. Whether the target
fits a description is read the other way, leniently: a reply that describes
the object asked about ("the leftmost circle is blue") need not use labels
the robot already holds, and a reader may place it a little differently.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from curiobot.core.answer import Answer
from curiobot.core.features import OBJECT
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.queries import Query
from curiobot.core.readings.geometry import (
    AXES,
    DEFAULT_THRESHOLDS,
    DIAGONALS,
    Thresholds,
    direction_table,
    grown_cells,
)

#: Referent kinds, as the reply reader names them.
TARGET, LANDMARK, PREVIOUS, OTHER, NONE = "target", "landmark", "previous", "other", "none"
REFERENTS: tuple[str, ...] = (TARGET, LANDMARK, PREVIOUS, OTHER, NONE)

_ROWS = {"top": 0, "center": 1, "bottom": 2}
_COLUMNS = {"left": 0, "center": 1, "right": 2}
#: Coordinate and sign of each extreme: the smallest value is the extreme.
_EXTREME_AXIS = {"left": (0, 1.0), "right": (0, -1.0), "top": (1, 1.0), "bottom": (1, -1.0)}
#: Relations that are no direction: the objects beside or near the landmark.
BESIDE, NEAR = "beside", "near"


@dataclass(frozen=True, slots=True)
class Description:
    """Words that pick out an object: labels, a part of the scene, an extreme, a relation.

    `labels` are (feature or "object", label) pairs; `row` ("top", "center",
    "bottom") and `column` ("left", "center", "right") a part of the scene;
    `extreme` and `rank` a count from one end ("leftmost": left, 1);
    `relation` a direction ("left of", "below right of", "beside", "near")
    from `anchor` ("target", "previous", "landmark") or from the one object
    `anchor_labels` name; `other` excludes the target; `plural` means more
    than one object, which never resolves to one. `text` is how the person
    said it.
    """

    text: str = ""
    labels: tuple[tuple[str, str], ...] = ()
    row: str | None = None
    column: str | None = None
    extreme: str | None = None
    rank: int = 1
    relation: str | None = None
    anchor: str | None = None
    anchor_labels: tuple[tuple[str, str], ...] = ()
    other: bool = False
    plural: bool = False


@dataclass(frozen=True, slots=True)
class Referent:
    """Who a claim is about: one of `REFERENTS`, and how the reply described it."""

    kind: str
    description: Description | None = None


@dataclass(frozen=True, slots=True)
class Claim:
    """Labels a reply asserts about one referent (`answer`), and those it denies.

    `hedged`: the person was not sure, so it is not learned before they confirm.
    """

    referent: Referent
    answer: Answer
    negated: tuple[tuple[str, str], ...] = ()
    hedged: bool = False


@dataclass(frozen=True, slots=True)
class Scope:
    """The objects a reply may refer back to: the question's target, the previous
    question's target (None before the second question), and the question's
    landmarks (ids of the objects its local items name)."""

    target: int
    previous: int | None = None
    landmarks: tuple[int, ...] = ()


def landmarks_of(kb: KnowledgeBase, query: Query) -> tuple[int, ...]:
    """The ids of the objects a question's local items name, each by all its labels."""
    target = kb.index_of(query.target)
    out: list[int] = []
    for item in query.context.local:
        for labels in (item.neighbor, item.other):
            if labels:
                named = _named(kb, labels) - {target}
                if len(named) == 1:
                    out.append(kb.ids[named.pop()])
    return tuple(dict.fromkeys(out))


def resolve(
    kb: KnowledgeBase,
    referent: Referent,
    scope: Scope,
    th: Thresholds = DEFAULT_THRESHOLDS,
) -> tuple[int, ...]:
    """The ids of the objects a referent may mean; exactly one when it names one.

    The target with a description is the target only if it fits that
    description leniently; otherwise the description is resolved as any other.
    """
    kind, d = referent.kind, referent.description
    if kind == NONE:
        return ()
    if kind == PREVIOUS:
        return () if scope.previous is None else (scope.previous,)
    if kind == TARGET and (d is None or fits_target(kb, d, scope, th)):
        return (scope.target,)
    if d is None or d.plural:
        return ()
    if kind == LANDMARK and scope.landmarks and not _says_more_than_labels(d):
        named = [o for o in scope.landmarks if kb.index_of(o) in _named(kb, d.labels)]
        if len(named) == 1:
            return (named[0],)
    exclude = {scope.target} if (d.other or kind in (LANDMARK, OTHER)) else set()
    mask = _mask(kb, d, scope, th, lenient=False)
    if mask is None:
        return ()
    for oid in exclude:
        mask[kb.index_of(oid)] = False
    return tuple(kb.ids[j] for j in np.flatnonzero(mask))


def fits_target(
    kb: KnowledgeBase, d: Description, scope: Scope, th: Thresholds = DEFAULT_THRESHOLDS
) -> bool:
    """Whether some reader could take a description for the object asked about.

    Labels the robot does not hold for the target may be what the reply
    teaches ("the leftmost circle" of an object whose shape is unknown), so
    only a held label that differs rules it out.
    """
    if d.other:
        return False  # ("both circles" may be the target and another: the plural is no bar)
    mask = _mask(kb, d, scope, th, lenient=True)
    return mask is not None and bool(mask[kb.index_of(scope.target)])


def _says_more_than_labels(d: Description) -> bool:
    return bool(d.row or d.column or d.extreme or d.relation or d.rank > 1)


def _named(kb: KnowledgeBase, labels: Sequence[tuple[str, str]]) -> set[int]:
    """Indices of the objects that hold every one of these labels."""
    mask = _label_mask(kb, labels, lenient=False)
    return {int(j) for j in np.flatnonzero(mask)}


def _label_mask(
    kb: KnowledgeBase, labels: Sequence[tuple[str, str]], *, lenient: bool
) -> np.ndarray:
    mask = np.ones(kb.m, dtype=bool)
    names = [f.name for f in kb.features]
    for kind, label in labels:
        if kind == OBJECT:
            held = [kb.label_of(oid) for oid in kb.ids]
        elif kind in names:
            i = names.index(kind)
            held = [kb.feature_label_at(i, j) for j in range(kb.m)]
        else:
            continue  # a feature this session does not learn says nothing here
        mask &= np.array([h == label or (lenient and h is None) for h in held], dtype=bool)
    return mask


def _mask(
    kb: KnowledgeBase, d: Description, scope: Scope, th: Thresholds, *, lenient: bool
) -> np.ndarray | None:
    """The objects that fit a description; None when it cannot be read (an anchor
    that names no single object, a relation with no direction)."""
    mask = _label_mask(kb, d.labels, lenient=lenient)
    width, height = kb.scene.width, kb.scene.height
    if d.row is not None or d.column is not None:
        cells = grown_cells(kb.xy, width, height, th.region_margin)
        rows = [_ROWS[d.row]] if d.row in _ROWS else [0, 1, 2]
        columns = [_COLUMNS[d.column]] if d.column in _COLUMNS else [0, 1, 2]
        place = np.zeros(kb.m, dtype=bool)
        for r in rows:
            for c in columns:
                place |= cells[r * 3 + c]
        mask &= place
    if d.relation is not None:
        anchor = _anchor(kb, d, scope)
        if anchor is None:
            return None
        related = _related(kb, d.relation, anchor, th)
        if related is None:
            return None
        mask &= related
    if d.extreme is not None:
        mask = _extreme(kb, mask, d.extreme, d.rank, th, lenient=lenient)
    return mask


def _anchor(kb: KnowledgeBase, d: Description, scope: Scope) -> int | None:
    """The index of the object a description's relation starts from, if one."""
    if d.anchor == TARGET:
        return kb.index_of(scope.target)
    if d.anchor == PREVIOUS:
        return None if scope.previous is None else kb.index_of(scope.previous)
    if d.anchor == LANDMARK:
        return kb.index_of(scope.landmarks[0]) if len(scope.landmarks) == 1 else None
    if d.anchor_labels:
        named = _named(kb, d.anchor_labels)
        return named.pop() if len(named) == 1 else None
    return None


def _related(kb: KnowledgeBase, relation: str, anchor: int, th: Thresholds) -> np.ndarray | None:
    """The objects some lenient reader may take for "REL of the anchor" (anchor excluded).

    "beside" and "near" have no axis: near is every object not much farther
    from the anchor than its nearest one (the wide-cone reader's distance
    ratio); beside is near and to the left or the right.
    """
    if relation in (BESIDE, NEAR):
        d = np.hypot(*(kb.xy - kb.xy[anchor]).T)
        d[anchor] = np.inf
        if not np.isfinite(d).any():
            return np.zeros(kb.m, dtype=bool)
        near = d <= th.distance_ratio * d.min() + 1e-9
        if relation == NEAR:
            return near
        return near & (
            _direction(kb, "left of", anchor, th) | _direction(kb, "right of", anchor, th)
        )
    if relation not in AXES and relation not in DIAGONALS:
        return None
    return _direction(kb, relation, anchor, th)


def _direction(kb: KnowledgeBase, relation: str, anchor: int, th: Thresholds) -> np.ndarray:
    parts = DIAGONALS.get(relation, (relation,))
    triples = kb.relations
    paper = np.ones(kb.m, dtype=bool)
    for part in parts:
        paper &= np.array([(o, part, anchor) in triples for o in range(kb.m)], dtype=bool)
    table = direction_table(kb.xy, relation, paper[None, :], th, np.array([anchor]))
    # The readers of people's words: the wide-cone and the graded one. (The paper
    # reader, the robot's own neighbour graph, is no way a person speaks.)
    lenient = table.masks[1:3, 0].any(axis=0)
    lenient[anchor] = False
    return lenient


def _extreme(
    kb: KnowledgeBase, mask: np.ndarray, end: str, rank: int, th: Thresholds, *, lenient: bool
) -> np.ndarray:
    """Of the objects in `mask`, the `rank`-th from one end of the scene.

    Strictly, only an object whose rank no reader doubts: the gaps around it
    along the axis are all at least the order margin. Leniently, every object
    within the order margin of the rank-th position.
    """
    coord, sign = _EXTREME_AXIS[end]
    side = kb.scene.width if coord == 0 else kb.scene.height
    margin = th.order_margin * side
    members = np.flatnonzero(mask)
    out = np.zeros(kb.m, dtype=bool)
    if len(members) < rank:
        return out
    values = sign * kb.xy[members, coord]
    order = np.argsort(values, kind="stable")
    ranked, sorted_values = members[order], values[order]
    at = sorted_values[rank - 1]
    if lenient:
        out[members[np.abs(values - at) <= margin]] = True
        return out
    gaps = np.diff(sorted_values)
    needed = gaps[: min(rank, len(gaps))]
    if (needed >= margin).all():
        out[ranked[rank - 1]] = True
    return out
