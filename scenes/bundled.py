"""The three bundled scenes of 12, 20 and 30 objects (the counts of the paper's Fig. 3 and 6).

The scene files under scenes/data/ are the scenes: truth scene files like any
other (`scenes.model`), read with `load_bundled`.

- scene12, like Fig. 3(a): an orange trapezoid alone in the bottom right cell;
  the red parallelogram is its only neighbor to the left ("left of" and nothing
  else); the red octagon is the only neighbor above the parallelogram. A pink
  star and a green arrow are there (two of the robot's four default objects);
  the blue heart and the yellow cross are not.
- scene20, like Fig. 3(b) (extended palette): a pink cross whose only neighbor
  to the left is a purple square, whose only neighbor above is a green heart;
  a yellow cross and a blue heart are there too.
- scene30: 30 objects, every shape twice, default palette.

Positions were searched for, then frozen in the files and checked by eye in
renders: every centroid is at least 12 px from the 3 x 3 grid lines, and
every scene passes `generator.ambiguous_objects` (no relation near a decision
boundary); tests/scenes/test_scene_bundled.py checks both.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from curiobot.scenes.model import Scene, SceneError, load_scene

BUNDLED: tuple[str, ...] = ("scene12", "scene20", "scene30")
#: The scene the chat opens without a scene option.
DEFAULT_SCENE = "scene12"
#: What the robot knows in the paper's worked examples on these scenes (Sec. 4.2),
#: and so when told nothing else (the chat's --knows, transcripts, batch --bundled).
PAPER_KNOWS = "pink star, green arrow, blue heart, yellow cross"
#: The palette each bundled scene draws from.
PALETTE_OF: dict[str, str] = {"scene12": "default", "scene20": "extended", "scene30": "default"}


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
