"""The result of parsing one reply: an intent, labels, and what the robot should ask next."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

from curiobot.nlu.lexicon import bundled_features

Intent = Literal["answer", "dont_know", "clarify", "affirm", "deny", "quit", "help", "none"]
#: What a question asks for: "object", or a feature of the lexicon ("color", "shape", "size").
Expect = str | None
#: A label's kind: a feature's name, or "object".
Kind = str
Polarity = Literal["yes", "no"] | None

INTENTS: tuple[Intent, ...] = (
    "answer",
    "dont_know",
    "clarify",
    "affirm",
    "deny",
    "quit",
    "help",
    "none",
)
OBJECT = "object"


def expects() -> tuple[str, ...]:
    """What a question may ask for with the bundled lexicon: "object", then every feature."""
    return (OBJECT, *bundled_features())


def _kinds(present: Iterable[str]) -> list[str]:
    """The bundled features, any other feature present, and "object" last: JSON keys in order."""
    return list(dict.fromkeys([*bundled_features(), *present, OBJECT]))


@dataclass(frozen=True)
class Labels:
    """Labels sorted by kind: each feature's, and (non-compositional or whole) objects'."""

    groups: tuple[tuple[str, tuple[str, ...]], ...] = ()

    @classmethod
    def of(cls, pairs: Iterable[tuple[str, str]]) -> Labels:
        """From (kind, label) pairs, each label once per kind, in order."""
        by_kind: dict[str, dict[str, None]] = {}
        for kind, label in pairs:
            by_kind.setdefault(kind, {})[label] = None
        if not by_kind:
            return NO_LABELS
        order = _kinds(by_kind)
        return cls(tuple((k, tuple(by_kind[k])) for k in order if k in by_kind))

    def get(self, kind: str) -> tuple[str, ...]:
        """The labels of one kind ("color", "size", "object"), in order."""
        for name, labels in self.groups:
            if name == kind:
                return labels
        return ()

    @property
    def color(self) -> tuple[str, ...]:
        return self.get("color")

    @property
    def shape(self) -> tuple[str, ...]:
        return self.get("shape")

    @property
    def object(self) -> tuple[str, ...]:
        return self.get(OBJECT)

    def __bool__(self) -> bool:
        return bool(self.groups)

    def flat(self) -> tuple[str, ...]:
        """Every label, in kind order (features, then objects)."""
        return tuple(label for _, labels in self.groups for label in labels)

    def to_json(self) -> dict[str, list[str]]:
        present = dict(self.groups)
        return {k: list(present.get(k, ())) for k in _kinds(present)}


NO_LABELS = Labels()

#: Who a claim is about: the question's target, one of the question's landmarks, the
#: object of the robot's previous question, another object the reply describes, or no
#: object at all (the person, the weather, the game).
ReferentKind = Literal["target", "landmark", "previous", "other", "none"]
REFERENT_KINDS: tuple[ReferentKind, ...] = ("target", "landmark", "previous", "other", "none")


@dataclass(frozen=True)
class Description:
    """How a reply picks out an object in words: "the trapezoid itself", "the one beside
    it", "bottom right", "the leftmost circle", "the other circles".

    The parser knows no scene; whoever holds one resolves the description to
    the objects it may mean (curiobot's core does, with its human reading).

    - `text`: the words as the reply said them (normal forms);
    - `labels`: the labels the description uses, as (kind, label) pairs ("trapezoid");
    - `row` and `column`: the part of the scene it names: row "top", "center"
      or "bottom", column "left", "center" or "right" ("bottom right"; "on the
      left" names a column only, "in the middle" both centers);
    - `extreme` and `rank`: the end of the scene it counts from ("left" for
      "leftmost", rank 1; "the second one from the left", rank 2);
    - `relation` and `anchor`: a direction from another object ("left of",
      "right of", "above", "below", "beside", "near") and that object: "target"
      (the one the clause before was about: "beside it"), "landmarks" (the
      objects named before: "between them"), "previous", or None
      when `anchor_labels` describe it ("next to the star");
    - `other`: it says it is not the object the reply was about ("the other one");
    - `plural`: it means more than one object ("the other circles", "both").
    """

    text: str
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
    #: An ordinal was said ("the first one"), so `rank` is the person's, not the default.
    ordinal: bool = False

    def to_json(self) -> dict[str, object]:
        return {
            "text": self.text,
            "labels": [list(p) for p in self.labels],
            "row": self.row,
            "column": self.column,
            "extreme": self.extreme,
            "rank": self.rank,
            "relation": self.relation,
            "anchor": self.anchor,
            "anchor_labels": [list(p) for p in self.anchor_labels],
            "other": self.other,
            "plural": self.plural,
        }


@dataclass(frozen=True)
class Claim:
    """What a reply says about one referent other than the question's target.

    `features` and `object` are labels asserted of it, as in a Parse; `negated`
    labels it is said not to have ("the last one was green, not blue");
    `hedged` says the person was not sure. `description` is how the reply
    named it (None for "previous" and "none").
    """

    referent: ReferentKind
    features: tuple[tuple[str, str], ...] = ()
    object: str | None = None
    description: Description | None = None
    negated: Labels = NO_LABELS
    hedged: bool = False

    def label(self, feature: str) -> str | None:
        for name, label in self.features:
            if name == feature:
                return label
        return None

    def to_json(self) -> dict[str, object]:
        given = dict(self.features)
        doc: dict[str, object] = {"referent": self.referent}
        doc |= {kind: given.get(kind) for kind in _kinds(given) if kind != OBJECT}
        return doc | {
            "object": self.object,
            "description": None if self.description is None else self.description.to_json(),
            "negated": self.negated.to_json(),
            "hedged": self.hedged,
        }


@dataclass(frozen=True)
class Parse:
    """What a reply says, and what the robot must still ask before it learns.

    Labels to learn (SPEC's keys):

    - `features`: the canonical label of every feature the reply gives for
      the object asked about, as (feature, label) pairs in the lexicon's
      order; `color`, `shape` and `label(feature)` read them. `object` is
      "<color> <shape>" when both are given, a
      non-compositional label ("mug") when the reply named the thing by words
      outside the lexicon, else None. None of them is ever a label the reply
      negated, a label of a landmark ("below the cross"), or a word that
      needs confirming.
    - `new_words`: the labels among those that are outside the lexicon, taken
      as open vocabulary: survey color names ("chartreuse", "burnt orange"),
      English nouns as shapes or objects ("squiggle", "mug").

    For the conversation (none of these is learned as it stands):

    - `negated`: labels the reply says the object is not, by kind ("definitely
      not blue or green" -> color blue, green; "not a red circle, a red oval"
      -> object "red circle"). A label the reply also asserts later is not in
      it. The robot can say "so not blue - what is it?". `rejected` is the
      same labels as one flat list (kept for older readers).
    - `unconfirmed`: a word that fills a slot but is in no vocabulary of that
      kind, though spelled like a word ("blorange" on a color question, "a
      flurbo" on a shape question). The robot should ask "Is 'blorange' the
      name of this color?" and learn it only after a yes.
    - `choices`: candidate shape labels for an everyday name that a reader
      would take for more than one ("diamond" -> parallelogram, square). The
      robot should ask which one is meant; `shape` stays None.
    - `echoes`: labels the reply used to point at other objects (landmarks of
      "below the cross", "next to the red star", or labels of the question
      itself repeated on a question of another type), never learned.
    - `polarity`: "yes" or "no" when the reply opens with one ("yes", "yep,
      red", "no, it's blue", "definitely not"), for yes/no confirmations such
      as "Earlier I learned that this color is blue. Is it red?"; else None.
      A reply can have a polarity and still be an answer ("no, it's blue").

    Who each label is about (SPEC: a reply is a set of claims, each about one
    referent): the fields above are the claims about the question's target.
    `description` is how the reply named the target when it did ("the
    leftmost circle is blue", "bottom left is a black octagon"), for whoever
    holds the scene to check that it fits. `claims` are what the reply says
    about other referents: the previous question's object ("no, the last one
    was green"), a landmark of the question ("the trapezoid itself is
    orange"), another object it describes ("the one beside it is pink"), or
    no object (the person: "my favourite colour is blue"). None of them is
    ever in the target's fields. `small_talk` marks a reply that says nothing
    of the scene (greetings, thanks, remarks about the game or the person);
    `about_person` those that talk about the person ("I love hearts").

    Flags: `hedged` (the human is not sure), `corrected` (a label was taken
    back on the way to the answer), `too_long` (refused unparsed, intent
    none). Intent "answer" means the reply gives a label to learn (about any
    object), a word to confirm, or candidates to choose from.
    """

    intent: Intent
    features: tuple[tuple[str, str], ...] = ()
    object: str | None = None
    hedged: bool = False
    corrected: bool = False
    new_words: tuple[str, ...] = ()
    rejected: tuple[str, ...] = ()
    too_long: bool = False
    negated: Labels = NO_LABELS
    unconfirmed: Labels = NO_LABELS
    choices: Labels = NO_LABELS
    echoes: Labels = NO_LABELS
    polarity: Polarity = None
    description: Description | None = None
    claims: tuple[Claim, ...] = ()
    small_talk: bool = False
    about_person: bool = False

    def label(self, feature: str) -> str | None:
        """The label the reply gives for one feature ("color", "size"), or None."""
        for name, label in self.features:
            if name == feature:
                return label
        return None

    @property
    def color(self) -> str | None:
        return self.label("color")

    @property
    def shape(self) -> str | None:
        return self.label("shape")

    @property
    def has_label(self) -> bool:
        return bool(self.features) or self.object is not None

    @property
    def needs_question(self) -> bool:
        """Whether the robot must ask before it can learn part of this reply."""
        return bool(self.unconfirmed or self.choices)

    def to_json(self) -> dict[str, object]:
        """The `curiobot parse` object: SPEC's keys (intent, every feature of the lexicon,
        object), then the flags and the rest."""
        given = dict(self.features)
        doc: dict[str, object] = {"intent": self.intent}
        doc |= {kind: given.get(kind) for kind in _kinds(given) if kind != OBJECT}
        return doc | {
            "object": self.object,
            "hedged": self.hedged,
            "corrected": self.corrected,
            "new_words": list(self.new_words),
            "rejected": list(self.rejected),
            "too_long": self.too_long,
            "negated": self.negated.to_json(),
            "unconfirmed": self.unconfirmed.to_json(),
            "choices": self.choices.to_json(),
            "echoes": self.echoes.to_json(),
            "polarity": self.polarity,
            "description": None if self.description is None else self.description.to_json(),
            "claims": [claim.to_json() for claim in self.claims],
            "small_talk": self.small_talk,
            "about_person": self.about_person,
        }
