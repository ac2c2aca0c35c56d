"""The result of parsing one reply: an intent, labels, and what the robot should ask next."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

Intent = Literal["answer", "dont_know", "clarify", "affirm", "deny", "quit", "help", "none"]
Expect = Literal["object", "color", "shape"] | None
Kind = Literal["color", "shape", "object"]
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
EXPECTS: tuple[str, ...] = ("object", "color", "shape")
KINDS: tuple[Kind, ...] = ("color", "shape", "object")


@dataclass(frozen=True)
class Labels:
    """Labels sorted by kind: colors, shapes and (non-compositional or whole) objects."""

    color: tuple[str, ...] = ()
    shape: tuple[str, ...] = ()
    object: tuple[str, ...] = ()

    @classmethod
    def of(cls, pairs: Iterable[tuple[str, str]]) -> Labels:
        """From (kind, label) pairs, each label once per kind, in order."""
        pairs = list(pairs)
        if not pairs:
            return NO_LABELS
        by_kind: dict[str, dict[str, None]] = {kind: {} for kind in KINDS}
        for kind, label in pairs:
            by_kind[kind][label] = None
        return cls(*(tuple(by_kind[kind]) for kind in KINDS))

    def __bool__(self) -> bool:
        return bool(self.color or self.shape or self.object)

    def flat(self) -> tuple[str, ...]:
        """Every label, colors first."""
        return (*self.color, *self.shape, *self.object)

    def to_json(self) -> dict[str, list[str]]:
        return {"color": list(self.color), "shape": list(self.shape), "object": list(self.object)}


NO_LABELS = Labels()


@dataclass(frozen=True)
class Parse:
    """What a reply says, and what the robot must still ask before it learns.

    Labels to learn (SPEC's keys):

    - `color`, `shape`: canonical labels the reply gives for the object asked
      about. `object` is "<color> <shape>" when both are given, a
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

    Flags: `hedged` (the human is not sure), `corrected` (a label was taken
    back on the way to the answer), `too_long` (refused unparsed, intent
    none). Intent "answer" means the reply gives a label to learn, a word to
    confirm, or shape candidates to choose from.
    """

    intent: Intent
    color: str | None = None
    shape: str | None = None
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

    @property
    def has_label(self) -> bool:
        return self.color is not None or self.shape is not None or self.object is not None

    @property
    def needs_question(self) -> bool:
        """Whether the robot must ask before it can learn part of this reply."""
        return bool(self.unconfirmed or self.choices)

    def to_json(self) -> dict[str, object]:
        """The `curiobot parse` object: SPEC's four keys, then the flags and the rest."""
        return {
            "intent": self.intent,
            "color": self.color,
            "shape": self.shape,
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
        }
