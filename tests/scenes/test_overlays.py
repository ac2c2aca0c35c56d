"""The chat's overlays on scene pictures: labels readable on any color, the grid, the marker."""

from __future__ import annotations

import numpy as np

from curiobot.scenes.render import annotate, grid, mark


def _canvas() -> np.ndarray:
    image = np.full((300, 300, 3), 255, dtype=np.uint8)
    image[100:200, 0:100] = (0, 0, 0)  # black
    image[100:200, 100:200] = (220, 90, 30)  # blue (BGR)
    image[100:200, 200:300] = (40, 30, 215)  # red (BGR)
    return image


def test_labels_are_light_with_a_dark_outline_on_any_color() -> None:
    image = _canvas()
    out = annotate(image, [(50, 150, "black"), (150, 150, "blue"), (250, 150, "red")])
    for x0 in (0, 100, 200):
        patch = out[120:180, x0 + 5 : x0 + 95].astype(int)
        light = (patch.min(axis=2) > 220).sum()
        dark = (patch.max(axis=2) < 60).sum()
        assert light > 20, f"no light text on the shape at x={x0}"
        assert dark > 20, f"no dark outline on the shape at x={x0}"


def test_the_grid_is_faint_and_never_covers_a_shape() -> None:
    image = _canvas()
    out = grid(image)
    changed = (out != image).any(axis=2)
    ys, xs = np.nonzero(changed)
    assert changed.any()
    # Only on the two vertical and two horizontal lines of the 3 x 3 grid.
    assert set(xs[~np.isin(ys, (100, 200))]) <= {100, 200}
    assert set(ys[~np.isin(xs, (100, 200))]) <= {100, 200}
    # Light grey, on the white background only (the black, blue and red stay).
    assert (out[changed] >= 150).all()
    assert (out[100:200][changed[100:200]] >= 150).all()
    assert (out[101:200, 0:100] == (0, 0, 0)).all()


def test_the_marker_has_dark_light_and_magenta_bands() -> None:
    image = np.full((200, 200, 3), 255, dtype=np.uint8)
    out = mark(image, 100, 100, 30)
    pixels = out.reshape(-1, 3).astype(int)
    magenta = ((pixels[:, 0] > 200) & (pixels[:, 1] < 60) & (pixels[:, 2] > 200)).sum()
    dark = (pixels.max(axis=1) < 60).sum()
    assert magenta > 50 and dark > 50  # seen in color and in grey alike
    assert (out[100, 100] == 255).all()  # the object inside stays visible
