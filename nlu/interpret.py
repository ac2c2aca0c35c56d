"""From matched items to a Parse: clauses, negation, open vocabulary, intent.

A reply is split into clauses at punctuation and at "but". Inside a clause a
negator rejects the labels after it until the clause ends or a new assertion
starts ("not red, blue"; "it's green not blue"; "it isn't a circle, it's an
oval"). Among the labels that stand, the last one of each kind wins, so a
correction ("red... sorry, I meant pink") overrides what came before.

Open vocabulary: a word outside the lexicon becomes a label only in a clause
that holds nothing but that word (or a run of up to three words), labels,
cue phrases and frame words such as "it's a" ("it's a mug"). A stop word,
keyboard mash, a number or small talk in the clause vetoes it, so that "stay
there", "across the room" or "nice weather" never name anything. The question decides
which slot the word fills:

- before a known shape it is a new color ("a puce star");
- after a known color, on an object or shape question, it is a new shape
  ("a teal blob");
- alone, it fills the slot asked about: a color ("chartreuse"), a shape ("it's
  a squiggle") or, on an object question, a non-compositional object label
  ("it's a mug"). A noun is needed for shapes and objects.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from curiobot.nlu.cues import CueBook
from curiobot.nlu.parse import Expect, Intent, Parse
from curiobot.nlu.pipeline import Item

#: Roles of cue items that may stand before a yes or a no in its clause ("oh well, yes").
_LEAD_ROLES = frozenset({"frame", "assertion", "hedge", "chitchat", "correction", "modifier"})
#: Words a noun phrase starts with; after them a color question's answer is a thing.
_ARTICLES = frozenset({"a", "an"})
_DENY = frozenset({"deny"})
_AFFIRM = frozenset({"affirm"})
MAX_RUN = 3


@dataclass(frozen=True)
class Said:
    """One label a clause asserts or rejects."""

    position: int  # token index, for "the last one wins"
    kind: Literal["color", "shape", "object"]
    label: str
    negated: bool
    new: bool  # open vocabulary


def split_clauses(items: Sequence[Item]) -> list[list[Item]]:
    """Clauses of a reply: split at clause punctuation and at "but"-like breaks."""
    clauses: list[list[Item]] = [[]]
    for item in items:
        if item.kind == "punct" or (item.kind == "cue" and item.role == "break"):
            if clauses[-1]:
                clauses.append([])
        else:
            clauses[-1].append(item)
    return [c for c in clauses if c]


def negation_marks(clause: Sequence[Item], cues: CueBook) -> list[bool]:
    """For each item, whether a negator before it in its clause rejects it."""
    marks: list[bool] = []
    negating = False
    for k, item in enumerate(clause):
        if item.kind == "cue" and item.role == "negator":
            negating = True
        elif item.kind == "cue" and item.role == "assertion" and negating:
            before = clause[k - 1].text.rsplit(" ", 1)[-1] if k else ""
            negating = before in cues.thinking  # "I don't think it's red" stays negated
        marks.append(negating)
    return marks


def _singular(run: Sequence[Item]) -> str:
    """A run of words as a label, its head noun made singular ("coffee mugs" -> "coffee mug")."""
    head = run[-1]
    last = head.label if head.noun and head.label else head.text
    return " ".join([*(it.text for it in run[:-1]), last])


def _vetoed(clause: Sequence[Item]) -> bool:
    """Whether the clause is not an answer frame: a stop word, mash, a number or small talk."""
    return any(
        (it.kind == "word" and it.role in ("stop", "mash", "number"))
        or (it.kind == "cue" and it.role == "chitchat")
        for it in clause
    )


def _content_runs(clause: Sequence[Item], negated: Sequence[bool]) -> list[list[int]]:
    """Indices of maximal runs of adjacent content words with the same negation."""
    runs: list[list[int]] = []
    for k, item in enumerate(clause):
        if item.kind == "word" and item.role == "content":
            if runs and runs[-1][-1] == k - 1 and negated[k] == negated[k - 1]:
                runs[-1].append(k)
            else:
                runs.append([k])
    return runs


def _is_label(item: Item | None, role: str) -> bool:
    return item is not None and item.kind == "label" and item.role == role


def _read_run(
    clause: Sequence[Item], ks: Sequence[int], negated: Sequence[bool], expect: Expect
) -> Said | None:
    """The slot one run of new words fills, given its neighbours and the question."""
    run = [clause[k] for k in ks]
    head = run[-1]
    before = clause[ks[0] - 1] if ks[0] > 0 else None
    after = clause[ks[-1] + 1] if ks[-1] + 1 < len(clause) else None
    describes = all(it.noun or it.adjective for it in run) and len(run) <= 2
    labels = [
        it
        for k, it in enumerate(clause)
        if it.kind == "label" and it.role in ("color", "shape") and not negated[k]
    ]
    words = " ".join(it.text for it in run)
    if _is_label(after, "shape"):  # "a puce star"
        if describes and not any(it.role == "color" for it in labels):
            return Said(head.start, "color", words, False, True)
        return None
    if _is_label(before, "color"):  # "a teal blob"; a color question did not ask for it
        if head.noun and expect != "color":
            return Said(head.start, "shape", _singular(run), False, True)
        return None
    if labels:
        return None  # next to no label, beside labels: "a circle, sort of wobbly"
    article = before is not None and before.kind == "cue" and before.text in _ARTICLES
    if expect == "color" and not (article and head.noun):  # "chartreuse"
        return Said(head.start, "color", words, False, True) if describes else None
    if not head.noun:
        return None
    if expect == "shape":  # "it's a squiggle"
        return Said(head.start, "shape", _singular(run), False, True)
    return Said(head.start, "object", _singular(run), False, True)  # "it's a mug"


def _open_vocabulary(clause: Sequence[Item], negated: Sequence[bool], expect: Expect) -> list[Said]:
    """What the words outside the lexicon in one clause say, if the clause lets them."""
    if _vetoed(clause):
        return []
    runs = _content_runs(clause, negated)
    positive = [r for r in runs if not negated[r[0]]]
    if len(positive) > 1 or any(len(r) > MAX_RUN for r in runs):
        return []  # several separate new words: a sentence, not a name
    said = [  # "it's not a mug, ..." rejects mug
        Said(clause[r[-1]].start, "object", _singular([clause[k] for k in r]), True, True)
        for r in runs
        if negated[r[0]] and clause[r[-1]].noun
    ]
    if positive:
        read = _read_run(clause, positive[0], negated, expect)
        if read is not None:
            said.append(read)
    return said


def _starts_clause(clause: Sequence[Item], roles: frozenset[str]) -> bool:
    """Whether the clause's first meaningful item is a cue of one of `roles`."""
    for item in clause:
        if item.kind == "cue" and item.role in roles:
            return True
        if not (item.kind == "cue" and item.role in _LEAD_ROLES):
            return False
    return False


