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


class SceneDrawing:
    """A rich renderable: the scene as half-block characters, sized at render time."""

    def __init__(self, image_bgr: np.ndarray, *, max_rows: int | None = None) -> None:
        self.image = image_bgr
        self.max_rows = max_rows

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        from rich.color import Color
        from rich.segment import Segment
        from rich.style import Style

        h, w = self.image.shape[:2]
        rows = self.max_rows or drawing_rows(console.height)
        cols, px_rows = fit_cells(w, h, options.max_width, rows)
        rgb = half_block_rows(self.image, cols, px_rows)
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
