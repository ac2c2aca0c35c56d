"""Feature types as data, so that the engine is generic over them.

The paper characterises an object by n features (Sec. 3, item 1); colour and
shape are the default pair. Everything core does with a feature goes through a
`FeatureType`: how to read an object's instance and measured value, whether its
label is an adjective ("red object") or a noun ("circle"), how a learned model
recognises a value (the matcher), and the canonical value of a label name (to
build models from initial knowledge such as "pink star"). A third feature such
as size is one more `FeatureType`; no code in core changes.

The default matchers and canonical values come from `curiobot.scenes.perception`,
imported lazily here and nowhere else in core, so that the learned models use
exactly the tests that perception groups instances by.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

from curiobot.core.errors import KnowledgeError
from curiobot.scenes.model import PerceivedObject

Role = Literal["adjective", "noun"]
Value = tuple[float, ...]

#: The name the object label takes wherever a feature name could appear
#: (answers, self items, neighbour descriptions); no feature may use it.
OBJECT = "object"


@dataclass(frozen=True, slots=True)
class FeatureType:
    """One kind of feature (colour, shape, size, ...).

    `instance` and `value` read an object's feature instance (an integer that
    perception assigned; equal integers mean a shared instance) and its measured
    value. `same(a, b)` tells whether two values are the same label's, which is
    what a learned model uses to recognise instances in a later scene.
    `canonical(name)` gives the value of a label name, raising LookupError or
    ValueError for a name it does not know. `preknown` labels are known from the
    start (white and black, for colour).
    """

    name: str
    role: Role
    instance: Callable[[PerceivedObject], int]
    value: Callable[[PerceivedObject], Value]
    same: Callable[[Sequence[float], Sequence[float]], bool]
    canonical: Callable[[str], Value]
    preknown: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.name or self.name == OBJECT or " " in self.name:
            raise KnowledgeError(f"invalid feature name {self.name!r}")
        if self.role not in ("adjective", "noun"):
            raise KnowledgeError(f"feature {self.name!r} has an unknown role {self.role!r}")

    @property
    def is_noun(self) -> bool:
        return self.role == "noun"

    def canonical_or_none(self, label: str) -> Value | None:
        """The canonical value of a label, or None when this feature has no such label."""
        try:
            value = self.canonical(label)
        except (LookupError, ValueError):
            return None
        return tuple(float(v) for v in value)


# --- the default colour and shape features --------------------------------
# Module-level functions rather than lambdas, so that feature types pickle
# (batch mode runs scenes in worker processes).


def _color_instance(obj: PerceivedObject) -> int:
    return obj.color_instance


def _color_value(obj: PerceivedObject) -> Value:
    return tuple(float(v) for v in obj.color_value)


def _same_color(a: Sequence[float], b: Sequence[float]) -> bool:
    from curiobot.scenes import perception  # deferred: perception pulls in OpenCV

    return bool(perception.same_color(tuple(a), tuple(b)))


#: The background: CIELAB's white point. No object is white, so the palette
#: (and perception's canonical values) may not list it.
_WHITE_LAB: Value = (100.0, 0.0, 0.0)


def _canonical_color(name: str) -> Value:
    from curiobot.scenes import perception

    try:
        return tuple(float(v) for v in perception.canonical_color_value(name))
    except ValueError:
        if name == "white":
            return _WHITE_LAB
        raise


def _shape_instance(obj: PerceivedObject) -> int:
    return obj.shape_instance


def _shape_value(obj: PerceivedObject) -> Value:
    return tuple(float(v) for v in obj.shape_descriptor)


def _same_shape(a: Sequence[float], b: Sequence[float]) -> bool:
    from curiobot.scenes import perception

    return bool(perception.same_shape(tuple(a), tuple(b)))


def _canonical_shape(name: str) -> Value:
    from curiobot.scenes import perception

    return tuple(float(v) for v in perception.canonical_shape_descriptor(name))


#: Colour: an adjective; white and black are known from the start (Sec. 4.1).
COLOR = FeatureType(
    name="color",
    role="adjective",
    instance=_color_instance,
    value=_color_value,
    same=_same_color,
    canonical=_canonical_color,
    preknown=("white", "black"),
)

#: Shape: the noun of a description ("the red circle").
SHAPE = FeatureType(
    name="shape",
    role="noun",
    instance=_shape_instance,
    value=_shape_value,
    same=_same_shape,
    canonical=_canonical_shape,
)

DEFAULT_FEATURES: tuple[FeatureType, ...] = (COLOR, SHAPE)


def check_features(features: Sequence[FeatureType]) -> tuple[FeatureType, ...]:
    """Validate a feature tuple: at least one, unique names, at most one noun."""
    feats = tuple(features)
    if not feats:
        raise KnowledgeError("at least one feature type is needed")
    names = [f.name for f in feats]
    if len(set(names)) != len(names):
        raise KnowledgeError(f"feature names must be unique, got {names}")
    if sum(f.is_noun for f in feats) > 1:
        # A description is adjectives then one noun; two noun features could not be phrased.
        raise KnowledgeError("at most one feature type may be a noun")
    return feats


def compose(features: Sequence[FeatureType], labels: Sequence[str]) -> str:
    """The compositional object label: adjectives in feature order, then the noun.

    With colour and shape this is "<color> <shape>" (the paper's footnote 5).
    """
    adjectives = [lab for f, lab in zip(features, labels, strict=True) if not f.is_noun]
    nouns = [lab for f, lab in zip(features, labels, strict=True) if f.is_noun]
    return " ".join(adjectives + nouns)


def parse_known_item(
    features: Sequence[FeatureType], item: str
) -> tuple[tuple[FeatureType, str, Value], ...]:
    """Split one item of a `knows` string ("pink star") into feature labels and values.

    The noun feature takes the last word; the words before it go, in order, to
    the adjective features (a multiword label such as "light blue" is tried as
    one label). Every feature of the item must accept its label's name through
    `canonical`; the item need not name every feature.
    """
    words = item.split()
    if not words:
        raise KnowledgeError("an empty item in the initial knowledge")
    nouns = [f for f in features if f.is_noun]
    adjectives = [f for f in features if not f.is_noun]
    found: list[tuple[FeatureType, str, Value]] = []
    rest = words
    if nouns:
        value = nouns[0].canonical_or_none(words[-1])
        if value is not None:
            found.append((nouns[0], words[-1], value))
            rest = words[:-1]
    split = _split_adjectives(adjectives, rest)
    if split is None or not (found or split):
        raise KnowledgeError(
            f"cannot read {item!r} as known labels of {', '.join(f.name for f in features)}"
        )
    return tuple(split) + tuple(found)


def _split_adjectives(
    adjectives: Sequence[FeatureType], words: Sequence[str]
) -> list[tuple[FeatureType, str, Value]] | None:
    """Assign consecutive word groups to an increasing subsequence of adjective features."""
    if not words:
        return []
    for k, feature in enumerate(adjectives):
        # Longest group first, so that "light blue" wins over "light".
        for end in range(len(words), 0, -1):
            label = " ".join(words[:end])
            value = feature.canonical_or_none(label)
            if value is None:
                continue
            tail = _split_adjectives(adjectives[k + 1 :], words[end:])
            if tail is not None:
                return [(feature, label, value), *tail]
    return None
