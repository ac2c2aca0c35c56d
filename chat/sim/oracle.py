"""The simulated human of batch mode and of the chat's --oracle demo.

It is independent of core/ on purpose: it reads each question's *text*, works
out from ground truth (true centroids and labels) which objects the question
can mean, with SPEC's semantics, and answers like a person would. Had it
reused core's query objects or match counts, a bug in core would be copied into
the answers and no test could see it; reading the text instead makes the
oracle a second, separate implementation of the same semantics.

The question grammar (docs/architecture.md) is

    What is the <label|color|shape> of the <head>[ <item>[ and <item>]...]?

where a head is adjectives (sizes and colors) then a noun ("object", a shape
name, or an object label), possibly with an order word ("the leftmost red
object", "the second object from the top"), and an item is one of the nine global phrases,
a relation phrase followed by "the <head>" of a landmark ("to the left of",
"below and to the right of", "closest to"), or "between the <head> and the
<head>". Its words live in chat/data/oracle.toml, with the reply phrasings.

How the oracle reads a question's context is a panel of person models
(`chat.sim.readers`). The default is the paper's reading alone, which reproduces
the paper's experiments; `panel=DEFAULT_PANEL` reads each question as several
different people would and answers only when all of them pick the same single
object ("which one?" otherwise).

The features the human answers about are a setting (`features`: color and
shape by default, size too for `--features color,shape,size`); the truth of
each is the scene's: color and shape as drawn, size as `scenes.sizes` finds
it from the true outlines.

All randomness (noise, don't-know, guesses, phrasing) comes from the rng
handed in, so a seeded oracle replies identically on every run.
"""

from __future__ import annotations

import re
import string
import tomllib
import zlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from typing import Any, Literal

import numpy as np

from curiobot.chat.sim.readers import PaperReader, PersonModel, SceneGeometry
from curiobot.scenes.model import Scene
from curiobot.scenes.palette import DEFAULT_COLORS, EXTENDED_COLORS
from curiobot.scenes.shapes import SHAPES
from curiobot.scenes.sizes import SIZE_NAMES

#: "object", or a feature the question asks about ("color", "shape", "size").
QuestionType = str
Outcome = Literal["answered", "ambiguous", "dont_know", "no_match"]

#: The NLU intent each outcome's reply text is written to carry, so that the
#: structured mode (which bypasses the parser) means what the text says.
INTENTS: dict[str, str] = {
    "answered": "answer",
    "ambiguous": "clarify",
    "dont_know": "dont_know",
    "no_match": "none",
}

#: The features the simulated human can name, in the order noise draws for them.
_FEATURES: tuple[str, ...] = ("color", "shape", "size")

#: Characters a question's body may hold; anything else (commas, quotes) is
#: outside the grammar, and is refused rather than read as part of a label.
_BODY_CHARS = re.compile(r"^[a-z0-9 '\-]*$")


class OracleError(ValueError):
    """A question outside the grammar, or a bad oracle setting; one line."""


# --------------------------------------------------------------------------- data


@dataclass(frozen=True, slots=True)
class _Grammar:
    opening: tuple[str, ...]
    verify_opening: tuple[str, ...]
    articles: tuple[str, ...]
    of_the: tuple[str, ...]
    the: str
    joiner: str
    any_object: str
    types: Mapping[str, str]
    #: Adjective features in the order a head says them ("large red circle").
    adjectives: tuple[str, ...]
    regions: tuple[tuple[str, ...], ...]
    relations: tuple[tuple[tuple[str, ...], str], ...]
    extremes: Mapping[str, str]
    ordinals: Mapping[str, int]
    order_from: tuple[tuple[tuple[str, ...], str], ...]
    #: "nearest the top left corner of the scene" after a head, and the order it names.
    near: tuple[tuple[tuple[str, ...], str], ...] = ()
    #: The six bands of the grid an order counts within, rows then columns.
    bands: tuple[tuple[str, ...], ...] = ()


#: Kinds of reply, each with its phrasings in oracle.toml: an answer to each type of
#: question, then the replies that answer nothing.
KINDS: tuple[str, ...] = ("object", "color", "shape", "size", "ambiguous", "dont_know", "no_match")


@dataclass(frozen=True, slots=True)
class _Phrasings:
    by_kind: Mapping[str, tuple[str, ...]]

    def of(self, kind: str) -> tuple[str, ...]:
        return self.by_kind[kind]


