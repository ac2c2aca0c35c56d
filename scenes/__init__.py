"""Scenes: the world the robot looks at.

A truth scene (`Scene`) is what the generator draws and what the simulated
human knows; a perceived scene (`PerceivedScene`) is what the robot measures
from pixels. The engine only ever sees the second kind.
"""

from curiobot.scenes.model import (
    PerceivedObject,
    PerceivedScene,
    Scene,
    SceneError,
    SceneObject,
    load_scene,
    save_scene,
)

__all__ = [
    "PerceivedObject",
    "PerceivedScene",
    "Scene",
    "SceneError",
    "SceneObject",
    "load_scene",
    "save_scene",
]
