"""Who each part of a reply is about: the target, a landmark, the previous object, another.

People say things about more than the object asked about, in one reply:

- "no, the last one was green" corrects the answer to the previous question;
- "orange, and the one beside it is pink" answers, then describes a neighbour;
- "a pink heart, and the trapezoid itself is orange" answers, then says
  something of the question's landmark;
- "bottom left is a black octagon, bottom right is a white cross" names two
  objects by place;
- "my favourite colour is blue", "I love hearts" are about the person.

A reply is read as segments, each about one referent. A clause opens a new
segment when it starts with a subject (`read_subject`): a phrase naming the
previous object ("the last one", "the one before"), an anaphor ("it's",
"that one is", which keeps the referent of the clause before), "this one"
(the object asked about now), or a description followed by a verb ("the one
beside it is", "the trapezoid itself is", "bottom right is", "above that
there's"). A clause without a subject goes on with the referent before it.
Inside a clause, a word for the person followed by a word of its own ("my
favourite ...", "I love ...", "I'm wearing ...") starts a segment about
nobody (`person_start`); inside a cue it does not ("I think", "my guess is").

What a description says is kept as words (`Description`): which object it
means is decided by whoever holds the scene. The parser decides only the
kind of referent, by these rules (`decide`):

- a description whose labels are a landmark of the question's ("the
  trapezoid", of "... left of the orange trapezoid?") is that landmark;
- a description whose head is a noun that names no shape and no landmark
  ("the sky", "my cat") is about nothing in the scene;
- the first description of a reply that has not yet said anything of the
  target is the target, as the person describes it ("the leftmost circle is
  blue"); whoever holds the scene checks that it fits;
- every later description, and any description related to the referent
  before ("the one beside it"), in the plural ("the other circles") or
  "other", is another object.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

from curiobot.nlu.cues import CueBook
from curiobot.nlu.parse import Description, ReferentKind
from curiobot.nlu.pipeline import Item

#: Determiners that open a description.
_DETERMINERS = frozenset(
    {"the", "this", "that", "these", "those", "both", "all", "every", "each", "another", "your",
     "our", "other"}
)  # fmt: skip
#: Head words of a description that name nothing ("the one", "the thing").
_HEADS = frozenset({"one", "ones", "object", "objects", "thing", "things", "shape", "shapes"})
_PLURAL_HEADS = frozenset({"ones", "objects", "things", "shapes"})
#: Small words a description may hold: "the one in the bottom right", "the one left of it".
_LINKS = frozenset({"in", "at", "on", "of", "from", "to", "the", "a", "an", "with"})
#: Words that only stress a description: "the one right next to it", "the thing just above it".
_STRESS = frozenset({"just", "right", "directly", "immediately", "exactly", "very", "all"})
#: Relative clauses a description may hold: "that star you mentioned".
_RELATIVE = frozenset({"you mentioned", "you said", "you asked about"})
#: Modifiers a description may hold that name no place of their own ("in the corner").
_PLACELESS = frozenset({"corner", "side", "in the corner"})
#: Existential openings after a place or a relation ("above that there's a star").
_EXISTENTIAL = frozenset({"there 's a", "there is a", "there 's", "there is", "there are"})
#: Where each place word points, as (row, column) parts.
_PLACE_WORDS = {
    "top": "top", "upper": "top", "bottom": "bottom", "lower": "bottom", "left": "left",
    "right": "right", "center": "center", "centre": "center", "middle": "center",
}  # fmt: skip
#: Extremes: the end of the scene each word names.
_EXTREMES = {
    "leftmost": "left", "left most": "left", "furthest left": "left", "far left": "left",
    "rightmost": "right", "right most": "right", "furthest right": "right",
    "far right": "right", "topmost": "top", "top most": "top", "uppermost": "top",
    "highest": "top", "bottommost": "bottom", "bottom most": "bottom", "lowermost": "bottom",
    "lowest": "bottom",
}  # fmt: skip
#: Ordinals of a description ("the second one from the left"); "first" is rank 1.
_ORDINALS = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5}
#: Anaphors for more than one object: as an anchor, the question's landmarks.
_PLURAL_ANAPHORS = frozenset({"them", "those two", "these two", "both of them"})
#: Numbers a person counts with ("one, two, three from the left"): a count before "from".
_CARDINALS = {"two": 2, "three": 3, "four": 4, "five": 5}
#: Words after an ordinal that say which way it counts ("the second one down").
_COUNT_WAYS = {"down": "top", "up": "bottom", "across": "left", "over": "left"}
#: Cue roles that may open a clause before its subject ("oh and the one ...", "sorry, the last").
_LEADING_ROLES = frozenset({"correction", "chitchat", "affirm", "deny", "hedge", "break"})

SubjectKind = Literal["previous", "anaphor", "current", "described"]


@dataclass(frozen=True)
class Subject:
    """The subject a clause opens with: its items [start, end), and what it is."""

    kind: SubjectKind
    start: int
    end: int
    description: Description | None = None
    #: A noun head that names no shape ("the sky"): the description may be of no object.
    thing: str | None = None
    #: "there's a heart to the left of it": an anaphor after it is the anchor again.
    existential: bool = False
    #: Opened by "fyi", "btw": said in passing, so of another object than the one asked.
    aside: bool = False
    #: "so is the one above it": the labels said just before are said of it too.
    elliptic: bool = False


@dataclass(frozen=True)
class Referent:
    """The referent of a segment: its kind, and the description that named it."""

    kind: ReferentKind
    description: Description | None = None


TARGET = Referent("target")
NOBODY = Referent("none")


def _text(items: Sequence[Item]) -> str:
    """A description's words; of a closing "it is", only the "it" ("the one beside it")."""
    words = [it.text for it in items]
    if items and items[-1].kind == "cue" and items[-1].role == "assertion":
        words[-1] = words[-1].split()[0]
    return " ".join(words)


