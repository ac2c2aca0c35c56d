"""What passes between the robot, the human and the observers: plain frozen data.

A human's turn is a `Reply`: the text, and the NLU's `Parse` of it when the
speaker already knows what it means (the simulated human in --structured
mode), so that the robot skips the parser. Everything the robot says is a
`RobotLine`; every posed question ends as a `QuestionRecord` (a row of the
--log event log); a conversation ends with a `Summary`.

`answer_of` is the one conversion from what a reply says to what the engine
learns: the labels of the knowledge base's features, and an object label
only when it is a name of its own ("mug"), never the composition of the
features the reply gave.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from curiobot.core.answer import Answer
    from curiobot.core.claims import Claim, Description, Referent
    from curiobot.core.features import FeatureType
    from curiobot.core.strategies import Selection
    from curiobot.nlu import Parse
    from curiobot.nlu.parse import Description as Words


@dataclass(frozen=True, slots=True)
class Reply:
    """A human turn: the text, and optionally its parse already worked out."""

    text: str
    parse: Parse | None = None


@dataclass(frozen=True, slots=True)
class RobotLine:
    """One robot utterance: always a single line of plain text.

    `kind` lets a display style it (a question, what was learned, a hint) and
    lets transcripts and tests pick lines out; the text is what a piped user sees.
    `view` is the line's content as data, for a front end that shows more than
    text (a `chat.phrases.Learned` on a "learned" line), else None.
    """

    kind: str
    text: str
    view: object = None


def answer_of(parse: Parse, features: Sequence[FeatureType]) -> Answer:
    """The structured answer a parse gives the engine about the query's target.

    Only the knowledge base's features count: a size said in a session that
    does not learn sizes teaches nothing. The NLU's object label is
    "<color> <shape>" whenever both are given, which adds nothing beyond the
    features; otherwise it is a name of its own ("mug").
    """
    from curiobot.core.answer import Answer

    names = {f.name for f in features}
    labels = tuple((name, label) for name, label in parse.features if name in names)
    named = parse.object if parse.color is None or parse.shape is None else None
    return Answer.of(object=named, **dict(labels))


def claims_of(parse: Parse, features: Sequence[FeatureType]) -> tuple[Claim, ...]:
    """What a parse says about referents other than the question's target, as core claims.

    Only the knowledge base's features count, as in `answer_of`; a claim that
    keeps no label (a size, in a session that does not learn sizes) is left out.
    """
    from curiobot.core.answer import Answer
    from curiobot.core.claims import Claim, Referent

    names = {f.name for f in features}
    out: list[Claim] = []
    for claim in parse.claims:
        labels = {name: label for name, label in claim.features if name in names}
        named = (
            claim.object if claim.label("color") is None or claim.label("shape") is None else None
        )
        answer = Answer.of(object=named, **labels)
        if answer.is_empty:
            continue
        negated = tuple((k, label) for k, labels_ in claim.negated.groups for label in labels_)
        referent = Referent(claim.referent, description_of(claim.description))
        out.append(Claim(referent, answer, negated=negated, hedged=claim.hedged))
    return tuple(out)


def target_referent(parse: Parse) -> Referent:
    """The target as the reply described it, if it did ("the leftmost circle is blue")."""
    from curiobot.core.claims import TARGET, Referent

    return Referent(TARGET, description_of(parse.description))


def description_of(words: Words | None) -> Description | None:
    """The core form of a reply's description of an object (nlu.parse.Description)."""
    from curiobot.core.claims import Description

    if words is None:
        return None
    return Description(
        text=words.text,
        labels=tuple(words.labels),
        row=words.row,
        column=words.column,
        extreme=words.extreme,
        rank=words.rank,
        relation=words.relation,
        anchor=words.anchor,
        anchor_labels=tuple(words.anchor_labels),
        other=words.other,
        plural=words.plural,
    )


@dataclass(frozen=True, slots=True)
class Pointing:
    """The view of a "point" line: the robot marks object `target` in the picture.

    `why` is "asked" (/point), "which_one" (a second "which one?") or
    "indescribable" (no clear question can name the object).
    """

    target: int
    why: str


@dataclass(frozen=True, slots=True)
class QuestionRecord:
    """One posed question and what came of it: a row of the --log event log."""

    number: int
    selection: Selection
    reask: bool
    reply: str | None
    parse: Parse | None
    outcome: str
    knowledge: float
    asked_at: float
    latency: float | None
    #: The reading of context the question was chosen under ("paper" or "human").
    semantics: str = "paper"
    #: A confirmation row (chat.repair): the check the reply settled ("kind",
    #: "question", "feature", and "known"/"given" or "choices"); None on a
    #: question's own row.
    check: dict[str, Any] | None = None
    #: Why the robot marked the target in the picture for this question, if it did:
    #: "asked" (/point), "which_one" (a second "which one?") or "indescribable".
    pointed: str | None = None

    def to_json(self, *, scores: bool = True) -> dict[str, Any]:
        q = self.selection.query
        doc: dict[str, Any] = {
            "n": self.number,
            "question": q.text,
            "type": q.type,
            "target": q.target,
            "context": q.context.to_json(),
            "level": q.level,
            "matches": q.matches,
            "semantics": self.semantics,
        }
        if q.asserted:  # a yes/no verification question: the labels it asks about
            doc["asserted"] = [list(p) for p in q.asserted]
        if scores:
            doc |= {
                "beta": self.selection.beta,
                "gamma": self.selection.gamma,
                "alpha": self.selection.alpha,
                "delta": self.selection.delta,
            }
        doc |= {
            "reask": self.reask,
            "reply": self.reply,
            # The same object `curiobot parse` prints for the reply.
            "parse": None if self.parse is None else self.parse.to_json(),
            "outcome": self.outcome,
            "pointed": self.pointed,
            "knowledge": round(self.knowledge, 4),
            "time": self.asked_at,
            "latency": None if self.latency is None else round(self.latency, 4),
        }
        if self.check is not None:
            doc["check"] = self.check
        return doc


@dataclass(frozen=True, slots=True)
class Summary:
    """How a conversation went, for the end-of-session line and batch results."""

    questions: int
    answered: int
    ambiguous: int
    dont_know: int
    skipped: int
    complete: bool
    stop_reason: str
    knowledge: float
    curve: tuple[float, ...]
    seconds: float

    unusable: int = 0
    #: Questions left open because the human left or a command withdrew them.
    unanswered: int = 0
    #: Replies the robot could not use (it answered with a hint or the help line).
    unusable_replies: int = 0
    #: Questions for which the robot marked its object in the picture (chat only).
    pointed: int = 0
    #: Of `unanswered`, those withdrawn by /undo or /forget (not left by the human).
    withdrawn: int = 0

    @property
    def failed(self) -> int:
        """Questions the human was asked and could not or would not answer."""
        return self.ambiguous + self.dont_know + self.skipped + self.unusable
