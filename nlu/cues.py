"""The closed-class phrases that steer parsing: intent cues, hedges, negators, frames.

They live in nlu/data/cues.toml, one list per role, so that a new way of
saying "I don't know" is a data change. This module only loads and checks
them; nlu/pipeline.py turns them into spaCy patterns. A phrase may name a
word class ("<can> not <tell>" covers "can't tell" and "couldn't say"),
which `expand` spells out.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from curiobot.nlu.lexicon import LexiconError, read_data, table

#: Roles whose phrases decide the intent of a reply, in the data file's order.
INTENT_ROLES: tuple[str, ...] = (
    "quit",
    "help",
    "clarify",
    "dont_know",
    "affirm",
    "deny",
    "chitchat",
)

#: Every role a matched phrase can have. "frame" and "modifier" phrases
#: carry no meaning of their own; they only make room for an answer.
#: "relation" phrases introduce a landmark ("below the cross"); "meta" nouns
#: are about the conversation ("good question", "the screen").
ROLES: tuple[str, ...] = (
    *INTENT_ROLES,
    "hedge",
    "correction",
    "negator",
    "assertion",
    "break",
    "frame",
    "modifier",
    "relation",
    "meta",
    "previous",
    "retraction",
)

#: Roles whose cues never negate, whatever words they hold: they say how sure
#: the human is or what they want ("not sure", "can't tell", "don't understand").
NON_NEGATING_ROLES = frozenset({"dont_know", "help", "clarify", "quit", "chitchat"})

#: A "<name>" in a phrase: a word of the class [classes].name ("<num>": a number).
CLASS_NAME = re.compile(r"<([a-z_]+)>")


@dataclass(frozen=True)
class Referents:
    """The words that say which object a clause is about ([referents] of cues.toml).

    `relations` maps a relation phrase of a reply to the direction it names
    ("to the left of" -> "left of", "next to" -> "beside"); the other fields
    are word lists, used as nlu/referents.py describes.
    """

    anaphors: frozenset[str] = frozenset()
    current: frozenset[str] = frozenset()
    persons: frozenset[str] = frozenset()
    copulas: frozenset[str] = frozenset()
    leads: frozenset[str] = frozenset()
    plurals: frozenset[str] = frozenset()
    others: frozenset[str] = frozenset()
    world: frozenset[str] = frozenset()
    canvas: frozenset[str] = frozenset()
    asides: frozenset[str] = frozenset()
    person_verbs: frozenset[str] = frozenset()
    relations: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class CueBook:
    """The phrases of every role, as written in the data file."""

    phrases: Mapping[str, tuple[str, ...]]  # role -> phrases
    thinking: frozenset[str]  # verbs after which an assertion stays negated
    quantifiers: tuple[str, ...]  # what "<num>" stands for, besides numerals
    norms: Mapping[str, str]  # token spelling -> normal form
    classes: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # "<name>" -> words
    fillers: frozenset[str] = frozenset()  # adverbs that may stand inside any phrase
    negation_words: frozenset[str] = frozenset()  # words that make a cue negate
    negating: frozenset[str] = frozenset()  # phrases that negate without such a word
    referents: Referents = field(default_factory=lambda: Referents())  # who a clause is about

    def of(self, role: str) -> tuple[str, ...]:
        return self.phrases.get(role, ())

    def expand(self, phrase: str) -> list[str]:
        """Every spelling of a phrase, its "<class>" names replaced by the class's words."""
        parts = CLASS_NAME.split(phrase)
        if len(parts) == 1:
            return [phrase]
        options: list[tuple[str, ...]] = []
        for k, part in enumerate(parts):
            if k % 2 == 0:
                options.append((part,))
            elif part in self.classes:
                options.append(self.classes[part])
            elif part == "num":  # numbers are spelled out by the matcher
                options.append(("<num>",))
            else:
                raise LexiconError(f"cues: {phrase!r} names unknown class <{part}>")
        return ["".join(choice) for choice in itertools.product(*options)]

    def negates(self, role: str, text: str) -> bool:
        """Whether a matched cue (its role, its normal forms) rejects the labels after it."""
        if role == "negator":
            return True
        if role in NON_NEGATING_ROLES:
            return False
        return text in self.negating or any(w in self.negation_words for w in text.split())


def _list(table: Mapping[str, object], key: str, where: str) -> tuple[str, ...]:
    value = table.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
        raise LexiconError(f"cues: {where}.{key} must be a list of non-empty strings")
    return tuple(v.strip().lower() for v in value)


def _section(data: Mapping[str, object], key: str) -> Mapping[str, object]:
    return table(data, key, "cues")


def build_cues(data: Mapping[str, object]) -> CueBook:
    """Build a CueBook from the parsed TOML document (see nlu/data/cues.toml)."""
    intents = _section(data, "intents")
    unknown = set(intents) - set(INTENT_ROLES)
    if unknown:
        raise LexiconError(f"cues: unknown intent role(s) {', '.join(sorted(unknown))}")
    phrases: dict[str, tuple[str, ...]] = {
        role: _list(intents, role, "intents") for role in INTENT_ROLES
    }
    negation = _section(data, "negation")
    frames = _section(data, "frames")
    phrases["hedge"] = _list(_section(data, "hedges"), "phrases", "hedges")
    phrases["correction"] = _list(_section(data, "corrections"), "phrases", "corrections")
    phrases["negator"] = _list(negation, "negators", "negation")
    phrases["assertion"] = _list(negation, "assertions", "negation")
    phrases["break"] = _list(negation, "breaks", "negation")
    phrases["frame"] = _list(frames, "phrases", "frames")
    phrases["modifier"] = _list(frames, "modifiers", "frames")
    phrases["relation"] = _list(_section(data, "relations"), "phrases", "relations")
    phrases["meta"] = _list(_section(data, "meta"), "nouns", "meta")
    referents = _section(data, "referents")
    phrases["previous"] = _list(referents, "previous", "referents")
    phrases["retraction"] = _list(referents, "retractions", "referents")
    classes_table = _section(data, "classes")
    classes = {name: _list(classes_table, name, "classes") for name in classes_table}
    norms = _section(data, "norms")
    if not all(isinstance(v, str) for v in norms.values()):
        raise LexiconError("cues: [norms] values must be strings")
    return CueBook(
        phrases=MappingProxyType(phrases),
        thinking=frozenset(_list(negation, "thinking", "negation")),
        quantifiers=_list(_section(data, "numbers"), "quantifiers", "numbers"),
        norms=MappingProxyType({k.lower(): str(v) for k, v in norms.items()}),
        classes=MappingProxyType(classes),
        fillers=frozenset(_list(_section(data, "fillers"), "words", "fillers")),
        negation_words=frozenset(_list(negation, "words", "negation")),
        negating=frozenset(_list(negation, "phrases", "negation")),
        referents=_referents(referents),
    )


def _referents(section: Mapping[str, object]) -> Referents:
    words = {
        key: frozenset(_list(section, key, "referents"))
        for key in (
            "anaphors",
            "current",
            "persons",
            "copulas",
            "leads",
            "plurals",
            "others",
            "world",
            "canvas",
            "asides",
            "person_verbs",
        )
    }
    table = _section(section, "relations")
    relations: dict[str, str] = {}
    for name in table:
        for phrase in _list(table, name, "referents.relations"):
            relations[phrase] = name
    return Referents(**words, relations=MappingProxyType(relations))


def load_cues(path: Path | None = None) -> CueBook:
    """Load the bundled cue book, or the TOML file at `path`."""
    return build_cues(read_data("cues", path))