def _is_frame(item: Item, words: frozenset[str]) -> bool:
    return item.kind in ("cue", "word") and item.text in words and item.role in (
        "frame", "stop", "content", "modifier", "assertion"
    )  # fmt: skip


def _is_copula(item: Item, book: CueBook, after: Item | None = None) -> bool:
    """Whether an item joins a subject to what is said of it ("is", "looks").

    "'s" is a verb only before a label or an article ("this one's a cross",
    "the trapezoid's orange"), else a possessive ("the heart's neighbour").
    """
    copulas = book.referents.copulas
    if item.text not in copulas or not (
        item.kind == "word" or (item.kind == "cue" and item.role in ("frame", "hedge"))
    ):
        return False
    if item.text != "'s":
        return True
    return after is not None and (after.kind == "label" or after.text in ("a", "an"))


def _next(items: Sequence[Item], j: int) -> Item | None:
    """The item after j, past words that only stress ("that arrow's actually blue")."""
    for later in items[j + 1 :]:
        if later.kind == "cue" and later.role == "correction":
            continue
        if later.text in _STRESS:
            continue
        return later
    return None


def _is_anaphor(item: Item, book: CueBook) -> bool:
    """ "it", "that", "that one", or an assertion made of one ("it's", "it is")."""
    ref = book.referents
    return item.kind in ("cue", "word") and item.text in ref.anaphors


def _is_current(item: Item, book: CueBook) -> bool:
    return item.kind in ("cue", "word") and item.text in book.referents.current


def _leading(items: Sequence[Item], book: CueBook) -> int:
    """Where the subject of a clause may start: past "and", "oh", "sorry", "no", "maybe"."""
    ref = book.referents
    k = 0
    while k < len(items):
        item = items[k]
        if item.text == "so" and k + 1 < len(items) and _is_copula(items[k + 1], book):
            break  # "so is the one above it": an ellipsis, read by its own rule
        if (item.kind == "cue" and item.role in _LEADING_ROLES) or (
            item.kind in ("word", "cue") and item.text in ref.leads | ref.asides
        ):
            k += 1
        elif (
            item.kind == "cue"
            and item.role == "frame"
            and item.text not in _DETERMINERS | _HEADS | ref.anaphors | ref.current | ref.copulas
            and item.text not in {"a", "an", "it"}
        ):
            k += 1  # "well", "um", "so", "also"
        else:
            break
    return k


