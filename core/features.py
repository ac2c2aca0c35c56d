"""Feature types as data, so that the engine is generic over them.

The paper characterises an object by n features (Sec. 3, item 1); colour and
shape are the default pair. Everything core does with a feature goes through a
`FeatureType`: how to read a scene's feature instances and measured values,
whether its label is an adjective ("red object") or a noun ("circle"), where
an adjective stands ("the large red circle": size before colour), how a
learned model recognises a value (the matcher), and the canonical value of a
label name (to build models from initial knowledge such as "pink star").
Size, the third feature, is one more `FeatureType` (`SIZE`); no code in core
changes for it. `FEATURES` names them all, for `--features color,shape,size`.

The default matchers and canonical values come from `curiobot.scenes`
(perception for colour and shape, `scenes.sizes` for size), imported lazily
here and nowhere else in core, so that the learned models use exactly the
tests that perception groups instances by.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from curiobot.core.errors import KnowledgeError
from curiobot.scenes.model import PerceivedScene

Role = Literal["adjective", "noun"]
Value = tuple[float, ...]

#: The name the object label takes wherever a feature name could appear
#: (answers, self items, neighbour descriptions); no feature may use it.
OBJECT = "object"


@dataclass(frozen=True, slots=True)
class FeatureType:
    """One kind of feature (colour, shape, size, ...).

    `instances` and `values` read every object's feature instance (an integer
    that perception assigned; equal integers mean a shared instance) and its
    measured value, in scene order; they take the whole scene because some
    features (size) are relative to it. `same(a, b)` tells whether two values
    are the same label's, which is what a learned model uses to recognise
    instances in a later scene. `canonical(name)` gives the value of a label
    name, raising LookupError or ValueError for a name it does not know.
    `preknown` labels are known from the start (white and black, for colour).
    `word_order` places an adjective: lower first ("large red circle").
    """

    name: str
    role: Role
    instances: Callable[[PerceivedScene], Sequence[int]]
    values: Callable[[PerceivedScene], Sequence[Value]]
    same: Callable[[Sequence[float], Sequence[float]], bool]
    canonical: Callable[[str], Value]
    preknown: tuple[str, ...] = ()
    word_order: int = 0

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


@dataclass(frozen=True, slots=True)
class ObjectField:
    """Reads one attribute of every perceived object: a feature's per-object instances
    or values (`as_value` makes each a tuple of floats). A class, not a lambda,
    so that feature types pickle (batch mode runs scenes in worker processes)."""

    attribute: str
    as_value: bool = False

    def __call__(self, scene: PerceivedScene) -> list:
        read = [getattr(o, self.attribute) for o in scene.objects]
        if self.as_value:
            return [tuple(float(v) for v in value) for value in read]
        return [int(v) for v in read]


# --- the colour, shape and size features -----------------------------------
# Module-level functions rather than lambdas, so that feature types pickle.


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


def _same_shape(a: Sequence[float], b: Sequence[float]) -> bool:
    from curiobot.scenes import perception

    return bool(perception.same_shape(tuple(a), tuple(b)))


def _canonical_shape(name: str) -> Value:
    from curiobot.scenes import perception

    return tuple(float(v) for v in perception.canonical_shape_descriptor(name))


def _size_instances(scene: PerceivedScene) -> tuple[int, ...]:
    from curiobot.scenes.sizes import perceived_sizes

    return perceived_sizes(scene)


def _size_values(scene: PerceivedScene) -> list[Value]:
    # A size's value is its class (small, medium, large), not an area: sizes are
    # relative to a scene, so a learned "large" recognises the larger objects of
    # the next scene, whatever their pixels.
    return [(float(code),) for code in _size_instances(scene)]


def _same_size(a: Sequence[float], b: Sequence[float]) -> bool:
    return tuple(a) == tuple(b)


def _canonical_size(name: str) -> Value:
    from curiobot.scenes.sizes import SIZE_NAMES

    return (float(SIZE_NAMES.index(name)),)  # ValueError for a name that is no size


#: Colour: an adjective; white and black are known from the start (Sec. 4.1).
COLOR = FeatureType(
    name="color",
    role="adjective",
    instances=ObjectField("color_instance"),
    values=ObjectField("color_value", as_value=True),
    same=_same_color,
    canonical=_canonical_color,
    preknown=("white", "black"),
)

#: Shape: the noun of a description ("the red circle").
SHAPE = FeatureType(
    name="shape",
    role="noun",
    instances=ObjectField("shape_instance"),
    values=ObjectField("shape_descriptor", as_value=True),
    same=_same_shape,
    canonical=_canonical_shape,
)

#: Size: an adjective said before the colour ("the large red circle"), perceived
#: from areas as the scene's size classes (`curiobot.scenes.sizes`).
SIZE = FeatureType(
    name="size",
    role="adjective",
    instances=_size_instances,
    values=_size_values,
    same=_same_size,
    canonical=_canonical_size,
    word_order=-1,
)

DEFAULT_FEATURES: tuple[FeatureType, ...] = (COLOR, SHAPE)
#: Every feature by name, in the order a knowledge base lists them.
FEATURES: Mapping[str, FeatureType] = {f.name: f for f in (COLOR, SHAPE, SIZE)}


def features_named(names: Sequence[str]) -> tuple[FeatureType, ...]:
    """The features of a list of names ("color,shape,size"), in FEATURES' order."""
    unknown = [n for n in names if n not in FEATURES]
    if unknown:
        raise KnowledgeError(f"unknown feature {unknown[0]!r} (known: {', '.join(FEATURES)})")
    if not names:
        raise KnowledgeError("at least one feature is needed")
    wanted = set(names)
    return tuple(f for name, f in FEATURES.items() if name in wanted)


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


def adjectives_first(features: Sequence[FeatureType]) -> list[int]:
    """Indices of the features in the order their words are said: adjectives by
    `word_order` (then feature order), the noun last."""
    return sorted(range(len(features)), key=lambda i: (features[i].is_noun, features[i].word_order))


def compose(features: Sequence[FeatureType], labels: Sequence[str]) -> str:
    """The compositional object label: adjectives in word order, then the noun.

    With colour and shape this is "<color> <shape>" (the paper's footnote 5);
    with size too, "<size> <color> <shape>".
    """
    return " ".join(labels[i] for i in adjectives_first(features))


def parse_known_item(
    features: Sequence[FeatureType], item: str
) -> tuple[tuple[FeatureType, str, Value], ...]:
    """Split one item of a `knows` string ("pink star") into feature labels and values.

    The noun feature takes the last word; the words before it go, in word
    order, to the adjective features (a multiword label such as "light blue" is tried as
    one label). Every feature of the item must accept its label's name through
    `canonical`; the item need not name every feature.
    """
    words = item.split()
    if not words:
        raise KnowledgeError("an empty item in the initial knowledge")
    nouns = [f for f in features if f.is_noun]
    adjectives = [features[i] for i in adjectives_first(features) if not features[i].is_noun]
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
