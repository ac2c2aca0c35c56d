"""What the human told the robot about a question's target, as structured labels.

The NLU parses free text into labels; the engine only ever sees this form, so
that a keyboard, a scripted transcript and the simulated human all feed the
update the same way. An answer may carry any subset of feature labels and/or an
object label, or nothing at all.
"""

from __future__ import annotations

from dataclasses import dataclass

from curiobot.core.errors import KnowledgeError
from curiobot.core.features import OBJECT


def _clean(label: str | None, what: str) -> str | None:
    if label is None:
        return None
    if not isinstance(label, str):
        raise KnowledgeError(f"the {what} label must be text, got {type(label).__name__}")
    # Labels are names: case and spacing carry no meaning.
    text = " ".join(label.lower().split())
    if not text:
        raise KnowledgeError(f"the {what} label is empty")
    return text


@dataclass(frozen=True, slots=True)
class Answer:
    """Labels about one object: `features` as (feature name, label) pairs, and `object`.

    An object label that is just the composition of the given feature labels
    ("red circle" with red and circle) adds nothing; any other object label
    ("mug") is a non-compositional name for the object.
    """

    features: tuple[tuple[str, str], ...] = ()
    object: str | None = None

    @classmethod
    def of(
        cls,
        color: str | None = None,
        shape: str | None = None,
        object: str | None = None,
        **other_features: str | None,
    ) -> Answer:
        """Build an answer from keyword labels; None means "not said"."""
        given = {"color": color, "shape": shape, **other_features}
        if OBJECT in other_features:
            raise KnowledgeError("'object' is the object label, not a feature")
        pairs = []
        for name in sorted(given):
            label = _clean(given[name], name)
            if label is not None:
                pairs.append((name, label))
        return cls(tuple(pairs), _clean(object, OBJECT))

    @classmethod
    def empty(cls) -> Answer:
        """The answer that says nothing (e.g. "I don't know")."""
        return cls()

    def get(self, feature: str) -> str | None:
        """The label given for a feature (or "object"), or None."""
        if feature == OBJECT:
            return self.object
        for name, label in self.features:
            if name == feature:
                return label
        return None

    @property
    def is_empty(self) -> bool:
        return not self.features and self.object is None

    def to_json(self) -> dict[str, str | None]:
        doc: dict[str, str | None] = dict(self.features)
        doc[OBJECT] = self.object
        return doc
