"""Repair in the conversation: what the robot asks before it learns from a reply.

A reply is a set of claims, each about one referent (core.claims): the
question's target, a landmark, the previous question's object, another object
the reply describes, or nobody. `plan` turns one reply into a `Repair`: the
labels to teach each object once every doubt is settled, and the `Check`s to
ask first, one yes/no or which-one question each:

- a *conflict*: the target's color instance is held as blue, the reply says
  red. Keeping blue and learning the rest would be a blend the person never
  said; overwriting blue silently would undo what another answer taught. So
  the robot asks, "Earlier I learned that this color is blue. Is it red?": yes
  relabels the instance; no withdraws the whole reply, which was evidently
  about another object ("OK, I'll leave that answer out"), and the question is
  asked again;
- a *hedge*: "I think it's red", "brownish", "red?": "You don't sound sure: is
  it red?"; yes teaches it, no withdraws the reply as a denied conflict does.
  Until then the label is held nowhere: it never reaches the knowledge base,
  so it neither names other objects in questions nor travels to later scenes;
- a *new word* in no vocabulary of its kind ("blorange" on a color question):
  "Is 'blorange' the name of this color?", learned only on yes;
- a *choice*: a word that fits several labels or sits near one ("diamond",
  "rhombus": parallelogram or square; "x": a cross; "red or orange"): "Do you
  mean a parallelogram or a square?". Where the target's perceived shape is
  nearer one of them, that one is named first; the person decides;
- a *correction*: a claim about the previous question's object ("no, the last
  one was green"), or one that contradicts what the robot holds for another
  object ("the star is purple, not blue"): "Do you mean that the blue
  rectangle I asked about before is green, not blue?"; yes changes that
  object's instance, no leaves it.

A claim about another object that holds no doubt is learned once its
referent resolves to exactly one object ("I also learned that ..."); one that
names no single object is left out, and the robot says so. The conversation
(chat.conversation) asks the checks one at a time and teaches the whole reply,
in one undo step, only when every check is settled.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from curiobot.chat import phrases

if TYPE_CHECKING:
    from curiobot.core.answer import Answer
    from curiobot.core.claims import Claim, Referent, Scope
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.nlu import Parse

#: Kinds of check.
CONFLICT, NEW_WORD, CHOICE, HEDGE, CORRECTION = (
    "conflict",
    "new_word",
    "choice",
    "hedge",
    "correction",
)
#: Checks whose "no" withdraws the whole reply: it was not about the target as said.
WITHDRAWING = frozenset({CONFLICT, HEDGE})


@dataclass(frozen=True, slots=True)
class Check:
    """One question the robot asks before it learns part of a reply.

    `feature` is a feature name or "object"; `given` the label the reply gave
    (the conflicting label, the new word, the corrected label); `known` the
    label held (conflicts, corrections); `instance` the feature instance a
    confirmed conflict or correction relabels; `choices` the candidate labels
    of a choice. `about` is the object a correction is about (None: the
    question's target) and `name` how the robot names it ("blue rectangle I
    asked about before"); `labels` are the labels a hedge asks about.
    """

    kind: str
    feature: str
    given: str | None = None
    known: str | None = None
    instance: int | None = None
    choices: tuple[str, ...] = ()
    about: int | None = None
    name: str = ""
    labels: tuple[str, ...] = ()

    @property
    def text(self) -> str:
        """The question, as the robot asks it."""
        noun = self.feature in ("shape", "object")
        if self.kind == CONFLICT:
            return phrases.line(
                "check_conflict",
                feature=self.feature,
                known=phrases.with_article(self.known or "", noun),
                given=phrases.with_article(self.given or "", noun),
            )
        if self.kind == NEW_WORD:
            return phrases.line("check_new_word", word=self.given, feature=self.feature)
        if self.kind == HEDGE:
            said = phrases.with_article(" ".join(self.labels), self.feature in ("shape", "object"))
            return phrases.line("check_hedge", labels=said)
        if self.kind == CORRECTION:
            given = phrases.with_article(self.given or "", noun)
            if self.known is None:
                return phrases.line("check_correction_new", name=self.name, given=given)
            known = phrases.with_article(self.known, noun)
            return phrases.line("check_correction", name=self.name, given=given, known=known)
        options = [phrases.with_article(c, noun) for c in self.choices]
        return phrases.line("check_choice", options=phrases.join_words(options, "or"))

    def to_json(self) -> dict[str, Any]:
        """The event log's `check` object of a confirmation row."""
        doc: dict[str, Any] = {"kind": self.kind, "question": self.text, "feature": self.feature}
        if self.kind in (CONFLICT, CORRECTION):
            doc |= {"known": self.known, "given": self.given}
            if self.about is not None:
                doc["object"] = self.about
        elif self.kind == NEW_WORD:
            doc["given"] = self.given
        elif self.kind == HEDGE:
            doc["labels"] = list(self.labels)
        else:
            doc["choices"] = list(self.choices)
        return doc


@dataclass(frozen=True, slots=True)
class Aside:
    """What a reply says of an object other than the target, to learn once settled.

    `labels` are (feature or "object", label) pairs; `words` how the reply
    named the object ("the one beside it"); `previous` marks the previous
    question's object.
    """

    object: int
    labels: tuple[tuple[str, str], ...]
    words: str
    previous: bool = False


@dataclass
class Repair:
    """A reply waiting on checks: what it will teach, and what is still to ask."""

    text: str
    parse: Parse
    #: Labels to teach the target once every check is settled: (feature, label) pairs.
    features: dict[str, str]
    object: str | None
    checks: list[Check]
    #: Confirmed conflicts and corrections: (feature, instance, new label, old label, object).
    relabels: list[tuple[str, int, str, str, int | None]] = field(default_factory=list)
    #: Claims about other objects to learn (those in doubt wait in `checks`).
    asides: list[Aside] = field(default_factory=list)
    #: How the reply named objects it said something of that the robot cannot find.
    ignored: list[str] = field(default_factory=list)
    #: A check was denied that withdraws the whole reply (a conflict, a hedge).
    withdrawn: bool = False
    #: Replies to the current check that were neither yes nor no.
    unclear: int = 0

    @property
    def current(self) -> Check:
        return self.checks[0]

    def answer(self) -> Answer:
        from curiobot.core.answer import Answer

        return Answer.of(object=self.object, **self.features)

    @property
    def teaches(self) -> bool:
        """Whether anything is left to learn or change once the checks are settled."""
        return bool(self.features or self.object or self.relabels or self.asides)


def object_name(kb: KnowledgeBase, oid: int) -> str:
    """How the robot names an object by what it holds of it: "blue rectangle",
    "blue object", "rectangle", "object"."""
    from curiobot.core.features import adjectives_first

    label = kb.label_of(oid)
    if label is not None:
        return label
    j = kb.index_of(oid)
    words = [kb.feature_label_at(i, j) for i in adjectives_first(kb.features)]
    nouns = [w for i, w in zip(adjectives_first(kb.features), words, strict=True)
             if w and kb.features[i].is_noun]  # fmt: skip
    adjectives = [w for i, w in zip(adjectives_first(kb.features), words, strict=True)
                  if w and not kb.features[i].is_noun]  # fmt: skip
    return " ".join([*adjectives, *(nouns or ["object"])])


def plan(
    kb: KnowledgeBase,
    scope: Scope,
    answer: Answer,
    parse: Parse,
    text: str,
    claims: Sequence[Claim] = (),
    target: Referent | None = None,
) -> Repair:
    """Sort a reply about `scope.target` into what can be taught and the checks to ask.

    `answer` holds the reply's claims about the target, `claims` those about
    other referents, `target` how the reply described the target (if it did):
    a description that fits another object moves the target's claims there.
    """
    from curiobot.core.claims import OTHER, PREVIOUS, Claim, Referent, resolve

    own = dict(answer.features)
    obj = answer.object
    others = list(claims)
    ignored: list[str] = []
    if target is not None and target.description is not None and not answer.is_empty:
        where = resolve(kb, target, scope)
        if where != (scope.target,):
            # "bottom left is a black octagon" about the object at the top right
            others.insert(0, Claim(Referent(OTHER, target.description), answer))
            own, obj = {}, None
    checks: list[Check] = []
    j = kb.index_of(scope.target)
    for name, given in list(own.items()):
        i = kb.feature_index(name)
        k = int(kb.instances[i, j])
        known = kb.instance_label(i, k)
        if known is not None and known != given:
            checks.append(Check(CONFLICT, name, given, known, instance=k))
            del own[name]
    if obj is not None and any(c.kind == CONFLICT for c in checks):
        obj = None  # a name composed of a conflicting label waits with it
    if parse.hedged and (own or obj):
        said = [own[f.name] for f in _in_word_order(kb, own)] + ([obj] if obj else [])
        feature = "object" if obj or "shape" in own else next(iter(own))
        checks.insert(0, Check(HEDGE, feature, labels=tuple(said)))
    names = {f.name for f in kb.features}
    for kind, words in parse.unconfirmed.groups:
        if words and (kind in names or kind == "object") and kind not in own:
            checks.append(Check(NEW_WORD, kind, words[0]))
    for kind, options in parse.choices.groups:
        if options and kind in names and kind not in own:
            ordered = _by_likeness(kb, scope.target, kind, options)
            checks.append(Check(CHOICE, kind, choices=ordered))
    asides: list[Aside] = []
    for claim in others:
        words = claim.referent.description.text if claim.referent.description else ""
        if claim.hedged and claim.referent.kind != PREVIOUS:
            # "I think the one beside it is pink": not sure enough to learn in passing (a
            # correction of the last answer is asked about anyway)
            ignored.append(words)
            continue
        where = resolve(kb, claim.referent, scope)
        if len(where) != 1:
            ignored.append(words or phrases.line("previous_words"))
            continue
        (oid,) = where
        if oid == scope.target:
            # "bottom left is ..." that is the target after all: the target's own claims
            for name, label in claim.answer.features:
                own.setdefault(name, label)
            continue
        previous = claim.referent.kind == PREVIOUS
        fresh: list[tuple[str, str]] = []
        for name, given in claim.answer.features:
            i = kb.feature_index(name)
            k = int(kb.instances[i, kb.index_of(oid)])
            known = kb.instance_label(i, k)
            if known == given and not previous:
                continue
            if known is None and not previous:
                fresh.append((name, given))
                continue
            if known == given:
                continue  # "the last one was blue", as the robot holds: nothing to change
            noun = object_name(kb, oid)
            label = phrases.line("previous_name" if previous else "other_name", name=noun)
            checks.append(Check(CORRECTION, name, given, known, instance=k, about=oid, name=label))
        if claim.answer.object is not None and not previous:
            fresh.append(("object", claim.answer.object))
        if fresh:
            asides.append(Aside(oid, tuple(fresh), words, previous))
    return Repair(text, parse, own, obj, checks, asides=asides, ignored=ignored)


def _in_word_order(kb: KnowledgeBase, labels: dict[str, str]) -> list[Any]:
    from curiobot.core.features import adjectives_first

    return [kb.features[i] for i in adjectives_first(kb.features) if kb.features[i].name in labels]


def _by_likeness(
    kb: KnowledgeBase, target: int, feature: str, options: Sequence[str]
) -> tuple[str, ...]:
    """The candidate labels, the one the target's perceived value is nearest first.

    Perception decides nothing here: the person is asked about every option;
    the order only puts the likelier one where a reader looks first.
    """
    import numpy as np

    f = kb.features[kb.feature_index(feature)]
    value = np.asarray(f.values(kb.scene)[kb.index_of(target)], dtype=float)
    scored = []
    for label in options:
        canonical = f.canonical_or_none(label)
        if canonical is None or len(canonical) != len(value):
            distance = float("inf")
        else:
            distance = float(np.linalg.norm(value - np.asarray(canonical, dtype=float)))
        scored.append((distance, label))
    return tuple(label for _, label in sorted(scored, key=lambda p: p[0]))


#: Words that pick an option of a choice by its place ("the first one", "the second").
_ORDINAL_PICKS = {"first": 0, "1st": 0, "former": 0, "second": 1, "2nd": 1, "latter": 1}


def named(check: Check, parse: Parse) -> str | None:
    """The label a reply names for what a check asks about ("a star" for a shape, "a
    red octagon" for an object): the object label, or its features in word order."""
    if check.feature != "object":
        return parse.label(check.feature)
    if parse.object is not None:
        return parse.object
    return " ".join(label for _, label in parse.features) or None


def verdict(check: Check, parse: Parse, text: str = "") -> tuple[str, str | None]:
    """What a reply to a check says: ("yes", label), ("no", label) or ("unclear", None).

    A yes/no check takes the reply's polarity (or an affirm / deny intent); a
    reply that names the label asked about ("red, yes", "a star") is a yes,
    one that names another ("yes, it's a hexagon", "blue") a no. A choice
    takes the option the reply names, or picks by place ("the first one", in
    `text`); a plain "yes" to a single option takes it. A "no" carries the
    label the reply says it is instead ("neither, it's brown"), or None.
    """
    said = named(check, parse)
    yes = parse.polarity == "yes" or parse.intent == "affirm"
    no = parse.polarity == "no" or parse.intent == "deny" or text.lower().startswith("neither")
    if check.kind == CHOICE:
        if said in check.choices:
            return "yes", said
        words = text.lower().split()
        picked = [_ORDINAL_PICKS[w] for w in words if w in _ORDINAL_PICKS]
        if picked and picked[0] < len(check.choices) and said is None:
            return "yes", check.choices[picked[0]]
        if len(check.choices) == 1 and yes and said is None:
            return "yes", check.choices[0]
        if said is not None and not parse.hedged and parse.intent == "answer":
            return "no", said  # "neither, it's brown": none of them, and what it is
        return ("no", None) if no else ("unclear", None)
    if check.kind == NEW_WORD:
        word = check.given or ""
        if word in (*parse.unconfirmed.get(check.feature), *parse.new_words) and not no:
            return "yes", word  # "blorange": the word again
    if check.kind == HEDGE:
        asked = " ".join(check.labels)
        agrees = said is None or said in check.labels or said == asked
        if yes:
            # "yes, looking closer it is": a word no label is, beside a yes, is no label
            return ("yes", None) if agrees or said in parse.new_words else ("no", said)
        if no:
            return "no", said
        if said is not None and not parse.negated:
            return ("yes", None) if agrees else ("no", said)  # "a brown moon": the same again
        return "unclear", None
    if yes:
        return ("yes", check.given) if said in (None, check.given) else ("no", said)
    if said == check.given and not parse.negated:
        return "yes", check.given
    if no or said is not None:
        return "no", said if said != check.given else None
    return "unclear", None
