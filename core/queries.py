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
Which candidates exist, and how many objects each matches, depends on the
reading of context (`core.readings`: `paper` or `human`); the human reading
adds the order items (extremes and ordinals: "the leftmost red object", "the
second object from the top"), diagonal relations, "closest to" and "between".
The human reading's order items also rank by size ("the biggest red object")
and by nearness to a corner, an edge or the center of the scene ("the object
nearest the top left corner of the scene"), and count within a row or a
column of the grid as well as within a cell ("the leftmost object in the top
row"). `generate` here lists the candidates as `Query` objects (for tests,
tools and small scenes).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any

from curiobot.core.errors import KnowledgeError
from curiobot.core.features import FEATURES, OBJECT, FeatureType, adjectives_first

if TYPE_CHECKING:
    from curiobot.core.knowledge import KnowledgeBase

#: A description of an object by known labels: (feature name or "object", label)
#: pairs, in feature order with the object label last.
Description = tuple[tuple[str, str], ...]


@dataclass(frozen=True, slots=True)
class Kind:
    """One row of the table of context levels (the paper's Sec. 3.1.1, plus order kinds).

    `order` marks the human reading's kinds with an order item (an extreme or
    an ordinal), which counts as one global item, as a region does; `band`
    the kinds whose order counts within a row or a column of the grid (the
    band is their global item, in place of a region).
    """

    name: str
    level: int
    n_self: int
    glob: bool
    n_local: int
    order: bool = False
    band: bool = False


#: The 4 + 4 + 5 kinds of Sec. 3.1.1.
PAPER_KINDS: tuple[Kind, ...] = (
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
#: The human reading's kinds with an order item: the order item alone, with a
#: self item, with the target's region (the order within the region), or both;
#: then the order within the target's row or column, alone or with a self item.
ORDER_KINDS: tuple[Kind, ...] = (
    Kind("order", 1, 0, False, 0, order=True),
    Kind("self_order", 2, 1, False, 0, order=True),
    Kind("order_global", 2, 0, True, 0, order=True),
    Kind("self_order_global", 3, 1, True, 0, order=True),
    Kind("order_band", 2, 0, True, 0, order=True, band=True),
    Kind("self_order_band", 3, 1, True, 0, order=True, band=True),
)
#: Every kind; a kind's code is its index here (the paper's come first, unchanged).
KINDS: tuple[Kind, ...] = PAPER_KINDS + ORDER_KINDS
KIND_CODES: Mapping[str, int] = {k.name: code for code, k in enumerate(KINDS)}
MAX_LEVEL = 3


@dataclass(frozen=True, slots=True)
class LocalItem:
    """A local item: the target is `relation` of some object that fits `neighbor`.

    `other` is the second landmark of "between" ("between the red cross and
    the blue star"), None for every other relation.
    """

    relation: str
    neighbor: Description
    other: Description | None = None

    def to_json(self) -> list[Any]:
        doc: list[Any] = [self.relation, [list(p) for p in self.neighbor]]
        if self.other is not None:
            doc.append([list(p) for p in self.other])
        return doc


#: Order directions: which end of the scene an order item counts from.
ORDER_DIRECTIONS: tuple[str, ...] = ("left", "right", "top", "bottom")
#: Orders by size: the extreme only ("the biggest red object", "the smallest object").
SIZE_ORDERS: tuple[str, ...] = ("biggest", "smallest")
#: Orders by nearness to a point or a side of the scene, the extreme only ("the
#: object nearest the top left corner of the scene"): the four corners, the
#: center and the four edges.
CORNERS: tuple[str, ...] = ("top left corner", "top right corner",
                            "bottom left corner", "bottom right corner")  # fmt: skip
EDGES: tuple[str, ...] = ("top edge", "bottom edge", "left edge", "right edge")
NEAR_ORDERS: tuple[str, ...] = (*CORNERS, "center", *EDGES)
#: Every order an order item may follow.
ORDERS: tuple[str, ...] = (*ORDER_DIRECTIONS, *SIZE_ORDERS, *NEAR_ORDERS)
#: The bands of the 3 x 3 grid an order may count within: rows 0-2 (top to
#: bottom), then columns 3-5 (left to right).
BANDS: tuple[str, ...] = ("top row", "middle row", "bottom row",
                          "left column", "middle column", "right column")  # fmt: skip


@dataclass(frozen=True, slots=True)
class OrderItem:
    """An order item: the target is the `rank`-th object of an order among those that
    fit the rest of the description (rank 1: "the leftmost", 2: "the second ...
    from the left"). `direction` is one of ORDERS: a side of the scene to count
    from (ORDER_DIRECTIONS, ranks 1 to 3), size (SIZE_ORDERS) or nearness to a
    point or an edge (NEAR_ORDERS), these two with rank 1 only."""

    direction: str
    rank: int

    def to_json(self) -> list[Any]:
        return [self.direction, self.rank]


@dataclass(frozen=True, slots=True)
class Context:
    """C = <SC, LC, gc>: self items, local items and the global region (or None).

    `order` is the human reading's order item, None in the paper reading;
    `band` (an index into BANDS) the row or column it counts within, in place
    of a region.
    """

    self_items: Description
    local: tuple[LocalItem, ...]
    region: int | None
    order: OrderItem | None = None
    band: int | None = None

    @property
    def size(self) -> int:
        """How many items of context the query embeds."""
        return (
            len(self.self_items)
            + len(self.local)
            + (self.region is not None)
            + (self.order is not None)
            + (self.band is not None)
        )

    def to_json(self) -> dict[str, Any]:
        phrases = templates()
        doc: dict[str, Any] = {
            "self": [list(p) for p in self.self_items],
            "local": [li.to_json() for li in self.local],
            "global": None if self.region is None else phrases.regions[self.region],
        }
        if self.order is not None:
            doc["order"] = self.order.to_json()
        if self.band is not None:
            doc["band"] = BANDS[self.band]
        return doc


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
    #: A yes/no verification question (core.verification) asks whether the
    #: target has these labels, already held: (feature, label) pairs. () for
    #: the open questions that ask for a label.
    asserted: Description = ()

    @property
    def alpha(self) -> int:
        return self.level

    @property
    def is_verification(self) -> bool:
        """A yes/no question about held labels, not a question for a new one."""
        return bool(self.asserted)

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "question": self.text,
            "type": self.type,
            "target": self.target,
            "kind": self.kind,
            "context": self.context.to_json(),
            "level": self.level,
            "matches": self.matches,
        }
        if self.asserted:
            doc["asserted"] = [list(p) for p in self.asserted]
        return doc


@dataclass(frozen=True, slots=True)
class Templates:
    """The phrases of `templates.toml`, checked once at load."""

    kinds: Mapping[str, str]
    local: str
    between: str
    noun: str
    types: Mapping[str, str]
    relations: Mapping[str, str]
    regions: tuple[str, ...]
    extremes: Mapping[str, str]
    ordinals: Mapping[str, str]
    ranks: Mapping[int, str]
    #: The phrases of BANDS, in their order ("in the top row", ...).
    bands: tuple[str, ...] = ()
    #: The yes/no verification question ([verify]): the open questions' common
    #: opening, the yes/no template, and the first letters that take "an".
    verify_opening: str = "What is the {type} of the "
    verify_question: str = "Is the {type} of the {subject} {label}?"
    an_before: tuple[str, ...] = ("a", "e", "i", "o", "u")

    def type_word(self, query_type: str) -> str:
        return self.types.get(query_type, query_type)

    def head(
        self, features: Sequence[FeatureType], parts: Description, order: OrderItem | None = None
    ) -> str:
        """Adjectives in word order, then the noun (or "object"), with an order item
        around them ("leftmost red object", "second large red object from the left")."""
        by_name = dict(parts)
        # A feature the session does not learn may still be said where the robot
        # perceives it (the human reading's sizes: "the small red object").
        named = {f.name for f in features}
        features = [*features, *(f for n, f in FEATURES.items() if n in by_name and n not in named)]
        said = [features[i] for i in adjectives_first(features) if features[i].name in by_name]
        adjectives = [by_name[f.name] for f in said if not f.is_noun]
        nouns = [by_name[f.name] for f in said if f.is_noun]
        if OBJECT in by_name:
            # A name of its own ("mug") names the thing: it takes the noun's place, and
            # says no less (an object label belongs to its combination of instances).
            nouns = [by_name[OBJECT]]
        if len(nouns) > 1:
            raise KnowledgeError(f"cannot phrase a description with two nouns: {parts}")
        words = " ".join([*adjectives, nouns[0] if nouns else self.noun])
        if order is None:
            return words
        if order.rank == 1:
            return self.extremes[order.direction].format(head=words)
        return self.ordinals[order.direction].format(rank=self.ranks[order.rank], head=words)

    def local_phrase(self, features: Sequence[FeatureType], item: LocalItem) -> str:
        """ "to the left of the red cross", "between the red cross and the blue star"."""
        head = self.head(features, item.neighbor)
        if item.other is not None:
            return self.between.format(
                relation=self.relations[item.relation],
                head=head,
                other=self.head(features, item.other),
            )
        return self.local.format(relation=self.relations[item.relation], head=head)

    def question(
        self, features: Sequence[FeatureType], kind: str, query_type: str, context: Context
    ) -> str:
        fields = {
            "type": self.type_word(query_type),
            "head": self.head(features, context.self_items, context.order),
            "global": "" if context.region is None else self.regions[context.region],
            "band": "" if context.band is None else self.bands[context.band],
        }
        for k, item in enumerate(context.local, start=1):
            fields[f"local{k}"] = self.local_phrase(features, item)
        return self.kinds[kind].format(**fields)

    def verification(self, open_text: str, query_type: str, label: str, noun: bool) -> str:
        """The yes/no form of an open question: "Is the color of the circle ... red?".

        `open_text` is the open question of the same context ("What is the
        color of the circle ...?"); a `noun` label takes its article ("a star").
        """
        word = self.type_word(query_type)
        opening = self.verify_opening.format(type=word)
        if not (open_text.startswith(opening) and open_text.endswith("?")):
            raise KnowledgeError(f"cannot phrase a verification of {open_text!r}")
        subject = open_text[len(opening) : -1]
        if noun:
            label = ("an " if label[:1] in self.an_before else "a ") + label
        return self.verify_question.format(type=word, subject=subject, label=label)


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
    order = doc["order"]
    missing_dirs = [d for d in ORDERS if d not in order["extremes"]]
    missing_dirs += [d for d in ORDER_DIRECTIONS if d not in order["ordinals"]]
    if missing_dirs:
        raise KnowledgeError(f"templates.toml lacks the order phrases for {missing_dirs}")
    bands = tuple(doc["bands"][name] for name in BANDS)
    verify = doc["verify"]
    return Templates(
        verify_opening=verify["opening"],
        verify_question=verify["question"],
        an_before=tuple(verify["an_before"]),
        kinds=kinds,
        local=doc["parts"]["local"],
        between=doc["parts"]["between"],
        noun=doc["parts"]["noun"],
        types=dict(doc["types"]),
        relations=dict(doc["relations"]),
        regions=regions,
        extremes=dict(order["extremes"]),
        ordinals=dict(order["ordinals"]),
        ranks={int(k): v for k, v in order["ranks"].items()},
        bands=bands,
    )


def generate(
    kb: KnowledgeBase, *, max_level: int = MAX_LEVEL, use_global: bool = True
) -> tuple[Query, ...]:
    """Every candidate query for the knowledge base's current state.

    This materialises `Query` objects, so it is meant for small scenes and
    tests; the engine works on the index's arrays directly.
    """
    from curiobot.core.readings.paper import CandidateIndex

    index = CandidateIndex(kb, max_level=max_level, use_global=use_global)
    rows, types = index.candidate_rows()
    return tuple(index.query(int(r), int(t)) for r, t in zip(rows, types, strict=True))
