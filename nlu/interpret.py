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
from dataclasses import dataclass, replace
from typing import Literal

from curiobot.nlu.cues import CueBook
from curiobot.nlu.lexicon import Lexicon
from curiobot.nlu.parse import Claim, Description, Expect, Intent, Kind, Labels, Parse, Polarity
from curiobot.nlu.pipeline import OPEN_ROLES, Item
from curiobot.nlu.referents import (
    NOBODY,
    TARGET,
    Order,
    Place,
    Referent,
    decide,
    order_of,
    person_start,
    place_of,
    read_subject,
    relations_of,
)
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
#: Words that name what a question asks for ("what shape"), by the feature they name.
_KIND_WORDS = {"shape": "shape", "shapes": "shape", "color": "color", "colors": "color"}
#: Hedge cues that, after a label, compare it rather than hedge it.
_LIKE = frozenset({"like a", "like an", "like"})
#: Correction cues that report an earlier answer rather than give one.
_REPORTS = frozenset({"i said"})
#: Frame words after a new word that make it a color ("a mauve colour", "mauve colored").
_COLOR_WORDS = frozenset({"color", "colors", "colored"})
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
    one tuple per landmark; `place` the part of the scene it names for its
    target, if any.
    """

    labels: frozenset[tuple[str, str]]
    expect: Expect
    landmarks: frozenset[tuple[tuple[str, str], ...]] = frozenset()
    #: The part of the scene the question names for its target ("in the top left
    #: corner of the scene": (top, left)), as nlu/referents.py reads places.
    place: Place | None = None
    #: The directions its relations name ("right of", "below right of").
    relations: frozenset[str] = frozenset()
    #: Its target's order item ("the second ... from the left": (left, 2)), if any.
    order: Order | None = None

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
        if any(it.verb for it in run):
            return None  # "getting coffee": a doing, not a name
        if len(run) == 1 and len(run[0].text) < 3:
            return None  # "ha", "ok", "x": too short to be a name of its own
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
        if after is not None and after.kind == "cue" and after.text in _COLOR_WORDS:
            return self.color(run, head.start) if len(run) <= 2 else None  # "a mauve colour"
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


def context_of(items: Sequence[Item], expect: Expect, book: CueBook) -> Context:
    """The labels a question's text holds, for recognising echoes in its replies."""
    labels = frozenset((it.role, it.label) for it in items if _is_feature(it))
    landmarks: set[tuple[tuple[str, str], ...]] = set()
    place: Place | None = None
    relations: set[str] = set()
    order: Order | None = None
    for clause in split_clauses(items):
        relations.update(relations_of(clause.items, book))
        order = order or order_of(clause.items, landmark_marks(clause.items))
        marks = landmark_marks(clause.items)
        for ks in _label_groups(clause.items):
            if all(marks[k] for k in ks):
                landmarks.add(_group(clause.items, ks))
        for k, (item, mark) in enumerate(zip(clause.items, marks, strict=True)):
            counted = k >= 2 and clause.items[k - 2].text == "from"  # "from the left": an order
            modifier = not mark and not counted and _is_cue(item, "modifier")
            found = place_of(item.text) if modifier else None
            if found is not None:
                # "at the bottom" "center": each modifier names what the other leaves open
                row, column = place or (None, None)
                if found == ("center", "center") and (row or column):
                    found = (None if row else "center", None if column else "center")
                place = (row or found[0], column or found[1])
    return Context(
        labels=labels,
        expect=expect,
        landmarks=frozenset(landmarks),
        place=place,
        relations=frozenset(relations),
        order=order,
    )


def _question_echoes(
    clause: Sequence[Item], context: Context, expect: Expect, asks: bool = False
) -> list[bool]:
    """Which items of a reply's clause repeat a landmark of the question.

    On a label question, a label group equal to a landmark's ("the red heart"
    on a question about the object right of the red heart) names that
    landmark, not the target; on any question, so does one asked back ("pink
    star?"). (A clause whose subject is a landmark, "and the circle is blue",
    is a claim about that landmark: nlu/referents.py.)
    """
    marks = [False] * len(clause)
    if expect not in (None, "object") and not asks:
        return marks
    for ks in _label_groups(clause):
        # A whole name ("red heart"), not one word of it: "blue" alone may be the answer.
        if (len(ks) > 1 or asks) and context.is_landmark(_group(clause, ks)):
            for k in ks:
                marks[k] = True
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


