"""Named colors: the sRGB value the renderer paints and the CIELAB value perception measures.

The default palette is SPEC's nine non-white colors (white is the background).
The extended palette adds open-vocabulary colors for tests of words the robot
does not know yet. Every color sits far from white (so the foreground mask
finds it) and far from every other color in CIELAB (so perception never merges
two of them); `tests/scenes/test_palette.py` checks both distances.

Lab here is real CIELAB (D65 white, L in 0..100, a and b signed), not OpenCV's
8-bit encoding, so that values in scene files mean something to a reader.
"""

from __future__ import annotations

import json
from functools import cache
from importlib.resources import files

import numpy as np

from curiobot.scenes.model import SceneError

PALETTES: tuple[str, ...] = ("default", "extended")


@cache
def _table() -> dict[str, dict[str, tuple[int, int, int]]]:
    # colors.json maps palette -> name -> [r, g, b]; the extended palette lists only
    # what it adds to the default one.
    doc = json.loads(files("curiobot.scenes").joinpath("data/colors.json").read_text("utf-8"))
    default = {k: (int(v[0]), int(v[1]), int(v[2])) for k, v in doc["default"].items()}
    added = {k: (int(v[0]), int(v[1]), int(v[2])) for k, v in doc["extended"].items()}
    return {"default": default, "extended": {**default, **added}}


DEFAULT_COLORS: tuple[str, ...] = tuple(_table()["default"])
EXTENDED_COLORS: tuple[str, ...] = tuple(_table()["extended"])


def palette(name: str = "default") -> tuple[str, ...]:
    """The color names of a palette ("default" or "extended"), in a fixed order."""
    if name == "default":
        return DEFAULT_COLORS
    if name == "extended":
        return EXTENDED_COLORS
    raise SceneError(f"unknown palette {name!r} (expected one of: {', '.join(PALETTES)})")


def color_rgb(name: str) -> tuple[int, int, int]:
    """sRGB 0..255 of a named color."""
    try:
        return _table()["extended"][name]
    except KeyError:
        raise SceneError(f"unknown color {name!r}") from None


def color_bgr(name: str) -> tuple[int, int, int]:
    """The BGR triple OpenCV paints a named color with."""
    r, g, b = color_rgb(name)
    return (b, g, r)


def color_lab(name: str) -> tuple[float, float, float]:
    """CIELAB of a named color, computed exactly as perception measures pixels."""
    lab = bgr_to_lab(np.array([color_bgr(name)], dtype=np.float64))[0]
    return (float(lab[0]), float(lab[1]), float(lab[2]))


# sRGB (D65) to XYZ, and the D65 reference white, as the sRGB standard gives them.
_RGB_TO_XYZ = np.array(
    [
        [0.4124564, 0.3575761, 0.1804375],
        [0.2126729, 0.7151522, 0.0721750],
        [0.0193339, 0.1191920, 0.9503041],
    ]
)
_WHITE = np.array([0.95047, 1.0, 1.08883])


def bgr_to_lab(bgr: np.ndarray) -> np.ndarray:
    """(k, 3) BGR values in 0..255 to (k, 3) CIELAB in real units."""
    rgb = np.asarray(bgr, dtype=np.float64).reshape(-1, 3)[:, ::-1] / 255.0
    lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = lin @ _RGB_TO_XYZ.T / _WHITE
    eps = (6.0 / 29.0) ** 3
    f = np.where(xyz > eps, np.cbrt(xyz), xyz / (3 * (6.0 / 29.0) ** 2) + 4.0 / 29.0)
    lab = np.empty_like(f)
    lab[:, 0] = 116.0 * f[:, 1] - 16.0
    lab[:, 1] = 500.0 * (f[:, 0] - f[:, 1])
    lab[:, 2] = 200.0 * (f[:, 1] - f[:, 2])
    return lab


def delta_e(lab_a: tuple[float, ...] | np.ndarray, lab_b: tuple[float, ...] | np.ndarray) -> float:
    """CIE76 color difference: plain Euclidean distance in Lab."""
    return float(np.linalg.norm(np.asarray(lab_a, dtype=float) - np.asarray(lab_b, dtype=float)))
