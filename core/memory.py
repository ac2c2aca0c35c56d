"""Learned models: what outlives a scene, and its versioned JSON file.

A feature label's model is a value (a colour prototype, a shape descriptor):
in a new scene every feature instance whose value the model recognises gets
the label. A non-compositional object label ("mug") is remembered as the
values of all its features, and is recognised when all of them match.
Compositional object labels need no model: they follow from the features.

The file is versioned and checked field by field, so that a corrupt or foreign
file is refused with a one-line `KnowledgeError` (and never overwritten).
Core owns the format (`to_json`, `from_text`); reading and writing the file,
atomically and under a lock, is the chat's (chat.persistence).
"""

from __future__ import annotations

import math
import unicodedata
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from curiobot.core.errors import KnowledgeError
from curiobot.scenes.jsonfile import JsonError, decode_json

MEMORY_FORMAT = "curiobot-knowledge"
MEMORY_VERSION = 1

Value = tuple[float, ...]

#: Features whose learned values may come in more than one length in one file.
#: Shape: knowledge files of curiobot 0.1 hold ten-number descriptors, today's
#: models are longer, and perception compares any two of them (on the ten shared
#: features when one is short: scenes.perception.same_shape). A file keeps its old
#: models as they are and adds new ones at today's length; nothing is converted,
#: as the features a short descriptor lacks cannot be recovered. The lengths a
#: scene accepts are checked when a session starts (chat.persistence.check_fits).
MIXED_LENGTHS: frozenset[str] = frozenset({"shape"})

#: No learned value comes near this (Lab within +-128, shape features under 100,
#: a perimeter of pixels); a file that holds one was not written by a learner, and
#: comparing with it would overflow.
MAX_MAGNITUDE = 1e9


@dataclass(frozen=True, slots=True)
class Model:
    """A learned feature label: `label` names values that `same` matches with `value`."""

    feature: str
    label: str
    value: Value


@dataclass(frozen=True, slots=True)
class ObjectModel:
    """A learned non-compositional object label and the values of its features."""

    label: str
    values: tuple[tuple[str, Value], ...]

    def value(self, feature: str) -> Value | None:
        for name, value in self.values:
            if name == feature:
                return value
        return None