Place = tuple[str | None, str | None]  # (row, column)
Order = tuple[str | None, int]  # (the end counted from, rank): "leftmost" is (left, 1)


def place_of(text: str) -> Place | None:
    """The part of the scene a modifier names, as (row, column), or None.

    "bottom right" is (bottom, right); "on the left" names a column only;
    "top center" is (top, center); "in the middle" and "center" alone are the
    middle cell, (center, center).
    """
    words = [w for w in text.split() if w not in ("the", "on", "in", "at", "to", "far")]
    parts = [_PLACE_WORDS[w] for w in words if w in _PLACE_WORDS]
    if not parts or len(parts) != len([w for w in words if w not in ("corner", "side")]):
        return None
    row = next((p for p in parts if p in ("top", "bottom")), None)
    column = next((p for p in parts if p in ("left", "right")), None)
    if "center" in parts:
        if row is None and column is None:
            row = column = "center"
        elif row is None:
            row = "center"
        elif column is None:
            column = "center"
    return row, column


def places_differ(a: Place, b: Place) -> bool:
    """Whether two places name different parts of the scene on an axis both name."""
    return any(x is not None and y is not None and x != y for x, y in zip(a, b, strict=True))


@dataclass
class _Draft:
    """A description being read, word by word."""

    labels: list[tuple[str, str]]
    anchor_labels: list[tuple[str, str]]
    row: str | None = None
    column: str | None = None
    extreme: str | None = None
    rank: int = 1
    relation: str | None = None
    anchor: str | None = None
    other: bool = False
    plural: bool = False
    thing: str | None = None
    counting: bool = False  # an ordinal was said: "from the left" counts from there
    related: bool = False  # a relation phrase was said, whether or not it names a direction

    def says_something(self) -> bool:
        return bool(
            self.labels or self.row or self.column or self.extreme or self.related
            or self.other or self.plural or self.thing or self.rank > 1 or self.counting
        )  # fmt: skip

    def done(self, items: Sequence[Item]) -> Description:
        return Description(
            text=_text(items),
            labels=tuple(self.labels),
            row=self.row,
            column=self.column,
            extreme=self.extreme,
            rank=self.rank,
            relation=self.relation,
            anchor=self.anchor,
            anchor_labels=tuple(self.anchor_labels),
            other=self.other,
            plural=self.plural,
            ordinal=self.counting,
        )


def _modifier(draft: _Draft, item: Item, book: CueBook) -> bool:
    """Read a modifier into the draft; False when it is none the description can use."""
    text = item.text
    bare = text.removeprefix("on ").removeprefix("the ")
    if bare in _EXTREMES:
        draft.extreme = _EXTREMES[bare]  # "leftmost", "on the far right"
        return True
    if text in book.referents.others:
        draft.other = True
        return True
    place = place_of(text)
    if place is None:
        return False
    if draft.rank > 1 or draft.counting:
        # "the second one from the left": a count from that end, not a place
        draft.extreme = place[1] or place[0]
        return True
    draft.row = draft.row or place[0]
    draft.column = draft.column or place[1]
    return True


def _relation(
    draft: _Draft, items: Sequence[Item], k: int, marks: Sequence[bool], book: CueBook
) -> int | None:
    """Read a relation and its landmark from items[k]; where they end, or None."""
    # "between", "behind", "after it": no direction a description can be resolved by; kept
    # as None, so that the description says it is another object and names none
    relation = book.referents.relations.get(items[k].text)
    j = k + 1
    # "below and to the right of": a diagonal, read as its quadrant
    while (
        j + 1 < len(items)
        and items[j].kind in ("word", "cue")
        and items[j].text == "and"
        and items[j + 1].kind == "cue"
        and items[j + 1].role == "relation"
    ):
        second = book.referents.relations.get(items[j + 1].text)
        relation = _diagonal(relation, second)
        j += 2
    draft.relation = relation
    draft.related = True
    if " its " in f" {items[k].text} ":
        draft.anchor = "target"  # "to its left"
        return j
    if j < len(items) and items[j].text in _PLURAL_ANAPHORS:
        draft.anchor = "landmarks"  # "between them": the objects named before, not one
        return j + 1
    if j < len(items) and (_is_anaphor(items[j], book) or _is_current(items[j], book)):
        draft.anchor = "target"  # "beside it", "above that"
        return j + 1
    if j < len(items) and _is_copula(items[j], book, _next(items, j)):
        draft.anchor = "target"  # "the one above is a triangle": above the one just named
        return j
    start = j
    while j < len(items) and marks[j]:
        if items[j].kind == "label":
            draft.anchor_labels.append((items[j].role, items[j].label))
        j += 1
    return j if j > start else None


