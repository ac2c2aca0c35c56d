"""From matched items to a Parse: clauses, landmarks, negation, open vocabulary, intent.

A reply is split into clauses at punctuation and at "but". Inside a clause:

- Landmarks. A relation phrase ("below", "next to", "left of", "between",
  "closest to", "than") and the noun phrase after it ("the cross", "the blue
  circle", "the star and the heart") point at another object: the labels
  in that noun phrase are echoes, never learned ("the one next to the star is
  red" gives red only). With the question's text as context, a label the
  question already holds is an echo too when it is not of the type asked
  ("the color of the object below the cross: a red cross" gives red).
- Negation. A negator rejects the labels after it until the clause ends or
  a new assertion starts ("not red, blue"; "it's green not blue"; "it isn't a
  circle, it's an oval"). Any cue holding a negation word negates the same
  way, whatever its role ("definitely not blue or green", "of course not
  red"), except the cues that only say how sure the human is ("not sure").
  A color and a shape negated together are negated as one object ("not a red
  circle, a red oval" rejects the red circle, not red). A negated label is
  never learned: a later negation of a label takes it back.
- Among the labels that stand, the last one of each kind wins, so a
  correction ("red... sorry, I meant pink") overrides what came before.

Open vocabulary: a word outside the lexicon becomes a label only in a clause
that holds nothing but that word (or a run of up to three words), labels,
cue phrases and frame words such as "it's a" ("it's a mug"). A stop word,
keyboard mash, a number, small talk or a noun about the conversation
("question", "screen") in the clause vetoes it, so that "stay there", "good
question" or "nice weather" never name anything. The question decides which
slot the word fills:

- before a known shape it is a new color ("a puce star");
- after a known color, on an object or shape question, it is a new shape
  ("a teal blob");
- alone, it fills the slot asked about: a color ("chartreuse"), a shape ("it's
  a squiggle") or, on an object question, a non-compositional object label
  ("it's a mug"). A noun is needed for shapes and objects.

A color must be a color name (the lexicon's, or the xkcd survey's and CSS's:
"chartreuse", "dusty rose"); an English word that is none ("shiny", "fair")
is no color. A word in no vocabulary that is spelled like English
("blorange") is not learned but marked unconfirmed, for the robot to ask
about. An English word one edit from a label of the slot's kind ("stay" for
star) is neither: it may be a typo, and it is not learned.

Clarifying: a clause that asks which object is meant ("which one?", "you mean
the blue one", "the one in the centre?") makes the reply a clarify, unless a
later clause answers anyway ("oh, you mean the blue one: a blue trapezoid").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from curiobot.nlu.cues import CueBook
from curiobot.nlu.lexicon import Lexicon
from curiobot.nlu.parse import Expect, Intent, Kind, Labels, Parse, Polarity
from curiobot.nlu.pipeline import OPEN_ROLES, Item
from curiobot.nlu.wordlists import ColorNames

#: Roles of cue items that may stand before a yes or a no in its clause ("oh well, yes").
_LEAD_ROLES = frozenset({"frame", "assertion", "hedge", "chitchat", "correction", "modifier"})
#: Words a noun phrase starts with; after them a color question's answer is a thing.
_ARTICLES = frozenset({"a", "an"})
#: Determiners of a landmark's noun phrase.
_DETERMINERS = frozenset(
    {"the", "a", "an", "that", "this", "these", "those", "another", "other", "my", "your"}
)
#: Frame words that head a noun phrase without naming anything ("the red one").
_HEADS = frozenset({"one", "ones", "object", "objects", "thing", "things", "shape", "shapes"})
#: Modifiers that say where an object is ("the one on the left?").
_LOCATIVE = frozenset(
    {
        "left", "right", "top", "bottom", "middle", "center", "centre", "corner", "upper",
        "lower", "side", "on the right", "to the right", "the right", "on the left",
        "in the middle",
    }
)  # fmt: skip
#: Words that join two landmarks ("between the star and the heart").
_JOINERS = frozenset({"and", "or", "&"})
#: Words that go on with the list of the clause before ("not red, or blue").
_LISTING = frozenset({"or", "nor"})
_DENY = frozenset({"deny"})
_AFFIRM = frozenset({"affirm"})
MAX_RUN = 3
#: Label roles that are not a feature's label: lexicon terms of their own kinds.
_NOT_FEATURES = frozenset({"choice", "intensifier"})

Status = Literal["asserted", "unconfirmed", "choice"]


@dataclass(frozen=True)
class Said:
    """One label a clause asserts, rejects, offers to confirm or leaves to choose."""

    position: int  # token index, for "the last one wins"
    kind: Kind
    label: str
    negated: bool
    new: bool  # outside the lexicon
    status: Status = "asserted"
    candidates: tuple[str, ...] = ()  # choice: the shapes it may be


@dataclass(frozen=True)
class Clause:
    items: list[Item]
    asks: bool  # ended with a question mark


@dataclass(frozen=True)
class Context:
    """What the question itself names, and the type it asks.

    `labels` are all its (kind, label) pairs; `landmarks` the labels of each
    landmark's noun phrase ("the red heart" of "to the right of the red heart"),
    one tuple per landmark.
    """

    labels: frozenset[tuple[str, str]]
    expect: Expect
    landmarks: frozenset[tuple[tuple[str, str], ...]] = frozenset()

    def is_landmark(self, group: tuple[tuple[str, str], ...]) -> bool:
        return group in self.landmarks


def split_clauses(items: Sequence[Item]) -> list[Clause]:
    """Clauses of a reply: split at clause punctuation and at "but"-like breaks."""
    clauses: list[Clause] = []
    current: list[Item] = []
    for item in items:
        if item.kind == "punct" or (item.kind == "cue" and item.role == "break"):
            if current:
                clauses.append(Clause(current, item.kind == "punct" and "?" in item.text))
                current = []
            elif clauses and item.kind == "punct" and "?" in item.text:
                clauses[-1] = Clause(clauses[-1].items, True)  # "red!?"
        else:
            current.append(item)
    if current:
        clauses.append(Clause(current, False))
    return clauses


def _is_cue(item: Item, role: str, texts: frozenset[str] | None = None) -> bool:
    return item.kind == "cue" and item.role == role and (texts is None or item.text in texts)


def _is_word(item: Item, texts: frozenset[str]) -> bool:
    return item.kind in ("word", "cue") and item.text in texts


def _is_feature(item: Item) -> bool:
    """Whether an item is the label of a feature (a color, a shape, a size, ...)."""
    return item.kind == "label" and item.role not in _NOT_FEATURES


def _noun_phrase_end(clause: Sequence[Item], j: int) -> tuple[int, bool]:
    """Where the noun phrase starting at j ends, and whether there is one.

    A phrase is a determiner, modifiers and adjectives (colors, sizes), then a head (a shape, "one",
    "object", a noun). Without a determiner a head is needed: "close to red"
    is a hedge, not a landmark.
    """
    start = j
    det = j < len(clause) and _is_cue(clause[j], "frame", _DETERMINERS)
    if det:
        j += 1
    while j < len(clause):
        item = clause[j]
        if item.kind == "label" and item.role in ("shape", "choice"):
            return j + 1, True
        if _is_cue(item, "frame", _HEADS) or (item.kind == "word" and item.noun):
            return j + 1, True
        if (
            (item.kind == "label" and item.role not in ("shape", "choice"))
            or _is_cue(item, "modifier")
            or (item.kind == "word" and item.adjective)
        ):
            j += 1
            continue
        break
    return j, det and j > start + 1


def landmark_marks(clause: Sequence[Item]) -> list[bool]:
    """For each item, whether it is part of a landmark's noun phrase."""
    marks = [False] * len(clause)
    k = 0
    n = len(clause)
    while k < n:
        if not _is_cue(clause[k], "relation"):
            k += 1
            continue
        between = clause[k].text in ("between", "in between")
        j = k + 1
        # Chained relations: "below and to the right of the star".
        while j + 1 < n and _is_word(clause[j], _JOINERS) and _is_cue(clause[j + 1], "relation"):
            j += 2
        end, found = _noun_phrase_end(clause, j)
        if not found:
            k = j
            continue
        marks[j:end] = [True] * (end - j)
        j = end
        # Coordinated landmarks: "between the star and the cross", "near the star or the moon".
        while j + 1 < n and _is_word(clause[j], _JOINERS):
            nxt = clause[j + 1]
            if not (_is_cue(nxt, "frame", _DETERMINERS) or (between and nxt.kind == "label")):
                break
            end, found = _noun_phrase_end(clause, j + 1)
            if not found:
                break
            marks[j + 1 : end] = [True] * (end - j - 1)
            j = end
        k = j
    return marks


