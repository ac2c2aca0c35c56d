"""The result of parsing one reply: an intent, labels and flags (SPEC section 3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Intent = Literal["answer", "dont_know", "clarify", "affirm", "deny", "quit", "help", "none"]
Expect = Literal["object", "color", "shape"] | None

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


@dataclass(frozen=True)
class Parse:
    """What a reply says.

    `object` is "<color> <shape>" when both features are given, a
    non-compositional label ("mug") when the reply named the thing by a lone
    word outside the lexicon, else None. `new_words` are the labels outside
    the lexicon that were accepted as open vocabulary; `rejected` are labels
    the reply said the object is not ("not red, blue" rejects "red").
    `too_long` marks a reply refused unparsed for its length (intent none).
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

    @property
    def has_label(self) -> bool:
        return self.color is not None or self.shape is not None or self.object is not None

    def to_json(self) -> dict[str, object]:
        """The `curiobot parse` object: SPEC's four keys, then the flags."""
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
        }
