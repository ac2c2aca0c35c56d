"""Repair in the conversation: what the robot asks before it learns a doubtful answer.

An answer can hold a label the robot must not learn as it stands:

- a *conflict*: the target's color instance is held as blue, the reply says
  red. Keeping blue and learning the rest would be a blend the person never
  said ("blue triangle" for "the red triangle"); overwriting blue silently
  would undo what another answer taught. So the robot asks, "Earlier I
  learned that this color is blue. Is it red?": yes relabels the instance,
  no keeps blue;
- a *new word* that is in no vocabulary of its kind ("blorange" on a color
  question, `Parse.unconfirmed`): "Is 'blorange' the name of this color?",
  learned only on yes;
- a *choice*: an everyday name a reader takes for more than one label
  ("diamond": parallelogram or square, `Parse.choices`): "Do you mean a
  parallelogram or a square?".

`plan` splits an answer into what can be taught now and the `Check`s to ask
first; the conversation (chat.conversation) asks them one at a time and
teaches the whole answer only when every check is settled, so that a
conflicting answer teaches nothing until the person confirmed it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from curiobot.chat import phrases

if TYPE_CHECKING:
    from curiobot.core.answer import Answer
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.nlu import Parse

#: Kinds of check.
CONFLICT, NEW_WORD, CHOICE = "conflict", "new_word", "choice"


@dataclass(frozen=True, slots=True)
class Check:
    """One question the robot asks before it learns part of an answer.

    `feature` is a feature name or "object"; `given` the label the reply gave
    (the conflicting label, the new word); `known` the label held (conflicts);
    `instance` the feature instance a confirmed conflict relabels; `choices`
    the candidate labels of a choice.
    """

    kind: str
    feature: str
    given: str | None = None
    known: str | None = None
    instance: int | None = None
    choices: tuple[str, ...] = ()

    @property
    def text(self) -> str:
        """The question, as the robot asks it."""
        noun = self.feature == "shape" or self.feature == "object"
        if self.kind == CONFLICT:
            return phrases.line(
                "check_conflict",
                feature=self.feature,
                known=phrases.with_article(self.known or "", noun),
                given=phrases.with_article(self.given or "", noun),
            )
        if self.kind == NEW_WORD:
            return phrases.line("check_new_word", word=self.given, feature=self.feature)
        options = [phrases.with_article(c, noun) for c in self.choices]
        return phrases.line("check_choice", options=phrases.join_words(options, "or"))

    def to_json(self) -> dict[str, Any]:
        """The event log's `check` object of a confirmation row."""
        doc: dict[str, Any] = {"kind": self.kind, "question": self.text, "feature": self.feature}
        if self.kind == CONFLICT:
            doc |= {"known": self.known, "given": self.given}
        elif self.kind == NEW_WORD:
            doc["given"] = self.given
        else:
            doc["choices"] = list(self.choices)
        return doc


@dataclass
class Repair:
    """An answer waiting on checks: what it will teach, and what is still to ask."""

    text: str
    parse: Parse
    #: Labels to teach once every check is settled: (feature, label) pairs.
    features: dict[str, str]
    object: str | None
    checks: list[Check]
    #: Confirmed conflicts: (feature, instance, new label, old label).
    relabels: list[tuple[str, int, str, str]] = field(default_factory=list)
    #: Conflicts the person denied: the held label stays (the question is answered).
    kept: list[Check] = field(default_factory=list)
    #: Replies to the current check that were neither yes nor no.
    unclear: int = 0

    @property
    def current(self) -> Check:
        return self.checks[0]

    def answer(self) -> Answer:
        from curiobot.core.answer import Answer

        return Answer.of(object=self.object, **self.features)


def plan(kb: KnowledgeBase, target: int, answer: Answer, parse: Parse, text: str) -> Repair | None:
    """Split an answer about `target` into what can be taught and the checks to ask
    first; None when nothing needs asking."""
    names = {f.name for f in kb.features}
    features = dict(answer.features)
    checks: list[Check] = []
    j = kb.index_of(target)
    for name, given in list(features.items()):
        i = kb.feature_index(name)
        k = int(kb.instances[i, j])
        known = kb.instance_label(i, k)
        if known is not None and known != given:
            checks.append(Check(CONFLICT, name, given, known, instance=k))
            del features[name]
    for kind, words in parse.unconfirmed.groups:
        if words and (kind in names or kind == "object") and kind not in features:
            checks.append(Check(NEW_WORD, kind, words[0]))
    for kind, options in parse.choices.groups:
        if len(options) > 1 and kind in names and kind not in features:
            checks.append(Check(CHOICE, kind, choices=tuple(options)))
    if not checks:
        return None
    obj = answer.object
    if obj is not None and any(c.kind == CONFLICT for c in checks):
        obj = None  # a name composed of a conflicting label waits with it
    return Repair(text, parse, features, obj, checks)


def verdict(check: Check, parse: Parse) -> tuple[str, str | None]:
    """What a reply to a check says: ("yes", label), ("no", None) or ("unclear", None).

    A yes/no check takes the reply's polarity (or an affirm / deny intent);
    a reply that names the label again ("red, yes") is a yes. A choice takes
    the label the reply names, which must be one of the choices (or a plain
    "no": none of them).
    """
    said = parse.label(check.feature) if check.feature != "object" else parse.object
    if check.kind == CHOICE:
        if said in check.choices:
            return "yes", said
        if parse.polarity == "no" or parse.intent == "deny":
            return "no", None
        return "unclear", None
    if parse.polarity == "yes" or parse.intent == "affirm":
        return ("yes", check.given) if said in (None, check.given) else ("no", None)
    if said == check.given and not parse.negated:
        return "yes", check.given
    if parse.polarity == "no" or parse.intent == "deny" or said is not None:
        return "no", None
    return "unclear", None