def interpret(items: Sequence[Item], expect: Expect, cues: CueBook) -> Parse:
    """The Parse of one analyzed reply (see the module docstring)."""
    clauses = split_clauses(items)
    if not clauses:
        return Parse(intent="none")
    said: list[Said] = []
    hedged = False
    for clause in clauses:
        negated = negation_marks(clause, cues)
        for k, item in enumerate(clause):
            if item.kind == "label" and item.role in ("color", "shape"):
                kind: Literal["color", "shape"] = "color" if item.role == "color" else "shape"
                said.append(Said(item.start, kind, item.label, negated[k], False))
                hedged |= item.hedged
        said.extend(_open_vocabulary(clause, negated, expect))
    said.sort(key=lambda s: s.position)

    roles = {it.role for it in items if it.kind == "cue"}
    chosen: dict[str, Said] = {}
    competing = False
    for s in said:
        if s.negated:
            continue
        if s.kind in chosen and chosen[s.kind].label != s.label:
            competing = True
        chosen[s.kind] = s
    color = chosen["color"].label if "color" in chosen else None
    shape = chosen["shape"].label if "shape" in chosen else None
    if color is not None and shape is not None:
        obj = f"{color} {shape}"
    else:
        obj = chosen["object"].label if "object" in chosen else None
    kept = {color, shape, obj}
    rejected = tuple(dict.fromkeys(s.label for s in said if s.negated and s.label not in kept))
    new_words = tuple(
        dict.fromkeys(
            s.label for s in chosen.values() if s.new and (s.kind != "object" or obj == s.label)
        )
    )
    has_label = color is not None or shape is not None or obj is not None

    intent: Intent
    if "clarify" in roles:
        return Parse(intent="clarify")
    if has_label:
        intent = "answer"
    elif "quit" in roles:
        intent = "quit"
    elif "help" in roles:
        intent = "help"
    elif "dont_know" in roles:
        intent = "dont_know"
    elif any(s.negated for s in said) or any(_starts_clause(c, _DENY) for c in clauses):
        intent = "deny"  # "it's not red" rejects without answering; so does "nope"
    elif any(_starts_clause(c, _AFFIRM) for c in clauses):
        intent = "affirm"
    else:
        intent = "none"

    if intent != "answer":
        return Parse(intent=intent, rejected=rejected if intent == "deny" else ())
    # The flags describe an answer: how sure the human is, and whether a
    # label was taken back on the way to it.
    hedged |= "hedge" in roles or "dont_know" in roles
    taken_back = "correction" in roles or "deny" in roles  # "no, it's red"; "red, no, pink"
    hedged |= competing and not taken_back  # "red or orange"
    hedged |= items[-1].kind == "punct" and "?" in items[-1].text  # "red?"
    corrected = taken_back or any(s.negated for s in said)
    return Parse(
        intent=intent,
        color=color,
        shape=shape,
        object=obj,
        hedged=hedged,
        corrected=corrected,
        new_words=new_words,
        rejected=rejected,
    )