@dataclass(frozen=True, slots=True)
class _Data:
    colors: frozenset[str]
    shapes: tuple[str, ...]
    sizes: tuple[str, ...]
    hedges: tuple[str, ...]
    numbers: tuple[str, ...]
    grammar: _Grammar
    a_before: tuple[str, ...]
    an_before: tuple[str, ...]
    natural: _Phrasings
    plain: _Phrasings
    verify_yes: str
    verify_no: str


#: Fields a reply template may use (see oracle.toml).
_LOWER_FIELDS: tuple[str, ...] = (
    "object", "a_object", "color", "shape", "a_shape", "size", "count",
)  # fmt: skip
TEMPLATE_FIELDS: frozenset[str] = frozenset(
    {*_LOWER_FIELDS, *(f[:1].upper() + f[1:] for f in _LOWER_FIELDS), "Title"}
)


def _words(phrase: str) -> tuple[str, ...]:
    return tuple(phrase.lower().split())


def _phrasings(table: Mapping[str, Any], where: str) -> _Phrasings:
    out: dict[str, tuple[str, ...]] = {}
    for kind in KINDS:
        raw = table[kind]
        templates = (raw,) if isinstance(raw, str) else tuple(raw)
        if not templates:
            raise ValueError(f"oracle.toml [{where}] {kind} has no phrasing")
        for t in templates:
            used = {name for _, name, _, _ in string.Formatter().parse(t) if name is not None}
            if not used <= TEMPLATE_FIELDS:
                raise ValueError(f"oracle.toml [{where}] {kind}: unknown field in {t!r}")
        out[kind] = templates
    return _Phrasings(out)


@cache
def _data() -> _Data:
    """oracle.toml, parsed once; a malformed file is a packaging bug, so it raises."""
    text = files("curiobot.chat").joinpath("data/oracle.toml").read_text("utf-8")
    doc = tomllib.loads(text)
    voc, gram, art = doc["vocabulary"], doc["grammar"], doc["articles"]
    grammar = _Grammar(
        opening=_words(gram["opening"]),
        verify_opening=_words(gram["verify_opening"]),
        articles=tuple(gram["articles"]),
        of_the=_words(gram["of_the"]),
        the=gram["the"],
        joiner=gram["joiner"],
        any_object=gram["any_object"],
        types=dict(gram["types"]),
        adjectives=tuple(gram["adjectives"]),
        regions=tuple(_words(p) for p in gram["regions"]),
        # Longest phrase first, so that a phrase that begins another never wins.
        relations=tuple(
            sorted(
                ((_words(p), rel) for p, rel in gram["relations"].items()),
                key=lambda pr: -len(pr[0]),
            )
        ),
        extremes=dict(gram["order"]["extremes"]),
        ordinals={k: int(v) for k, v in gram["order"]["ordinals"].items()},
        order_from=tuple((_words(p), d) for p, d in gram["order"]["from"].items()),
        near=tuple(
            sorted(
                ((_words(p), d) for p, d in gram["order"]["near"].items()),
                key=lambda pd: -len(pd[0]),
            )
        ),
        bands=tuple(_words(p) for p in gram["bands"]),
    )
    if len(grammar.regions) != 9:
        raise ValueError("oracle.toml [grammar] regions must list the nine global phrases")
    if len(grammar.bands) != 6:
        raise ValueError("oracle.toml [grammar] bands must list the three rows and three columns")
    return _Data(
        # The scenes module's names are the domain's; the data file adds words.
        colors=frozenset((*EXTENDED_COLORS, *voc["extra_colors"])),
        shapes=tuple(dict.fromkeys((*SHAPES, *voc["extra_shapes"]))),
        sizes=SIZE_NAMES,
        hedges=tuple(voc["hedges"]),
        numbers=tuple(voc["numbers"]),
        grammar=grammar,
        a_before=tuple(art["a_before"]),
        an_before=tuple(art["an_before"]),
        natural=_phrasings(doc["natural"], "natural"),
        plain=_phrasings(doc["plain"], "plain"),
        verify_yes=doc["verify"]["yes"],
        verify_no=doc["verify"]["no"],
    )


# --------------------------------------------------------------------------- readings