@dataclass
class _Segment:
    """What a reply says about one referent, gathered over its clauses."""

    said: list[Said]
    items: list[Item]  # the items about it (for its cues: hedges, corrections, "or")


@dataclass(frozen=True)
class _ClauseRefs:
    """Who each item of a clause is about (`refs`), which items only describe a referent
    (`described`: not claims), and which are under an explicit "this one" (`current`)."""

    refs: list[Referent]
    described: list[bool]
    current: list[bool]
    #: The referent of an ellipsis ("so is the one above it"): the labels said just before
    #: are said of it too.
    elliptic: Referent | None = None


def _clause_referents(
    items: Sequence[Item],
    marks: Sequence[bool],
    cues: CueBook,
    chain: Referent,
    target_named: bool,
    context: Context | None,
) -> _ClauseRefs:
    """Each item's referent in one clause (nlu/referents.py), in passes: the person and
    the world; the subjects, the first and those after "and"; a phrase naming the
    previous object anywhere; a landmark's clause handing back to the target."""
    n = len(items)
    refs: list[Referent] = [chain] * n
    described = [False] * n
    current = [False] * n
    world = cues.referents.world
    if any(
        it.kind == "word" and it.text in world and not m for it, m in zip(items, marks, strict=True)
    ):
        # "the moon is so pretty tonight", "the sky is blue today": the world, not the scene
        return _ClauseRefs([NOBODY] * n, described, current)
    person = person_start(items, cues)
    if person is not None:
        refs[person:] = [NOBODY] * (n - person)
    # A clause opens with a subject; "and" may open another ("top right is a brown
    # arrow and the thing under it is a grey oval").
    starts = [0]
    starts += [
        q
        for q, it in enumerate(items)
        if q and _is_word(it, _JOINERS) and not _is_cue(items[q - 1], "relation")
    ]  # not "below and to the right of"
    ref = chain
    elliptic: Referent | None = None
    anchor_back: Referent | None = None  # "there's a heart left of it and it's ...": "it"
    for start in starts:
        subject = read_subject(items[start:], marks[start:], cues)
        if subject is None:
            continue
        if start and subject.kind == "anaphor":
            if refs[start - 1].kind == "none" or anchor_back is not None:
                ref = anchor_back or TARGET  # "I drive a blue car and that thing is orange"
                refs[start:] = [ref] * (n - start)
            continue
        named = target_named or any(
            it.kind == "label" and r.kind == "target"
            for it, r in zip(items[:start], refs, strict=False)
        )
        ref = decide(
            subject,
            ref if start else chain,
            named,
            context.landmarks if context is not None else frozenset(),
            context.labels if context is not None else frozenset(),
            context.place if context is not None else None,
            context.relations if context is not None else frozenset(),
            context.order if context is not None else None,
        )
        a, b = start + subject.start, start + subject.end
        if person is not None and a <= person < b:
            person = None  # "you marked the green one": the words name the object, not you
        refs[start:] = [ref] * (n - start)
        if ref.kind != "target":
            described[a:b] = [True] * (b - a)
        if subject.kind == "current":
            current[a:] = [True] * (n - a)
        anchor_back = TARGET if subject.existential else None
        if subject.elliptic:
            elliptic = ref
        if person is not None and person >= start:
            refs[person:] = [NOBODY] * (n - person)
    for q, item in enumerate(items):
        if item.kind == "cue" and item.role == "previous" and refs[q].kind != "previous":
            # "blue and the last one was a square": from the words before the cue on;
            # "purple for the last one": the whole clause
            back = q
            if not (q and items[q - 1].text in ("for", "about", "on")):
                while back > 0 and items[back - 1].kind != "label":
                    back -= 1
            else:
                back = 0
            refs[back:] = [Referent("previous")] * (n - back)
            described[q] = True
            break
        if refs[q].kind == "none" and _is_cue(item, "assertion") and item.text.startswith("it"):
            # "my kid says it's a black pentagon": the object again
            refs[q:] = [TARGET] * (n - q)
            break
        if (
            refs[q].kind == "landmark"
            and not described[q]
            and item.kind == "cue"
            and item.role == "assertion"
        ):
            # "the star is above it and it's green": back to the object asked about
            refs[q:] = [TARGET] * (n - q)
            break
    return _ClauseRefs(refs, described, current, elliptic)


