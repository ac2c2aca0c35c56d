"""Palette: names, sRGB/Lab values and the distances perception relies on."""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest

from curiobot.scenes.model import SceneError
from curiobot.scenes.palette import (
    DEFAULT_COLORS,
    EXTENDED_COLORS,
    bgr_to_lab,
    color_bgr,
    color_lab,
    delta_e,
    palette,
)
from curiobot.scenes.perception import COLOR_TOLERANCE


def test_default_palette_is_specs_nine_non_white_colors() -> None:
    assert set(DEFAULT_COLORS) == {
        "blue", "brown", "grey", "green", "orange", "pink", "red", "yellow", "black",
    }  # fmt: skip
    assert "white" not in EXTENDED_COLORS
    assert EXTENDED_COLORS[: len(DEFAULT_COLORS)] == DEFAULT_COLORS
    assert {"purple", "cyan", "magenta", "teal"} <= set(EXTENDED_COLORS)
    assert palette("default") == DEFAULT_COLORS and palette("extended") == EXTENDED_COLORS


def test_unknown_palette_and_color_are_scene_errors() -> None:
    with pytest.raises(SceneError, match="unknown palette"):
        palette("neon")
    with pytest.raises(SceneError, match="unknown color"):
        color_bgr("chartreuse")


def test_lab_is_real_cielab() -> None:
    white = bgr_to_lab(np.array([[255, 255, 255]]))[0]
    assert white == pytest.approx([100.0, 0.0, 0.0], abs=1e-3)
    assert color_lab("black") == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    # Agrees with OpenCV's float conversion (which uses real Lab units for float input).
    for name in EXTENDED_COLORS:
        bgr = np.array([[color_bgr(name)]], dtype=np.float32) / 255.0
        ref = cv2.cvtColor(bgr, cv2.COLOR_BGR2Lab)[0, 0]
        assert color_lab(name) == pytest.approx(tuple(ref), abs=0.6), name


def test_colors_stay_far_apart_and_far_from_white() -> None:
    white = (100.0, 0.0, 0.0)
    for name in EXTENDED_COLORS:
        assert delta_e(color_lab(name), white) > 30, name
        # Some channel is far below 255, so the foreground mask finds the color.
        assert min(color_bgr(name)) <= 150, name
    for a, b in itertools.combinations(EXTENDED_COLORS, 2):
        assert delta_e(color_lab(a), color_lab(b)) > 2.5 * COLOR_TOLERANCE, (a, b)