def _diagonal(a: str | None, b: str | None) -> str | None:
    """ "below" and "right of" are the diagonal "below right of"; other pairs are none."""
    vertical = {a, b} & {"above", "below"}
    horizontal = {a, b} & {"left of", "right of"}
    if len(vertical) != 1 or len(horizontal) != 1:
        return None
    return f"{vertical.pop()} {horizontal.pop()}"


def order_of(items: Sequence[Item], marks: Sequence[bool]) -> Order | None:
    """The order item of a question's target ("the leftmost", "the second ... from the
    top"), from its words outside landmarks; None when it has none."""
    end: str | None = None
    rank = 1
    counting = False
    for item, mark in zip(items, marks, strict=True):
        if mark:
            continue
        if item.text in _ORDINALS:
            rank, counting = _ORDINALS[item.text], True
        elif item.kind == "cue" and item.role == "modifier":
            if item.text in _EXTREMES:
                end = _EXTREMES[item.text]
            elif counting and end is None:
                place = place_of(item.text)
                if place is not None:
                    end = place[1] or place[0]
    return (end, rank) if end is not None or counting else None


def relations_of(items: Sequence[Item], book: CueBook) -> set[str]:
    """The directions a text's relation phrases name ("below and to the right of")."""
    out: set[str] = set()
    k = 0
    while k < len(items):
        item = items[k]
        if item.kind == "cue" and item.role == "relation":
            draft = _Draft([], [])
            _relation(draft, items, k, [True] * len(items), book)
            if draft.relation is not None:
                out.add(draft.relation)
        k += 1
    return out


def read_subject(items: Sequence[Item], marks: Sequence[bool], book: CueBook) -> Subject | None:
    """The subject a clause opens with, if any (see the module docstring).

    `marks` says which items belong to a landmark's noun phrase ("the star" of
    "next to the star"): their labels describe the landmark.
    """
    subject = _read_subject(items, marks, book)
    k = _leading(items, book)
    if subject is not None and any(it.text in book.referents.asides for it in items[:k]):
        return replace(subject, aside=True)
    return subject


def _read_subject(items: Sequence[Item], marks: Sequence[bool], book: CueBook) -> Subject | None:
    k = _leading(items, book)
    n = len(items)
    if k >= n:
        return None
    first = items[k]
    if first.text == "so" and k + 1 < n and _is_copula(items[k + 1], book, _next(items, k + 1)):
        # "so is the one above it", "and so is this one": an ellipsis of what came before
        rest = _read_subject(items[k + 2 :], marks[k + 2 :], book)
        if rest is None:
            return None
        return replace(rest, start=k, end=k + 2 + rest.end, elliptic=True)
    if first.kind == "cue" and first.role == "previous":
        return Subject("previous", k, k + 1)
    pair = " ".join(it.text for it in items[k : k + 2])
    if pair in book.referents.current and k + 2 <= n:
        # "current one: blue square", "you marked the green one"
        if k + 2 == n or _is_copula(items[k + 2], book, _next(items, k + 2)):
            return Subject("current", k, min(n, k + 3) if k + 2 < n else k + 2)
        return Subject("current", k, k + 2)
    if _is_current(first, book) and first.kind == "cue" and first.role == "assertion":
        return Subject("current", k, k + 1)  # "this is"
    if _is_anaphor(first, book) and first.kind == "cue" and first.role == "assertion":
        return Subject("anaphor", k, k + 1)  # "it's", "that's"
    if _is_anaphor(first, book) or _is_current(first, book):
        kind: SubjectKind = "current" if _is_current(first, book) else "anaphor"
        if k + 1 == n:
            return Subject(kind, k, k + 1)  # "this:", "that one:" before what is said of it
        if _is_copula(items[k + 1], book, _next(items, k + 1)):  # "that one is", "this one was"
            return Subject(kind, k, k + 2)
    if first.kind == "cue" and first.role == "relation":
        return _relational(items, k, marks, book)
    if first.kind == "cue" and first.text in _EXISTENTIAL:
        return _existential(items, k, marks, book)
    return _described(items, k, marks, book)