def _explicit_target_wins(
    segments: dict[Referent, _Segment],
    described: dict[int, Referent],
    explicit: set[int],
) -> None:
    """A description taken for the target is another object when the reply names the
    target outright later: "the topmost one is a green oval, this one is a red square"."""
    target = segments[TARGET]
    if not explicit or not any(s.position in explicit for s in target.said):
        return
    first = min(explicit)
    for position, ref in sorted(described.items()):
        if position >= first or ref.description is None:
            continue
        moved = [s for s in target.said if s.position in described and s.position < first]
        other = Referent("other", ref.description)
        segment = segments.setdefault(other, _Segment([], []))
        segment.said.extend(s for s in moved if described[s.position] == ref)
        segment.items.extend(it for it in target.items if described.get(it.start) == ref)
    target.said[:] = [
        s for s in target.said if not (s.position in described and s.position < first)
    ]
    target.items[:] = [
        it for it in target.items if not (it.start in described and it.start < first)
    ]
    for position in [p for p in described if p < first]:
        del described[position]


def _choose(said: Sequence[Said]) -> tuple[dict[str, Said], dict[str, list[Said]]]:
    """The labels that stand, last one of each kind winning; and every distinct asserted
    label of each kind in order (for "red or orange")."""
    chosen: dict[str, Said] = {}
    distinct: dict[str, list[Said]] = {}
    for s in said:
        if s.negated:
            if s.kind in chosen and chosen[s.kind].label == s.label:
                del chosen[s.kind]  # "red, no, definitely not red": taken back
            distinct[s.kind] = [d for d in distinct.get(s.kind, []) if d.label != s.label]
            continue
        chosen[s.kind] = s
        if s.status == "asserted" and all(d.label != s.label for d in distinct.get(s.kind, [])):
            distinct.setdefault(s.kind, []).append(s)
    return chosen, distinct


def _features(chosen: dict[str, Said], lexicon: Lexicon) -> tuple[tuple[str, str], ...]:
    asserted = {k: s for k, s in chosen.items() if s.status == "asserted"}
    return tuple((k, asserted[k].label) for k in lexicon.features if k in asserted)


def _object(chosen: dict[str, Said]) -> str | None:
    asserted = {k: s for k, s in chosen.items() if s.status == "asserted"}
    if "color" in asserted and "shape" in asserted:
        return f"{asserted['color'].label} {asserted['shape'].label}"
    return asserted["object"].label if "object" in asserted else None


def _negated(said: Sequence[Said], kept: set[tuple[str, str]]) -> Labels:
    return Labels.of((s.kind, s.label) for s in said if s.negated and (s.kind, s.label) not in kept)


def has_said_after(said: Sequence[Said], position: int) -> bool:
    """Whether a label is asserted after a token position (after a correction)."""
    return any(not s.negated and s.position > position for s in said)


def _text_of(items: Sequence[Item]) -> str:
    return " ".join(it.text for it in items)


def _cue_roles(items: Sequence[Item]) -> set[str]:
    return {it.role for it in items if it.kind == "cue"}


def _hedged(items: Sequence[Item]) -> bool:
    """Whether items hold a hedge of an answer: not "kind of fun" (a remark), nor
    "octagon like a stop sign" (a comparison after the label)."""
    for k, item in enumerate(items):
        if item.kind == "label" and item.hedged:
            return True
        if not _is_cue(item, "hedge"):
            continue
        after = items[k + 1] if k + 1 < len(items) else None
        if after is not None and _is_cue(after, "chitchat"):
            continue
        if item.text in _LIKE and k and items[k - 1].kind == "label":
            continue
        return True
    return False