def negation_marks(clause: Sequence[Item], cues: CueBook, negating: bool = False) -> list[bool]:
    """For each item, whether a negation before it in its clause rejects it.

    `negating` carries a negation over from the clause before, for a clause
    that goes on listing with "or" ("not red, or blue").
    """
    marks: list[bool] = []
    for k, item in enumerate(clause):
        if item.kind == "cue" and cues.negates(item.role, item.text):
            negating = True
        elif item.kind == "cue" and item.role == "assertion" and negating:
            before = clause[k - 1].text.rsplit(" ", 1)[-1] if k else ""
            negating = before in cues.thinking  # "I don't think it's red" stays negated
        marks.append(negating)
    return marks


def _is_clarifying(clause: Clause) -> bool:
    """Whether a clause asks which object is meant.

    Either it holds a clarify cue ("which one", "you mean"), or it is a
    question made of a pointing noun phrase alone: "the one in the centre?",
    "the red one on the left?", "next to the blue circle?".
    """
    items = clause.items
    if any(_is_cue(it, "clarify") for it in items):
        return True
    if not clause.asks:
        return False
    body = [it for it in items if not (it.kind == "cue" and it.role in ("frame", "chitchat"))
            or _is_cue(it, "frame", _DETERMINERS | _HEADS)]  # fmt: skip
    if not body or any(it.kind == "cue" and it.role == "assertion" for it in items):
        return False
    if any(_is_word(it, frozenset({"is", "are", "was", "looks"})) for it in items):
        return False
    first = body[0]
    if not (_is_cue(first, "frame", _DETERMINERS - _ARTICLES) or _is_cue(first, "relation")):
        return False
    return any(
        _is_cue(it, "relation")
        or _is_cue(it, "modifier", _LOCATIVE)
        or _is_cue(it, "frame", _HEADS)
        for it in items
    )


