"""The human reading: only questions that every reasonable reader resolves to one object.

A description is **clear** when its target fits it under a strict reading and
no other object fits it under any lenient reading (`core.readings.geometry`).
For each lenient reader R the objects that fit every item of the question are
S_R (items are joined by AND, each read by R); x, the number of matches, is
|S_paper | S_wide | S_graded|, and only questions with x = 1 are candidates.

The items a question can use, beyond the paper's:
- **definite landmarks**: a phrase that names a landmark ("the red object",
  "the cross", "the red cross") must fit exactly one object, judged by the
  instances the robot perceives (Dale & Haddock 1991). A landmark is named by
  all of its known labels, which is definite whenever any part of it is;
  two items of one question never name the same landmark;
- **directions** without the neighbour graph, diagonals read as quadrants;
- **regions** with margins;
- **order items**: extremes and ordinals over the objects that fit the head
  ("the leftmost red object", "the second object from the top"), also within
  the target's region ("the bottommost circle in the top right corner of the
  scene", "the second object from the right in the top right corner of the
  scene");
- **"closest to"** and **"between"**, which name landmarks.

Candidates are minimal: a clear context that contains a smaller clear one says
nothing more and is left out, so every candidate is a shortest clear
description of its kind. Every candidate has x = 1, so gamma is the same for
all of them and the strategies choose by beta, level and chance.

A failed question bars every candidate whose lenient objects are the same as
its own, whatever their wording, until the knowledge changes: with x = 1 that
is every question about the same object.

Incremental. Geometry (who is whose nearest neighbour to the left, who is
between whom) does not depend on knowledge and is computed once, for every
object as a landmark, in a few vectorised passes. An answer only adds labels,
so clear contexts stay clear; after an answer only the objects whose labels
changed, and the targets of those objects as landmarks, are described anew. A
label that is removed (undo, forget) or given to a second instance changes what
existing phrases fit, and rebuilds everything.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from itertools import combinations
from typing import ClassVar

import numpy as np

from curiobot.core.features import OBJECT
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.queries import (
    KINDS,
    MAX_LEVEL,
    NEAR_ORDERS,
    ORDER_DIRECTIONS,
    SIZE_ORDERS,
    Context,
    Description,
    LocalItem,
    OrderItem,
    Query,
)
from curiobot.core.readings.base import ReadingIndex
from curiobot.core.readings.geometry import (
    BETWEEN,
    CLOSEST,
    DEFAULT_THRESHOLDS,
    DIAGONALS,
    DIRECTIONS,
    Thresholds,
    axis_angle,
    between_masks,
    direction_table,
    graded_scores,
    grown_bands,
    grown_cells,
    near_leader,
    near_measures,
    order_ranks,
    proximity_targets,
    region_readings,
    size_extreme,
    strict_bands,
)
from curiobot.scenes.descriptor import LEGACY_FEATURES
from curiobot.scenes.model import PerceivedScene
from curiobot.scenes.sizes import SIZE_NAMES, perceived_sizes

#: Where a shape descriptor holds its disc fill (area / minimum enclosing circle).
_DISC_FILL = LEGACY_FEATURES.index("disc_fill")

#: gamma(1): every human-reading candidate has x = 1.
_GAMMA_ONE = 0.5
#: Local items in a question's text: directions first, then proximity, then betweenness.
_LOCAL_ORDER = {name: k for k, name in enumerate((*DIRECTIONS, CLOSEST, BETWEEN))}
_KIND_CODE = {(k.n_self, k.glob, k.n_local, k.order, k.band): code for code, k in enumerate(KINDS)}
#: The size words said of what the robot perceives (never "medium": where three
#: sizes are seen, a reader may take a medium object for either of the others).
_SAID_SIZES = ("small", "large")
#: Scope codes of an order item: none, a cell (0-8), a band of the grid (BAND0 + 0-5).
_NO_SCOPE, _BAND0 = -1, 9

Part = tuple[int, str]  # (slot, label): slot i < n is feature i, slot n the object label


#: The middle cell of the 3 x 3 grid of regions ("in the center of the scene").
CENTER_CELL = 4


def _bits(mask: np.ndarray) -> int:
    """A bool vector as a Python int bitset (bit j is object j)."""
    packed = np.packbits(np.asarray(mask, dtype=bool), bitorder="little")
    return int.from_bytes(packed.tobytes(), "little")


def _unbits(bits: int, m: int) -> np.ndarray:
    """A Python int bitset as a bool vector of m objects (the inverse of `_bits`)."""
    raw = np.frombuffer(bits.to_bytes((m + 7) // 8, "little"), dtype=np.uint8)
    return np.unpackbits(raw, bitorder="little")[:m].astype(bool)


def _extent_areas(scene: PerceivedScene, areas: np.ndarray) -> np.ndarray:
    """Each object's enclosing-circle area, from its area and the disc fill its shape
    descriptor holds (area / minimum enclosing circle); NaN where none was measured."""
    out = np.full(len(areas), np.nan)
    for j, o in enumerate(scene.objects):
        desc = o.shape_descriptor
        if len(desc) > _DISC_FILL and desc[_DISC_FILL] > 0:
            out[j] = areas[j] / desc[_DISC_FILL]
    return out


def _members(bits: int, m: int) -> np.ndarray:
    """The indices of a bitset's objects."""
    return np.flatnonzero(_unbits(bits, m)).astype(np.int64)


