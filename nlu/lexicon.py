"""The label vocabulary: which words name colors, shapes and sizes, and their canonical labels.

The vocabulary is data (nlu/data/lexicon.toml), so that adding a color or a
synonym never means touching the parser. Every surface form a reply may use
("gray", "plus sign", "crosses", "pale blue") maps to one `Term` holding the
canonical label the rest of curiobot sees ("grey", "cross", "light blue").
A few everyday names stand for more than one shape ("diamond": a square or a
parallelogram); they are `choice` terms, whose candidates the robot asks
about instead of guessing.
"""

from __future__ import annotations

import functools
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType

#: A term's kind: a feature's name ("color", "shape", "size"), "intensifier" or "choice".
Kind = str
#: Kinds a `[features.NAME]` table may not take: they mean something else.
RESERVED_KINDS = frozenset({"color", "shape", "intensifier", "choice", "object"})


class LexiconError(ValueError):
    """A lexicon data file is malformed; the message is one line."""


@dataclass(frozen=True)
class Term:
    """One surface form and what it means."""

    form: str  # normalized: lowercase words joined by single spaces
    kind: Kind
    label: str  # canonical label ("" for intensifiers; the singular form for choices)


def normalize_phrase(text: str) -> str:
    """Lowercase, hyphens as spaces, single spaces: how lexicon forms are keyed."""
    return " ".join(text.lower().replace("-", " ").split())


def plural(form: str) -> str:
    """English plural of the last word of `form` by the regular s / es rule."""
    head, _, last = form.rpartition(" ")
    if last.endswith(("s", "x", "z", "ch", "sh")):
        last += "es"
    elif last.endswith("y") and last[-2:-1] not in ("a", "e", "i", "o", "u"):
        last = last[:-1] + "ies"
    else:
        last += "s"
    return f"{head} {last}" if head else last


@dataclass(frozen=True)
class Lexicon:
    """Canonical color and shape labels and every surface form that names them."""

    colors: frozenset[str]
    shapes: frozenset[str]
    terms: Mapping[str, Term]  # form -> term, read-only
    plurals: Mapping[str, str]  # plural form -> singular form, for the lemmatizer
    shade_bases: Mapping[str, str]  # shade label -> base color ("light blue" -> "blue")
    choices: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # choice -> shapes
    #: Features beyond color and shape, in file order ("size"), and their labels.
    extra: Mapping[str, frozenset[str]] = field(default_factory=dict)

    @property
    def features(self) -> tuple[str, ...]:
        """Every feature the lexicon names labels of: color, shape, then the extra ones."""
        return ("color", "shape", *self.extra)

    def term(self, word: str) -> Term | None:
        """The term a surface form names, if any (case and hyphens ignored)."""
        return self.terms.get(normalize_phrase(word))

    def canonical(self, word: str) -> str | None:
        """The canonical label of a feature's form ("gray" -> "grey", "big" -> "large")."""
        term = self.term(word)
        return term.label if term is not None and term.kind in self.features else None

    def is_color(self, word: str) -> bool:
        term = self.term(word)
        return term is not None and term.kind == "color"

    def is_shape(self, word: str) -> bool:
        term = self.term(word)
        return term is not None and term.kind == "shape"

    def base_color(self, label: str) -> str:
        """The color a shade is a kind of ("dark green" -> "green"); other labels unchanged."""
        return self.shade_bases.get(label, label)

    @property
    def single_forms(self) -> frozenset[str]:
        """One-word surface forms: the targets of typo correction."""
        return frozenset(form for form in self.terms if " " not in form)


def _strings(value: object, where: str) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise LexiconError(f"lexicon: {where} must be a list of strings")
    return list(value)


def table(data: Mapping[str, object], key: str, source: str = "lexicon") -> Mapping[str, object]:
    """The table `key` of a data file's document (empty when absent); one line if it is none."""
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise LexiconError(f"{source}: [{key}] must be a table")
    return value