@dataclass(frozen=True, slots=True)
class Description:
    """A head as the question wrote it: "the large red circle", "the object", "the mug".

    `adjectives` are (feature, label) pairs ("size", "large"), `shape` the
    shape noun (None for "object"), `label` a non-compositional object label.
    Truth objects carry only feature labels, so a description with a label
    fits no object.
    """

    adjectives: tuple[tuple[str, str], ...] = ()
    shape: str | None = None
    label: str | None = None

    @property
    def colors(self) -> tuple[str, ...]:
        return tuple(label for feature, label in self.adjectives if feature == "color")

    def fits(self, labels: Mapping[str, str]) -> bool:
        """Whether an object with these true labels ({"color": "red", ...}) fits."""
        if self.label is not None:
            return False
        if any(labels.get(feature) != label for feature, label in self.adjectives):
            return False
        return self.shape is None or self.shape == labels.get("shape")


@dataclass(frozen=True, slots=True)
class Order:
    """An order word of the head: the `rank`-th object from `direction` ("leftmost": 1)."""

    direction: str
    rank: int


@dataclass(frozen=True, slots=True)
class GlobalItem:
    """A global context item: the target lies in `region` (row * 3 + col)."""

    region: int
    phrase: str


@dataclass(frozen=True, slots=True)
class BandItem:
    """A row or column of the grid the order item counts within: `band` 0-2 are the
    rows (top to bottom), 3-5 the columns (left to right)."""

    band: int
    phrase: str


@dataclass(frozen=True, slots=True)
class LocalItem:
    """A local context item: "target REL n" for some neighbor n != target fitting `neighbor`.

    `other` is the second landmark of "between".
    """

    relation: str
    neighbor: Description
    phrase: str
    other: Description | None = None


@dataclass(frozen=True, slots=True)
class Context:
    """Everything a question says about its target; the items are joined by AND."""

    head: Description
    items: tuple[GlobalItem | BandItem | LocalItem, ...] = ()
    order: Order | None = None

    @property
    def global_items(self) -> tuple[GlobalItem, ...]:
        return tuple(i for i in self.items if isinstance(i, GlobalItem))

    @property
    def band_items(self) -> tuple[BandItem, ...]:
        return tuple(i for i in self.items if isinstance(i, BandItem))

    @property
    def local_items(self) -> tuple[LocalItem, ...]:
        return tuple(i for i in self.items if isinstance(i, LocalItem))


@dataclass(frozen=True, slots=True)
class Reading:
    """How the oracle understood a question, and which truth objects fit it.

    `matches` are the ids every reader of the panel could mean (their union);
    `readers` the ids each reader resolved it to, in panel order.
    """

    question: str
    type: QuestionType
    context: Context
    matches: tuple[int, ...]
    readers: tuple[tuple[int, ...], ...] = ()

    @property
    def x(self) -> int:
        """The number of scene objects that some reader takes the question to mean."""
        return len(self.matches)

    @property
    def agreed(self) -> int | None:
        """The one object every reader resolved the question to, else None."""
        picks = set(self.readers)
        if len(picks) == 1:
            (only,) = picks
            if len(only) == 1:
                return only[0]
        return None


@dataclass(frozen=True, slots=True)
class Labels:
    """What the human meant by a reply: only the labels the question asked for,
    as (feature, label) pairs in the order the feature list gives them."""

    features: tuple[tuple[str, str], ...] = ()

    @classmethod
    def of(cls, **labels: str | None) -> Labels:
        return cls(tuple((f, label) for f, label in labels.items() if label is not None))

    def get(self, feature: str) -> str | None:
        return dict(self.features).get(feature)

    @property
    def color(self) -> str | None:
        return self.get("color")

    @property
    def shape(self) -> str | None:
        return self.get("shape")

    @property
    def said(self) -> str:
        """The labels as a person says them: adjectives in order, then the shape."""
        order = _data().grammar.adjectives
        given = dict(self.features)
        words = [given[f] for f in order if f in given]
        words += [label for f, label in self.features if f not in order and f != "shape"]
        if "shape" in given:
            words.append(given["shape"])
        return " ".join(words)

    @property
    def object(self) -> str | None:
        """The compositional object label, when an object answer gave color and shape."""
        if self.color is None or self.shape is None:
            return None
        return self.said


