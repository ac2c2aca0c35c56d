"""OpenCV rendering of truth scenes, plus the overlays the chat draws on them.

Pixel (col, row) has its center at the point (col, row): the same convention
as image moments, so a shape's area centroid and its measured centroid agree.

Anti-aliasing is done by supersampling rather than with OpenCV's LINE_AA:
LINE_AA's edge coverage is biased (areas come out 5-13% too large, unevenly
in x and y), which moved measured centroids by up to half a pixel. Each shape
is filled at SUPERSAMPLE times the resolution in its own bounding box and
box-filtered down to a coverage mask, which is then blended over the white
canvas. That keeps memory small even for a 1,000-object canvas.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from curiobot.scenes.model import Scene, SceneError
from curiobot.scenes.palette import color_bgr
from curiobot.scenes.shapes import outline

#: Vertices are passed to OpenCV in fixed point with this many fractional bits.
_SHIFT = 4
#: Linear supersampling factor of the coverage masks (8 keeps centroids within 0.1 px).
SUPERSAMPLE = 8
_WHITE = (255, 255, 255)


def _fixed(points: np.ndarray) -> np.ndarray:
    return np.round(points * (1 << _SHIFT)).astype(np.int32).reshape(-1, 1, 2)


def coverage(points: np.ndarray) -> tuple[int, int, np.ndarray]:
    """Fraction of each pixel a polygon covers, over its bounding box.

    Returns (x0, y0, mask): mask[r, c] is the coverage of pixel (x0 + c, y0 + r)
    in 0..1, as float32.
    """
    x0 = int(np.floor(points[:, 0].min())) - 1
    y0 = int(np.floor(points[:, 1].min())) - 1
    x1 = int(np.ceil(points[:, 0].max())) + 2
    y1 = int(np.ceil(points[:, 1].max())) + 2
    w, h = x1 - x0, y1 - y0
    big = np.zeros((h * SUPERSAMPLE, w * SUPERSAMPLE), dtype=np.uint8)
    # Sub-pixel k of pixel c has its center at c - 1/2 + (k + 1/2) / SUPERSAMPLE.
    p = (points - (x0, y0)) * SUPERSAMPLE + (SUPERSAMPLE - 1) / 2
    cv2.fillPoly(big, [_fixed(p)], 255, cv2.LINE_8, _SHIFT)
    mask = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0
    return x0, y0, mask


def paint(image: np.ndarray, points: np.ndarray, bgr: tuple[int, int, int]) -> None:
    """Blend one anti-aliased polygon into `image` in place."""
    x0, y0, mask = coverage(points)
    h, w = image.shape[:2]
    # Clip the box to the image (a shape may touch the border of a user's canvas).
    cx0, cy0 = max(x0, 0), max(y0, 0)
    cx1, cy1 = min(x0 + mask.shape[1], w), min(y0 + mask.shape[0], h)
    if cx0 >= cx1 or cy0 >= cy1:
        return
    a = mask[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0, None]
    roi = image[cy0:cy1, cx0:cx1].astype(np.float32)
    roi += (np.array(bgr, dtype=np.float32) - roi) * a
    image[cy0:cy1, cx0:cx1] = np.rint(roi).astype(np.uint8)


def render(scene: Scene, *, width: int | None = None, height: int | None = None) -> np.ndarray:
    """Draw a truth scene: a BGR uint8 image, white background, anti-aliased shapes.

    A different output size scales the whole scene uniformly (centered if the
    aspect ratio differs); by default the image is the scene's own size.
    """
    w = width or scene.width
    h = height or scene.height
    if w <= 0 or h <= 0:
        raise SceneError(f"image size must be positive, got {w}x{h}")
    k = min(w / scene.width, h / scene.height)
    ox = (w - k * scene.width) / 2
    oy = (h - k * scene.height) / 2
    image = np.full((h, w, 3), 255, dtype=np.uint8)
    for obj in scene.objects:
        pts = outline(obj.shape, obj.scale * k, obj.rotation, ox + k * obj.x, oy + k * obj.y)
        paint(image, pts, color_bgr(obj.color))
    return image


def write_png(image: np.ndarray, path: str | Path) -> None:
    """Write an image as PNG; equal images give equal bytes (fixed encoder settings)."""
    ok, buf = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, 6])
    if not ok:
        raise SceneError(f"cannot encode a PNG for {path}")
    try:
        Path(path).write_bytes(buf.tobytes())
    except OSError as exc:
        raise SceneError(f"cannot write {path}: {exc.strerror or exc}") from None


#: Light text with a dark outline: readable on white and on every shape color.
_TEXT_FILL = (255, 255, 255)
_TEXT_EDGE = (20, 20, 20)
#: The pointing marker: a thick ring in two tones (black and white), so that it
#: stands out on white, on any shape color, and in a grey-scale copy too.
_MARK_DARK = (20, 20, 20)
_MARK_LIGHT = (255, 255, 255)
_MARK_ACCENT = (255, 0, 255)  # magenta: no palette color, seen at a glance in color
#: The 3 x 3 grid of the region questions: a faint grey that no shape is drawn in.
_GRID = (200, 200, 200)


def annotate(image: np.ndarray, items: Sequence[tuple[float, float, str]]) -> np.ndarray:
    """A copy of `image` with each text drawn centered at its point.

    Light text with a dark outline, so that it stays readable on any shape
    color: on black, blue or red shapes as on the white background.
    """
    out = image.copy()
    font = cv2.FONT_HERSHEY_SIMPLEX
    size = max(0.4, min(0.6, out.shape[1] / 1200))
    # The text as a coverage mask, its outline the mask grown by two pixels: a thick
    # dark putText under a light one would be eaten by the light one's anti-aliasing.
    fill = np.zeros(out.shape[:2], dtype=np.uint8)
    for x, y, text in items:
        (tw, th), _ = cv2.getTextSize(text, font, size, 1)
        org = (round(x - tw / 2), round(y + th / 2))
        cv2.putText(fill, text, org, font, size, 255, 1, cv2.LINE_AA)
    edge = cv2.dilate((fill > 0).astype(np.uint8), np.ones((3, 3), np.uint8), iterations=2)
    out[edge.astype(bool)] = _TEXT_EDGE
    alpha = (fill.astype(np.float32) / 255.0)[:, :, None]
    blended = out.astype(np.float32) * (1 - alpha) + np.array(_TEXT_FILL, np.float32) * alpha
    return np.rint(blended).astype(np.uint8)


def grid(image: np.ndarray) -> np.ndarray:
    """A copy of `image` with the 3 x 3 grid of the region questions drawn faintly.

    Dashed light grey lines: they show where "the top left corner of the scene"
    ends without hiding any shape.
    """
    out = image.copy()
    h, w = out.shape[:2]
    dash, gap = max(4, w // 80), max(3, w // 120)
    for k in (1, 2):
        x = round(k * w / 3)
        for y0 in range(0, h, dash + gap):
            cv2.line(out, (x, y0), (x, min(h - 1, y0 + dash)), _GRID, 1)
        y = round(k * h / 3)
        for x0 in range(0, w, dash + gap):
            cv2.line(out, (x0, y), (min(w - 1, x0 + dash), y), _GRID, 1)
    return out


def mark(
    image: np.ndarray, x: float, y: float, radius: float, *, thickness: int | None = None
) -> np.ndarray:
    """A copy of `image` with a marker around (x, y): the object the robot points at.

    A ring in dark, light and magenta bands, and an arrow from outside the ring,
    so that it stands out on any background, in color and without. `thickness`
    (pixels of the magenta band) lets a small copy, such as a terminal's
    drawing, keep the marker visible after scaling down.
    """
    out = image.copy()
    h, w = out.shape[:2]
    scale = 1 << _SHIFT
    thick = thickness if thickness is not None else max(2, round(min(w, h) / 160))
    center = (round(x * scale), round(y * scale))
    r = round(radius * scale)
    cv2.circle(out, center, r, _MARK_LIGHT, 3 * thick + 2, cv2.LINE_AA, _SHIFT)
    cv2.circle(out, center, r, _MARK_DARK, 2 * thick, cv2.LINE_AA, _SHIFT)
    cv2.circle(out, center, r, _MARK_ACCENT, thick, cv2.LINE_AA, _SHIFT)
    # The arrow comes in from the side with more room, pointing at the ring.
    dx = -1.0 if x > w / 2 else 1.0
    dy = -1.0 if y > h / 2 else 1.0
    norm = 2**-0.5
    tip = (x + dx * norm * (radius + 2 * thick), y + dy * norm * (radius + 2 * thick))
    length = max(24.0, radius * 1.2)
    tail = (tip[0] + dx * norm * length, tip[1] + dy * norm * length)

    def px(p: tuple[float, float]) -> tuple[int, int]:
        return round(p[0] * scale), round(p[1] * scale)

    for color, t in ((_MARK_LIGHT, 3 * thick + 2), (_MARK_DARK, 2 * thick), (_MARK_ACCENT, thick)):
        cv2.arrowedLine(out, px(tail), px(tip), color, t, cv2.LINE_AA, _SHIFT, 0.35)
    return out