def build_lexicon(data: Mapping[str, object]) -> Lexicon:
    """Build a Lexicon from the parsed TOML document (see nlu/data/lexicon.toml)."""
    terms: dict[str, Term] = {}
    plurals: dict[str, str] = {}

    def add(form: str, kind: Kind, label: str) -> None:
        key = normalize_phrase(form)
        if not key:
            raise LexiconError(f"lexicon: empty form for {label!r}")
        old = terms.get(key)
        if old is not None and (old.kind, old.label) != (kind, label):
            raise LexiconError(f"lexicon: {key!r} names both {old.label!r} and {label!r}")
        terms[key] = Term(key, kind, label)

    colors_table = table(data, "colors")
    color_forms: dict[str, list[str]] = {}
    for label, variants in colors_table.items():
        canon = normalize_phrase(label)
        forms = [canon, *map(normalize_phrase, _strings(variants, f"colors.{label}"))]
        color_forms[canon] = forms
        for form in forms:
            add(form, "color", canon)

    shades = table(data, "shades")
    shade_bases: dict[str, str] = {}
    prefixes = shades.get("prefixes", {})
    if not isinstance(prefixes, dict):
        raise LexiconError("lexicon: [shades.prefixes] must be a table")
    for base in _strings(shades.get("bases", []), "shades.bases"):
        base = normalize_phrase(base)
        if base not in color_forms:
            raise LexiconError(f"lexicon: shade base {base!r} is not a color")
        for prefix, prefix_variants in prefixes.items():
            label = f"{normalize_phrase(prefix)} {base}"
            shade_bases[label] = base
            words = [prefix, *_strings(prefix_variants, f"shades.prefixes.{prefix}")]
            for word in words:
                for base_form in color_forms[base]:
                    add(f"{word} {base_form}", "color", label)

    intensifiers = table(data, "intensifiers")
    for word in _strings(intensifiers.get("words", []), "intensifiers.words"):
        add(word, "intensifier", "")

    for label, variants in table(data, "shapes").items():
        canon = normalize_phrase(label)
        for form in [canon, *map(normalize_phrase, _strings(variants, f"shapes.{label}"))]:
            add(form, "shape", canon)
            many = plural(form)
            add(many, "shape", canon)
            plurals[many] = form

    irregular: dict[str, str] = {}
    for many, one in table(data, "plurals").items():
        if not isinstance(one, str):
            raise LexiconError(f"lexicon: plurals.{many} must be a string")
        irregular[normalize_phrase(many)] = normalize_phrase(one)

    extra: dict[str, frozenset[str]] = {}
    for feature, labels in table(data, "features").items():
        if feature in RESERVED_KINDS or not feature.isalpha() or not isinstance(labels, dict):
            raise LexiconError(f"lexicon: [features.{feature}] must be a table of a new feature")
        for label, variants in labels.items():
            canon = normalize_phrase(label)
            for form in [canon, *map(normalize_phrase, _strings(variants, f"{feature}.{label}"))]:
                add(form, feature, canon)
        extra[feature] = frozenset(normalize_phrase(label) for label in labels)

    choices: dict[str, tuple[str, ...]] = {}
    for name, candidates in table(data, "choices").items():
        canon = normalize_phrase(name)
        shapes_named = tuple(sorted(map(normalize_phrase, _strings(candidates, f"choices.{name}"))))
        for shape in shapes_named:
            term = terms.get(shape)
            if term is None or term.kind != "shape" or term.label != shape:
                raise LexiconError(f"lexicon: choice {name!r} lists {shape!r}, not a shape label")
        if not shapes_named:
            raise LexiconError(f"lexicon: choice {name!r} needs at least one shape")
        choices[canon] = shapes_named
        add(canon, "choice", canon)
        add(plural(canon), "choice", canon)
        plurals[plural(canon)] = canon

    # Irregular plurals, of shapes and of choices ("rhombi"), once both are known.
    for many, one in irregular.items():
        term = terms.get(one)
        if term is None or term.kind not in ("shape", "choice"):
            raise LexiconError(f"lexicon: plural {many!r} of unknown shape form {one!r}")
        add(many, term.kind, term.label)
        plurals[many] = one

    colors = frozenset(t.label for t in terms.values() if t.kind == "color")
    shapes = frozenset(t.label for t in terms.values() if t.kind == "shape")
    return Lexicon(
        colors=colors,
        shapes=shapes,
        terms=MappingProxyType(terms),
        plurals=MappingProxyType(plurals),
        shade_bases=MappingProxyType(shade_bases),
        choices=MappingProxyType(choices),
        extra=MappingProxyType(extra),
    )


def read_data(name: str, path: Path | None = None) -> dict:
    """The TOML data file `nlu/data/<name>.toml`, or the file at `path` in its place."""
    try:
        if path is None:
            raw = resources.files("curiobot.nlu").joinpath(f"data/{name}.toml").read_bytes()
        else:
            raw = Path(path).read_bytes()
        return tomllib.loads(raw.decode("utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise LexiconError(f"{name}: cannot read {path or f'bundled {name}'}: {exc}") from exc


def load_lexicon(path: Path | None = None) -> Lexicon:
    """Load the bundled lexicon, or the TOML file at `path`."""
    return build_lexicon(read_data("lexicon", path))


@functools.cache
def bundled_features() -> tuple[str, ...]:
    """The features of the bundled lexicon: the keys every parse's JSON lists."""
    return load_lexicon().features


def words_of(phrases: Iterable[str]) -> set[str]:
    """Every word of every phrase (used to tell known words from keyboard mash)."""
    return {word for phrase in phrases for word in normalize_phrase(phrase).split()}