@dataclass(frozen=True, slots=True)
class OracleReply:
    """One reply of the simulated human.

    `labels` is what the text says (wrong labels included, under noise), None
    when it gives no label. `target` is the truth id the human answered about
    (also set for "I don't know", when the object was clear), else None.
    `guessed` marks a guess among several matches; `corrupted` names the
    features that noise changed, so callers can audit wrong answers; `hedged`
    says the answer came with a hedge ("I think ..."), as a parser would flag it.
    """

    text: str
    labels: Labels | None
    outcome: Outcome
    target: int | None
    reading: Reading
    guessed: bool = False
    corrupted: tuple[str, ...] = ()
    hedged: bool = False

    @property
    def intent(self) -> str:
        """The intent a reply parser should read from `text` (SPEC's parse intents)."""
        return INTENTS[self.outcome]


# --------------------------------------------------------------------------- the reader


def _starts(words: Sequence[str], i: int, phrase: Sequence[str]) -> bool:
    return tuple(words[i : i + len(phrase)]) == tuple(phrase)


class _Reader:
    """Parses question text into a `Context`, with a given adjective and shape vocabulary."""

    def __init__(self, adjectives: Mapping[str, Iterable[str]], shapes: Iterable[str]) -> None:
        self.g = _data().grammar
        self.shapes = frozenset(shapes)
        # Multiword adjectives ("light blue") are matched longest first.
        self.adjectives = sorted(
            {(_words(word), feature) for feature, words in adjectives.items() for word in words},
            key=lambda wf: (-len(wf[0]), wf),
        )
        # The same, by first word, each list in that order: a head's adjective at a
        # word is looked up among those that begin with it, not among all of them.
        self._adjectives_at: dict[str, list[tuple[tuple[str, ...], str]]] = {}
        for words, feature in self.adjectives:
            if words:  # an empty one would match anywhere and never end _describe
                self._adjectives_at.setdefault(words[0], []).append((words, feature))
        # First words of the region and relation phrases: a word that begins none of
        # them starts no context item (None if a phrase were empty: then test them all).
        phrases = [*self.g.regions, *self.g.bands, *(p for p, _ in self.g.relations)]
        self._item_firsts: frozenset[str] | None = (
            frozenset(p[0] for p in phrases) if all(phrases) else None
        )

    def read(self, question: str) -> tuple[QuestionType, Context]:
        text = " ".join(question.split()).lower()
        if not text.endswith("?"):
            raise self._error("it must end with '?'", question)
        words = text[:-1].split()
        g = self.g
        if not _starts(words, 0, g.opening):
            raise self._error(f"it must begin {' '.join(g.opening)!r}", question)
        i = len(g.opening)
        if i >= len(words) or words[i] not in g.types:
            asked = words[i] if i < len(words) else ""
            kinds = "|".join(g.types)
            raise self._error(f"asks for {asked!r}, not one of {kinds}", question)
        qtype: QuestionType = g.types[words[i]]  # type: ignore[assignment]
        i += 1
        if not _starts(words, i, g.of_the):
            raise self._error(f"expected {' '.join(g.of_the)!r} after the question type", question)
        i += len(g.of_the)
        body = " ".join(words[i:])
        if not _BODY_CHARS.match(body):
            raise self._error("it holds punctuation inside", question)
        (head, order), i = self._head(words, i, question, ordered=True)
        items: list[GlobalItem | BandItem | LocalItem] = []
        while i < len(words):
            if items:
                if words[i] != g.joiner:
                    raise self._error(f"expected {g.joiner!r} before {words[i]!r}", question)
                i += 1
            item, i = self._item(words, i, question)
            items.append(item)
        return qtype, Context(head, tuple(items), order)

    def question_type(self, question: str) -> QuestionType:
        """What a question asks for, from its opening alone ("What is the label of ...").

        The question about a marked object ("What is the label of the object I
        marked?") says no more than that: the mark says which object."""
        words = " ".join(question.split()).lower().rstrip("?").split()
        g = self.g
        i = len(g.opening)
        if not _starts(words, 0, g.opening) or i >= len(words) or words[i] not in g.types:
            raise self._error(f"it must begin {' '.join(g.opening)!r} and a type", question)
        return g.types[words[i]]  # type: ignore[return-value]

    def open_form(self, question: str) -> tuple[str, Description] | None:
        """A yes/no verification question as its open question and the labels asked
        about; None for an open question.

        "Is the color of the circle below the star red?" is "What is the color
        of the circle below the star?" asking about red; a noun label comes
        after its article ("... a red star?", "... a red object?").
        """
        g = self.g
        text = " ".join(question.split()).lower()
        words = text[:-1].split() if text.endswith("?") else text.split()
        if not _starts(words, 0, g.verify_opening):
            return None
        i = len(g.verify_opening)
        if i >= len(words) or words[i] not in g.types:
            raise self._error("a yes/no question must ask about a type", question)
        qtype = g.types[words[i]]
        if qtype == "object" or qtype == "shape":
            cut = max((k for k, w in enumerate(words) if w in g.articles), default=-1)
            if cut <= i:
                raise self._error("the label asked about needs 'a' or 'an'", question)
            label_words = words[cut + 1 :]
        else:
            # The longest adjective of that feature at the end ("light blue").
            found = [
                w
                for w, f in self.adjectives
                if f == qtype and len(w) < len(words) and tuple(words[-len(w) :]) == w
            ]
            if not found:
                raise self._error(f"no {qtype} to ask about at its end", question)
            label_words = list(max(found, key=len))
            cut = len(words) - len(label_words)
        if not label_words:
            raise self._error("no label to ask about", question)
        asked = self._describe(label_words, question) if qtype == "object" else None
        if asked is None:
            described = Description(((qtype, " ".join(label_words)),))
            if qtype == "shape":
                described = Description(shape=" ".join(label_words))
        else:
            described = asked
        body = " ".join(words[i:cut])
        return f"{' '.join(g.opening)} {body}?", described

    def _item_start(self, words: Sequence[str], i: int) -> bool:
        if self._item_firsts is not None and (i >= len(words) or words[i] not in self._item_firsts):
            return False
        return (
            any(_starts(words, i, p) for p in self.g.regions)
            or any(_starts(words, i, p) for p in self.g.bands)
            or any(_starts(words, i, p) for p, _ in self.g.relations)
        )

    def _item(
        self, words: Sequence[str], i: int, question: str
    ) -> tuple[GlobalItem | BandItem | LocalItem, int]:
        g = self.g
        if i >= len(words):
            raise self._error(f"a context item is missing after {g.joiner!r}", question)
        for region, phrase in enumerate(g.regions):
            if _starts(words, i, phrase):
                return GlobalItem(region, " ".join(phrase)), i + len(phrase)
        for band, phrase in enumerate(g.bands):
            if _starts(words, i, phrase):
                return BandItem(band, " ".join(phrase)), i + len(phrase)
        for phrase, rel in g.relations:
            if _starts(words, i, phrase):
                j = i + len(phrase)
                if j >= len(words) or words[j] != g.the:
                    what = f"{' '.join(phrase)!r} must be followed by 'the <object>'"
                    raise self._error(what, question)
                if rel == "between":
                    return self._between(words, i, j + 1, question)
                (neighbor, _), k = self._head(words, j + 1, question)
                return LocalItem(rel, neighbor, " ".join(words[i:k])), k
        got = " ".join(words[i : i + 4])
        raise self._error(f"{got!r} is neither a scene phrase nor a relation", question)

    def _between(
        self, words: Sequence[str], start: int, i: int, question: str
    ) -> tuple[LocalItem, int]:
        """ "between the <head> and the <head>": the first head ends at "and the"."""
        g = self.g
        j = i
        while j + 1 < len(words) and not (words[j] == g.joiner and words[j + 1] == g.the):
            j += 1
        if j + 1 >= len(words) or j == i:
            raise self._error("'between' needs 'the <object> and the <object>'", question)
        first = self._describe(words[i:j], question)
        (second, _), k = self._head(words, j + 2, question)
        return LocalItem("between", first, " ".join(words[start:k]), other=second), k

    def _head(
        self, words: Sequence[str], i: int, question: str, *, ordered: bool = False
    ) -> tuple[tuple[Description, Order | None], int]:
        """Adjectives then a noun, up to the next item (or "and" + item) or the end.

        With `ordered` (the target's head), an order word may come first
        ("leftmost", "second", "biggest") and, for an ordinal, "from the <side>"
        after the noun; or the noun may be followed by "nearest the <corner, center
        or edge> of the scene".
        """
        g = self.g
        order: Order | None = None
        if ordered and i < len(words) and words[i] in g.extremes:
            order = Order(g.extremes[words[i]], 1)
            i += 1
        elif ordered and i < len(words) and words[i] in g.ordinals:
            order = Order("", g.ordinals[words[i]])
            i += 1
        j = i
        while j < len(words) and not self._item_start(words, j):
            if words[j] == g.joiner and self._item_start(words, j + 1):
                break
            if ordered and order is None:
                near = next(((p, d) for p, d in g.near if _starts(words, j, p)), None)
                if near is not None:
                    head = self._describe(words[i:j], question)
                    return (head, Order(near[1], 1)), j + len(near[0])
            if order is not None and order.direction == "":
                side = next((d for p, d in g.order_from if _starts(words, j, p)), None)
                if side is not None:
                    head = self._describe(words[i:j], question)
                    phrase = next(p for p, d in g.order_from if d == side)
                    return (head, Order(side, order.rank)), j + len(phrase)
            j += 1
        if j == i:
            raise self._error("an object description is missing", question)
        if order is not None and order.direction == "":
            raise self._error("an ordinal needs 'from the left|right|top|bottom'", question)
        return (self._describe(words[i:j], question), order), j

    def _describe(self, head: Sequence[str], question: str) -> Description:
        adjectives: list[tuple[str, str]] = []
        k = 0
        while k < len(head):
            at = self._adjectives_at.get(head[k], ())
            found = next(((w, f) for w, f in at if _starts(head, k, w)), None)
            if found is None:
                break
            adjectives.append((found[1], " ".join(found[0])))
            k += len(found[0])
        rest = head[k:]
        noun = " ".join(rest)
        if not rest:
            raise self._error(f"{' '.join(head)!r} has no noun", question)
        if self.g.the in rest or self.g.any_object in rest[:-1]:
            # An unknown phrase swallowed into a head ("object at the top of the
            # scene") must not pass as an object label that silently fits nothing.
            raise self._error(f"{' '.join(head)!r} is not an object description", question)
        if noun == self.g.any_object:
            return Description(tuple(adjectives))
        if noun in self.shapes:
            return Description(tuple(adjectives), shape=noun)
        if rest[-1] == self.g.any_object or rest[-1] in self.shapes:
            # "shiny red circle": the noun is ours, the adjective is not.
            raise self._error(f"unknown adjective {rest[0]!r} in {' '.join(head)!r}", question)
        return Description(tuple(adjectives), label=noun)

    @staticmethod
    def _error(reason: str, question: str) -> OracleError:
        return OracleError(f"question outside the grammar ({reason}): {question!r}")