@dataclass(frozen=True, slots=True)
class Memory:
    """Everything a knowledge base carries into the next scene."""

    models: tuple[Model, ...] = ()
    objects: tuple[ObjectModel, ...] = ()

    def labels(self, feature: str) -> tuple[str, ...]:
        """Distinct labels with a model for a feature, in the order they were learned."""
        return tuple(dict.fromkeys(m.label for m in self.models if m.feature == feature))

    def object_labels(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(o.label for o in self.objects))

    def to_json(self) -> dict[str, Any]:
        return {
            "format": MEMORY_FORMAT,
            "version": MEMORY_VERSION,
            "models": [
                {"feature": m.feature, "label": m.label, "value": [_round(v) for v in m.value]}
                for m in self.models
            ],
            "objects": [
                {
                    "label": o.label,
                    "values": {name: [_round(v) for v in value] for name, value in o.values},
                }
                for o in self.objects
            ],
        }

    @classmethod
    def from_text(cls, text: str) -> Memory:
        """Parse and validate a knowledge file's text; KnowledgeError names what is wrong."""
        try:
            # The project's one bounded decoder: depth, number digits, no NaN (scenes.jsonfile).
            doc = decode_json(text, what="a knowledge file")
        except JsonError as exc:
            raise KnowledgeError(str(exc)) from None
        return cls.from_json(doc)

    @classmethod
    def from_json(cls, doc: Any) -> Memory:
        """Validate a parsed knowledge document; KnowledgeError names what is wrong."""
        if not isinstance(doc, Mapping):
            raise KnowledgeError("a knowledge file must hold a JSON object")
        if doc.get("format") != MEMORY_FORMAT:
            raise KnowledgeError("not a curiobot knowledge file (missing or wrong 'format')")
        version = doc.get("version")
        if version != MEMORY_VERSION:
            raise KnowledgeError(
                f"unsupported knowledge file version {version!r} (expected {MEMORY_VERSION})"
            )
        models_doc = doc.get("models")
        objects_doc = doc.get("objects", [])
        if not isinstance(models_doc, list) or not isinstance(objects_doc, list):
            raise KnowledgeError("knowledge file fields 'models' and 'objects' must be lists")
        models = []
        for i, m in enumerate(models_doc):
            where = f"model {i}"
            if not isinstance(m, Mapping):
                raise KnowledgeError(f"{where} is not a JSON object")
            models.append(
                Model(_text(m, "feature", where), _text(m, "label", where), _vector(m, where))
            )
        objects = []
        for i, o in enumerate(objects_doc):
            where = f"object model {i}"
            if not isinstance(o, Mapping):
                raise KnowledgeError(f"{where} is not a JSON object")
            values = o.get("values")
            if not isinstance(values, Mapping) or not values:
                raise KnowledgeError(f"{where} needs a non-empty 'values' object")
            if any(_has_control(str(name)) for name in values):
                raise KnowledgeError(f"{where} has control characters in a feature name")
            parts = tuple(
                (str(name), _vector({"value": v}, f"{where} {name}"))
                for name, v in sorted(values.items())
            )
            objects.append(ObjectModel(_text(o, "label", where), parts))
        memory = cls(tuple(models), tuple(objects))
        memory.check_dimensions({})
        return memory

    def check_dimensions(self, dims: Mapping[str, Collection[int]]) -> None:
        """Refuse vectors of the wrong length: `dims` gives a feature's accepted lengths.

        A feature may accept more than one length (perception still compares
        the shorter shape descriptors older files hold). Without lengths for a
        feature, its vectors must at least agree with each other, unless the
        feature is one of MIXED_LENGTHS; a model that could never be compared
        with a measured value is a corrupt file, not something to fail on
        mid-session.
        """
        seen: dict[str, tuple[int, str]] = {}
        items = [
            (m.feature, m.value, f"model {i} ({m.label!r})") for i, m in enumerate(self.models)
        ]
        for i, o in enumerate(self.objects):
            items += [(name, v, f"object model {i} ({o.label!r}) {name}") for name, v in o.values]
        for feature, value, where in items:
            if feature in dims:
                allowed = sorted(dims[feature])
                if len(value) not in allowed:
                    lengths = " or ".join(str(n) for n in allowed)
                    raise KnowledgeError(
                        f"{where} has a {feature} vector of {len(value)} numbers, "
                        f"but this scene's values have {lengths}"
                    )
                continue
            if feature in MIXED_LENGTHS:
                continue
            expected = seen.setdefault(feature, (len(value), where))
            if len(value) != expected[0]:
                raise KnowledgeError(
                    f"{where} has a {feature} vector of {len(value)} numbers, "
                    f"but {expected[1]} have {expected[0]}"
                )


def _round(v: float) -> float:
    return round(float(v), 6)


def _text(doc: Mapping[str, Any], key: str, where: str) -> str:
    value = doc.get(key)
    if not isinstance(value, str) or not value.strip():
        raise KnowledgeError(f"{where} needs a non-empty text field {key!r}")
    if _has_control(value):
        # Such a label would reach the terminal raw wherever it is shown.
        raise KnowledgeError(f"{where} has control characters in its field {key!r}")
    return " ".join(value.lower().split())


#: Bidirectional overrides and isolates and the line separators: as unsafe to print as C0/C1.
_INVISIBLE = frozenset(
    "\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u2028\u2029"
)


def _has_control(text: str) -> bool:
    return any(unicodedata.category(ch) == "Cc" or ch in _INVISIBLE for ch in text)


def _vector(doc: Mapping[str, Any], where: str) -> Value:
    value = doc.get("value")
    if not isinstance(value, Sequence) or isinstance(value, str) or not value:
        raise KnowledgeError(f"{where} needs a non-empty list of numbers as its value")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise KnowledgeError(f"{where} has a value that is not a finite number")
        if isinstance(v, int) and abs(v) > MAX_MAGNITUDE:  # before float(): 10**400 overflows
            raise KnowledgeError(f"{where} has a value out of range ({MAX_MAGNITUDE:g} at most)")
        if not math.isfinite(v):
            raise KnowledgeError(f"{where} has a value that is not a finite number")
        if abs(v) > MAX_MAGNITUDE:
            raise KnowledgeError(f"{where} has a value out of range ({MAX_MAGNITUDE:g} at most)")
        out.append(float(v))
    return tuple(out)
