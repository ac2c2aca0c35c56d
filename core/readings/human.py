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
    ORDER_DIRECTIONS,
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
    between_masks,
    direction_table,
    grown_cells,
    order_ranks,
    proximity_targets,
    region_readings,
)

#: gamma(1): every human-reading candidate has x = 1.
_GAMMA_ONE = 0.5
#: Local items in a question's text: directions first, then proximity, then betweenness.
_LOCAL_ORDER = {name: k for k, name in enumerate((*DIRECTIONS, CLOSEST, BETWEEN))}
_KIND_CODE = {(k.n_self, k.glob, k.n_local, k.order): code for code, k in enumerate(KINDS)}

Part = tuple[int, str]  # (slot, label): slot i < n is feature i, slot n the object label


#: The middle cell of the 3 x 3 grid of regions ("in the center of the scene").
CENTER_CELL = 4


def _bits(mask: np.ndarray) -> int:
    """A bool vector as a Python int bitset (bit j is object j)."""
    packed = np.packbits(np.asarray(mask, dtype=bool), bitorder="little")
    return int.from_bytes(packed.tobytes(), "little")


@dataclass(frozen=True, slots=True)
class _Item:
    """One context item for one target: its atoms (for minimality), its lenient
    objects under each reader, and how it reads in a Context."""

    atoms: frozenset[tuple]
    masks: tuple[int, int, int, int]  # per reader of geometry.READERS
    landmarks: frozenset[int] = frozenset()
    local: LocalItem | None = None
    parts: tuple[Part, ...] = ()  # a head's labels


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

    def _fit(self, parts: Iterable[Part]) -> int:
        """Objects that fit a description (every part's label), as a bitset."""
        key = tuple(parts)
        hit = self._fits.get(key)
        if hit is None:
            kb = self.kb
            mask = np.ones(self.m, dtype=bool)
            for slot, label in key:
                if slot < self.n:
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
        """Name object j as a landmark by all its known labels, if they fit it alone."""
        parts = self._parts[j]
        definite = bool(parts) and self._fit(parts) == 1 << j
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
        names = [f.name for f in self.kb.features] + [OBJECT]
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
        """t's minimal clear contexts (its known labels as self items, or `parts`)."""
        parts = self._parts[t] if parts is None else parts
        heads, region, local = self._items(t, parts)
        tbit = 1 << t
        everything = _Item(frozenset(), (self._all,) * 4)
        combos: list[tuple[frozenset, int, _Item, _Item | None, tuple[_Item, ...]]] = []
        for head in [everything, *heads]:
            n_self = len(head.atoms)
            for reg in (None, region) if region is not None else (None,):
                for k in range(3):
                    for locs in combinations(local, k):
                        if k == 2 and locs[0].landmarks & locs[1].landmarks:
                            continue  # one landmark named twice
                        code = _KIND_CODE.get((n_self, reg is not None, k, False))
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
            union = 0
            fits_all = True
            # One item alone is read as a search ("the nearest to the left of X"); with
            # more, a relation is a filter, read by the wide-cone reader at any distance.
            alone = len(head.atoms) + (reg is not None) + len(locs) == 1
            for r in (0, 1, 2) if alone else (0, 3, 2):
                s = head.masks[r]
                if reg is not None:
                    s &= reg.masks[r]
                for li in locs:
                    s &= li.masks[r]
                if not s & tbit:
                    fits_all = False
                    break
                union |= s
            if not fits_all or union != tbit:
                continue
            kept.append(atoms)
            rows.append(self._row(t, head, reg, locs, code))
        rows.extend(self._order_rows(t, parts, heads, region, kept))
        return rows

    def _order_rows(
        self,
        t: int,
        parts: tuple[Part, ...],
        heads: list[_Item],
        region: _Item | None,
        kept: list[frozenset],
    ) -> list[_Row]:
        """Extremes and ordinals that single t out among the objects fitting its head."""
        rows = []
        subsets = [()] + [(p,) for p in parts]
        subsets += [c for c in combinations(parts, 2) if self._phrasable(c)]
        cell = int(self._cell[t]) if region is not None else -1
        for sub in subsets:
            n_self = len(sub)
            head_atoms = frozenset(("self", slot) for slot, _ in sub)
            for scoped in (False, True) if cell >= 0 else (False,):
                code = _KIND_CODE.get((n_self, scoped, 0, True))
                if code is None or not self._on[code]:
                    continue
                ranks = self._ranks(sub, cell if scoped else -1)
                for direction in ORDER_DIRECTIONS:
                    rank = ranks[direction].get(t)
                    if rank is None:
                        continue
                    atoms = head_atoms | {("order", direction, rank)}
                    if scoped:
                        atoms = atoms | {("region",)}
                    if any(k <= atoms for k in kept):
                        continue
                    kept.append(atoms)
                    context = Context(
                        self._description(sub),
                        (),
                        cell if scoped else None,
                        OrderItem(direction, rank),
                    )
                    rows.append(_Row(context, code, 1 << t))
        return rows

    def _ranks(self, sub: tuple[Part, ...], cell: int) -> dict[str, dict[int, int]]:
        """Clear ranks from each direction among the objects fitting `sub` (in the widest
        area a reader takes for `cell` when given: the center's band along the
        direction's axis for the center; counting before the target only objects
        strictly in the cell)."""
        key = (sub, cell)
        ranks = self._order_cache.get(key)
        if ranks is None:
            fitting = self._fit(sub) if sub else self._all
            counted = self._cell == cell if cell >= 0 else None
            ranks = {}
            for d in ORDER_DIRECTIONS:
                scope = fitting
                if cell >= 0:
                    scope &= self._band_bits[d] if cell == CENTER_CELL else self._scope_bits[cell]
                members = np.array([j for j in range(self.m) if scope >> j & 1], dtype=np.int64)
                ranks[d] = order_ranks(
                    self._xy, members, d, self._width, self._height, self.th, counted=counted
                )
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
