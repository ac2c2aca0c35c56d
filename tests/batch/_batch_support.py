"""Helpers for the batch tests: hand-made perceived scenes and small batch settings."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from curiobot.core.answer import Answer
from curiobot.core.knowledge import KnowledgeBase
from curiobot.scenes.model import PerceivedObject, PerceivedScene

#: Measured values far from white and black, so that the preknown models
#: (white, black) recognise none of the hand-made instances.
_COLOR_VALUE = (55.0, 40.0, 30.0)
_SHAPE_VALUE = (0.5, 0.25, 0.125)


def perceived(edges: Sequence[tuple[int, int]]) -> PerceivedScene:
    """A scene with one object per (color instance, shape instance) pair, in a row."""
    objects = tuple(
        PerceivedObject(
            id=k,
            x=40.0 + 50.0 * k,
            y=100.0 + 7.0 * (k % 3),
            color_value=_COLOR_VALUE,
            shape_descriptor=_SHAPE_VALUE,
            color_instance=c,
            shape_instance=s,
        )
        for k, (c, s) in enumerate(edges)
    )
    return PerceivedScene(width=max(400, 60 * len(edges) + 80), height=300, objects=objects)


def kb_for(
    edges: Sequence[tuple[int, int]], known: Mapping[int, tuple[str | None, str | None]] = {}
) -> KnowledgeBase:
    """A knowledge base over `perceived(edges)`; `known` gives objects' color/shape labels."""
    answers = {oid: Answer.of(color=c, shape=s) for oid, (c, s) in known.items()}
    return KnowledgeBase.from_scene(perceived(edges), known_objects=answers)
