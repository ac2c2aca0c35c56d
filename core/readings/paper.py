"""The paper reading: every query of Algorithm 1 at levels 1 to 3, kept up to date.

Regions are the cells of the 3 x 3 grid and relations hold between Delaunay
neighbours (`curiobot.scenes.relations`), exactly as the paper's Sec. 3.1
defines them; x counts every object a question's context fits.

Why incremental. At 1,000 objects a turn has about 260,000 level-3
candidates; regenerating and rescoring them in Python each turn costs over
100 ms. Two facts make an update cheap:

- A context (the items that describe a target) stays a true description of
  its target when the robot learns more; learning only adds items. So contexts
  are append-only: after an answer, only contexts that use at least one NEW
  item are generated, and old contexts keep their match counts.
- An item's set of matching objects changes only when a label already in use
  gains instances (a second colour instance also called "red"), or when a
  label is removed (undo, forget). Those rare events rebuild the index from
  scratch; an ordinary answer introduces new labels, hence new items only.

Representation. Every item (a region, a description of the target itself, a
relation to a described neighbour) has a bitset over the m objects (packed
uint64 words), and a context's match count x is the popcount of the AND of
its items' bitsets. Contexts are rows of numpy arrays (target, head item,
global item, two local items, kind, x). Query types are not stored: a context
serves every type its target can still be asked about (object if in US, each
unlabeled feature), so the candidates are the valid (context, type) cells.

Determinism. Label codes and item ids are assigned in order of discovery
(scene order, feature order), never by label text or hash order, so that
renaming labels leaves the candidate structure unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import combinations
from typing import ClassVar

import numpy as np
from scipy import sparse

from curiobot.core.features import OBJECT
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.measures import gamma
from curiobot.core.queries import KINDS, MAX_LEVEL, Context, LocalItem, Query
from curiobot.core.readings.base import LabelState, ReadingIndex
from curiobot.scenes.relations import RELATIONS

_REL_CODE = {name: code for code, name in enumerate(RELATIONS)}
_K = {k.name: code for code, k in enumerate(KINDS)}
LEVELS = np.array([k.level for k in KINDS], dtype=np.int8)
_ALL, _REGION0 = 0, 1  # item 0 matches everything; items 1..9 are the regions
_CHUNK = 1 << 15


def popcount_rows(words: np.ndarray) -> np.ndarray:
    """Number of set bits in each row of a (k, W) uint64 array."""
    if hasattr(np, "bitwise_count"):
        return np.bitwise_count(words).sum(axis=1, dtype=np.int64)
    table = np.array([bin(i).count("1") for i in range(256)], dtype=np.uint8)
    as_bytes = words.view(np.uint8).reshape(len(words), -1)
    return table[as_bytes].sum(axis=1, dtype=np.int64)


def pack(mask: np.ndarray, words: int) -> np.ndarray:
    """A bool vector as `words` little-endian uint64 words."""
    packed = np.packbits(mask.astype(bool), bitorder="little")
    out = np.zeros(words * 8, dtype=np.uint8)
    out[: len(packed)] = packed
    return out.view(np.uint64)


class _Rebuild(Exception):
    """Raised inside an update when only a rebuild keeps the index exact."""


class CandidateIndex(ReadingIndex):
    """All candidate (context, type) pairs of a knowledge base, with their x."""

    COLUMNS: ClassVar[Mapping[str, int]] = {
        "targets": 0, "kinds": 5, "x": 6, "levels": 7, "gammas": 8,
    }  # fmt: skip

    def __init__(
        self, kb: KnowledgeBase, *, max_level: int = MAX_LEVEL, use_global: bool = True
    ) -> None:
        super().__init__(kb, max_level=max_level, use_global=use_global)
        m = kb.m
        self.words = max(1, (m + 63) // 64)
        self._regions = np.asarray(kb.regions, dtype=np.int64)
        # Neighbours: for target t, (relation code, neighbour) with "t REL nb".
        self._nbrs: list[list[tuple[int, int]]] = [[] for _ in range(m)]
        self._rev: list[list[tuple[int, int]]] = [[] for _ in range(m)]
        rows: list[list[int]] = [[] for _ in RELATIONS]
        cols: list[list[int]] = [[] for _ in RELATIONS]
        for a, rel, b in kb.relations:
            r = _REL_CODE[rel]
            self._nbrs[a].append((r, b))
            self._rev[b].append((a, r))
            rows[r].append(a)
            cols[r].append(b)
        # rel_mats[r][o, nb] = 1 when "o REL nb": a local item's objects are
        # rel_mats[r] @ (objects fitting the neighbour's description).
        self._rel_mats = [
            sparse.csr_matrix(
                (np.ones(len(rows[r]), dtype=np.int32), (rows[r], cols[r])), shape=(m, m)
            )
            for r in range(len(RELATIONS))
        ]
        self._full_build()

    # --- item and description tables ----------------------------------------

    def _reset(self) -> None:
        m, w = self.m, self.words
        self._masks = np.zeros((64, w), dtype=np.uint64)
        self._counts: list[int] = []  # popcount of every item's bitset
        self._n_items = 0
        self._item_rel: list[int] = []
        self._item_desc: list[int] = []
        self._add_item(pack(np.ones(m, dtype=bool), w), -1, -1)
        for r in range(9):
            self._add_item(pack(self._regions == r, w), -1, -1)
        self._codes: list[dict[str, int]] = [{} for _ in range(self.n + 1)]
        self._names: list[list[str]] = [[] for _ in range(self.n + 1)]
        self._desc_id: dict[tuple[int, ...], int] = {}
        self._desc_keys: list[tuple[int, ...]] = []
        self._desc_fit: list[np.ndarray] = []
        self._desc_head: list[int] = []
        self._local: dict[tuple[int, int], int] = {}
        self._by_parts: dict[tuple[tuple[int, int], ...], tuple[list[int], ...]] = {}
        self._obj_descs: list[tuple[list[int], ...]] = [([], [], []) for _ in range(self.m)]
        self._h1: list[list[int]] = [[] for _ in range(self.m)]
        self._h2: list[list[int]] = [[] for _ in range(self.m)]
        self._loc: list[list[int]] = [[] for _ in range(self.m)]
        self._loc_set: list[set[int]] = [set() for _ in range(self.m)]
        self._chunks: list[tuple[np.ndarray, ...]] = []
        self._cols: tuple[np.ndarray, ...] | None = None
        self._failed = np.zeros((0, self.n + 1), dtype=bool)
        self._rows_of = np.zeros(self.m, dtype=np.int64)  # context rows per target

    def _add_item(self, mask: np.ndarray, rel: int, desc: int) -> int:
        if self._n_items == len(self._masks):
            grown = np.zeros((2 * len(self._masks), self.words), dtype=np.uint64)
            grown[: self._n_items] = self._masks[: self._n_items]
            self._masks = grown
        self._masks[self._n_items] = mask
        self._counts.append(int(popcount_rows(mask.reshape(1, -1))[0]))
        self._item_rel.append(rel)
        self._item_desc.append(desc)
        self._n_items += 1
        return self._n_items - 1

    def _code(self, slot: int, label: str) -> int:
        codes = self._codes[slot]
        if label not in codes:
            codes[label] = len(codes)
            self._names[slot].append(label)
        return codes[label]

    def _slot_mask(self, slot: int, code: int) -> np.ndarray:
        """Objects whose feature (or object label) in `slot` is the label `code`."""
        label = self._names[slot][code]
        kb = self.kb
        if slot < self.n:
            labels = kb.instance_labels(slot)
            hit = np.array([lab == label for lab in labels], dtype=bool)
            return hit[kb.instances[slot]]
        mask = np.zeros(self.m, dtype=bool)
        for combo, lab in kb.object_label_items():
            if lab == label:
                mask[kb.combo_members(combo)] = True
        return mask

    def _desc(self, parts: tuple[tuple[int, int], ...]) -> int:
        key = [-1] * (self.n + 1)
        for slot, code in parts:
            key[slot] = code
        tkey = tuple(key)
        d = self._desc_id.get(tkey)
        if d is None:
            fit = np.ones(self.m, dtype=bool)
            for slot, code in parts:
                fit &= self._slot_mask(slot, code)
            d = len(self._desc_keys)
            self._desc_id[tkey] = d
            self._desc_keys.append(tkey)
            self._desc_fit.append(fit)
            self._desc_head.append(self._add_item(pack(fit, self.words), -1, d))
        return d

    def _local_item(self, rel: int, desc: int) -> int:
        item = self._local.get((rel, desc))
        if item is None:
            hit = self._rel_mats[rel] @ self._desc_fit[desc].astype(np.int32)
            item = self._add_item(pack(hit > 0, self.words), rel, desc)
            self._local[(rel, desc)] = item
        return item

    def _object_parts(self, j: int) -> list[tuple[int, int]]:
        """An object's known labels as (slot, code): its SC (Procedure Context, line 35-37)."""
        kb = self.kb
        parts = []
        for i in range(self.n):
            label = kb.feature_label_at(i, j)
            if label is not None:
                parts.append((i, self._code(i, label)))
        given = kb.noncompositional_label_at(j)
        if given is not None:
            parts.append((self.n, self._code(self.n, given)))
        return parts

    def _describe(self, j: int) -> list[int]:
        """Recompute object j's heads (1 and 2 self items) and neighbour descriptions.

        Returns the neighbour descriptions that are new since the last call.
        """
        parts = tuple(self._object_parts(j))
        known = self._by_parts.get(parts)
        if known is None:
            # Objects with the same known labels have the same descriptions.
            h1 = [self._desc((p,)) for p in parts]
            h2 = [self._desc(c) for c in combinations(parts, 2) if self._phrasable(c)]
            every = [
                self._desc(c)
                for size in range(1, len(parts) + 1)
                for c in combinations(parts, size)
                if self._phrasable(c)
            ]
            known = self._by_parts[parts] = (h1, h2, every)
        h1, h2, every = known
        old = set(self._obj_descs[j][2])
        if not old.issubset(every):
            raise _Rebuild
        self._obj_descs[j] = (h1, h2, every)
        return [d for d in every if d not in old]

    # --- building and updating -------------------------------------------------

    def _full_build(self) -> None:
        self._reset()
        self._state = self._label_state()
        self._version = self.kb.version
        self._update(list(range(self.m)), full=True)

    def sync(self) -> bool:
        """Bring the index up to the knowledge base; True when the knowledge had changed.

        A change of knowledge also clears the failed marks (SPEC: a failed
        question leaves the candidate set until the knowledge changes).
        """
        if self._version == self.kb.version:
            return False
        state = self._label_state()
        try:
            changed = self._changed_objects(state)
            self._state = state
            self._version = self.kb.version
            self._update(changed, full=False)
        except _Rebuild:
            self._full_build()
            return True
        self._failed = np.zeros((self._rows(), self.n + 1), dtype=bool)
        self._maybe_compact()
        return True

    def _changed_objects(self, state: LabelState) -> list[int]:
        """Objects that gained labels since the last sync; _Rebuild if any mask must change."""
        changed = self._gained_labels(state, self._state)
        if changed is None:
            raise _Rebuild  # a label removed or reused: existing items change
        return changed

    def _update(self, changed: list[int], *, full: bool) -> None:
        """Refresh the descriptions of `changed` objects and append the new contexts.

        New local items arise only from changed neighbours' new descriptions,
        so only the targets next to a changed object are visited.
        """
        fresh_loc: dict[int, list[int]] = {}
        for nb in changed:
            new_descs = self._describe(nb)
            if not new_descs:
                continue
            for t, r in self._rev[nb]:
                have = self._loc_set[t]
                for d in new_descs:
                    item = self._local_item(r, d)
                    if item not in have:
                        have.add(item)
                        fresh_loc.setdefault(t, []).append(item)
        valid = self._type_valid().any(axis=1)
        # Targets that can no longer be asked about need no new contexts.
        targets = sorted(t for t in set(changed) | set(fresh_loc) if valid[t])
        self._extend(targets, fresh_loc, full=full)

    def _extend(self, targets: list[int], fresh_loc: dict[int, list[int]], *, full: bool) -> None:
        """Append the contexts of `targets` that use at least one new item."""
        h1_t: list[int] = []
        h1_i: list[int] = []
        h1_n: list[bool] = []
        h2_t: list[int] = []
        h2_i: list[int] = []
        h2_n: list[bool] = []
        l_t: list[int] = []
        l_i: list[int] = []
        l_n: list[bool] = []
        for g, t in enumerate(targets):
            h1, h2, _ = self._obj_descs[t]
            for old, new, lists in (
                (self._h1[t], [self._desc_head[d] for d in h1], (h1_t, h1_i, h1_n)),
                (self._h2[t], [self._desc_head[d] for d in h2], (h2_t, h2_i, h2_n)),
            ):
                old_set = set(old)
                _grow(lists, g, old, [it for it in new if it not in old_set])
            _grow((l_t, l_i, l_n), g, self._loc[t], fresh_loc.get(t, []))
        self._emit_all(targets, (h1_t, h1_i, h1_n), (h2_t, h2_i, h2_n), (l_t, l_i, l_n), full)

    def _emit_all(
        self,
        targets: list[int],
        h1_lists: tuple[list[int], list[int], list[bool]],
        h2_lists: tuple[list[int], list[int], list[bool]],
        loc_lists: tuple[list[int], list[int], list[bool]],
        full: bool,
    ) -> None:
        """Generate every kind of the level table from the targets' item lists."""
        tg = np.asarray(targets, dtype=np.int64)
        groups = len(targets)
        h1 = _Group(*h1_lists, full)
        h2 = _Group(*h2_lists, full)
        loc = _Group(*loc_lists, full)
        glob = (_REGION0 + self._regions[tg]) if groups else np.zeros(0, dtype=np.int64)
        on = self._on
        out: list[tuple[np.ndarray, ...]] = []
        none = np.zeros(0, dtype=np.int64)

        def emit(
            kind: str,
            g: np.ndarray,
            head: np.ndarray = none,
            gl: bool = False,
            l1: np.ndarray = none,
            l2: np.ndarray = none,
        ) -> None:
            if not on[_K[kind]] or len(g) == 0:
                return
            zeros = np.zeros(len(g), dtype=np.int64)
            out.append(
                (
                    tg[g],
                    head if len(head) else zeros,
                    glob[g] if gl else zeros,
                    l1 if len(l1) else zeros,
                    l2 if len(l2) else zeros,
                    np.full(len(g), _K[kind], dtype=np.int8),
                )
            )

        # Level 1.
        emit("self", h1.g[h1.new], head=h1.item[h1.new])
        emit("two_self", h2.g[h2.new], head=h2.item[h2.new])
        emit("local", loc.g[loc.new], l1=loc.item[loc.new])
        if full:
            emit("global", np.arange(groups), gl=True)
        # Level 2.
        emit("self_global", h1.g[h1.new], head=h1.item[h1.new], gl=True)
        a, b = _cross(h1, loc, groups)
        emit("self_local", h1.g[a], head=h1.item[a], l1=loc.item[b])
        emit("local_global", loc.g[loc.new], l1=loc.item[loc.new], gl=True)
        all_a, all_b, pair_new = self._pairs(loc)
        pa, pb = all_a[pair_new], all_b[pair_new]
        pair_g = loc.g[pa]
        emit("two_local", pair_g, l1=loc.item[pa], l2=loc.item[pb])
        # Level 3.
        emit("self_global_local", h1.g[a], head=h1.item[a], gl=True, l1=loc.item[b])
        a2, b2 = _cross(h2, loc, groups)
        emit("two_self_local", h2.g[a2], head=h2.item[a2], l1=loc.item[b2])
        emit("two_self_global", h2.g[h2.new], head=h2.item[h2.new], gl=True)
        if on[_K["self_two_local"]] and len(all_a):
            # Every pair, old ones too: a new self item makes new contexts with old pairs.
            pairs = _Group.of(loc.g[all_a], np.arange(len(all_a)), pair_new)
            a3, b3 = _cross(h1, pairs, groups)
            emit(
                "self_two_local",
                h1.g[a3],
                head=h1.item[a3],
                l1=loc.item[all_a[b3]],
                l2=loc.item[all_b[b3]],
            )
        emit("global_two_local", pair_g, gl=True, l1=loc.item[pa], l2=loc.item[pb])
        if not out:
            return
        cols = [np.concatenate(parts) for parts in zip(*out, strict=True)]
        x = self._matches(cols[1], cols[2], cols[3], cols[4])
        target = cols[0].astype(np.int32)
        self._chunks.append(
            (
                target,
                cols[1].astype(np.int32),
                cols[2].astype(np.int32),
                cols[3].astype(np.int32),
                cols[4].astype(np.int32),
                cols[5],
                x.astype(np.int32),
                LEVELS[cols[5]],
                gamma(x),
            )
        )
        self._rows_of += np.bincount(target, minlength=self.m)
        self._cols = None

    def _pairs(self, loc: _Group) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unordered pairs of a target's local items where neither implies the other,
        and whether each pair has a new item.

        "above the red object" is implied by "above the red circle" (the circle
        IS a red object), so such a pair says no more than its stronger item.
        """
        a, b = _pairs_within(loc.g)
        if len(a) == 0:
            return a, b, np.zeros(0, dtype=bool)
        items_a, items_b = loc.item[a], loc.item[b]
        rel = np.asarray(self._item_rel, dtype=np.int64)
        desc = np.asarray(self._item_desc, dtype=np.int64)
        keys = np.asarray(self._desc_keys, dtype=np.int64).reshape(-1, self.n + 1)
        same_rel = rel[items_a] == rel[items_b]
        ka, kb = keys[desc[items_a]], keys[desc[items_b]]
        a_in_b = ((ka == -1) | (ka == kb)).all(axis=1)
        b_in_a = ((kb == -1) | (kb == ka)).all(axis=1)
        keep = ~(same_rel & (a_in_b | b_in_a))
        a, b = a[keep], b[keep]
        return a, b, loc.new[a] | loc.new[b]

    def _matches(self, *items: np.ndarray) -> np.ndarray:
        """x: popcount of the AND of each row's item bitsets (item 0 matches all).

        Item tuples repeat across targets (neighbours share neighbours), so
        each distinct tuple is computed once; single items use stored counts.
        """
        n_items = self._n_items
        cols = [np.asarray(c, dtype=np.int64) for c in items]
        if n_items ** len(cols) >= 2**62:
            return self._and_count(cols)
        key = np.zeros(len(cols[0]), dtype=np.int64)
        for c in cols:
            key = key * n_items + c
        uniq, inverse = np.unique(key, return_inverse=True)
        parts = []
        rest = uniq
        for _ in cols:
            parts.append(rest % n_items)
            rest = rest // n_items
        parts.reverse()
        return self._and_count(parts)[inverse]

    def _and_count(self, cols: list[np.ndarray]) -> np.ndarray:
        masks = self._masks[: self._n_items]
        counts = np.asarray(self._counts, dtype=np.int64)
        size = len(cols[0])
        x = np.empty(size, dtype=np.int64)
        used = np.stack([c > 0 for c in cols])
        single = used.sum(axis=0) <= 1
        # One item (or none): its stored count.
        x[single] = counts[np.max(np.stack(cols), axis=0)[single]]
        multi = np.flatnonzero(~single)
        for lo in range(0, len(multi), _CHUNK):
            rows = multi[lo : lo + _CHUNK]
            acc = None
            for c, u in zip(cols, used, strict=True):
                pick = rows[u[rows]]
                if len(pick) == len(rows):
                    part = masks[c[rows]]
                    acc = part if acc is None else acc & part
                elif len(pick):
                    # Rows without this item keep their accumulator (item 0 = all).
                    part = masks[np.where(u[rows], c[rows], 0)]
                    acc = part if acc is None else acc & part
            x[rows] = popcount_rows(acc)
        return x

    def _rows(self) -> int:
        return sum(len(c[0]) for c in self._chunks)

    def _columns(self) -> tuple[np.ndarray, ...]:
        if self._cols is None:
            if self._chunks:
                self._cols = tuple(
                    np.concatenate(parts) for parts in zip(*self._chunks, strict=True)
                )
                self._chunks = [self._cols]
            else:
                empty = np.zeros(0, dtype=np.int32)
                small = np.zeros(0, dtype=np.int8)
                self._cols = (empty,) * 5 + (small, empty, small, np.zeros(0))
            if len(self._failed) != len(self._cols[0]):
                grown = np.zeros((len(self._cols[0]), self.n + 1), dtype=bool)
                grown[: len(self._failed)] = self._failed[: len(grown)]
                self._failed = grown
        return self._cols

    def _maybe_compact(self) -> None:
        """Drop contexts of targets that can never be asked about again (over half of them)."""
        total = int(self._rows_of.sum())
        if total < 4096:
            return
        dead = ~self._type_valid().any(axis=1)
        if 2 * int(self._rows_of[dead].sum()) <= total:
            return
        cols = self._columns()
        alive = ~dead[cols[0]]
        self._cols = tuple(c[alive] for c in cols)
        self._chunks = [self._cols]
        self._failed = self._failed[alive]
        self._rows_of[dead] = 0

    # --- reading candidates ----------------------------------------------------

    def candidate_rows(self, target: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(context rows, type codes) of every candidate; type 0 is object, i + 1 feature i."""
        self.sync()
        cols = self._columns()
        valid = self._type_valid()[cols[0]] & ~self._failed
        if target is not None:
            valid &= (cols[0] == target)[:, None]
        rows, types = np.nonzero(valid)
        return rows, types

    def mark_failed(self, row: int, type_code: int) -> None:
        self._columns()
        self._failed[row, type_code] = True

    def indescribable(self) -> tuple[int, ...]:
        """Ids of the unlabeled objects that no candidate with x = 1 names (failures aside)."""
        self.sync()
        cols = self._columns()
        ls = self.kb.ls_mask()
        named = np.zeros(self.m, dtype=bool)
        named[cols[0][cols[6] == 1]] = True
        return tuple(self.kb.ids[j] for j in np.flatnonzero(~ls & ~named))

    def _parts(self, desc: int) -> tuple[tuple[str, str], ...]:
        key = self._desc_keys[desc]
        names = [f.name for f in self.kb.features] + [OBJECT]
        return tuple(
            (names[slot], self._names[slot][code]) for slot, code in enumerate(key) if code >= 0
        )

    def context(self, row: int) -> Context:
        cols = self._columns()
        head, glob, l1, l2 = (int(cols[c][row]) for c in (1, 2, 3, 4))
        self_items = self._parts(self._item_desc[head]) if head else ()
        local = tuple(
            sorted(
                (
                    LocalItem(RELATIONS[self._item_rel[it]], self._parts(self._item_desc[it]))
                    for it in (l1, l2)
                    if it
                ),
                key=_local_order,
            )
        )
        return Context(self_items, local, (glob - _REGION0) if glob else None)

    def query(self, row: int, type_code: int) -> Query:
        """The frozen Query of one candidate."""
        cols = self._columns()
        kind, matches = int(cols[5][row]), int(cols[6][row])
        return self._query(row, type_code, self.context(row), kind, matches)


