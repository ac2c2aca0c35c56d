"""Scene data: truth and perceived scenes, and their versioned JSON files.

Both kinds share a top level (`version`, `width`, `height`, `objects`); a truth
object carries its labels, a perceived object carries measured values and the
integer feature instances that perception grouped it into, and no label.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from curiobot.scenes.files import FileRefused, read_bounded
from curiobot.scenes.jsonfile import JsonError, decode_json, shown

SCENE_FILE_VERSION = 1

#: The largest truth-scene canvas: it is rendered and perceived at full size
#: (the 1,000-object generator canvas is about 3700 x 2770).
MAX_CANVAS_PIXELS = 4096 * 3072
#: The largest side of any scene, truth or perceived.
MAX_CANVAS_SIDE = 16384
#: The largest picture perception decodes (a decompression-bomb guard); it is
#: also the largest perceived scene's canvas.
MAX_IMAGE_PIXELS = 64_000_000
#: Scene files larger than this are refused unread (1,000 objects take about 0.5 MB).
MAX_SCENE_BYTES = 32 * 1024 * 1024


class SceneError(ValueError):
    """A scene that cannot be built, read or perceived; the message is one line."""


@dataclass(frozen=True, slots=True)
class SceneObject:
    """One ground-truth object: where it is, what it is, and how it was drawn."""

    id: int
    x: float
    y: float
    color: str
    shape: str
    scale: float
    rotation: float


@dataclass(frozen=True, slots=True)
class Scene:
    """A ground-truth scene; `seed` records how it was drawn, when it was."""

    width: int
    height: int
    objects: tuple[SceneObject, ...]
    seed: int | None = None

    def __post_init__(self) -> None:
        _check_top(self.width, self.height, [o.id for o in self.objects])
        if self.width * self.height > MAX_CANVAS_PIXELS:
            raise SceneError(
                f"the canvas {self.width}x{self.height} is too large "
                f"(at most {MAX_CANVAS_PIXELS:,} pixels)"
            )

    def object(self, object_id: int) -> SceneObject:
        for obj in self.objects:
            if obj.id == object_id:
                return obj
        raise KeyError(object_id)

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "version": SCENE_FILE_VERSION,
            "kind": "truth",
            "width": self.width,
            "height": self.height,
        }
        if self.seed is not None:
            doc["seed"] = self.seed
        doc["objects"] = [
            {
                "id": o.id,
                "x": round(o.x, 3),
                "y": round(o.y, 3),
                "color": o.color,
                "shape": o.shape,
                "scale": round(o.scale, 3),
                "rotation": round(o.rotation, 3),
            }
            for o in self.objects
        ]
        return doc


@dataclass(frozen=True, slots=True)
class PerceivedObject:
    """One object as the robot measured it.

    `color_value` is the object's color in CIELAB (L in 0..100, a and b in
    -128..127); `shape_descriptor` is the vector perception classifies shapes by.
    Objects with equal `color_instance` share a color feature instance; likewise
    for `shape_instance`. `uncertain` marks a blob that may be several touching
    shapes of one color, kept as one object because no neck was clear enough.
    """

    id: int
    x: float
    y: float
    color_value: tuple[float, float, float]
    shape_descriptor: tuple[float, ...]
    color_instance: int
    shape_instance: int
    area: float = 0.0
    uncertain: bool = False


@dataclass(frozen=True, slots=True)
class PerceivedScene:
    """What perception made of an image: positions, measured values, instances.

    `notes` says what a reader of the scene should know about how it was
    perceived (a picture processed at reduced resolution, a blob kept as one
    object although it may be several shapes).
    """

    width: int
    height: int
    objects: tuple[PerceivedObject, ...]
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        _check_top(self.width, self.height, [o.id for o in self.objects])
        if self.width * self.height > MAX_IMAGE_PIXELS:
            raise SceneError(
                f"the canvas {self.width}x{self.height} is too large "
                f"(at most {MAX_IMAGE_PIXELS:,} pixels)"
            )

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "version": SCENE_FILE_VERSION,
            "kind": "perceived",
            "width": self.width,
            "height": self.height,
        }
        if self.notes:
            doc["notes"] = list(self.notes)
        doc["objects"] = [_perceived_object_json(o) for o in self.objects]
        return doc


def _perceived_object_json(o: PerceivedObject) -> dict[str, Any]:
    item: dict[str, Any] = {
        "id": o.id,
        "x": round(o.x, 3),
        "y": round(o.y, 3),
        "color_value": [round(v, 3) for v in o.color_value],
        "shape_descriptor": [round(v, 5) for v in o.shape_descriptor],
        "color_instance": o.color_instance,
        "shape_instance": o.shape_instance,
        "area": round(o.area, 1),
    }
    if o.uncertain:
        item["uncertain"] = True
    return item


def _check_top(width: int, height: int, ids: Sequence[int]) -> None:
    if width <= 0 or height <= 0:
        raise SceneError(f"scene size must be positive, got {width}x{height}")
    if max(width, height) > MAX_CANVAS_SIDE:
        raise SceneError(
            f"the canvas {width}x{height} is too large (at most {MAX_CANVAS_SIDE} pixels a side)"
        )
    if len(set(ids)) != len(ids):
        raise SceneError("scene object ids must be unique")


def save_scene(scene: Scene | PerceivedScene, path: str | Path) -> None:
    """Write a scene file; the output is byte-identical for equal scenes."""
    text = json.dumps(scene.to_json(), indent=2) + "\n"
    Path(path).write_text(text, encoding="utf-8")


def read_regular_file(path: str | Path, limit: int, what: str) -> bytes:
    """The bytes of a regular file of at most `limit` bytes, or a one-line SceneError.

    A FIFO, a device such as /dev/zero or a directory is refused at once
    rather than hanging or filling memory (see scenes.files).
    """
    p = Path(path)
    try:
        return read_bounded(p, limit)
    except FileNotFoundError:
        raise SceneError(f"{what} not found: {p}") from None
    except FileRefused as exc:
        if exc.kind == "too large":
            raise SceneError(
                f"{what} {p} is too large ({exc.size:,} bytes; the limit is {limit:,})"
            ) from None
        raise SceneError(f"{what} {p} is {exc.what_it_is}, not a regular file") from None
    except OSError as exc:
        raise SceneError(f"cannot read {what} {p}: {exc.strerror or exc}") from None


def load_scene(path: str | Path) -> Scene | PerceivedScene:
    """Read and validate a truth or perceived scene file."""
    p = Path(path)
    data = read_regular_file(p, MAX_SCENE_BYTES, "scene file")
    try:
        doc = decode_json(data, what="a scene file")
    except JsonError as exc:
        raise SceneError(f"cannot read scene file {p}: {exc}") from None
    try:
        return scene_from_json(doc)
    except SceneError as exc:
        raise SceneError(f"{p}: {exc}") from None


def scene_from_json(doc: Any) -> Scene | PerceivedScene:
    """Validate a parsed scene document; which kind it is follows from its objects."""
    if not isinstance(doc, Mapping):
        raise SceneError("a scene file must hold a JSON object")
    version = _field(doc, "version", int, "scene")
    if version != SCENE_FILE_VERSION:
        raise SceneError(
            f"unsupported scene file version {version} (expected {SCENE_FILE_VERSION})"
        )
    width = _field(doc, "width", int, "scene")
    height = _field(doc, "height", int, "scene")
    objects = _field(doc, "objects", list, "scene")
    kind = doc.get("kind")
    if kind is None:
        perceived = (
            bool(objects) and isinstance(objects[0], Mapping) and "color_instance" in objects[0]
        )
        kind = "perceived" if perceived else "truth"
    if kind == "truth":
        return _truth_from_json(width, height, objects, doc.get("seed"))
    if kind == "perceived":
        notes = doc.get("notes", [])
        if not isinstance(notes, list) or not all(isinstance(n, str) for n in notes):
            raise SceneError("scene field 'notes' must be a list of strings")
        return _perceived_from_json(width, height, objects, tuple(notes))
    raise SceneError(f"unknown scene kind {kind!r} (expected 'truth' or 'perceived')")


def _truth_from_json(width: int, height: int, objects: list[Any], seed: Any) -> Scene:
    from curiobot.scenes.shapes import SHAPES  # deferred: shapes pulls in geometry

    parsed = []
    for where, o in _object_docs(objects):
        shape = _field(o, "shape", str, where)
        if shape not in SHAPES:
            raise SceneError(f"{where} has unknown shape {shape!r}")
        color = _field(o, "color", str, where)
        if color == "white":
            raise SceneError(f"{where} is white, the background color")
        scale = _number(o, "scale", where)
        if scale <= 0:
            raise SceneError(f"{where} has a non-positive scale {scale}")
        parsed.append(
            SceneObject(
                **_place(o, where),
                color=color,
                shape=shape,
                scale=scale,
                rotation=_number(o, "rotation", where),
            )
        )
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool) or seed < 0):
        # The seed seeds the simulated human's random numbers, which take none below 0.
        raise SceneError(f"scene seed must be a whole number from 0 up, got {shown(seed)}")
    scene = Scene(width, height, tuple(parsed), seed)
    from curiobot.scenes.generator import check_layout  # deferred, as above

    check_layout(scene)
    return scene


def _perceived_from_json(
    width: int, height: int, objects: list[Any], notes: tuple[str, ...] = ()
) -> PerceivedScene:
    parsed = []
    for where, o in _object_docs(objects):
        cv = _field(o, "color_value", list, where)
        sd = _field(o, "shape_descriptor", list, where)
        if len(cv) != 3 or not all(_is_number(v) for v in cv):
            raise SceneError(f"{where} needs a color_value of 3 numbers")
        if not sd or not all(_is_number(v) for v in sd):
            raise SceneError(f"{where} needs a non-empty shape_descriptor of numbers")
        parsed.append(
            PerceivedObject(
                **_place(o, where),
                color_value=(float(cv[0]), float(cv[1]), float(cv[2])),
                shape_descriptor=tuple(float(v) for v in sd),
                color_instance=_field(o, "color_instance", int, where),
                shape_instance=_field(o, "shape_instance", int, where),
                area=float(o.get("area", 0.0)) if _is_number(o.get("area", 0.0)) else 0.0,
                uncertain=o.get("uncertain") is True,
            )
        )
    return PerceivedScene(width, height, tuple(parsed), notes)


def _object_docs(objects: list[Any]) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """("object i", its document) for every object of a scene file, each a JSON object."""
    for i, o in enumerate(objects):
        where = f"object {i}"
        if not isinstance(o, Mapping):
            raise SceneError(f"{where} is not a JSON object")
        yield where, o


def _place(o: Mapping[str, Any], where: str) -> dict[str, Any]:
    """An object's id and centroid, the fields both kinds of scene object share."""
    return {
        "id": _field(o, "id", int, where),
        "x": _number(o, "x", where),
        "y": _number(o, "y", where),
    }


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _field(doc: Mapping[str, Any], key: str, kind: type, where: str) -> Any:
    if key not in doc:
        raise SceneError(f"{where} is missing the field {key!r}")
    value = doc[key]
    if kind is int and (not isinstance(value, int) or isinstance(value, bool)):
        raise SceneError(f"{where} field {key!r} must be an integer")
    if kind is not int and not isinstance(value, kind):
        raise SceneError(f"{where} field {key!r} must be a {kind.__name__}")
    return value


def _number(doc: Mapping[str, Any], key: str, where: str) -> float:
    if key not in doc:
        raise SceneError(f"{where} is missing the field {key!r}")
    value = doc[key]
    if not _is_number(value):
        raise SceneError(f"{where} field {key!r} must be a finite number")
    return float(value)
