"""What both readings' candidate indexes share (core.readings.paper and .human).

An index is built on a knowledge base and kept up to date with it: it needs
to know which objects gained labels since it last looked (and when a label
was removed or reused, which only a rebuild handles), which question types
are still open for every object, which descriptions can be phrased, and how a
candidate becomes a `Query`. Which contexts exist, and how many objects each
matches, is each reading's own.

Subclasses name their per-row columns in `COLUMNS` (targets, x, levels,
gammas, kinds) and build them in `_columns()`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from curiobot.core.errors import KnowledgeError
from curiobot.core.features import OBJECT
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.queries import KINDS, MAX_LEVEL, Context, Query, templates

#: Every feature's instance labels, and the object labels by their combination.
LabelState = tuple[tuple[tuple[str | None, ...], ...], dict[tuple[int, ...], str]]


class _Column:
    """A per-row column of an index by name (one entry per context row), read from its
    `_columns()` at the position its class's COLUMNS gives."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, index: ReadingIndex, owner: type | None = None) -> np.ndarray:
        return index._columns()[index.COLUMNS[self.name]]


class ReadingIndex:
    """The part of a candidate index that does not depend on the reading."""

    #: Position of each named column in `_columns()`.
    COLUMNS: ClassVar[Mapping[str, int]] = {}

    def __init__(self, kb: KnowledgeBase, *, max_level: int, use_global: bool) -> None:
        if not isinstance(max_level, int) or not 1 <= max_level <= MAX_LEVEL:
            raise KnowledgeError(f"max_level must be 1, 2 or 3, got {max_level!r}")
        self.kb = kb
        self.max_level = max_level
        self.use_global = use_global
        self.m, self.n = kb.m, kb.n
        #: The kinds this index may produce (by code): within the level, global if allowed.
        self._on = np.array(
            [k.level <= max_level and (use_global or not k.glob) for k in KINDS], dtype=bool
        )
        self._noun_slots = frozenset([i for i, f in enumerate(kb.features) if f.is_noun] + [kb.n])

    def _columns(self) -> tuple[np.ndarray, ...]:
        raise NotImplementedError

    # The columns the engine reads: each context row's target index, its x, level,
    # gamma (computed once, when the context was made) and kind code.
    targets = _Column()
    x = _Column()
    levels = _Column()
    gammas = _Column()
    kinds = _Column()

    # --- knowledge ----------------------------------------------------------------

    def _label_state(self) -> LabelState:
        kb = self.kb
        return (
            tuple(kb.instance_labels(i) for i in range(self.n)),
            dict(kb.object_label_items()),
        )

    def _gained_labels(self, state: LabelState, old: LabelState) -> list[int] | None:
        """Indices of the objects that gained labels from `old` to `state`; None when a
        label was removed or given to a second instance, so that what existing
        phrases fit has changed and only a rebuild keeps the index exact."""
        old_labels, old_objects = old
        new_labels, new_objects = state
        kb = self.kb
        changed = np.zeros(self.m, dtype=bool)
        for i in range(self.n):
            used = {lab for lab in old_labels[i] if lab is not None}
            for k, (before, after) in enumerate(zip(old_labels[i], new_labels[i], strict=True)):
                if before == after:
                    continue
                if before is not None or after in used:
                    return None
                changed[kb.instances[i] == k] = True
        if any(new_objects.get(combo) != label for combo, label in old_objects.items()):
            return None
        used_objects = set(old_objects.values())
        for combo, label in new_objects.items():
            if combo in old_objects:
                continue
            if label in used_objects:
                return None
            changed[kb.combo_members(combo)] = True
        return [int(j) for j in np.flatnonzero(changed)]

    def _type_valid(self) -> np.ndarray:
        """(m, n + 1): object questions for US, feature questions for unlabeled features."""
        kb = self.kb
        valid = np.empty((self.m, self.n + 1), dtype=bool)
        valid[:, 0] = ~kb.ls_mask()
        valid[:, 1:] = ~kb.labeled_mask().T
        return valid

    def _phrasable(self, parts: tuple[tuple[int, object], ...]) -> bool:
        # A description is adjectives then ONE noun (a shape or an object label).
        return sum(slot in self._noun_slots for slot, _ in parts) <= 1

    # --- questions ----------------------------------------------------------------

    def type_name(self, type_code: int) -> str:
        return OBJECT if type_code == 0 else self.kb.features[type_code - 1].name

    def _query(
        self, row: int, type_code: int, context: Context, kind_code: int, matches: int
    ) -> Query:
        """The frozen Query of one candidate: context row `row` asked as `type_code`."""
        kind = KINDS[kind_code]
        qtype = self.type_name(type_code)
        return Query(
            type=qtype,
            target=self.kb.ids[int(self.targets[row])],
            context=context,
            level=kind.level,
            matches=matches,
            text=templates().question(self.kb.features, kind.name, qtype, context),
            kind=kind.name,
        )