def _singular(run: Sequence[Item]) -> str:
    """A run of words as a label, its head noun made singular ("coffee mugs" -> "coffee mug")."""
    head = run[-1]
    last = head.label if head.noun and head.label else head.text
    return " ".join([*(it.text for it in run[:-1]), last])


def _vetoed(clause: Sequence[Item]) -> bool:
    """Whether the clause is not an answer frame: a stop word, mash, a number or small talk."""
    return any(
        (it.kind == "word" and it.role in ("stop", "mash", "number"))
        or (it.kind == "cue" and it.role in ("chitchat", "meta"))
        for it in clause
    )


def _content_runs(clause: Sequence[Item], negated: Sequence[bool]) -> list[list[int]]:
    """Indices of maximal runs of adjacent open words with the same negation."""
    runs: list[list[int]] = []
    for k, item in enumerate(clause):
        if item.kind == "word" and item.role in OPEN_ROLES:
            if runs and runs[-1][-1] == k - 1 and negated[k] == negated[k - 1]:
                runs[-1].append(k)
            else:
                runs.append([k])
    return runs


def _is_label(item: Item | None, role: str) -> bool:
    return item is not None and item.kind == "label" and item.role == role


class _Reader:
    """Reads runs of words outside the lexicon as labels of one slot or another."""

    def __init__(self, colors: ColorNames, expect: Expect) -> None:
        self.colors = colors
        self.expect = expect

    def color(self, run: Sequence[Item], position: int) -> Said | None:
        words = " ".join(it.text for it in run)
        if words in self.colors:
            return Said(position, "color", words, False, True)  # "chartreuse", "dusty rose"
        if len(run) == 1 and run[0].role == "content" and self.colors.spelling_of(words):
            return Said(position, "color", words, False, True)  # "vermilion"
        if len(run) == 1 and run[0].role == "novel":
            return Said(position, "color", words, False, True, "unconfirmed")  # "blorange"
        return None  # "shiny", "fair", "tough": English words that name no color

    def thing(self, run: Sequence[Item], position: int, kind: Kind) -> Said | None:
        """A shape or an object: a novel word to confirm, or an English noun."""
        if len(run) == 1 and run[0].role == "novel":
            return Said(position, kind, run[0].text, False, True, "unconfirmed")  # "a flurbo"
        if any(it.role == "novel" for it in run) or not run[-1].noun:
            return None
        if len(run) == 1 and run[0].near:
            return None  # "stay", "hart": one edit from a label, maybe a typo of it
        return Said(position, kind, _singular(run), False, True)  # "a squiggle", "a mug"

    def read(
        self, clause: Sequence[Item], ks: Sequence[int], negated: Sequence[bool]
    ) -> Said | None:
        """The slot one run of new words fills, given its neighbours and the question."""
        if self.expect not in (None, "object", "color", "shape"):
            return None  # the other features' labels are a closed set ("size": small, large)
        run = [clause[k] for k in ks]
        head = run[-1]
        before = clause[ks[0] - 1] if ks[0] > 0 else None
        after = clause[ks[-1] + 1] if ks[-1] + 1 < len(clause) else None
        labels = [
            it
            for k, it in enumerate(clause)
            if it.kind == "label" and it.role in ("color", "shape", "choice") and not negated[k]
        ]
        if _is_label(after, "shape") or _is_label(after, "choice"):  # "a puce star"
            if len(run) <= 2 and not any(it.role == "color" for it in labels):
                return self.color(run, head.start)
            return None
        if _is_label(before, "color"):  # "a teal blob"; a color question did not ask for it
            return self.thing(run, head.start, "shape") if self.expect != "color" else None
        if labels:
            return None  # next to no label, beside labels: "a circle, sort of wobbly"
        article = before is not None and before.kind == "cue" and before.text in _ARTICLES
        if self.expect == "color" and not (article and head.noun):  # "chartreuse"
            return self.color(run, head.start) if len(run) <= 2 else None
        if self.expect == "shape":  # "it's a squiggle"
            return self.thing(run, head.start, "shape")
        return self.thing(run, head.start, "object")  # "it's a mug"


