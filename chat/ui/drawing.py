"""The scene drawn in a terminal: truecolor half-block characters, sized at render time."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from rich.console import Console, ConsoleOptions, RenderResult

#: The upper half block: its foreground paints the upper pixel, its background the lower.
HALF_BLOCK = "▀"
#: A drawing takes at most this share of the terminal's rows, so that the
#: question and a few turns of the conversation stay on screen below it.
HEIGHT_SHARE = 0.5
#: The fewest rows a drawing is given, however small the terminal.
MIN_ROWS = 6


def drawing_rows(terminal_rows: int) -> int:
    """The rows a scene drawing may take in a terminal of this many rows."""
    return max(MIN_ROWS, int(terminal_rows * HEIGHT_SHARE))


def fit_cells(width: int, height: int, max_cols: int, max_rows: int) -> tuple[int, int]:
    """The (columns, pixel rows) of a drawing of a width x height image.

    Each character cell shows one pixel across and two down, and a cell is
    about twice as tall as it is wide, so pixels come out square. The image
    fills the width unless that would need more than max_rows cell rows.
    """
    cols = max(1, max_cols)
    px_rows = max(2, round(cols * height / width))
    if math.ceil(px_rows / 2) > max_rows:
        px_rows = 2 * max(1, max_rows)
        cols = max(1, min(cols, round(px_rows * width / height)))
    px_rows += px_rows % 2  # whole cells
    return cols, px_rows


def half_block_rows(image_bgr: np.ndarray, cols: int, px_rows: int) -> np.ndarray:
    """The image scaled to cols x px_rows as RGB, ready to be paired into half blocks.

    INTER_AREA averages the pixels a cell covers, which anti-aliases shape
    edges at any scale.
    """
    import cv2

    small = cv2.resize(image_bgr, (cols, px_rows), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(small[:, :, ::-1])


#: The grid's tint: a light grey, faint beside the shapes' colors but visible on white.
GRID_RGB = np.array([212, 212, 212], dtype=np.uint8)


def grid_cells(rgb: np.ndarray) -> np.ndarray:
    """A copy of a drawing's pixels with the 3 x 3 region grid dotted in, one pixel wide.

    Drawn at the drawing's own resolution: a grid drawn on the full picture
    would blur away when scaled down to cells. Only white pixels are tinted,
    so the grid never hides a shape.
    """
    out = rgb.copy()
    h, w = out.shape[:2]
    white = (out >= 235).all(axis=2)
    for k in (1, 2):
        c = min(w - 1, round(k * w / 3))
        rows = np.arange(0, h, 2)
        out[rows[white[rows, c]], c] = GRID_RGB
        r = min(h - 1, round(k * h / 3))
        cols = np.arange(0, w, 2)
        out[r, cols[white[r, cols]]] = GRID_RGB
    return out


class SceneDrawing:
    """A rich renderable: the scene as half-block characters, sized at render time."""

    def __init__(
        self,
        image_bgr: np.ndarray,
        *,
        max_rows: int | None = None,
        marker: tuple[float, float, float] | None = None,
        grid: bool = False,
    ) -> None:
        self.image = image_bgr
        #: Draw the 3 x 3 grid of the region questions, dotted, a cell wide.
        self.grid = grid
        self.max_rows = max_rows
        #: (x, y, radius) of the pointing marker, drawn as thick as a cell or more.
        self.marker = marker

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        from rich.color import Color
        from rich.segment import Segment
        from rich.style import Style

        h, w = self.image.shape[:2]
        rows = self.max_rows or drawing_rows(console.height)
        cols, px_rows = fit_cells(w, h, options.max_width, rows)
        image = self.image
        if self.marker is not None:
            from curiobot.scenes.render import mark

            x, y, r = self.marker
            # Bands about a cell wide (thinner ones blur into the shapes' colors),
            # on a ring pushed out by as much, so that it does not cover the object.
            thick = max(2, round(0.9 * w / cols))
            image = mark(image, x, y, r + 2 * thick, thickness=thick)
        rgb = half_block_rows(image, cols, px_rows)
        if self.grid:
            rgb = grid_cells(rgb)
        styles: dict[bytes, Style] = {}  # most cells are white on white: build each style once
        left = max(0, (options.max_width - cols) // 2)  # centered in the full width
        for r in range(0, px_rows, 2):
            top, bottom = rgb[r], rgb[r + 1]
            if left:
                yield Segment(" " * left)
            for c in range(cols):
                key = top[c].tobytes() + bottom[c].tobytes()
                style = styles.get(key)
                if style is None:
                    style = Style(
                        color=Color.from_rgb(*(int(v) for v in top[c])),
                        bgcolor=Color.from_rgb(*(int(v) for v in bottom[c])),
                    )
                    styles[key] = style
                yield Segment(HALF_BLOCK, style)
            yield Segment.line()