# --------------------------------------------------------------------------- phrasing


def article(phrase: str) -> str:
    """ "a" or "an" for the phrase that follows it, by the sound of its first word."""
    data = _data()
    word = phrase.split()[0].lower() if phrase.split() else ""
    if word.startswith(data.an_before):
        return "an"
    if word.startswith(data.a_before):
        return "a"
    return "an" if word[:1] in ("a", "e", "i", "o", "u") else "a"


def is_hedged(text: str) -> bool:
    """Whether a reply says one of the data file's hedges ("I think", "probably")."""
    low = " ".join(text.lower().split())
    return any(re.search(rf"(?<![a-z']){re.escape(h)}(?![a-z'])", low) for h in _data().hedges)


def _upper_first(text: str) -> str:
    return text[:1].upper() + text[1:]


def render(template: str, labels: Labels | None = None, count: int = 0) -> str:
    """Fill one reply template with the labels meant (and a count, for clarifying)."""
    data = _data()
    color = labels.color if labels and labels.color else ""
    shape = labels.shape if labels and labels.shape else ""
    obj = labels.said if labels else ""
    fields = {
        "object": obj,
        "a_object": f"{article(obj)} {obj}" if obj else "",
        "color": color,
        "shape": shape,
        "a_shape": f"{article(shape)} {shape}" if shape else "",
        "size": (labels.get("size") or "") if labels else "",
        "count": data.numbers[count] if 0 <= count < len(data.numbers) else str(count),
    }
    for name in _LOWER_FIELDS:
        fields[_upper_first(name)] = _upper_first(fields[name])
    fields["Title"] = " ".join(w.capitalize() for w in obj.split())
    return template.format_map(fields)