def _claim(ref: Referent, segment: _Segment, lexicon: Lexicon) -> Claim | None:
    """What the reply says of a referent other than the target, if it says anything."""
    said = [s for s in segment.said if s.status == "asserted"]
    chosen, _ = _choose(said)
    features = _features(chosen, lexicon)
    obj = _object(chosen)
    negated = _negated(said, {*features, ("object", obj)})
    if not features and obj is None and not negated:
        return None
    return Claim(
        referent=ref.kind,
        features=features,
        object=obj,
        description=ref.description,
        negated=negated,
        hedged=_hedged(segment.items),
    )


def interpret(
    items: Sequence[Item],
    expect: Expect,
    cues: CueBook,
    lexicon: Lexicon,
    colors: ColorNames,
    context: Context | None = None,
) -> Parse:
    """The Parse of one analyzed reply (see the module docstring and nlu/referents.py)."""
    clauses = split_clauses(items)
    if not clauses:
        return Parse(intent="none")
    reader = _Reader(colors, expect)
    clarifying = [_is_clarifying(c) for c in clauses]
    last_clarify = max((i for i, c in enumerate(clarifying) if c), default=-1)
    segments: dict[Referent, _Segment] = {TARGET: _Segment([], [])}
    echoes: list[tuple[str, str]] = []
    or_words: list[int] = []  # token positions of "or", for "red or orange"
    #: Token positions said of the target as a description named it ("the leftmost
    #: circle is blue"), with that description; and those under "this one".
    described_target: dict[int, Referent] = {}
    explicit: set[int] = set()
    clause_of: dict[int, int] = {}  # token position -> clause index
    last_said: list[Said] = []  # what the clause before asserted, of whomever
    about_nobody = False
    carried = False  # a negation still open at the end of the clause before
    chain = TARGET  # the referent a clause without a subject goes on with
    for i, clause in enumerate(clauses):
        if i <= last_clarify:
            continue  # labels there point at an object; they answer nothing
        landmarks = landmark_marks(clause.items)
        for item, mark in zip(clause.items, landmarks, strict=True):
            if mark and _is_feature(item):
                echoes.append((item.role, item.label))
        target_named = bool(segments[TARGET].said)
        found = _clause_referents(clause.items, landmarks, cues, chain, target_named, context)
        refs, described = found.refs, found.described
        for k, ref in enumerate(refs):
            if ref.kind == "target" and ref.description is not None:
                described_target.setdefault(clause.items[k].start, ref)
            if found.current[k]:
                explicit.add(clause.items[k].start)
            refs[k] = TARGET if ref.kind == "target" else ref
        if context is not None and context.landmarks:
            repeated = _question_echoes(clause.items, context, expect, clause.asks)
            for k, item in enumerate(clause.items):
                if repeated[k] and refs[k] == TARGET and not landmarks[k]:
                    if item.kind == "label":
                        echoes.append((item.role, item.label))
                    landmarks[k] = True
        keep = [not (m or d) for m, d in zip(landmarks, described, strict=True)]
        kept = [it for it, ok in zip(clause.items, keep, strict=True) if ok]
        kept_refs = [r for r, ok in zip(refs, keep, strict=True) if ok]
        ref_at = {it.start: r for it, r in zip(kept, kept_refs, strict=True)}
        goes_on = bool(kept) and _is_word(kept[0], _LISTING)
        negated = negation_marks(kept, cues, carried and goes_on)
        carried = bool(negated) and negated[-1]
        for k, item in enumerate(kept):
            if _is_cue(item, "retraction"):
                negated[:k] = [True] * k  # "I said star by mistake": star taken back
            elif _is_cue(item, "previous") and item.text.startswith("what i"):
                # "what I called a square is really a rectangle": square is the old label
                for j in range(k + 1, len(kept)):
                    if kept[j].kind != "label" and kept[j].text not in ("a", "an", "the"):
                        break
                    negated[j] = True
            elif _is_cue(item, "correction", _REPORTS) and i < len(clauses) - 1:
                # ("I said red" alone insists on red; "I said red, but ..." reports it)
                # "I said red, but ...": what was said before, reported, not said now (up
                # to a new assertion: "I said yellow and it's actually brown")
                for j in range(k + 1, len(kept)):
                    if kept[j].kind == "cue" and kept[j].role in ("assertion", "correction"):
                        break
                    negated[j] = True
        for item, ref in zip(kept, kept_refs, strict=True):
            segments.setdefault(ref, _Segment([], [])).items.append(item)
            clause_of[item.start] = i
            if item.kind in ("word", "cue") and item.text == "or":
                or_words.append(item.start)
        if found.elliptic is not None and last_said:
            # "red, and so is the one above it": red is said of that one too
            ref = TARGET if found.elliptic.kind == "target" else found.elliptic
            segment = segments.setdefault(ref, _Segment([], []))
            segment.said.extend(replace(s, position=clause.items[0].start) for s in last_said)
        clause_said: list[Said] = []
        for s in _labels_of(kept, negated, lexicon):
            ref = ref_at.get(s.position, TARGET)
            if not s.negated and s.status == "asserted":
                clause_said.append(s)
            if ref.kind == "none":
                about_nobody = True
                continue
            echoed = (
                ref == TARGET
                and context is not None
                and expect not in (None, "object")
                and s.kind != "object"
                and s.kind != expect
                and (s.kind, s.label) in context.labels
            )
            if echoed and not s.negated:
                echoes.append((s.kind, s.label))  # the question's own words, repeated
            else:
                segments.setdefault(ref, _Segment([], [])).said.append(s)
        # Words outside the lexicon name the target only: what a reply says of other
        # objects is learned from known labels, never from a new word.
        own = [(it, n) for it, n, r in zip(kept, negated, kept_refs, strict=True) if r == TARGET]
        if own and not _vetoed(kept):  # the whole clause vetoes: "let me count" names nothing
            segments[TARGET].said.extend(
                _open_vocabulary([it for it, _ in own], [n for _, n in own], reader)
            )
        about_nobody |= any(r.kind == "none" for r in refs)
        last_said = [s for s in clause_said if found.elliptic is None] or last_said
        chain = refs[-1] if refs and refs[-1].kind != "none" else TARGET
        repeated_only = [it for it, ok in zip(clause.items, keep, strict=True) if not ok]
        relational = any(_is_cue(it, "relation") for it in clause.items)
        if (
            chain == TARGET
            and repeated_only
            and not relational  # "below the cross..." restates the question, not its landmark
            and not any(it.kind == "label" for it in kept)
        ):
            # "pink star? the thing right of it ...": "it" is the landmark just repeated
            group = tuple((it.role, it.label) for it in repeated_only if _is_feature(it))
            if group and context is not None and context.is_landmark(group):
                chain = Referent("landmark", Description(_text_of(repeated_only), labels=group))
    _explicit_target_wins(segments, described_target, explicit)
    target_description = next(
        (r.description for p, r in sorted(described_target.items()) if r.description), None
    )
    target = segments[TARGET]
    said = sorted(target.said, key=lambda s: s.position)
    target_items = target.items

    roles = _cue_roles(target_items)
    chosen, distinct = _choose(said)
    taken_back = "correction" in roles or "deny" in roles  # "no, it's red"; "red, no, pink"
    # How sure the person is, of what stands: "I think it's orangish... no, orange
    # trapezoid" takes the hedge back with the label.
    back = max(
        (it.start for it in target_items if _is_cue(it, "correction") or _is_cue(it, "deny")),
        default=-1,
    )
    standing = (
        [it for it in target_items if it.start > back]
        if has_said_after(said, back)
        else target_items
    )
    # A hedge counts in a clause that gives the target's labels, or next to one:
    # "before I forget, the last one was ..." hedges nothing.
    answering = {clause_of.get(s.position, -1) for s in said}
    near = {c + d for c in answering for d in (-1, 0, 1)}  # "I think... red", "red, I guess"
    standing = [it for it in standing if it.kind == "label" or clause_of.get(it.start) in near]
    # Not knowing one feature is no doubt of another: "no idea what shape, but it's red".
    said_kinds = {s.kind for s in said}
    doubting = False
    for it in standing:
        if not _is_cue(it, "dont_know"):
            continue
        clause = clause_of.get(it.start)
        about = {
            _KIND_WORDS[other.text]
            for other in items
            if clause_of.get(other.start) == clause and other.text in _KIND_WORDS
        }
        doubting |= not about or bool(about & said_kinds)
    hedged = _hedged(standing) or doubting
    choice_kinds: dict[str, tuple[str, ...]] = {}
    unsure = False
    for kind, labels in distinct.items():
        if len(labels) < 2 or taken_back:
            continue
        first, last = labels[0].position, labels[-1].position
        if any(first < p < last for p in or_words):
            before = [it for it in target_items if it.start < first]
            if any(_is_cue(it, "dont_know") for it in before):
                unsure = True  # "can't tell if it's red or orange": no answer
            else:
                choice_kinds[kind] = tuple(sorted({s.label for s in labels}))  # "red or orange"
            chosen.pop(kind, None)
        else:
            hedged = True  # "red, orange": two answers, neither taken back
    features = _features(chosen, lexicon)
    obj = _object(chosen)
    unconfirmed = Labels.of((k, s.label) for k, s in chosen.items() if s.status == "unconfirmed")
    choices = Labels.of(
        [
            *(("shape", c) for s in chosen.values() if s.status == "choice" for c in s.candidates),
            *((kind, c) for kind, options in choice_kinds.items() for c in options),
        ]
    )
    negated_labels = _negated(said, {*features, ("object", obj)})
    asserted = {k: s for k, s in chosen.items() if s.status == "asserted"}
    new_words = tuple(
        dict.fromkeys(
            s.label for s in asserted.values() if s.new and (s.kind != "object" or obj == s.label)
        )
    )
    claims = tuple(
        claim
        for ref, segment in segments.items()
        if ref != TARGET and ref.kind != "none"
        for claim in [_claim(ref, segment, lexicon)]
        if claim is not None
    )
    for _position, ref in sorted(described_target.items()):
        d = ref.description
        if d is None or not d.plural:
            continue
        # "both circles are green": the circle asked about, and the others it names
        plural = [s for s in said if described_target.get(s.position) == ref and not s.negated]
        labels = tuple((k, lab) for k, lab in features if any(s.label == lab for s in plural))
        if labels:
            claims += (Claim("other", features=labels, description=d),)
        break
    has_label = obj is not None or bool(features)
    gives = (
        has_label
        or bool(unconfirmed)
        or bool(choices)
        or any(c.features or c.object for c in claims)
    )
    echo_labels = Labels.of(echoes)
    all_roles = {it.role for it in items if it.kind == "cue"}

    intent: Intent
    if last_clarify >= 0 and not gives:
        return Parse(intent="clarify", echoes=echo_labels)
    if gives:
        intent = "answer"
    elif "quit" in all_roles:
        intent = "quit"
    elif "help" in all_roles:
        intent = "help"
    elif "dont_know" in all_roles or unsure:
        intent = "dont_know"
    elif negated_labels or any(_starts_clause(c, _DENY) for c in clauses):
        intent = "deny"  # "it's not red" rejects without answering; so does "nope"
    elif "retraction" in all_roles:
        intent = "deny"  # "the previous one was wrong"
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
            claims=tuple(c for c in claims if c.negated) if intent == "deny" else (),
            small_talk=intent == "none" and (about_nobody or "chitchat" in all_roles),
            about_person=intent == "none" and about_nobody,
        )
    # The flags describe the answer about the target: how sure the human is, and
    # whether a label was taken back on the way to it.
    hedged |= bool(clauses[-1].asks) and has_label  # "red?"
    corrected = taken_back or any(s.negated for s in said)
    return Parse(
        intent=intent,
        features=features,
        object=obj,
        hedged=hedged and has_label,
        corrected=corrected and has_label,
        new_words=new_words,
        rejected=negated_labels.flat(),
        negated=negated_labels,
        unconfirmed=unconfirmed,
        choices=choices,
        echoes=echo_labels,
        polarity=polarity,
        description=target_description if has_label or choices or unconfirmed else None,
        claims=claims,
    )