def _open_vocabulary(
    clause: Sequence[Item], negated: Sequence[bool], reader: _Reader
) -> list[Said]:
    """What the words outside the lexicon in one clause say, if the clause lets them."""
    if _vetoed(clause):
        return []
    runs = _content_runs(clause, negated)
    positive = [r for r in runs if not negated[r[0]]]
    if len(positive) > 1 or any(len(r) > MAX_RUN for r in runs):
        return []  # several separate new words: a sentence, not a name
    said: list[Said] = []
    for r in runs:  # "it's not a mug, ..." rejects mug; "not chartreuse" rejects that color
        if not negated[r[0]]:
            continue
        run = [clause[k] for k in r]
        words = " ".join(it.text for it in run)
        if reader.expect == "color" and words in reader.colors:
            said.append(Said(run[-1].start, "color", words, True, True))
        elif run[-1].noun:
            said.append(Said(run[-1].start, "object", _singular(run), True, True))
    if positive:
        read = reader.read(clause, positive[0], negated)
        if read is not None:
            said.append(read)
    return said


def _starts_clause(clause: Clause, roles: frozenset[str]) -> bool:
    """Whether the clause's first meaningful item is a cue of one of `roles`."""
    for item in clause.items:
        if item.kind == "cue" and item.role in roles:
            return True
        if not (item.kind == "cue" and item.role in _LEAD_ROLES):
            return False
    return False


def _labels_of(clause: Sequence[Item], negated: Sequence[bool], lexicon: Lexicon) -> list[Said]:
    """The lexicon labels (and choices) a clause says, negated ones included.

    A clause about the conversation ("my screen is too small": a `meta` noun)
    gives no label of the closed features: its sizes describe the screen.
    """
    out: list[Said] = []
    skip = -1
    about_us = any(_is_cue(it, "meta") for it in clause)
    for k, item in enumerate(clause):
        if k == skip or item.kind != "label":
            continue
        if item.role == "color":
            nxt = clause[k + 1] if k + 1 < len(clause) else None
            if negated[k] and _is_label(nxt, "shape") and negated[k + 1]:
                # "not a red circle": the pair is rejected, not each of its features
                assert nxt is not None
                out.append(Said(item.start, "object", f"{item.label} {nxt.label}", True, False))
                skip = k + 1
                continue
            out.append(Said(item.start, "color", item.label, negated[k], item.new))
        elif item.role == "shape":
            out.append(Said(item.start, "shape", item.label, negated[k], False))
        elif item.role == "choice" and not negated[k]:
            candidates = lexicon.choices.get(item.label, ())
            out.append(Said(item.start, "shape", item.label, False, False, "choice", candidates))
        elif _is_feature(item) and not about_us:  # a closed feature: "big" is the size large
            out.append(Said(item.start, item.role, item.label, negated[k], False))
    return out


def _label_groups(clause: Sequence[Item]) -> list[list[int]]:
    """Indices of runs of adjacent feature labels: one noun phrase's labels each."""
    groups: list[list[int]] = []
    for k, item in enumerate(clause):
        if _is_feature(item):
            if groups and groups[-1][-1] == k - 1:
                groups[-1].append(k)
            else:
                groups.append([k])
    return groups