@dataclass(frozen=True, slots=True)
class _Item:
    """One context item for one target: its atoms (for minimality), its lenient
    objects under each reader, and how it reads in a Context."""

    atoms: frozenset[tuple]
    masks: tuple[int, int, int, int]  # per reader of geometry.READERS
    landmarks: frozenset[int] = frozenset()
    local: LocalItem | None = None
    parts: tuple[Part, ...] = ()  # a head's labels
    #: A direction's (relation, landmark), for the graded reader's product over items.
    graded: tuple[str, int] | None = None
    #: False for a relation the target fits strictly without being the nearest object
    #: in that direction: it is said only beside other items, as a filter.
    alone: bool = True


@dataclass(frozen=True, slots=True)
class _Row:
    """A clear candidate context of one target."""

    context: Context
    kind: int
    lenient: int


class HumanIndex(ReadingIndex):
    """Every clear candidate (context, type) of a knowledge base under the human reading.

    It offers the candidate index's interface that the engine uses (`sync`,
    `candidate_rows`, the per-row columns, `query`, `mark_failed`).
    """

    COLUMNS: ClassVar[Mapping[str, int]] = {
        "targets": 0, "kinds": 1, "x": 2, "levels": 3, "gammas": 4,
    }  # fmt: skip

    def __init__(
        self,
        kb: KnowledgeBase,
        *,
        max_level: int = MAX_LEVEL,
        use_global: bool = True,
        thresholds: Thresholds = DEFAULT_THRESHOLDS,
    ) -> None:
        super().__init__(kb, max_level=max_level, use_global=use_global)
        self.th = thresholds
        self._xy = np.asarray(kb.xy, dtype=float).reshape(-1, 2)
        self._width, self._height = kb.scene.width, kb.scene.height
        areas = np.array([o.area for o in kb.scene.objects], dtype=float)
        self._radii = np.sqrt(np.maximum(areas, 0.0) / math.pi)
        strict, lenient = region_readings(self._xy, self._width, self._height, thresholds)
        self._cell = strict
        self._cell_bits = [_bits(row) for row in lenient]
        scopes = grown_cells(self._xy, self._width, self._height, thresholds.region_scope_margin)
        self._scope_bits = [_bits(row) for row in scopes]
        # "The bottommost object in the center": the center names no side, so
        # an extreme or ordinal along an axis is read by some people down the
        # whole central band along that axis (the middle column for top and
        # bottom, the middle row for left and right). Counted there too, the
        # target must come out the same.
        self._band_bits = {
            "top": self._scope_bits[1] | self._scope_bits[4] | self._scope_bits[7],
            "left": self._scope_bits[3] | self._scope_bits[4] | self._scope_bits[5],
        }
        self._band_bits["bottom"] = self._band_bits["top"]
        self._band_bits["right"] = self._band_bits["left"]
        self._all = (1 << self.m) - 1
        # Rows and columns of the grid ("the leftmost object in the top row"): the band
        # each object lies in strictly, and each band grown as a cell is for counting.
        self._strict_row, self._strict_col = strict_bands(
            self._xy, self._width, self._height, thresholds.region_margin
        )
        grown = grown_bands(self._xy, self._width, self._height, thresholds.region_scope_margin)
        self._grown_band_bits = [_bits(row) for row in grown]
        # Orders by size (area, and the enclosing circle's area: extent) and by
        # nearness to a corner, the center or an edge.
        self._sizes_by = np.stack([areas, _extent_areas(kb.scene, areas)])
        self._near = {
            order: near_measures(self._xy, self._radii, order, self._width, self._height)
            for order in NEAR_ORDERS
        }
        # Sizes the robot perceives, said of objects ("the small red object") where the
        # scene has two or three sizes and size is not a feature it learns.
        self._size_slot = self.n + 1
        self._sizes: tuple[int, ...] = ()
        self._size_fits: dict[str, int] = {}
        if all(f.name != "size" for f in kb.features):
            codes = perceived_sizes(kb.scene)
            if len(set(codes)) >= 2:
                self._sizes = codes
                medium = SIZE_NAMES.index("medium")
                for name in _SAID_SIZES:
                    code = SIZE_NAMES.index(name)
                    self._size_fits[name] = _bits(np.isin(codes, (code, medium)))
        self._graded_cache: dict[tuple[str, int, float], np.ndarray] = {}
        # Geometry does not depend on knowledge: computed once, kept across rebuilds.
        # Landmark -> the targets its items can point at, and the reverse.
        self._points_at: dict[int, set[int]] = {}
        self._pointed_by: dict[int, set[int]] = {}
        self._direction_targets: dict[str, np.ndarray] = {}
        self._direction_masks: dict[str, np.ndarray] = {}  # (3, m, words) packed bits
        self._direction_geometry()
        self._closest = proximity_targets(self._xy, self._radii, thresholds)
        for j, t in enumerate(self._closest.tolist()):
            if t >= 0:
                self._link(j, t)
        # Relations a target fits strictly without being the nearest object that way,
        # said only beside other items ("below the red cross and to the left of the
        # blue star"): from the landmarks the paper reading relates it to.
        self._filters: dict[int, list[tuple[str, int]]] = {}
        self._filter_geometry()
        self._between: dict[int, list[tuple[int, int, int]]] = {}
        self._between_lenient: dict[tuple[int, int], int] = {}
        self._full_build()

    # --- knowledge-dependent tables ---------------------------------------------

    def _object_parts(self, j: int) -> tuple[Part, ...]:
        kb = self.kb
        parts = [(i, lab) for i in range(self.n) if (lab := kb.feature_label_at(i, j)) is not None]
        given = kb.noncompositional_label_at(j)
        if given is not None:
            parts.append((self.n, given))
        return tuple(parts)

    def _size_part(self, j: int) -> tuple[Part, ...]:
        """Object j's perceived size as a part of a description, if one is said of it."""
        if not self._sizes:
            return ()
        name = SIZE_NAMES[self._sizes[j]]
        return ((self._size_slot, name),) if name in self._size_fits else ()

    def _fit(self, parts: Iterable[Part]) -> int:
        """Objects that fit a description (every part's label), as a bitset.

        A perceived size fits leniently: where three sizes are seen, "small" may
        be taken to mean a medium object too.
        """
        key = tuple(parts)
        hit = self._fits.get(key)
        if hit is None:
            kb = self.kb
            mask = np.ones(self.m, dtype=bool)
            for slot, label in key:
                if slot == self._size_slot:
                    fits = self._size_fits[label]
                    mask &= np.array([fits >> j & 1 for j in range(self.m)], dtype=bool)
                elif slot < self.n:
                    labels = np.array(
                        [lab == label for lab in kb.instance_labels(slot)], dtype=bool
                    )
                    mask &= labels[kb.instances[slot]] if labels.size else False
                else:
                    fits = np.zeros(self.m, dtype=bool)
                    for combo, lab in kb.object_label_items():
                        if lab == label:
                            fits[kb.combo_members(combo)] = True
                    mask &= fits
            hit = self._fits[key] = _bits(mask)
        return hit

    def _describe_landmark(self, j: int) -> None:
        """Name object j as a landmark by all its known labels, if they fit it alone;
        else by them and its perceived size ("the large red circle"), if those do."""
        parts = self._parts[j]
        definite = bool(parts) and self._fit(parts) == 1 << j
        if not definite and self._sizes:
            sized = (*parts, *self._size_part(j))
            if len(sized) > len(parts) and self._phrasable(sized) and self._fit(sized) == 1 << j:
                parts, definite = sized, True
        self._landmark[j] = self._description(parts) if definite else None

    def _direction_geometry(self) -> None:
        """Every object's strict target and lenient readers in every direction, as a landmark."""
        m = self.m
        paper: dict[str, np.ndarray] = {}  # paper[rel][b, a]: "a REL b"
        for a, rel, b in self.kb.relations:
            paper.setdefault(rel, np.zeros((m, m), dtype=bool))[b, a] = True
        empty = np.zeros((m, m), dtype=bool)
        for rel in DIRECTIONS:
            if rel in DIAGONALS:
                first, second = DIAGONALS[rel]
                mask = paper.get(first, empty) & paper.get(second, empty)
            else:
                mask = paper.get(rel, empty)
            table = direction_table(self._xy, rel, mask, self.th)
            self._direction_targets[rel] = table.targets
            self._direction_masks[rel] = np.packbits(table.masks, axis=2, bitorder="little")
            for j, t in enumerate(table.targets.tolist()):
                if t >= 0:
                    self._link(j, t)

    def _direction_bits(self, rel: str, landmark: int) -> tuple[int, int, int, int]:
        packed = self._direction_masks[rel][:, landmark]
        return tuple(int.from_bytes(row.tobytes(), "little") for row in packed)  # type: ignore[return-value]

    def _link(self, landmark: int, target: int) -> None:
        self._points_at.setdefault(landmark, set()).add(target)
        self._pointed_by.setdefault(target, set()).add(landmark)

    def _filter_geometry(self) -> None:
        """For every object, the (relation, landmark) pairs it strictly fits as a filter:
        it lies within the strict cone of the relation from the landmark and fits the
        paper reading, but is not the nearest object that way (else the relation
        alone names it)."""
        paper: dict[tuple[int, int], set[str]] = {}
        for a, rel, b in self.kb.relations:
            paper.setdefault((a, b), set()).add(rel)
        for (t, j), rels in sorted(paper.items()):
            for rel in DIRECTIONS:
                needed = DIAGONALS.get(rel, (rel,))
                if not all(r in rels for r in needed) or self._direction_targets[rel][j] == t:
                    continue
                if axis_angle(self._xy, j, t, rel) <= self.th.strict_cone:
                    self._filters.setdefault(t, []).append((rel, j))
                    self._link(j, t)

    def _graded(self, rel: str, landmark: int, power: float) -> np.ndarray:
        key = (rel, landmark, power)
        scores = self._graded_cache.get(key)
        if scores is None:
            scores = self._graded_cache[key] = graded_scores(self._xy, landmark, rel, power)
        return scores

    def _between_pairs(self, t: int) -> list[tuple[int, int, int]]:
        """Landmark pairs (a, b) among t's nearest objects that t lies clearly between."""
        pairs = self._between.get(t)
        if pairs is None:
            xy = self._xy
            d = np.hypot(*(xy - xy[t]).T)
            d[t] = np.inf
            pool = np.sort(np.argsort(d, kind="stable")[: self.th.between_pool])
            pairs = []
            if len(pool) >= 2:
                a, b = np.array(list(combinations(pool.tolist(), 2))).T
                ab = xy[b] - xy[a]
                rel = xy[t] - xy[a]
                length2 = np.maximum((ab * ab).sum(axis=1), 1e-12)
                u = (rel * ab).sum(axis=1) / length2
                off = np.abs(rel[:, 0] * ab[:, 1] - rel[:, 1] * ab[:, 0]) / np.sqrt(length2)
                lo, hi = self.th.between_span
                strict = (u >= lo) & (u <= hi) & (off <= self.th.between_offset * np.sqrt(length2))
                for k in np.flatnonzero(strict):
                    pa, pb = int(a[k]), int(b[k])
                    lenient = self._between_lenient.get((pa, pb))
                    if lenient is None:
                        lenient = _bits(between_masks(xy, pa, pb, self.th)[1])
                        self._between_lenient[(pa, pb)] = lenient
                    pairs.append((pa, pb, lenient))
                    self._link(pa, t)
                    self._link(pb, t)
            self._between[t] = pairs
        return pairs

    def _description(self, parts: Iterable[Part]) -> Description:
        names = [f.name for f in self.kb.features] + [OBJECT, "size"]
        return tuple((names[slot], label) for slot, label in parts)

    # --- building and updating ---------------------------------------------------

    def _full_build(self) -> None:
        self._version = self.kb.version
        self._state = self._label_state()
        self._fits: dict[tuple[Part, ...], int] = {}
        self._order_cache: dict[tuple, dict[str, dict[int, int]]] = {}
        self._parts = [self._object_parts(j) for j in range(self.m)]
        self._landmark: list[Description | None] = [None] * self.m
        for j in range(self.m):
            self._describe_landmark(j)
        self._rows: dict[int, list[_Row]] = {}
        valid = self._askable()
        for t in range(self.m):
            if valid[t]:
                self._rows[t] = self._generate(t)
        self._barred: set[int] = set()
        self._cols: tuple[np.ndarray, ...] | None = None

    def _askable(self) -> np.ndarray:
        return self._type_valid().any(axis=1)

    def sync(self) -> bool:
        """Bring the index up to the knowledge base; True when the knowledge had changed.

        A change of knowledge also lifts the bars of failed questions.
        """
        if self._version == self.kb.version:
            return False
        state = self._label_state()
        changed = self._gained_labels(state, self._state)
        if changed is None:
            self._full_build()
            return True
        self._version = self.kb.version
        self._state = state
        affected: set[int] = set(changed)
        for j in changed:
            self._parts[j] = self._object_parts(j)
        for j in changed:
            self._describe_landmark(j)
            if self._landmark[j] is not None:
                affected |= self._points_at.get(j, set())
        valid = self._askable()
        for t in affected:
            if valid[t]:
                self._rows[t] = self._generate(t)
            else:
                self._rows.pop(t, None)
        self._barred.clear()
        self._cols = None
        return True

    # --- one target's clear contexts ----------------------------------------------

    def _items(
        self, t: int, parts: tuple[Part, ...]
    ) -> tuple[list[_Item], _Item | None, list[_Item]]:
        """(heads, region, local items) that t strictly fits."""
        heads = []
        subsets = [(p,) for p in parts] + [c for c in combinations(parts, 2) if self._phrasable(c)]
        for sub in subsets:
            fit = self._fit(sub)
            atoms = frozenset(("self", slot) for slot, _ in sub)
            heads.append(_Item(atoms, (fit,) * 4, parts=sub))
        region = None
        if self.use_global and self._cell[t] >= 0:
            cell = self._cell_bits[int(self._cell[t])]
            region = _Item(frozenset({("region",)}), (cell,) * 4)
        local: list[_Item] = []
        self._between_pairs(t)  # links t with the landmarks it lies between
        for j in sorted(self._pointed_by.get(t, ())):
            name = self._landmark[j]
            if name is None:
                continue
            for rel in DIRECTIONS:
                if self._direction_targets[rel][j] == t:
                    local.append(
                        _Item(
                            frozenset({("local", rel, j)}),
                            self._direction_bits(rel, j),
                            frozenset({j}),
                            LocalItem(rel, name),
                            graded=(rel, j),
                        )
                    )
            if self._closest[j] == t:
                only = 1 << t
                local.append(
                    _Item(
                        frozenset({("local", CLOSEST, j)}),
                        (only,) * 4,
                        frozenset({j}),
                        LocalItem(CLOSEST, name),
                    )
                )
        for rel, j in self._filters.get(t, ()):
            name = self._landmark[j]
            if name is None:
                continue
            local.append(
                _Item(
                    frozenset({("local", rel, j)}),
                    self._direction_bits(rel, j),
                    frozenset({j}),
                    LocalItem(rel, name),
                    graded=(rel, j),
                    alone=False,
                )
            )
        for a, b, lenient in self._between_pairs(t):
            na, nb = self._landmark[a], self._landmark[b]
            if na is None or nb is None or t in (a, b):
                continue
            local.append(
                _Item(
                    frozenset({("local", BETWEEN, a, b)}),
                    (lenient,) * 4,
                    frozenset({a, b}),
                    LocalItem(BETWEEN, na, nb),
                )
            )
        return heads, region, local

    def _generate(self, t: int, parts: tuple[Part, ...] | None = None) -> list[_Row]:
        """t's minimal clear contexts (its known labels as self items, or `parts`), with
        its perceived size as one more self item where sizes are said."""
        parts = self._parts[t] if parts is None else parts
        parts = (*parts, *self._size_part(t))
        heads, region, local = self._items(t, parts)
        everything = _Item(frozenset(), (self._all,) * 4)
        combos: list[tuple[frozenset, int, _Item, _Item | None, tuple[_Item, ...]]] = []
        for head in [everything, *heads]:
            n_self = len(head.atoms)
            for reg in (None, region) if region is not None else (None,):
                for k in range(3):
                    for locs in combinations(local, k):
                        if k == 2 and locs[0].landmarks & locs[1].landmarks:
                            continue  # one landmark named twice
                        if k == 1 and n_self == 0 and reg is None and not locs[0].alone:
                            continue  # a filter needs something to filter
                        code = _KIND_CODE.get((n_self, reg is not None, k, False, False))
                        if code is None or not self._on[code] or (n_self + k == 0 and reg is None):
                            continue
                        atoms = head.atoms.union(*(li.atoms for li in locs))
                        if reg is not None:
                            atoms = atoms | reg.atoms
                        combos.append((atoms, code, head, reg, locs))
        combos.sort(key=lambda c: (len(c[0]), KINDS[c[1]].level, c[1]))
        kept: list[frozenset] = []
        rows: list[_Row] = []
        for atoms, code, head, reg, locs in combos:
            if any(k <= atoms for k in kept):
                continue
            if not self._clear(t, head, reg, locs):
                continue
            kept.append(atoms)
            rows.append(self._row(t, head, reg, locs, code))
        rows.extend(self._order_rows(t, parts, region, kept))
        return rows

    def _clear(self, t: int, head: _Item, reg: _Item | None, locs: tuple[_Item, ...]) -> bool:
        """Whether t fits every reader's reading of these items, and no other object does.

        One item alone is read as a search ("the nearest to the left of X"); with
        more, a relation is a filter, read by the wide-cone reader at any distance.
        With a filter relation the graded reader weighs every relation together, by
        the product of their scores.
        """
        tbit = 1 << t
        alone = len(head.atoms) + (reg is not None) + len(locs) == 1
        together = any(not li.alone for li in locs)
        union = 0
        for r in (0, 1, 2) if alone else (0, 3) if together else (0, 3, 2):
            s = head.masks[r]
            if reg is not None:
                s &= reg.masks[r]
            for li in locs:
                s &= li.masks[r]
            if not s & tbit:
                return False
            union |= s
            if union != tbit:
                return False
        if together:
            graded = self._graded_together(head, reg, locs)
            if graded != tbit:
                return False
        return True

    def _graded_together(self, head: _Item, reg: _Item | None, locs: tuple[_Item, ...]) -> int:
        """The graded readers' objects for several items read together: those scoring at
        least `graded_fraction` of the best, a score being the product of the
        relations' graded scores over the objects every other item fits, for each
        distance power (the union over the readers)."""
        fits = head.masks[2] if reg is None else head.masks[2] & reg.masks[2]
        for li in locs:
            if li.graded is None:
                fits &= li.masks[2]
        mask = _unbits(fits, self.m)
        out = 0
        for power in self.th.graded_distance_powers:
            score = mask.astype(float)
            for li in locs:
                if li.graded is not None:
                    score = score * self._graded(*li.graded, power)
            best = float(score.max()) if len(score) else 0.0
            if best <= 0.0:
                return 0
            out |= _bits(score >= self.th.graded_fraction * best - 1e-12 * best)
        return out

    def _order_rows(
        self,
        t: int,
        parts: tuple[Part, ...],
        region: _Item | None,
        kept: list[frozenset],
    ) -> list[_Row]:
        """Orders that single t out among the objects fitting its head: extremes and
        ordinals along an axis, size, nearness to a corner, the center or an edge;
        within t's cell, row or column of the grid as well as in the whole scene."""
        rows = []
        subsets = [()] + [(p,) for p in parts]
        subsets += [c for c in combinations(parts, 2) if self._phrasable(c)]
        scopes = [_NO_SCOPE]
        if region is not None:
            scopes.append(int(self._cell[t]))
        if self.use_global:
            scopes += [
                _BAND0 + int(b) for b in (self._strict_row[t], self._strict_col[t]) if b >= 0
            ]
        for sub in subsets:
            n_self = len(sub)
            head_atoms = frozenset(("self", slot) for slot, _ in sub)
            for scope in scopes:
                band = scope >= _BAND0
                code = _KIND_CODE.get((n_self, scope != _NO_SCOPE, 0, True, band))
                if code is None or not self._on[code]:
                    continue
                for direction, ranked in self._ranks(sub, scope).items():
                    rank = ranked.get(t)
                    if rank is None:
                        continue
                    atoms = head_atoms | {("order", direction, rank)}
                    if band:
                        atoms = atoms | {("band", scope)}
                    elif scope != _NO_SCOPE:
                        atoms = atoms | {("region",)}
                    if any(k <= atoms for k in kept):
                        continue
                    kept.append(atoms)
                    context = Context(
                        self._description(sub),
                        (),
                        scope if _NO_SCOPE < scope < _BAND0 else None,
                        OrderItem(direction, rank),
                        scope - _BAND0 if band else None,
                    )
                    rows.append(_Row(context, code, 1 << t))
        return rows

    def _ranks(self, sub: tuple[Part, ...], scope: int) -> dict[str, dict[int, int]]:
        """Clear ranks of each order among the objects fitting `sub`, within `scope`:
        none, a cell (in the widest area a reader takes for it: the center's band along
        the direction's axis for the center) or a band (grown as a cell is); counting
        before the target only objects strictly in the cell or band. Size and nearness
        name the extreme only, and nearness only in the whole scene."""
        key = (sub, scope)
        ranks = self._order_cache.get(key)
        if ranks is None:
            fitting = self._fit(sub) if sub else self._all
            if scope >= _BAND0:
                bands = self._strict_row if scope < _BAND0 + 3 else self._strict_col
                counted = bands == scope - _BAND0
                area = fitting & self._grown_band_bits[scope - _BAND0]
            elif scope >= 0:
                counted = self._cell == scope
                area = fitting & self._scope_bits[scope]
            else:
                counted, area = None, fitting
            ranks = {}
            for d in ORDER_DIRECTIONS:
                within = area
                if scope == CENTER_CELL:
                    within = fitting & self._band_bits[d]
                members = _members(within, self.m)
                ranks[d] = order_ranks(
                    self._xy, members, d, self._width, self._height, self.th, counted=counted
                )
            members = _members(area, self.m)
            for d in SIZE_ORDERS:
                big = size_extreme(self._sizes_by, members, d, self.th)
                ranks[d] = {big: 1} if big >= 0 else {}
            if scope == _NO_SCOPE:
                for d in NEAR_ORDERS:
                    measures, side = self._near[d]
                    near = near_leader(measures, side, members, self.th)
                    ranks[d] = {near: 1} if near >= 0 else {}
            self._order_cache[key] = ranks
        return ranks

    def _row(
        self,
        t: int,
        head: _Item,
        reg: _Item | None,
        locs: tuple[_Item, ...],
        code: int,
    ) -> _Row:
        local = tuple(
            sorted(
                (li.local for li in locs if li.local is not None),
                key=lambda item: (_LOCAL_ORDER[item.relation], item.neighbor, item.other or ()),
            )
        )
        region = int(self._cell[t]) if reg is not None else None
        return _Row(Context(self._description(head.parts), local, region), code, 1 << t)

    # --- reading candidates -------------------------------------------------------

    def _columns(self) -> tuple[np.ndarray, ...]:
        if self._cols is None:
            order = sorted(self._rows)
            self._row_list = [row for t in order for row in self._rows[t]]
            targets = np.array([t for t in order for _ in self._rows[t]], dtype=np.int32)
            kinds = np.array([row.kind for row in self._row_list], dtype=np.int8)
            levels = np.array([KINDS[k].level for k in kinds], dtype=np.int8)
            ones = np.ones(len(targets), dtype=np.int32)
            self._cols = (targets, kinds, ones, levels, np.full(len(targets), _GAMMA_ONE))
        return self._cols

    def candidate_rows(self, target: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(context rows, type codes) of every candidate; type 0 is object, i + 1 feature i."""
        self.sync()
        targets = self._columns()[0]
        valid = self._type_valid()[targets]
        if self._barred:
            barred = np.array([row.lenient in self._barred for row in self._row_list], dtype=bool)
            valid &= ~barred[:, None]
        if target is not None:
            valid &= (targets == target)[:, None]
        rows, types = np.nonzero(valid)
        return rows, types

    def mark_failed(self, row: int, type_code: int) -> None:
        """Bar every candidate that fits the same objects leniently (any wording, any type)."""
        self._columns()
        self._barred.add(self._row_list[row].lenient)

    def context(self, row: int) -> Context:
        self._columns()
        return self._row_list[row].context

    def query(self, row: int, type_code: int) -> Query:
        """The frozen Query of one candidate."""
        self._columns()
        entry = self._row_list[row]
        return self._query(row, type_code, entry.context, entry.kind, 1)

    def indescribable(self) -> tuple[int, ...]:
        """Ids of the unlabeled objects that no clear question names (bars aside)."""
        self.sync()
        ls = self.kb.ls_mask()
        return tuple(self.kb.ids[j] for j in range(self.m) if not ls[j] and not self._rows.get(j))


def describable_objects(
    kb: KnowledgeBase, *, max_level: int = MAX_LEVEL, thresholds: Thresholds = DEFAULT_THRESHOLDS
) -> tuple[int, ...]:
    """Ids of the objects some clear question can name, at best.

    "At best" is once every other object is labeled: landmarks are then as
    definite as they can be. The object's own features are known where it
    shares an instance with another object, or where the knowledge base knows
    them now. Labels enter only through the instances they pick out, so
    placeholder names stand in for the labels the robot would be told.
    """
    from curiobot.core.answer import Answer

    placeholder = {
        oid: Answer(
            tuple(
                (f.name, f"{f.name}-{int(kb.instances[i, j])}") for i, f in enumerate(kb.features)
            )
        )
        for j, oid in enumerate(kb.ids)
    }
    full = KnowledgeBase.from_scene(kb.scene, features=kb.features, known_objects=placeholder)
    index = HumanIndex(full, max_level=max_level, thresholds=thresholds)
    labeled = kb.labeled_mask()
    out = []
    for j, oid in enumerate(kb.ids):
        shared = [
            (i, full.feature_label_at(i, j))
            for i in range(kb.n)
            if labeled[i, j] or kb.instance_sizes[i][kb.instances[i, j]] > 1
        ]
        parts = tuple((i, label) for i, label in shared if label is not None)
        if index._generate(j, parts):
            out.append(oid)
    return tuple(out)
