"""Candidate queries q = <t, s, C> with C = <SC, LC, gc> (Sec. 3.1), and their text.

A query asks for the object label ("object") or one feature's label of a
target object s, describing s by context items joined by AND:
- self items: s's own known labels, written as the head ("the red object");
- local items: a relation to a neighbour named by any of its known labels
  ("above the red object", "to the left of the cross");
- the global item: s's cell of the 3 x 3 grid ("in the top left corner of
  the scene").
The levels are the paper's table in Sec. 3.1.1 (`KINDS`: 4, 4 and 5 kinds at
levels 1, 2 and 3). The number of matches x counts the scene objects that
satisfy every item, for feature questions too (SPEC section 2).

Question text comes from `core/data/templates.toml`, one template per kind.
The incremental generator that produces candidates lives in `core.index`;
`generate` here lists them as `Query` objects (for tests, tools and small
scenes).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any

from curiobot.core.errors import KnowledgeError
from curiobot.core.features import OBJECT, FeatureType

if TYPE_CHECKING:
    from curiobot.core.knowledge import KnowledgeBase

#: A description of an object by known labels: (feature name or "object", label)
#: pairs, in feature order with the object label last.
Description = tuple[tuple[str, str], ...]


@dataclass(frozen=True, slots=True)
class Kind:
    """One row of the paper's table of context levels (Sec. 3.1.1)."""

    name: str
    level: int
    n_self: int
    glob: bool
    n_local: int


#: The 4 + 4 + 5 kinds of Sec. 3.1.1; a kind's code is its index here.
KINDS: tuple[Kind, ...] = (
    Kind("self", 1, 1, False, 0),
    Kind("two_self", 1, 2, False, 0),
    Kind("local", 1, 0, False, 1),
    Kind("global", 1, 0, True, 0),
    Kind("self_global", 2, 1, True, 0),
    Kind("self_local", 2, 1, False, 1),
    Kind("local_global", 2, 0, True, 1),
    Kind("two_local", 2, 0, False, 2),
    Kind("self_global_local", 3, 1, True, 1),
    Kind("two_self_local", 3, 2, False, 1),
    Kind("two_self_global", 3, 2, True, 0),
    Kind("self_two_local", 3, 1, False, 2),
    Kind("global_two_local", 3, 0, True, 2),
)
KIND_CODES: Mapping[str, int] = {k.name: code for code, k in enumerate(KINDS)}
MAX_LEVEL = 3


@dataclass(frozen=True, slots=True)
class LocalItem:
    """A local item: the target is `relation` of some object that fits `neighbor`."""

    relation: str
    neighbor: Description


@dataclass(frozen=True, slots=True)
class Context:
    """C = <SC, LC, gc>: self items, local items and the global region (or None)."""

    self_items: Description
    local: tuple[LocalItem, ...]
    region: int | None

    @property
    def size(self) -> int:
        """How many items of context the query embeds."""
        return len(self.self_items) + len(self.local) + (self.region is not None)

    def to_json(self) -> dict[str, Any]:
        phrases = templates()
        return {
            "self": [list(p) for p in self.self_items],
            "local": [[li.relation, [list(p) for p in li.neighbor]] for li in self.local],
            "global": None if self.region is None else phrases.regions[self.region],
        }


@dataclass(frozen=True, slots=True)
class Query:
    """A candidate question about `target` (an object id).

    `type` is "object" or a feature name; `level` is alpha; `matches` is x.
    """

    type: str
    target: int
    context: Context
    level: int
    matches: int
    text: str
    kind: str

    @property
    def alpha(self) -> int:
        return self.level

    def to_json(self) -> dict[str, Any]:
        return {
            "question": self.text,
            "type": self.type,
            "target": self.target,
            "kind": self.kind,
            "context": self.context.to_json(),
            "level": self.level,
            "matches": self.matches,
        }


@dataclass(frozen=True, slots=True)
class Templates:
    """The phrases of `templates.toml`, checked once at load."""

    kinds: Mapping[str, str]
    local: str
    noun: str
    types: Mapping[str, str]
    relations: Mapping[str, str]
    regions: tuple[str, ...]

    def type_word(self, query_type: str) -> str:
        return self.types.get(query_type, query_type)

    def head(self, features: Sequence[FeatureType], parts: Description) -> str:
        """Adjectives in feature order, then the noun (or "object")."""
        by_name = dict(parts)
        adjectives = [by_name[f.name] for f in features if not f.is_noun and f.name in by_name]
        nouns = [by_name[f.name] for f in features if f.is_noun and f.name in by_name]
        if OBJECT in by_name:
            nouns.append(by_name[OBJECT])
        if len(nouns) > 1:
            raise KnowledgeError(f"cannot phrase a description with two nouns: {parts}")
        return " ".join([*adjectives, nouns[0] if nouns else self.noun])

    def question(
        self, features: Sequence[FeatureType], kind: str, query_type: str, context: Context
    ) -> str:
        fields = {
            "type": self.type_word(query_type),
            "head": self.head(features, context.self_items),
            "global": "" if context.region is None else self.regions[context.region],
        }
        for k, item in enumerate(context.local, start=1):
            fields[f"local{k}"] = self.local.format(
                relation=self.relations[item.relation], head=self.head(features, item.neighbor)
            )
        return self.kinds[kind].format(**fields)


@cache
def templates() -> Templates:
    """Load and check the bundled templates (once per process)."""
    raw = resources.files("curiobot.core").joinpath("data/templates.toml").read_text("utf-8")
    doc = tomllib.loads(raw)
    kinds = dict(doc["kinds"])
    missing = [k.name for k in KINDS if k.name not in kinds]
    if missing:
        raise KnowledgeError(f"templates.toml lacks the kinds {missing}")
    regions = tuple(doc["regions"][str(r)] for r in range(9))
    return Templates(
        kinds=kinds,
        local=doc["parts"]["local"],
        noun=doc["parts"]["noun"],
        types=dict(doc["types"]),
        relations=dict(doc["relations"]),
        regions=regions,
    )


def generate(
    kb: KnowledgeBase, *, max_level: int = MAX_LEVEL, use_global: bool = True
) -> tuple[Query, ...]:
    """Every candidate query for the knowledge base's current state.

    This materialises `Query` objects, so it is meant for small scenes and
    tests; the engine works on the index's arrays directly.
    """
    from curiobot.core.index import CandidateIndex

    index = CandidateIndex(kb, max_level=max_level, use_global=use_global)
    rows, types = index.candidate_rows()
    return tuple(index.query(int(r), int(t)) for r, t in zip(rows, types, strict=True))
