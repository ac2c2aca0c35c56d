"""The three bundled scenes of 12, 20 and 30 objects (the counts of the paper's Fig. 3 and 6).

The scene files under scenes/data/ are written from the object lists below by
`write_bundled()`; a test checks that the files and the lists agree, so edit
the lists and rerun `write_bundled()` rather than editing the JSON by hand.

- scene12, like Fig. 3(a): an orange trapezoid alone in the bottom right cell;
  the red parallelogram is its only neighbor to the left ("left of" and nothing
  else); the red octagon is the only neighbor above the parallelogram. A pink
  star and a green arrow are there (two of the robot's four default objects);
  the blue heart and the yellow cross are not.
- scene20, like Fig. 3(b) (extended palette): a pink cross whose only neighbor
  to the left is a purple square, whose only neighbor above is a green heart;
  a yellow cross and a blue heart are there too.
- scene30: 30 objects, every shape twice, default palette.

Positions were searched for, then frozen here and checked by eye in renders:
every centroid is at least 12 px from the 3 x 3 grid lines, and every scene
passes `generator.ambiguous_objects` (no relation near a decision boundary).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from curiobot.scenes.model import Scene, SceneError, SceneObject, load_scene, save_scene

BUNDLED: tuple[str, ...] = ("scene12", "scene20", "scene30")
#: The scene the chat opens without a scene option.
DEFAULT_SCENE = "scene12"
#: The palette each bundled scene draws from.
PALETTE_OF: dict[str, str] = {"scene12": "default", "scene20": "extended", "scene30": "default"}

_Row = tuple[str, str, float, float, float, float]  # color, shape, x, y, scale, rotation

#: Object lists: (color, shape, x, y, scale, rotation); ids are the list positions.
OBJECTS: dict[str, tuple[_Row, ...]] = {
    "scene12": (
        ("orange", "trapezoid", 574.0, 401.0, 28.0, 0.0),
        ("red", "parallelogram", 356.0, 391.0, 28.0, 0.0),
        ("red", "octagon", 347.0, 211.0, 28.0, 0.0),
        ("pink", "star", 114.0, 114.0, 30.0, 0.0),
        ("green", "arrow", 201.0, 85.0, 30.0, 20.0),
        ("blue", "circle", 518.0, 43.0, 26.0, 0.0),
        ("yellow", "hexagon", 60.0, 226.0, 28.0, 0.0),
        ("grey", "square", 441.0, 35.0, 26.0, 15.0),
        ("brown", "moon", 173.0, 425.0, 30.0, 30.0),
        ("black", "triangle", 89.0, 355.0, 28.0, 0.0),
        ("green", "oval", 49.0, 406.0, 30.0, 60.0),
        ("pink", "pentagon", 604.0, 305.0, 27.0, 0.0),
    ),
    "scene20": (
        ("pink", "cross", 338.0, 379.0, 28.0, 0.0),
        ("purple", "square", 193.0, 370.0, 25.0, 0.0),
        ("green", "heart", 195.0, 223.0, 28.0, 0.0),
        ("yellow", "cross", 449.0, 55.0, 27.0, 10.0),
        ("blue", "heart", 472.0, 140.0, 27.0, 340.0),
        ("orange", "star", 537.0, 373.0, 28.0, 0.0),
        ("red", "circle", 524.0, 301.0, 24.0, 0.0),
        ("cyan", "triangle", 589.0, 277.0, 27.0, 200.0),
        ("brown", "rectangle", 406.0, 445.0, 28.0, 30.0),
        ("grey", "octagon", 569.0, 439.0, 25.0, 0.0),
        ("teal", "oval", 552.0, 221.0, 28.0, 120.0),
        ("magenta", "pentagon", 536.0, 79.0, 26.0, 10.0),
        ("black", "arrow", 470.0, 377.0, 28.0, 160.0),
        ("olive", "moon", 469.0, 289.0, 27.0, 300.0),
        ("navy", "hexagon", 89.0, 52.0, 25.0, 0.0),
        ("yellow", "parallelogram", 405.0, 359.0, 28.0, 15.0),
        ("red", "trapezoid", 321.0, 443.0, 27.0, 350.0),
        ("lime", "square", 354.0, 53.0, 23.0, 40.0),
        ("maroon", "star", 270.0, 36.0, 26.0, 20.0),
        ("beige", "circle", 555.0, 136.0, 24.0, 0.0),
    ),
    "scene30": (
        ("blue", "arrow", 502.0, 193.0, 26.0, 133.0),
        ("orange", "circle", 601.0, 216.0, 25.0, 241.0),
        ("black", "cross", 412.0, 134.0, 26.0, 188.0),
        ("green", "heart", 314.0, 142.0, 25.0, 71.0),
        ("yellow", "hexagon", 115.0, 234.0, 24.0, 45.0),
        ("grey", "moon", 552.0, 121.0, 24.0, 193.0),
        ("red", "octagon", 250.0, 74.0, 28.0, 142.0),
        ("brown", "oval", 549.0, 368.0, 18.0, 190.0),
        ("pink", "parallelogram", 384.0, 351.0, 21.0, 267.0),
        ("blue", "pentagon", 247.0, 349.0, 23.0, 137.0),
        ("orange", "rectangle", 593.0, 336.0, 29.0, 141.0),
        ("black", "square", 60.0, 402.0, 22.0, 125.0),
        ("green", "star", 323.0, 262.0, 24.0, 34.0),
        ("yellow", "trapezoid", 114.0, 86.0, 25.0, 332.0),
        ("grey", "triangle", 121.0, 393.0, 25.0, 268.0),
        ("yellow", "arrow", 178.0, 254.0, 30.0, 303.0),
        ("grey", "circle", 174.0, 51.0, 27.0, 293.0),
        ("red", "cross", 446.0, 285.0, 28.0, 91.0),
        ("brown", "heart", 309.0, 413.0, 24.0, 123.0),
        ("pink", "hexagon", 377.0, 200.0, 21.0, 206.0),
        ("blue", "moon", 529.0, 430.0, 22.0, 223.0),
        ("orange", "octagon", 226.0, 444.0, 25.0, 38.0),
        ("black", "oval", 95.0, 145.0, 24.0, 140.0),
        ("green", "parallelogram", 236.0, 180.0, 27.0, 32.0),
        ("yellow", "pentagon", 75.0, 348.0, 20.0, 185.0),
        ("grey", "rectangle", 399.0, 443.0, 23.0, 240.0),
        ("red", "square", 601.0, 415.0, 22.0, 71.0),
        ("brown", "star", 317.0, 54.0, 30.0, 88.0),
        ("pink", "trapezoid", 403.0, 31.0, 20.0, 101.0),
        ("blue", "triangle", 132.0, 305.0, 22.0, 81.0),
    ),
}


def build_bundled(name: str) -> Scene:
    """The bundled scene built from its object list (what its file must hold)."""
    rows = OBJECTS.get(name)
    if rows is None:
        raise SceneError(f"unknown bundled scene {name!r} (expected one of: {', '.join(BUNDLED)})")
    objects = tuple(
        SceneObject(id=i, x=x, y=y, color=color, shape=shape, scale=scale, rotation=rotation)
        for i, (color, shape, x, y, scale, rotation) in enumerate(rows)
    )
    return Scene(640, 480, objects)


def bundled_path(name: str) -> Path:
    """Where a bundled scene's file is installed."""
    if name not in BUNDLED:
        raise SceneError(f"unknown bundled scene {name!r} (expected one of: {', '.join(BUNDLED)})")
    return Path(str(files("curiobot.scenes").joinpath(f"data/{name}.json")))


def load_bundled(name: str) -> Scene:
    """Read a bundled scene from its installed file."""
    scene = load_scene(bundled_path(name))
    if not isinstance(scene, Scene):
        raise SceneError(f"bundled scene {name} is not a truth scene")
    return scene


def write_bundled(directory: str | Path) -> list[Path]:
    """Write every bundled scene's file into `directory` (scenes/data/ to regenerate them)."""
    out = []
    for name in BUNDLED:
        path = Path(directory) / f"{name}.json"
        save_scene(build_bundled(name), path)
        out.append(path)
    return out