def _existential(
    items: Sequence[Item], k: int, marks: Sequence[bool], book: CueBook
) -> Subject | None:
    """ "there's a heart to the left of it": labels, then a relation to the referent before.

    The labels are what is said of that other object; the subject is the opening
    alone. Without such a relation it is no subject ("there's a red circle").
    """
    j = k + 1
    labels = 0
    while j < len(items) and (
        items[j].kind == "label" or items[j].text in _HEADS or items[j].text in _STRESS
    ):
        labels += items[j].kind == "label"
        j += 1
    relation = j < len(items) and items[j].kind == "cue" and items[j].role == "relation"
    if not labels or not relation:
        return None
    draft = _Draft([], [])
    end = _relation(draft, items, j, marks, book)
    if end is None or draft.anchor != "target":
        return None
    description = draft.done(items[j:end])
    return Subject("described", k, k + 1, description, existential=True)


def _relational(
    items: Sequence[Item], k: int, marks: Sequence[bool], book: CueBook
) -> Subject | None:
    """A clause that opens with a relation: "above that there's a star", "next to it is a ..."."""
    draft = _Draft([], [])
    j = _relation(draft, items, k, marks, book)
    if j is None:
        return None
    n = len(items)
    end = j
    held = items[j - 1].kind == "cue" and items[j - 1].role == "assertion"  # "next to it is"
    if held or j >= n:
        pass
    elif (items[j].kind == "cue" and items[j].text in _EXISTENTIAL) or _is_copula(
        items[j], book, _next(items, j)
    ):
        end = j + 1
    elif items[j].kind == "cue" and items[j].role == "assertion":
        end = j + 1  # "next to it, it's a square" is the same
    elif draft.anchor != "target" or not (items[j].kind == "label" or items[j].text in ("a", "an")):
        return None  # "next to the star, red": the clause says its label, not its subject
    return Subject("described", k, end, draft.done(items[k:j]))