def _group(clause: Sequence[Item], ks: Sequence[int]) -> tuple[tuple[str, str], ...]:
    return tuple((clause[k].role, clause[k].label) for k in ks)


def context_of(items: Sequence[Item], expect: Expect) -> Context:
    """The labels a question's text holds, for recognising echoes in its replies."""
    labels = frozenset((it.role, it.label) for it in items if _is_feature(it))
    landmarks: set[tuple[tuple[str, str], ...]] = set()
    for clause in split_clauses(items):
        marks = landmark_marks(clause.items)
        for ks in _label_groups(clause.items):
            if all(marks[k] for k in ks):
                landmarks.add(_group(clause.items, ks))
    return Context(labels=labels, expect=expect, landmarks=frozenset(landmarks))


#: Verbs after a subject that describe it ("the circle is blue"); not "'s", which
#: is as often a possessive ("the heart's neighbour").
_COPULAS = frozenset({"is", "was", "looks", "seems", "are"})


def _question_echoes(clause: Sequence[Item], context: Context, expect: Expect) -> list[bool]:
    """Which items of a reply's clause repeat a landmark of the question.

    On a label question, a label group equal to a landmark's ("the red heart"
    on a question about the object right of the red heart) names that
    landmark. On any question, a clause whose subject is a landmark ("and the
    circle is blue") describes it, up to the next assertion ("the star is
    above it and it's green" still answers green).
    """
    marks = [False] * len(clause)
    for n, ks in enumerate(_label_groups(clause)):
        if not context.is_landmark(_group(clause, ks)):
            continue
        if expect in (None, "object"):
            for k in ks:
                marks[k] = True
        after = clause[ks[-1] + 1] if ks[-1] + 1 < len(clause) else None
        leading = all(  # "and the circle is ...", not "the one below the circle is ..."
            _is_word(it, _JOINERS)
            or (it.kind == "cue" and it.role in ("frame", "correction", "hedge", "chitchat"))
            for it in clause[: ks[0]]
        )
        if n == 0 and leading and after is not None and after.text in _COPULAS:
            end = next(
                (j for j in range(ks[-1] + 1, len(clause)) if _is_cue(clause[j], "assertion")),
                len(clause),
            )
            marks[:end] = [True] * end
    return marks


def _bare_assertion(items: Sequence[Item]) -> bool:
    """Whether a reply is an assertion with nothing asserted: "it is", "it's not", "that's it"."""
    meaningful = [it for it in items if it.kind != "punct"]
    return any(_is_cue(it, "assertion") for it in meaningful) and all(
        it.kind == "cue" and it.role in ("assertion", "negator", "frame") for it in meaningful
    )


def _polarity(clauses: Sequence[Clause], intent: Intent) -> Polarity:
    if not clauses:
        return None
    if _starts_clause(clauses[0], _AFFIRM):
        return "yes"
    if _starts_clause(clauses[0], _DENY):
        return "no"
    return {"deny": "no", "affirm": "yes"}.get(intent)


