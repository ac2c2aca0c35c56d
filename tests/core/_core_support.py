"""Shared helpers for core's tests: features that need no perception, scene builders.

The test features use the same labels as the default palette and shape list,
with simple canonical values (colour: a CIELAB-like triple; shape: a one-hot
descriptor) and a distance matcher, so that core can be tested on hand-built
PerceivedScenes without OpenCV.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

from curiobot.core.answer import Answer
from curiobot.core.features import FeatureType, ObjectField
from curiobot.scenes.model import PerceivedObject, PerceivedScene
from curiobot.scenes.shapes import SHAPES as SHAPES_IN_SPEC_ORDER

COLORS: dict[str, tuple[float, float, float]] = {
    "white": (100.0, 0.0, 0.0),
    "black": (0.0, 0.0, 0.0),
    "blue": (32.0, 79.0, -108.0),
    "brown": (40.0, 27.0, 40.0),
    "grey": (54.0, 0.0, 0.0),
    "green": (46.0, -52.0, 50.0),
    "orange": (67.0, 43.0, 74.0),
    "pink": (73.0, 46.0, -6.0),
    "red": (53.0, 80.0, 67.0),
    "yellow": (97.0, -21.0, 94.0),
    "purple": (30.0, 58.0, -36.0),
}
SHAPE_NAMES = SHAPES_IN_SPEC_ORDER
SHAPES: dict[str, tuple[float, ...]] = {
    name: tuple(1.0 if j == i else 0.0 for j in range(len(SHAPE_NAMES)))
    for i, name in enumerate(SHAPE_NAMES)
}


def _near(a: Sequence[float], b: Sequence[float], limit: float) -> bool:
    return math.dist(a, b) < limit


def same_color(a: Sequence[float], b: Sequence[float]) -> bool:
    return _near(a, b, 10.0)


def same_shape(a: Sequence[float], b: Sequence[float]) -> bool:
    return len(a) == len(b) and _near(a, b, 0.5)


def canonical_color(name: str) -> tuple[float, ...]:
    return COLORS[name]


def canonical_shape(name: str) -> tuple[float, ...]:
    return SHAPES[name]


TCOLOR = FeatureType(
    "color",
    "adjective",
    ObjectField("color_instance"),
    ObjectField("color_value", as_value=True),
    same_color,
    canonical_color,
    preknown=("white", "black"),
)
TSHAPE = FeatureType(
    "shape",
    "noun",
    ObjectField("shape_instance"),
    ObjectField("shape_descriptor", as_value=True),
    same_shape,
    canonical_shape,
)
TFEATURES = (TCOLOR, TSHAPE)


@dataclass(frozen=True)
class Truth:
    """A hand-built scene: what the robot perceives, and the labels only tests know."""

    scene: PerceivedScene
    colors: dict[int, str]
    shapes: dict[int, str]

    def answer(self, obj_id: int) -> Answer:
        return Answer.of(color=self.colors[obj_id], shape=self.shapes[obj_id])


def build(
    objects: Sequence[tuple[float, float, str, str]],
    width: int = 300,
    height: int = 300,
    *,
    ids: Sequence[int] | None = None,
) -> Truth:
    """A PerceivedScene from (x, y, color, shape) rows: equal names share an instance."""
    color_ids: dict[str, int] = {}
    shape_ids: dict[str, int] = {}
    objs = []
    colors, shapes = {}, {}
    for k, (x, y, color, shape) in enumerate(objects):
        oid = k if ids is None else ids[k]
        objs.append(
            PerceivedObject(
                id=oid,
                x=float(x),
                y=float(y),
                color_value=COLORS[color],
                shape_descriptor=SHAPES[shape],
                color_instance=color_ids.setdefault(color, len(color_ids) + 10),
                shape_instance=shape_ids.setdefault(shape, len(shape_ids) + 20),
                area=100.0,
            )
        )
        colors[oid] = color
        shapes[oid] = shape
    return Truth(PerceivedScene(width, height, tuple(objs)), colors, shapes)


#: The hypothesis profile of core's property tests, registered in tests/core/conftest.py:
#: derandomized when the CI environment variable is set.
CORE_PROFILE = "curiobot-core-ci" if os.environ.get("CI") else "curiobot-core-dev"