def _described(
    items: Sequence[Item], k: int, marks: Sequence[bool], book: CueBook
) -> Subject | None:
    """A description followed by a verb: "the one beside it is", "bottom right is"."""
    n = len(items)
    draft = _Draft([], [])
    j = k
    ref = book.referents
    this = items[j].text == "this"
    if _is_frame(items[j], _DETERMINERS):
        if items[j].text in ("these", "those", "both", "all", "every", "each"):
            draft.plural = True
        if items[j].text in ("another", "other"):
            draft.other = True
        j += 1
    while j < n:
        item = items[j]
        if _is_copula(item, book, _next(items, j)) and j > k:
            return _subject(draft, items, k, j, j + 1, this)
        if item.kind == "cue" and item.text in _EXISTENTIAL and j > k:
            return _subject(draft, items, k, j, j + 1, this)
        if item.kind == "label" and item.role not in ("intensifier", "choice") and not marks[j]:
            draft.labels.append((item.role, item.label))
            draft.plural |= item.plural
        elif item.kind == "label" and item.role == "intensifier":
            pass
        elif item.text in _ORDINALS:
            draft.rank = _ORDINALS[item.text]
            draft.counting = True
        elif item.text in _CARDINALS and getattr(_next(items, j), "text", "") == "from":
            draft.rank = _CARDINALS[item.text]  # "... three from the left": the third
            draft.counting = True
        elif item.kind == "cue" and item.role == "modifier":
            if item.text not in _PLACELESS and not _modifier(draft, item, book):
                return None  # "the tall one": a description we cannot resolve... nor skip
        elif item.text == "and" and draft.plural and draft.labels:
            pass  # "both the cross and the star are": one subject
        elif item.kind in ("cue", "word") and item.text in _STRESS:
            pass  # "the one right next to it"
        elif item.kind == "cue" and item.text in _RELATIVE:
            pass  # "that star you mentioned"
        elif item.kind == "cue" and item.role == "correction":
            pass  # "the arrow actually is ..."
        elif item.kind in ("cue", "word") and item.text in _HEADS:
            draft.plural |= item.text in _PLURAL_HEADS
            if draft.thing is not None:
                # "the closest one": the noun before a head word only modifies it, in
                # ways no description here resolves; the head names what it is
                draft.thing = None
                draft.related = True
        elif item.kind in ("cue", "word") and item.text in ref.plurals:
            draft.plural = True
        elif item.kind in ("cue", "word") and item.text in ref.others:
            draft.other = True
        elif item.kind == "cue" and item.role == "relation":
            after = _relation(draft, items, j, marks, book)
            if after is None:
                return None
            last = items[after - 1]
            if last.kind == "cue" and last.role == "assertion":
                # "the one beside it is pink": the assertion "it is" holds the anchor and the verb
                return _subject(draft, items, k, after, after, this)
            j = after
            continue
        elif item.kind == "word" and item.noun and item.role == "content" and not draft.labels:
            if draft.thing is not None:
                return None
            draft.thing = item.label or item.text
        elif item.kind in ("word", "cue") and item.text in _LINKS | {"scene", "picture"}:
            pass  # "the one at the center of the scene"
        elif draft.counting and item.text in _COUNT_WAYS:
            draft.extreme = _COUNT_WAYS[item.text]  # "the second one down": from the top
        else:
            return None
        j += 1
    if draft.row or draft.column or draft.extreme or draft.counting or draft.related:
        # a clause that only describes ("second one down...", "on the left:"): what
        # follows it is said of that object
        return _subject(draft, items, k, n, n, this)
    return None


def _subject(
    draft: _Draft, items: Sequence[Item], k: int, stop: int, end: int, this: bool = False
) -> Subject | None:
    if not draft.says_something():
        # "this one is" is the object asked about; "the one is", "that thing was" the same
        # object as before
        return Subject("current" if this else "anaphor", k, end)
    description = draft.done(items[k:stop])
    if this and not (draft.other or draft.plural or draft.related):
        return Subject("current", k, end, description)  # "this circle is green"
    if draft.thing is not None and not any(kind == "shape" for kind, _ in draft.labels):
        return Subject("described", k, end, description, thing=draft.thing)
    return Subject("described", k, end, description)


def person_start(items: Sequence[Item], book: CueBook) -> int | None:
    """Where a clause turns to the person: a word for them followed by a word of its own.

    "my favourite colour is blue", "I love hearts", "I'm wearing a red shirt":
    from the person word on, the clause is about them. Inside a cue the word
    is part of it ("I think", "my guess is", "I'm sure"); followed by frames
    and labels only ("my answer is red") it frames an answer.
    """
    persons = book.referents.persons
    for k, item in enumerate(items):
        if item.end - item.start != 1 or item.text not in persons:
            continue
        if item.kind == "cue" and item.role not in ("frame",):
            continue
        before = items[k - 1] if k else None
        if before is not None and (
            (before.kind == "cue" and before.role in ("assertion", "relation"))
            or _is_copula(before, book, item)
        ):
            continue  # "that's my phone", "same as my cat": the person's thing is named
        for later in items[k + 1 :]:
            if later.kind == "word" and later.role in ("content", "novel"):
                return k
            if later.kind == "cue" and later.role == "meta":
                return k  # "my eyes are brown", "my screen is small"
            if later.text in book.referents.person_verbs:
                return k  # "I have a red car", "I like triangles"
            if later.kind == "label" or (later.kind == "cue" and later.role != "frame"):
                break
    return None