def interpret(
    items: Sequence[Item],
    expect: Expect,
    cues: CueBook,
    lexicon: Lexicon,
    colors: ColorNames,
    context: Context | None = None,
) -> Parse:
    """The Parse of one analyzed reply (see the module docstring)."""
    clauses = split_clauses(items)
    if not clauses:
        return Parse(intent="none")
    reader = _Reader(colors, expect)
    clarifying = [_is_clarifying(c) for c in clauses]
    last_clarify = max((i for i, c in enumerate(clarifying) if c), default=-1)
    said: list[Said] = []
    echoes: list[tuple[str, str]] = []
    hedged = False
    carried = False  # a negation still open at the end of the clause before
    for i, clause in enumerate(clauses):
        if i <= last_clarify:
            continue  # labels there point at an object; they answer nothing
        landmarks = landmark_marks(clause.items)
        for item, mark in zip(clause.items, landmarks, strict=True):
            if mark and _is_feature(item):
                echoes.append((item.role, item.label))
        if context is not None and context.landmarks:
            repeated = _question_echoes(clause.items, context, expect)
            for item, mark in zip(clause.items, repeated, strict=True):
                if mark and not landmarks[clause.items.index(item)] and item.kind == "label":
                    echoes.append((item.role, item.label))
            landmarks = [a or b for a, b in zip(landmarks, repeated, strict=True)]
        kept = [it for it, mark in zip(clause.items, landmarks, strict=True) if not mark]
        goes_on = bool(kept) and _is_word(kept[0], _LISTING)
        negated = negation_marks(kept, cues, carried and goes_on)
        carried = bool(negated) and negated[-1]
        for s in _labels_of(kept, negated, lexicon):
            echoed = (
                context is not None
                and expect not in (None, "object")
                and s.kind != "object"
                and s.kind != expect
                and (s.kind, s.label) in context.labels
            )
            if echoed and not s.negated:
                echoes.append((s.kind, s.label))  # the question's own words, repeated
            else:
                said.append(s)
        hedged |= any(it.hedged for it in kept if it.kind == "label")
        said.extend(_open_vocabulary(kept, negated, reader))
    said.sort(key=lambda s: s.position)

    roles = {it.role for it in items if it.kind == "cue"}
    chosen: dict[str, Said] = {}
    competing = False
    for s in said:
        if s.negated:
            if s.kind in chosen and chosen[s.kind].label == s.label:
                del chosen[s.kind]  # "red, no, definitely not red": taken back
            continue
        old = chosen.get(s.kind)
        if old is not None and old.label != s.label and old.status == "asserted":
            competing = True
        chosen[s.kind] = s
    asserted = {k: s for k, s in chosen.items() if s.status == "asserted"}
    features = tuple((k, asserted[k].label) for k in lexicon.features if k in asserted)
    color = asserted["color"].label if "color" in asserted else None
    shape = asserted["shape"].label if "shape" in asserted else None
    if color is not None and shape is not None:
        obj: str | None = f"{color} {shape}"
    else:
        obj = asserted["object"].label if "object" in asserted else None
    unconfirmed = Labels.of((k, s.label) for k, s in chosen.items() if s.status == "unconfirmed")
    choices = Labels.of(
        ("shape", c) for s in chosen.values() if s.status == "choice" for c in s.candidates
    )
    kept_labels = {*features, ("object", obj)}
    negated_labels = Labels.of(
        (s.kind, s.label) for s in said if s.negated and (s.kind, s.label) not in kept_labels
    )
    new_words = tuple(
        dict.fromkeys(
            s.label for s in asserted.values() if s.new and (s.kind != "object" or obj == s.label)
        )
    )
    has_label = obj is not None or bool(features)
    gives = has_label or bool(unconfirmed) or bool(choices)
    echo_labels = Labels.of(echoes)

    intent: Intent
    if last_clarify >= 0 and not gives:
        return Parse(intent="clarify", echoes=echo_labels)
    if gives:
        intent = "answer"
    elif "quit" in roles:
        intent = "quit"
    elif "help" in roles:
        intent = "help"
    elif "dont_know" in roles:
        intent = "dont_know"
    elif negated_labels or any(_starts_clause(c, _DENY) for c in clauses):
        intent = "deny"  # "it's not red" rejects without answering; so does "nope"
    elif any(_starts_clause(c, _AFFIRM) for c in clauses):
        intent = "affirm"
    elif _bare_assertion(items):  # "it is", "it isn't": a yes or a no to "Is it red?"
        intent = "deny" if any(cues.negates(it.role, it.text) for it in items) else "affirm"
    else:
        intent = "none"
    polarity = _polarity(clauses, intent)

    if intent != "answer":
        negated_out = negated_labels if intent == "deny" else Labels()
        return Parse(
            intent=intent,
            rejected=negated_out.flat(),
            negated=negated_out,
            echoes=echo_labels,
            polarity=polarity if intent in ("affirm", "deny") else None,
        )
    # The flags describe an answer: how sure the human is, and whether a
    # label was taken back on the way to it.
    hedged |= "hedge" in roles or "dont_know" in roles
    taken_back = "correction" in roles or "deny" in roles  # "no, it's red"; "red, no, pink"
    hedged |= competing and not taken_back  # "red or orange"
    hedged |= clauses[-1].asks  # "red?"
    corrected = taken_back or any(s.negated for s in said)
    return Parse(
        intent=intent,
        features=features,
        object=obj,
        hedged=hedged,
        corrected=corrected,
        new_words=new_words,
        rejected=negated_labels.flat(),
        negated=negated_labels,
        unconfirmed=unconfirmed,
        choices=choices,
        echoes=echo_labels,
        polarity=polarity,
    )
