"""The scene at full resolution, in terminals that can show pictures.

textual-image asks the terminal, when it is first imported, which graphics
protocol it speaks (sixel, or kitty's terminal graphics protocol) and picks
its renderable for it; elsewhere it falls back to character cells. We use its
renderable only when it found a real graphics protocol, and keep our own
half-block drawing (chat.ui.drawing) everywhere else, with the same fitting
rule for both: the terminal's full width, at most half of its height.

The query is made only for an interactive chat (stdin and stdout both a
terminal) and only once; CURIOBOT_GRAPHICS=off skips it, for terminals that
answer it wrongly.
"""

from __future__ import annotations

import math
import os
from functools import cache
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np
    from rich.console import Console, ConsoleOptions, RenderResult

#: Environment variable that turns the graphics protocols off ("off", "0", "no").
GRAPHICS_ENV = "CURIOBOT_GRAPHICS"


@cache
def image_renderable() -> Any | None:
    """textual-image's renderable class for this terminal's graphics protocol, or None.

    None when the terminal speaks none (the library would draw cells, and ours
    are sized and gridded for the chat), when it is turned off, or when the
    library cannot be imported.
    """
    if os.environ.get(GRAPHICS_ENV, "").strip().lower() in ("off", "0", "no", "false"):
        return None
    try:
        import textual_image.renderable as library  # queries the terminal on import
    except Exception:  # a broken install must not stop the chat: fall back to cells
        return None
    if library.Image in (library.SixelImage, library.TGPImage):
        return library.Image
    return None


def protocol_name() -> str | None:
    """ "sixel" or "tgp" when the scene is shown as a picture, else None."""
    renderable = image_renderable()
    if renderable is None:
        return None
    return "sixel" if "sixel" in renderable.__module__ else "tgp"


def cell_pixels() -> tuple[int, int]:
    """The width and height of one terminal cell in pixels, as the library measured them."""
    try:
        from textual_image._terminal import get_cell_size

        size = get_cell_size()
        return max(1, size.width), max(1, size.height)
    except Exception:  # the library's guess of a VT340 when the terminal will not say
        return 10, 20


def fit_picture(
    width: int, height: int, max_cols: int, max_rows: int, cell: tuple[int, int]
) -> tuple[int, int]:
    """(columns, rows) of cells for a width x height picture: the full width unless
    that would take more than max_rows rows, keeping the picture's proportions."""
    cw, ch = cell
    cols = max(1, max_cols)
    rows = max(1, math.ceil(cols * cw * height / width / ch))
    if rows > max_rows:
        rows = max(1, max_rows)
        cols = max(1, min(cols, math.floor(rows * ch * width / height / cw)))
    return cols, rows


class ScenePicture:
    """A rich renderable: the scene through the terminal's graphics protocol."""

    def __init__(self, image_bgr: np.ndarray, *, max_rows: int | None = None) -> None:
        self.image = image_bgr
        self.max_rows = max_rows

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        from PIL import Image as PILImage
        from rich.padding import Padding

        from curiobot.chat.ui.drawing import drawing_rows

        renderable = image_renderable()
        assert renderable is not None, "ScenePicture needs a graphics protocol"
        h, w = self.image.shape[:2]
        rows = self.max_rows or drawing_rows(console.height)
        cols, rows = fit_picture(w, h, options.max_width, rows, cell_pixels())
        picture = PILImage.fromarray(self.image[:, :, ::-1].copy())
        left = max(0, (options.max_width - cols) // 2)
        yield Padding(renderable(picture, width=cols, height=rows), (0, 0, 0, left))