# --------------------------------------------------------------------------- the oracle


class Oracle:
    """A simulated human who knows the truth scene and answers questions about it.

    Options beyond the paper, all off by default: `noise` (each label given is
    wrong with this probability: another palette color or shape), `dont_know`
    (the probability of an "I don't know" instead of an answer),
    `guess_ambiguous` (when several objects fit, answer for one of them at
    random instead of asking which one). `natural=False` gives the plain
    "<color> <shape>" replies; `palette` is where wrong colors come from
    (scenes.palette's default palette, SPEC's nine object colors, when None).
    `features` are what an object answer names ("a large red circle" with
    size), and what noise may change.
    """

    def __init__(
        self,
        scene: Scene,
        rng: np.random.Generator,
        *,
        noise: float = 0.0,
        dont_know: float = 0.0,
        guess_ambiguous: bool = False,
        natural: bool = True,
        palette: Iterable[str] | None = None,
        panel: Sequence[PersonModel] | None = None,
        features: Sequence[str] = ("color", "shape"),
    ) -> None:
        for name, p in (("noise", noise), ("dont_know", dont_know)):
            if not 0.0 <= p <= 1.0:
                raise OracleError(f"{name} must be a probability in [0, 1], got {p}")
        data = _data()
        self.scene = scene
        self.rng = rng
        self.noise = float(noise)
        self.dont_know = float(dont_know)
        self.guess_ambiguous = guess_ambiguous
        self.natural = natural
        chosen = DEFAULT_COLORS if palette is None else tuple(palette)
        self.palette: tuple[str, ...] = tuple(dict.fromkeys(chosen))
        if self.noise > 0 and len(self.palette) < 2:
            raise OracleError("noise needs a palette of at least two colors")
        unknown = [f for f in features if f not in _FEATURES]
        if unknown or not features:
            raise OracleError(f"the simulated human knows no feature {unknown or features!r}")
        # In a fixed order, so that noise draws from the rng the same way for any listing.
        self.features: tuple[str, ...] = tuple(f for f in _FEATURES if f in features)
        self._shapes = tuple(dict.fromkeys((*data.shapes, *(o.shape for o in scene.objects))))
        colors = (*data.colors, *self.palette, *(o.color for o in scene.objects))
        self._reader = _Reader({"color": colors, "size": data.sizes}, self._shapes)
        #: What can be said instead of a true label, under noise.
        self._others: dict[str, tuple[str, ...]] = {
            "color": self.palette,
            "shape": self._shapes,
            "size": data.sizes,
        }

        # Regions, relations, sizes and labels from the TRUE scene, computed once.
        self._objects = scene.objects
        self._geometry = SceneGeometry.of(scene)
        self.panel: tuple[PersonModel, ...] = tuple(panel) if panel else (PaperReader(),)

    # ---------------------------------------------------------------- reading

    def read(self, question: str) -> Reading:
        """Parse a question and find the truth objects each reader of the panel takes it to mean."""
        qtype, context = self._reader.read(question)
        ids = self._geometry.ids
        readers = tuple(
            tuple(ids[i] for i in reader.resolve(context, self._geometry)) for reader in self.panel
        )
        matches = tuple(sorted({oid for pick in readers for oid in pick}))
        return Reading(question, qtype, context, matches, readers)

    # ---------------------------------------------------------------- answering

    def answer(self, question: str) -> OracleReply:
        """Reply to a question as the configured human would.

        Draws from the rng in a fixed order (guess, don't-know, noise per
        label, phrasing), so that a seed fixes every reply. A yes/no
        verification question draws exactly as its open question does: the
        human works out the label it would give (noise included), then says
        "yes" if that is the one asked about, else "no" and that label.
        """
        verify = self._reader.open_form(question)
        if verify is None:
            return self._answer_open(question)
        open_question, asked = verify
        reply = self._answer_open(open_question)
        if reply.outcome != "answered" or reply.labels is None:
            return reply
        data = _data()
        if asked.fits(dict(reply.labels.features)):
            text = data.verify_yes
        else:
            text = data.verify_no.format(reply=reply.text[:1].lower() + reply.text[1:])
        return OracleReply(
            text=text,
            labels=reply.labels,
            outcome=reply.outcome,
            target=reply.target,
            reading=reply.reading,
            guessed=reply.guessed,
            corrupted=reply.corrupted,
            hedged=reply.hedged,
        )

    def answer_marked(self, question: str, target: int) -> OracleReply:
        """Reply to a question about the object the robot marked in the picture: truth
        object `target` (an id). Every reader sees the mark, so all of them mean it;
        the reply draws from the rng as any other answer does."""
        qtype = self._reader.question_type(question)
        if target not in self._geometry.ids:
            raise OracleError(f"the marked object {target} is not in the scene")
        picks = tuple((target,) for _ in self.panel)
        return self._answer_reading(
            Reading(question, qtype, Context(Description()), (target,), picks)
        )

    def _answer_open(self, question: str) -> OracleReply:
        """`answer` for an open question ("What is the color of ...?")."""
        return self._answer_reading(self.read(question))

    def _answer_reading(self, reading: Reading) -> OracleReply:
        """The reply to a question once read: which objects it means, then the answer."""
        matches = reading.matches
        if not matches:
            return self._reply("no_match", reading)
        agreed = reading.agreed
        guessed = agreed is None
        if guessed and not self.guess_ambiguous:
            return self._reply("ambiguous", reading, count=len(matches))
        target = matches[int(self.rng.integers(len(matches)))] if guessed else agreed
        assert target is not None
        if self.dont_know > 0 and self.rng.random() < self.dont_know:
            return self._reply("dont_know", reading, target=target, guessed=guessed)
        truth = self._geometry.labels[self._geometry.ids.index(target)]
        asked = self.features if reading.type == "object" else (reading.type,)
        said: list[tuple[str, str]] = []
        corrupted: list[str] = []
        for feature in asked:
            label = truth[feature]
            if self._flip():
                label = self._other(self._others[feature], label)
                corrupted.append(feature)
            said.append((feature, label))
        return self._reply(
            "answered",
            reading,
            labels=Labels(tuple(said)),
            target=target,
            guessed=guessed,
            corrupted=tuple(corrupted),
        )

    def _flip(self) -> bool:
        return self.noise > 0 and self.rng.random() < self.noise

    def _other(self, choices: Sequence[str], true: str) -> str:
        """A label other than the true one, uniformly (the palette has two or more)."""
        others = [c for c in choices if c != true]
        return others[int(self.rng.integers(len(others)))]

    def _reply(
        self,
        outcome: Outcome,
        reading: Reading,
        *,
        labels: Labels | None = None,
        target: int | None = None,
        count: int = 0,
        guessed: bool = False,
        corrupted: tuple[str, ...] = (),
    ) -> OracleReply:
        data = _data()
        kind = reading.type if outcome == "answered" else outcome
        templates = (data.natural if self.natural else data.plain).of(kind)
        template = (
            templates[int(self.rng.integers(len(templates)))] if self.natural else templates[0]
        )
        text = render(template, labels, count)
        return OracleReply(
            text=text,
            labels=labels,
            outcome=outcome,
            target=target,
            reading=reading,
            guessed=guessed,
            corrupted=corrupted,
            hedged=outcome == "answered" and is_hedged(text),
        )


#: The oracle's stream of a run's seed sequence (batch's initial subset is stream 1).
ORACLE_STREAM = 2


def oracle_rng(scene_seed: int, objects: int, strategy: str) -> np.random.Generator:
    """The simulated human's random numbers for one run: a scene, its size, a strategy.

    The one way the oracle is seeded, in batch mode and in the chat's demo.
    SeedSequence entropy keeps its stream apart from every other of the run;
    the strategy's name enters through CRC-32, which, unlike hash(), is the
    same in every process and Python run.
    """
    name = zlib.crc32(strategy.encode("utf-8"))
    return np.random.default_rng(np.random.SeedSequence([scene_seed, objects, name, ORACLE_STREAM]))


def phrasings(natural: bool = True) -> Mapping[str, tuple[str, ...]]:
    """Every reply template by kind (KINDS: an answer of each type, ambiguous, dont_know,
    no_match)."""
    p = _data().natural if natural else _data().plain
    return {k: p.of(k) for k in KINDS}


def vocabulary() -> tuple[frozenset[str], tuple[str, ...]]:
    """The color and shape words the oracle understands in questions by default."""
    return _data().colors, _data().shapes