def decide(
    subject: Subject | None,
    chain: Referent,
    target_named: bool,
    landmarks: frozenset[tuple[tuple[str, str], ...]],
    question_labels: frozenset[tuple[str, str]],
    question_place: Place | None = None,
    question_relations: frozenset[str] = frozenset(),
    question_order: Order | None = None,
) -> Referent:
    """The referent of a clause that opens with `subject`, after clauses about `chain`.

    `landmarks`, `question_labels`, `question_place`, `question_relations` and
    `question_order` come from the question's text, when known: the labels of
    its landmarks, all its labels, the part of the scene it names for its
    target ("in the top left corner"), its relations ("right of" the
    landmark), and its order item ("the second ... from the left": left, 2).
    """
    if subject is None or subject.kind == "anaphor":
        return chain
    if subject.kind == "previous":
        return Referent("previous")
    if subject.kind == "current":
        return TARGET
    d = subject.description
    assert d is not None
    if d.labels and any(set(d.labels) <= set(group) for group in landmarks):
        return Referent("landmark", d)  # "the trapezoid itself is orange"
    named_landmarks = {label for group in landmarks for label in group}
    if (
        d.plural
        and d.labels
        and set(d.labels) <= named_landmarks - _own(question_labels, landmarks)
    ):
        return Referent("landmark", d)  # "both the cross and the star are right"
    if d.anchor == "landmarks":
        # "between them is a moon", asked about the object between the cross and the star
        if len(landmarks) >= 2 and d.relation in question_relations and not target_named:
            return described_target(replace(d, anchor=None))
        return Referent("other", d)
    if d.anchor == "target":
        # "the one beside it": beside whatever the clause before was about
        if chain.kind == "landmark" and d.relation in question_relations and not target_named:
            return described_target(d)  # "pink star? the thing right of it is blue"
        anchor = chain.kind if chain.kind in ("previous", "landmark") else "target"
        return Referent("other", replace(d, anchor=anchor, other=True))
    restated = (
        bool(d.anchor_labels)
        and any(set(d.anchor_labels) <= set(group) for group in landmarks)
        and (not question_relations or d.relation in question_relations)
    )  # "the one below the trapezoid" on a question about the one left of it: another
    if restated and not (target_named or d.other or d.plural):
        return described_target(d)  # "the one next to the star is red": the question's own words
    of_landmark = bool(d.anchor_labels) and any(
        set(d.anchor_labels) <= set(group) for group in landmarks
    )
    if of_landmark and question_relations and d.relation not in question_relations:
        return Referent("other", d)  # "the one below the trapezoid", asked about the one left of it
    if subject.thing is not None and not d.labels:
        if ("object", subject.thing) in question_labels:
            return Referent("landmark", d)
        return NOBODY  # "the sky is blue", "my cat is orange"
    if question_order is not None and not (d.extreme or d.ordinal):
        # "the top one" on a question about the second from the top: the first from there
        end = question_order[0]
        if end is not None and end in (d.row, d.column):
            d = replace(d, extreme=end)
    if question_order is not None and (d.extreme or d.ordinal) and not (d.other or d.plural):
        end, rank = question_order
        if (d.extreme and end and d.extreme != end) or d.rank != rank:
            return Referent("other", d)  # "the rightmost circle" on the leftmost one
        return described_target(d)  # "the third is a brown hexagon" on the third one
    here = (d.row, d.column)
    if question_place is not None and any(here):
        if places_differ(here, question_place):
            return Referent("other", d)  # "bottom left is ..." on a question about the top right
        if not (d.other or d.plural):
            return described_target(d)  # "bottom left is ..." on a question about the bottom left
    if d.plural and not d.other and d.labels and set(d.labels) <= question_labels:
        return described_target(d)  # "both circles are green": the circle asked about too
    if d.other or d.plural or target_named or subject.aside:
        return Referent("other", d)
    return described_target(d)


def _own(
    labels: frozenset[tuple[str, str]], landmarks: frozenset[tuple[tuple[str, str], ...]]
) -> set[tuple[str, str]]:
    """The question's labels that are not its landmarks': its target's own words."""
    return set(labels) - {label for group in landmarks for label in group}


def described_target(description: Description) -> Referent:
    """The target, as the reply described it."""
    return Referent("target", description)