def _grow(
    lists: tuple[list[int], list[int], list[bool]], g: int, old: list[int], fresh: list[int]
) -> None:
    """Append a target's items to the (group, item, new) lists, old ones first; the
    fresh ones join the target's own list."""
    groups, items, new = lists
    groups.extend([g] * (len(old) + len(fresh)))
    items.extend(old)
    items.extend(fresh)
    new.extend([False] * len(old))
    new.extend([True] * len(fresh))
    old.extend(fresh)


def _local_order(item: LocalItem) -> tuple:
    """Relation order, then the description's form, then its words: text is canonical."""
    return (_REL_CODE[item.relation], tuple(name for name, _ in item.neighbor), item.neighbor)


class _Group:
    """Items of several targets: group number (position in the target list), item, new flag."""

    def __init__(self, g: list[int], item: list[int], new: list[bool], full: bool) -> None:
        self.g = np.asarray(g, dtype=np.int64)
        self.item = np.asarray(item, dtype=np.int64)
        self.new = np.asarray(new, dtype=bool) | full

    @classmethod
    def of(cls, g: np.ndarray, item: np.ndarray, new: np.ndarray) -> _Group:
        grp = cls.__new__(cls)
        grp.g, grp.item, grp.new = g, item, new
        return grp


def _ramp(counts: np.ndarray) -> np.ndarray:
    """0..c-1 for each count c, concatenated."""
    total = int(counts.sum())
    starts = np.cumsum(counts) - counts
    return np.arange(total, dtype=np.int64) - np.repeat(starts, counts)


def _cross(a: _Group, b: _Group, groups: int) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i in a, j in b) of the same target where either is new (b sorted by group)."""
    if len(a.g) == 0 or len(b.g) == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    counts = np.bincount(b.g, minlength=groups)
    offsets = np.cumsum(counts) - counts
    rep = counts[a.g]
    ai = np.repeat(np.arange(len(a.g), dtype=np.int64), rep)
    bj = np.repeat(offsets[a.g], rep) + _ramp(rep)
    keep = a.new[ai] | b.new[bj]
    return ai[keep], bj[keep]


def _pairs_within(g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs i < j within each group (g sorted)."""
    if len(g) < 2:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    counts = np.bincount(g)
    offsets = np.cumsum(counts) - counts
    pos = np.arange(len(g), dtype=np.int64) - offsets[g]
    rep = counts[g] - pos - 1
    ai = np.repeat(np.arange(len(g), dtype=np.int64), rep)
    bj = ai + 1 + _ramp(rep)
    return ai, bj
