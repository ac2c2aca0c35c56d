"""Perception: from pixels to objects with centroids, color values, shape descriptors and instances.

Pipeline (no ground truth anywhere; docs/perception.md explains each rule and
its numbers):

1. Background (`scenes.background`): the paper's color and a smooth
   illumination field are estimated from the picture, with its noise level.
   Pictures that have no plain background, or are mostly noise, are refused.
2. Foreground: each pixel's contrast is its largest channel difference from
   the background there. Pixels above SEED_LEVELS (raised with the noise, on
   a lightly smoothed picture when it is noisy) seed 8-connected components.
3. Each component's interior colors are examined: shapes of different colors
   that touch are separated by a color watershed. Each color part gets its
   coverage (contrast relative to its own color's contrast), its pieces at
   half coverage (shapes of one color a pixel apart), and each piece is split
   where a distance-transform watershed finds a neck (same-color shapes that
   touch). A neck that is only nearly deep enough keeps one object, marked
   `uncertain`.
4. Color: the per-channel median of the part's interior, normalised to the
   paper's reference lighting, in CIELAB. Centroid and moments: coverage
   weighted. Shape: the descriptor of `scenes.descriptor`.
5. Instances: colors within COLOR_TOLERANCE share a color instance (within
   PRECISE_COLOR_TOLERANCE in a picture without noise or compression); shapes
   share a shape instance when `scenes.categories` puts them in the same
   category (a rectangle of any proportions is a rectangle), and shapes of no
   category when their legacy features agree within SHAPE_TOLERANCES.

Objects are numbered 0..m-1 in reading order of their centroids: by y (top to
bottom), then by x. Instances are numbered in order of first appearance in that
object order.
"""

from __future__ import annotations

import io
import math
import warnings
from dataclasses import dataclass
from functools import cache, cached_property, lru_cache
from pathlib import Path
from typing import NamedTuple

import cv2
import numpy as np

from curiobot.scenes import background as bgmod
from curiobot.scenes.categories import category
from curiobot.scenes.descriptor import (
    LEGACY_FEATURES,
    OUTLINE_UPSAMPLE,
    SHAPE_FEATURES,
    Outline,
    describe_all,
    notch_features,
    trace,
)
from curiobot.scenes.model import (
    MAX_IMAGE_PIXELS,
    PerceivedObject,
    PerceivedScene,
    Scene,
    SceneError,
    read_regular_file,
)
from curiobot.scenes.palette import bgr_to_lab, color_bgr, delta_e
from curiobot.scenes.shapes import SHAPES, outline

__all__ = [
    "COLOR_TOLERANCE",
    "SHAPE_FEATURES",
    "SHAPE_TOLERANCES",
    "canonical_color_value",
    "canonical_shape_descriptor",
    "match_truth",
    "perceive",
    "perceive_file",
    "same_color",
    "same_shape",
]

#: A pixel whose contrast to the background exceeds this seeds an object (levels).
SEED_LEVELS = 10.0
#: ...or this many noise sigmas of the (smoothed) picture, whichever is more.
SEED_SIGMAS = 5.0
#: An object's color must differ from the paper by this much (largest channel).
MIN_CONTRAST = 12.0
#: Pictures noisier than this (sigma, levels) are smoothed before finding objects...
SMOOTH_NOISE = 2.0
#: ...and pictures noisier than this are not flat shapes on plain paper.
MAX_NOISE = 24.0
#: Pixels this far above the paper are strong edges, around which JPEG rings...
STRONG_LEVELS = 100
#: ...from this many px outside them to this many (its 16 x 16 blocks of color)...
RINGING_FROM = 3
RINGING_REACH = 15
#: ...and a faint blob there whose median contrast is at most this many times the
#: ringing level is ringing.
RINGING_MARGIN = 1.3
#: ...or this many times it, for a component smaller than twice a speck: the
#: blobs a low-quality JPEG rings in beside a strong edge peak at up to 3
#: times the level, and small ones have little inside to lift their median.
RINGING_SMALL_MARGIN = 2.0
#: A picture ringing at the level of a strong edge would dent outlines by this
#: many px (JPEG blocks are 8 px; half of that, the block's reach from its middle).
RINGING_DENT = 4.0
#: The ringing level is this percentile of the contrast there.
RINGING_PERCENTILE = 99.5
#: In a ringing (compressed) picture, a shape at least this much brighter or
#: darker than the paper (levels of luma, Rec. 601) is traced from its luma.
LUMA_LEVELS = 40.0
#: Rec. 601 luma weights of B, G and R (JPEG's Y).
_LUMA_BGR = np.array([0.114, 0.587, 0.299], np.float32)
#: A background whose blocks stray from the smooth field by more than this
#: (median, levels) is not plain paper: a photograph's backdrop, a texture.
MAX_MISFIT = 4.0
#: Fewer background blocks than this fraction: no plain background.
MIN_BACKGROUND = 0.25
#: Components with fewer pixels are specks, not objects.
MIN_PIXELS = 20
#: Visible specks (contrast >= 2 * MIN_CONTRAST) beyond this many, and more than
#: there are objects, make a picture "specks", not shapes.
MAX_SPECKS = 100
#: More objects than this: not a picture of shapes a person could talk about.
MAX_OBJECTS = 1000
#: Larger pictures are perceived at a resolution reduced to this many pixels.
PROCESS_MAX_PIXELS = 4096 * 3072
#: Image files larger than this many bytes are refused before decoding.
MAX_IMAGE_BYTES = 256 * 1024 * 1024
#: The smallest picture side: a shape needs a few pixels and paper around it.
MIN_IMAGE_SIDE = 8

#: Outlines with fewer partly covered pixels than this share of their length
#: are aliased (drawn without anti-aliasing) and are smoothed before tracing...
ALIASED_SHARE = 0.3
#: ...by a Gaussian of this sigma (px).
UNALIAS_SIGMA = 0.6
#: A shape's outline within this many px of another shape's pixels is contact
#: (see descriptor.CONTACT_PIXELS): the seam's blended pixels and a cut between
#: split parts lie within it.
CONTACT_REACH = 3
#: Same-color shapes a sub-pixel gap apart: their fully covered cores (coverage
#: at least VALLEY_LEVEL) are separate, in pictures whose noise is at most
#: VALLEY_NOISE of the shape's contrast (so that interiors stay above the level).
VALLEY_LEVEL = 0.9
VALLEY_NOISE = 0.025
#: The coverage steps of the flood that assigns a valley split's rim (see _flood).
VALLEY_STEP = 0.05
#: Only blobs with two notches and less solid than this can be touching shapes.
NECK_SOLIDITY = 0.97
#: Two same-color parts of a blob are separate shapes when the neck between
#: them is narrower than this fraction of the smaller part's inscribed width...
NECK_SPLIT = 0.5
#: ...and the split is called uncertain (one object kept, marked) below this.
NECK_UNCERTAIN = 0.62
#: Colors a person tells apart inside one blob are at least this far apart (CIE76).
DISTINCT_COLORS = 15.0
#: A color part holds at least MIN_PIXELS interior pixels, and in a small blob
#: this fraction of its interior.
COLOR_PART_SHARE = 0.12
#: The most colors one blob of touching shapes is split into.
MAX_COLOR_PARTS = 6
#: The interior of a flat shape is within this many levels of its median
#: (largest channel), or this many noise sigmas.
FLAT_LEVELS = 14.0
FLAT_SIGMAS = 4.0
#: A component is textured (not a flat shape) when the interior's median
#: deviation from its colors exceeds this (largest channel, levels).
TEXTURE_LEVELS = 10.0

#: Two descriptors of shapes without a category describe the same shape when
#: every legacy feature differs by at most its tolerance. Measured over the 15
#: classes at scales 14..44 px and all rotations (tests/scenes/test_scene_perception.py),
#: each tolerance is above the largest spread within a class and below the gap
#: that separates every pair of classes in at least one feature.
SHAPE_TOLERANCES: tuple[float, ...] = (
    0.03,
    0.06,
    0.08,
    0.05,
    0.04,
    0.045,
    0.03,
    0.02,
    0.018,
    0.06,
)
#: Colors within this CIE76 distance are the same color. Flat colors measure
#: exactly; palette colors are at least 29 apart.
COLOR_TOLERANCE = 10.0
#: ...and within this one in a picture that measures colors precisely: noise of
#: sigma at most PRECISE_NOISE and no compression ringing. There one color's
#: objects measure within about 2.4 of each other (the medians of pure interior
#: pixels; the strongest pixels of shapes too small to have any), on two
#: independent drawers and JPEGs of quality 88 and more, while two pale colors
#: a person tells apart at once can be 9 apart.
PRECISE_COLOR_TOLERANCE = 5.0
PRECISE_NOISE = 2.5

#: Scale at which canonical descriptors are measured (mid-range of the generator).
CANONICAL_SCALE = 28.0


def perceive_file(path: str | Path) -> PerceivedScene:
    """Read an image file and perceive it (SceneError if it is not a readable image)."""
    image = read_image(path)
    try:
        return perceive(image)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc}") from None


def read_image(path: str | Path) -> np.ndarray:
    """An image file as the 8-bit BGR picture perception sees (transparent pixels over white).

    SceneError names the file: missing, not an image, or of a kind perception refuses.
    The file must be a regular file of at most MAX_IMAGE_BYTES whose header
    gives at most MAX_IMAGE_PIXELS pixels: a compressed "bomb" is refused before
    it is decoded.
    """
    p = Path(path)
    data = read_regular_file(p, MAX_IMAGE_BYTES, "image file")
    _check_header(p, data)
    image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise SceneError(f"{p} is not an image OpenCV can read")
    try:
        return _as_bgr(image)
    except SceneError as exc:
        raise SceneError(f"{p}: {exc}") from None


def _check_header(path: Path, data: bytes) -> None:
    """Refuse files whose header promises more than MAX_IMAGE_PIXELS, before decoding."""
    from PIL import Image, UnidentifiedImageError

    if not data:
        raise SceneError(f"{path} is not an image OpenCV can read (the file is empty)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Pillow's own bomb warning: we decide below
            with Image.open(io.BytesIO(data)) as im:
                w, h = im.size
    except Image.DecompressionBombError:
        w, h = MAX_IMAGE_PIXELS + 1, 1
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError):
        raise SceneError(f"{path} is not an image OpenCV can read") from None
    if w * h > MAX_IMAGE_PIXELS:
        raise SceneError(
            f"{path} is too large to perceive ({w}x{h} pixels; the limit is "
            f"{MAX_IMAGE_PIXELS:,} pixels)"
        )


def perceive(image: np.ndarray) -> PerceivedScene:
    """Find the objects of a picture of flat-colored shapes (see the module docstring)."""
    bgr = _as_bgr(image)
    h, w = bgr.shape[:2]
    if min(h, w) < MIN_IMAGE_SIDE:
        raise SceneError(
            f"the image is {w}x{h} pixels, too small to hold shapes "
            f"(at least {MIN_IMAGE_SIDE} pixels each way)"
        )
    if h * w > MAX_IMAGE_PIXELS:
        raise SceneError(f"the image has {w}x{h} pixels; the limit is {MAX_IMAGE_PIXELS:,}")
    notes: list[str] = []
    k = 1.0
    work = bgr
    if h * w > PROCESS_MAX_PIXELS:
        k = math.sqrt(PROCESS_MAX_PIXELS / (h * w))
        size = (max(1, int(w * k)), max(1, int(h * k)))
        work = cv2.resize(bgr, size, interpolation=cv2.INTER_AREA)
        k = size[0] / w
        notes.append(f"perceived at {size[0]}x{size[1]}, reduced from {w}x{h}")
    # One OpenCV thread: a picture's work is hundreds of calls on small boxes,
    # where waking a thread pool costs more than the call (twice the time of a
    # connected-components call on a 40 x 40 box).
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        found = _Perceiver(work).run()
    finally:
        cv2.setNumThreads(threads)
    notes += found.notes
    found_objects = found.objects
    if k != 1.0:
        found_objects = [
            _Measured(
                (t.x + 0.5) / k - 0.5,
                (t.y + 0.5) / k - 0.5,
                t.bgr,
                t.descriptor,
                t.area / (k * k),
                t.uncertain,
            )
            for t in found_objects
        ]
    measured = sorted(found_objects, key=lambda t: (t.y, t.x))  # reading order
    labs = bgr_to_lab(np.array([t.bgr for t in measured]))  # one conversion for all objects
    colors = [(float(v[0]), float(v[1]), float(v[2])) for v in labs]
    descs = [t.descriptor for t in measured]
    color_inst = _group_colors(colors, found.color_tolerance)
    shape_inst = _group_shapes(descs)
    objects = tuple(
        PerceivedObject(
            id=i,
            x=t.x,
            y=t.y,
            color_value=colors[i],
            shape_descriptor=t.descriptor,
            color_instance=color_inst[i],
            shape_instance=shape_inst[i],
            area=t.area,
            uncertain=t.uncertain,
        )
        for i, t in enumerate(measured)
    )
    for o in objects:
        if o.uncertain:
            notes.append(f"object {o.id} may be several touching shapes; kept as one")
    return PerceivedScene(w, h, objects, tuple(notes))


def _as_bgr(image: np.ndarray) -> np.ndarray:
    if not isinstance(image, np.ndarray) or image.size == 0:
        raise SceneError("the image is empty")
    img = image
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    if img.dtype != np.uint8:
        raise SceneError(f"unsupported image type {img.dtype} (expected 8-bit)")
    if img.ndim == 2:
        return cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    if img.ndim == 3 and img.shape[2] == 4:
        # Transparent pixels count as white paper.
        alpha = img[:, :, 3:4].astype(np.float32) / 255.0
        rgb = img[:, :, :3].astype(np.float32)
        return np.rint(rgb * alpha + 255.0 * (1 - alpha)).astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 3:
        return np.ascontiguousarray(img)
    raise SceneError(f"unsupported image shape {img.shape}")


_KERNEL = np.ones((3, 3), dtype=np.uint8)
# A square's erosion or dilation twice is one by the square twice as wide, which
# OpenCV applies at half the cost of its `iterations`.
_KERNEL5 = np.ones((5, 5), dtype=np.uint8)
_CONTACT_KERNEL = np.ones((2 * CONTACT_REACH + 1,) * 2, dtype=np.uint8)
_LEVELS = np.arange(256, dtype=np.float32)  # every 8-bit level
_RINGING_KERNEL = np.ones((2 * RINGING_REACH + 1,) * 2, dtype=np.uint8)
_ROW3 = np.ones((1, 3), dtype=np.uint8)


def _channel_max(image: np.ndarray) -> np.ndarray:
    """Each pixel's largest channel of a 3-channel picture (uint8 or float32), as max(axis=2).

    A 3-wide row dilation of the interleaved channels, read at each pixel's
    middle channel: a quarter of the time of cv2.split and two maxima on a
    large picture, and numpy's max(axis=2) is 30 times slower.
    """
    h, w = image.shape[:2]
    wide = cv2.dilate(np.ascontiguousarray(image).reshape(h, 3 * w), _ROW3)
    return np.ascontiguousarray(wide[:, 1::3])


class _Measured(NamedTuple):
    """One object's measurements, before objects are ordered and grouped.

    (Named tuples, not dataclasses: a picture makes one of these and one
    _Pending per object, and a frozen dataclass costs four times as much to make.)
    """

    x: float
    y: float
    bgr: tuple[float, float, float]
    descriptor: tuple[float, ...]
    area: float
    uncertain: bool = False


class _Pending(NamedTuple):
    """One object's measurements before its descriptor (computed for all objects at once)."""

    x: float
    y: float
    bgr: tuple[float, float, float]
    outline: Outline | None
    moments: dict[str, float]
    cx: float  # the centroid in its ROI's pixels (the outline's frame)
    cy: float
    notch: tuple[float, float]
    area: float
    uncertain: bool


@dataclass(frozen=True, slots=True)
class _Found:
    objects: list[_Measured]
    notes: list[str]
    color_tolerance: float = COLOR_TOLERANCE  # how far apart objects of one color measure


class _Perceiver:
    """One picture's perception: background, components, and their objects."""

    def __init__(self, bgr: np.ndarray) -> None:
        self.bgr = bgr
        self.h, self.w = bgr.shape[:2]
        self.bg = bgmod.estimate(bgr)
        self.ref = np.array(self.bg.reference, dtype=np.float32)
        self.ref_values: list[float] = self.ref.tolist()
        self.smooth = self.bg.noise > SMOOTH_NOISE
        self.dent = 0.0
        self.ringing = 0.0
        self._edge_map: np.ndarray | None = None

    def run(self) -> _Found:
        bg = self.bg
        if bg.coverage < MIN_BACKGROUND:
            raise SceneError(
                "the picture does not look like flat shapes on plain paper "
                f"(only {100 * bg.coverage:.0f}% of it reads as a plain background)"
            )
        if bg.misfit > MAX_MISFIT:
            raise SceneError(
                "the picture does not look like flat shapes on plain paper "
                f"(its background changes by {bg.misfit:.0f} levels from place to place)"
            )
        if bg.noise > MAX_NOISE:
            raise SceneError(
                "the picture does not look like flat shapes on plain paper "
                f"(it is mostly noise: sigma {bg.noise:.0f} levels)"
            )
        src = self.bgr
        noise = bg.noise
        if self.smooth:
            # A Gaussian of sigma s divides white noise by about 2 s sqrt(pi); this
            # one brings it to a level the seed threshold clears by SEED_SIGMAS.
            s = min(2.0, max(0.7, noise / (2 * math.sqrt(math.pi) * SEED_LEVELS / SEED_SIGMAS)))
            src = cv2.GaussianBlur(self.bgr, (0, 0), s)
            noise = noise / (2 * s * math.sqrt(math.pi))
        self.src = src
        self.noise = noise
        if bg.flat:
            self.field = None
            diff = cv2.absdiff(src, np.full(3, 0, np.uint8) + np.rint(self.ref).astype(np.uint8))
        else:
            self.field = bg.field(self.h, self.w)
            diff = cv2.absdiff(src, self.field)
        self.contrast = _channel_max(diff)
        seed_level = max(SEED_LEVELS, SEED_SIGMAS * noise)
        _, mask = cv2.threshold(self.contrast, seed_level, 1, cv2.THRESH_BINARY)
        # BBDT gives the same labels and stats as the default algorithm (both
        # scan 2 x 2 blocks in the same order), and computes the stats in a
        # third of the time.
        _, labels, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
            mask, 8, cv2.CV_32S, cv2.CCL_BBDT
        )
        self.labels = labels
        # Components large enough to be shapes (what a shape can touch).
        self.shapes = stats[:, cv2.CC_STAT_AREA] >= MIN_PIXELS
        self.shapes[0] = False
        ringing, near_strong = self._ringing(mask)
        # JPEG's blocks move an outline by up to about a block times the
        # ringing's share of a strong edge's contrast: notches must be deeper.
        self.ringing = ringing
        self.dent = RINGING_DENT * ringing / STRONG_LEVELS
        objects: list[_Pending] = []
        textured = 0.0
        fg = 0.0
        specks, more = self._specks(stats, ringing)
        for k, (x, y, bw, bh, area) in enumerate(stats.tolist()):
            if k == 0 or area < MIN_PIXELS:
                continue
            # The component's box with 3 px of paper around it (its ROI).
            x0, y0 = max(x - 3, 0), max(y - 3, 0)
            x1, y1 = min(x + bw + 3, self.w), min(y + bh + 3, self.h)
            lab = labels[y0:y1, x0:x1]
            own = lab == k
            if cv2.minMaxLoc(self.contrast[y0:y1, x0:x1], own.view(np.uint8))[1] < MIN_CONTRAST:
                continue
            if ringing and near_strong is not None:
                values = self.contrast[y0:y1, x0:x1][own]
                middle = float(np.partition(values, len(values) // 2)[len(values) // 2])
                margin = RINGING_MARGIN if area >= 2 * MIN_PIXELS else RINGING_SMALL_MARGIN
                if middle <= margin * ringing:
                    if near_strong[y0:y1, x0:x1][own].any():
                        continue  # as faint as the ringing beside a strong edge: ringing
                    # Beside a weaker edge, ringing is weaker in proportion: a pale
                    # shape's fringe of the opposite hue, where the JPEG is poorest.
                    edge = cv2.minMaxLoc(self._edges()[y0:y1, x0:x1], own.view(np.uint8))[1]
                    if middle <= margin * ringing * edge / STRONG_LEVELS:
                        continue
            got, tex = self._component(_Roi(self, x0, y0, x1, y1, lab, own, area))
            objects += got
            fg += area
            textured += area * tex
            if len(objects) > MAX_OBJECTS:
                raise SceneError(
                    "the picture does not look like flat shapes: it has more than "
                    f"{MAX_OBJECTS} objects"
                )
        if fg and textured / fg > 0.5:
            raise SceneError(
                "the picture does not look like flat shapes on plain paper "
                "(its regions are textured or shaded, as in a photograph)"
            )
        if specks > MAX_SPECKS and specks > len(objects):
            raise SceneError(
                "the picture does not look like flat shapes: it has "
                f"{'more than ' if more else ''}{specks} specks too small to be shapes"
            )
        if not objects:
            plain = "all white" if min(self.bg.reference) >= 254.5 else "all one color"
            raise SceneError(f"the image has no objects (it is empty or {plain})")
        descs = describe_all([(t.outline, t.moments, t.cx, t.cy, t.notch) for t in objects])
        measured = [
            _Measured(t.x, t.y, t.bgr, d, t.area, t.uncertain)
            for t, d in zip(objects, descs, strict=True)
        ]
        precise = self.ringing == 0 and bg.noise <= PRECISE_NOISE
        return _Found(measured, [], PRECISE_COLOR_TOLERANCE if precise else COLOR_TOLERANCE)

    def _edges(self) -> np.ndarray:
        """Per pixel, the highest contrast of a shape-sized component within RINGING_REACH.

        Made once, when first asked for (only a ringing picture's faint blobs ask).
        """
        if self._edge_map is None:
            on_shapes = np.where(self.shapes[self.labels], self.contrast, 0).astype(np.uint8)
            self._edge_map = cv2.dilate(on_shapes, _RINGING_KERNEL)
        return self._edge_map

    def _specks(self, stats: np.ndarray, ringing: float) -> tuple[int, bool]:
        """How many clearly visible specks the picture has, and whether there are more.

        Specks are components too small to be shapes, counted when clearly
        visible (contrast 2 * MIN_CONTRAST). In a compressed picture, specks
        within RINGING_REACH of a shape are its edges' ringing, not specks (a
        low-quality JPEG rings in hundreds of them, up to about three times
        the ringing level). Only their boxes are looked at, so that a picture
        of a few shapes stays cheap; counting stops once the count decides
        (more specks than a picture may have objects).
        """
        enough = MAX_SPECKS + MAX_OBJECTS
        specks = 0
        labels = self.labels
        near_shapes: np.ndarray | None = None
        for k in (np.nonzero(stats[1:, cv2.CC_STAT_AREA] < MIN_PIXELS)[0] + 1).tolist():
            x, y, bw, bh = stats[k, :4].tolist()
            own = (labels[y : y + bh, x : x + bw] == k).view(np.uint8)
            if cv2.minMaxLoc(self.contrast[y : y + bh, x : x + bw], own)[1] < 2 * MIN_CONTRAST:
                continue
            if ringing:
                if near_shapes is None:  # once, and only for a ringing picture's specks
                    near_shapes = cv2.dilate(self.shapes[labels].view(np.uint8), _RINGING_KERNEL)
                if near_shapes[y : y + bh, x : x + bw][own.view(bool)].any():
                    continue
            specks += 1
            if specks > enough:
                return enough, True
        return specks, False

    def _ringing(self, seeds: np.ndarray) -> tuple[float, np.ndarray | None]:
        """How strong the ringing beside strong edges is (levels), and where it can be.

        JPEG compression rings around strong edges, within its blocks (8 x 8
        for brightness, 16 x 16 for subsampled color),
        with an amplitude in proportion to the edge. The level is the
        RINGING_PERCENTILE of contrast RINGING_FROM..RINGING_REACH px outside
        strong pixels (STRONG_LEVELS), leaving out the bodies of shapes there
        (what of the `seeds` mask survives an opening of 5 x 5 px: ringing
        is specks and thin bands, without an inside), and the whole of a
        shape with a body but no strong pixel; on a clean picture it is 0.
        Without that, a shape of medium contrast beside a strong one (a slate
        hexagon beside a navy one on grey paper, a pale star's points) would
        be taken for ringing as strong as itself, and dropped.
        """
        # The contrast is whole levels (uint8): above STRONG_LEVELS - 1 is at least STRONG_LEVELS.
        _, strong = cv2.threshold(self.contrast, STRONG_LEVELS - 1, 1, cv2.THRESH_BINARY)
        if not cv2.countNonZero(strong):
            return 0.0, None
        inner = cv2.dilate(
            strong, cv2.getStructuringElement(cv2.MORPH_RECT, (2 * RINGING_FROM + 1,) * 2)
        )
        # Square dilations add up: the inner one grown by the rest of the reach
        # is the full reach, from fewer pixels per output pixel.
        rest = 2 * (RINGING_REACH - RINGING_FROM) + 1
        near = cv2.dilate(inner, cv2.getStructuringElement(cv2.MORPH_RECT, (rest, rest)))
        band = cv2.subtract(near, inner)  # inner lies within near: 1 in near but not inner
        level = self._band_level(band)
        if level >= SEED_LEVELS:
            # Shapes' bodies are seed pixels, above the level: leaving them out can
            # only lower it, so only a level that counts is measured again without them.
            inside = cv2.erode(seeds, _KERNEL5)
            body = cv2.dilate(inside, _KERNEL5)
            # A shape without strong pixels is left out whole, its thin parts too:
            # a pale star's points and a moon's tips beside a strong neighbour are
            # as bright as the shape. (Not so a strong shape's component: JPEG's
            # ringing beside its edge can join it.)
            labels = self.labels
            weak = np.zeros(len(self.shapes), bool)
            weak[labels[inside.view(bool)]] = True
            weak[labels[strong.view(bool)]] = False
            weak[0] = False
            body = cv2.max(body, weak[labels].view(np.uint8))
            level = self._band_level(cv2.subtract(band, body))
        return (level if level >= SEED_LEVELS else 0.0), near

    def _band_level(self, band: np.ndarray) -> float:
        """The RINGING_PERCENTILE of the contrast in a band (0 for fewer than 50 pixels,
        and 0 when no level there reaches SEED_LEVELS, the least that counts as ringing)."""
        if cv2.minMaxLoc(self.contrast, band)[1] < SEED_LEVELS:
            # Then so is the percentile: the histogram's pass is not needed.
            return 0.0
        # From the histogram of the levels under the band, in one pass over the
        # picture: no copy of the band's values, and no sort as in np.percentile.
        # (float32 counts are exact up to 2^24, past the picture size limit.)
        counts = cv2.calcHist([self.contrast], [0], band, [256], [0, 256]).ravel()
        if counts.sum() < 50:
            return 0.0
        return histogram_percentile(counts, RINGING_PERCENTILE)

    # -- one component -------------------------------------------------------------

    def _component(self, roi: _Roi) -> tuple[list[_Pending], bool]:
        """The objects of one component (its ROI), and whether its interior is textured."""
        parts, textured = roi.color_parts()
        out: list[_Pending] = []
        for part_mask, color in parts:
            out += roi.objects_of(part_mask, color, [p for p, _ in parts if p is not part_mask])
        return out, textured


class _Roi:
    """A component's box, with the arrays its objects are measured from."""

    def __init__(
        self,
        per: _Perceiver,
        x0: int,
        y0: int,
        x1: int,
        y1: int,
        lab: np.ndarray,
        own: np.ndarray,
        area: int,
    ) -> None:
        """`lab` is the picture's component labels in the box, `own` (bool) the
        component's, `area` its pixel count."""
        self.per = per
        self.x0, self.y0 = x0, y0
        # Masks of 0 and 1: bool arrays viewed as bytes, no copies.
        self.own = own.view(np.uint8)
        # Most boxes hold no other component: then no masks of others to build or apply.
        self.alone = cv2.countNonZero(lab) == area
        self._lab = lab
        pix = per.src[y0:y1, x0:x1]
        self.pix = pix
        if per.field is None:
            self.norm = pix  # flat paper: colors are read as they are
            self.contrast = per.contrast[y0:y1, x0:x1]
        else:
            # Colors as if lit like the paper's brightest part.
            # (The field is whole levels: its maximum with 1 is taken before
            # the conversion to float32, the same values with one pass less.)
            gain = per.ref / np.maximum(per.field[y0:y1, x0:x1], 1)
            self.norm = pix * gain  # float32
            away = np.subtract(self.norm, per.ref)
            self.contrast = _channel_max(np.abs(away, out=away))

    @cached_property
    def others(self) -> np.ndarray:
        """The other components' pixels in the box (0 and 1), built only when asked for."""
        if self.alone:
            return np.zeros_like(self.own)
        return np.not_equal(self._lab, 0).view(np.uint8) ^ self.own

    @cached_property
    def neighbours(self) -> np.ndarray:
        """The pixels of shape-sized other components in the box (bool)."""
        if self.alone:
            return self.others.view(bool)
        return self.others.view(bool) & self.per.shapes[self._lab]

    def _interior(self, mask: np.ndarray) -> np.ndarray:
        core = cv2.erode(mask, _KERNEL5)
        if not cv2.countNonZero(core):
            core = cv2.erode(mask, _KERNEL)
        return core.view(bool)  # 0 and 1: valid bools

    def _uniform(self, core: np.ndarray) -> np.ndarray | None:
        """The color of the interior `core` (bool) when every pixel there has it, else None."""
        inside = core.view(np.uint8)
        _, any_inside, _, (x, y) = cv2.minMaxLoc(inside)  # an interior pixel, if any
        if not any_inside:
            return None
        first = self.norm[y, x]
        bound = tuple(first.tolist())
        same = cv2.inRange(self.norm, bound, bound)
        return first if cv2.minMaxLoc(same, inside)[0] == 255 else None

    def color_parts(self) -> tuple[list[tuple[np.ndarray, np.ndarray]], bool]:
        """[(mask, BGR color)] of the component's color parts, and whether it is textured."""
        core = self._interior(self.own)
        if self.norm.dtype == np.uint8 and (first := self._uniform(core)) is not None:
            # One color exactly (a rendered shape on flat paper): its median, no
            # deviation, flat, which the tests below would find at more cost.
            return [(self.own, first.astype(np.float64))], False
        if core.any():
            samples = self.norm[core]
        else:  # a sliver: its strongest pixels are the least blended with the paper
            d = self.contrast[self.own.astype(bool)]
            samples = self.norm[self.own.astype(bool)][d >= np.percentile(d, 75)]
        color = _median(samples)
        dev = _nearest_deviation(samples, color)  # each sample's largest-channel distance
        flat = max(FLAT_LEVELS, FLAT_SIGMAS * self.per.noise)
        # Flat: nearly all of the interior is within `flat` of its median, and
        # what is not is too little to be a shape of another color touching
        # this one (fewer samples than _color_clusters keeps as a color).
        n = len(dev)
        few = max(MIN_PIXELS, COLOR_PART_SHARE * min(n, 200)) * max(1.0, n / _CLUSTER_SAMPLES)
        if self.per.dent:
            few = math.inf  # a ringing picture's interiors stray by its blocks: 90% rule only
        if n < 8 or (_quantile(dev, 0.9) <= flat and np.count_nonzero(dev > flat) < few):
            return [(self.own, color)], False
        clusters = _color_clusters(samples, flat, strays=not self.per.dent)
        textured = float(_median(_nearest_deviation(samples, clusters))) > TEXTURE_LEVELS
        if len(clusters) < 2:
            return [(self.own, color)], textured
        return self._split_by_color(core, clusters, flat, color), textured

    def _split_by_color(
        self, core: np.ndarray, clusters: np.ndarray, flat: float, whole: np.ndarray
    ) -> list[tuple[np.ndarray, np.ndarray]]:
        """Color watershed: pure interior pixels seed each color, paper seeds the rest."""
        norm = self.norm.astype(np.float32)
        nearest, deviation = _nearest_center(norm, clusters)
        pure = core & (deviation <= flat)
        markers = np.zeros(self.own.shape, np.int32)
        markers[pure] = nearest[pure] + 1
        paper = (cv2.dilate(self.own, _KERNEL5) == 0) | (self.others > 0)
        markers[paper & (markers == 0)] = len(clusters) + 1
        image = np.clip(np.rint(norm), 0, 255).astype(np.uint8)
        cv2.watershed(image, markers)
        parts = []
        for j in range(len(clusters)):
            m = ((markers == j + 1) & (self.own > 0)).astype(np.uint8)
            seam = (markers == -1) & (self.own > 0) & (cv2.dilate(m, _KERNEL) > 0)
            m[seam] = 1
            # A shape has an inside: a part that erodes away is a band along an
            # edge (JPEG's color bleeding, an anti-aliased seam), not a shape.
            inner = pure & (markers == j + 1) & (cv2.erode(m, _KERNEL5) > 0)
            if int(inner.sum()) < MIN_PIXELS // 2:
                continue
            parts.append((m, _median(norm[inner])))
        if len(parts) < 2:
            return [(self.own, whole)]
        return parts

    def objects_of(
        self, part: np.ndarray, color: np.ndarray, rivals: list[np.ndarray]
    ) -> list[_Pending]:
        """The objects of one color part: its pieces at half coverage, split at necks."""
        per = self.per
        # The largest channel's distance from the paper, as float32 arithmetic gives
        # it: the exact difference of float32 values, rounded once to float32.
        c0, c1, c2 = color.astype(np.float32).tolist()
        r0, r1, r2 = per.ref_values
        depth = float(np.float32(max(abs(c0 - r0), abs(c1 - r1), abs(c2 - r2))))
        if depth < MIN_CONTRAST:
            return []
        if rivals and depth <= RINGING_MARGIN * per.ringing:
            # A part of another color's component no stronger than the ringing:
            # the halo JPEG rings around that color's edge.
            return []
        region = cv2.dilate(part, _KERNEL)
        contact = None
        if rivals or not self.alone:
            blocked = self.others
            if rivals:
                blocked = blocked.copy()
                for r in rivals:
                    blocked |= r
            # All masks are 0 and 1: the saturated difference is "in one, not the other".
            region = cv2.subtract(region, blocked)
            # Where this part touches another shape: a rival color part, or another
            # shape's component a pixel or two away (not a speck of noise or ringing).
            touching = sum(rivals, self.neighbours.view(np.uint8))
            contact = _near(touching) if touching.any() else None
        # The coverage: contrast / depth (in a compressed picture, luma's share
        # of the color's luma, see _luma_coverage), at most 1, within the region
        # (neither is negative, so only the upper clip acts).
        alpha = self._luma_coverage(color) if per.dent else None
        if alpha is None:
            alpha = _coverage(self.contrast, depth)
        else:
            np.minimum(alpha, np.float32(1.0), out=alpha)
        np.multiply(alpha, region, out=alpha)
        half = cv2.compare(alpha, 0.5, cv2.CMP_GE)
        n, lab = cv2.connectedComponents(half, connectivity=8)
        if n <= 2:  # one piece (or none): no sizes needed
            return self._measure_piece(alpha, color, depth, contact, half=half)
        sizes = np.bincount(lab.ravel(), minlength=n)
        big = [j for j in range(1, n) if sizes[j] >= MIN_PIXELS]
        if len(big) <= 1:
            return self._measure_piece(alpha, color, depth, contact)
        out: list[_Pending] = []
        for j in big:
            piece = (lab == j).astype(np.uint8)
            rest = ((lab != j) & (lab != 0)).astype(np.uint8)
            # A piece keeps its faint rim, never a neighbour's pixels.
            reg = cv2.dilate(piece, _KERNEL5) & region & (1 - cv2.dilate(rest, _KERNEL))
            out += self._measure_piece(alpha * reg, color, depth, _with(contact, rest))
        return out

    def _luma_coverage(self, color: np.ndarray) -> np.ndarray | None:
        """The coverage of a shape of `color` read from luma alone (not clipped at 1), or None.

        JPEG stores color at half the resolution of brightness (chroma
        subsampling) and quantizes it harder: a yellow shape on white, whose
        contrast is nearly all in blue, gets an outline blurred and dented by
        16 px color blocks, which read as notches (trapezoids as hearts). Its
        luma keeps the outline sharp. A shape too close to the paper in luma
        (a pale yellow) keeps the largest channel's contrast (None).
        """
        y_color = float(np.dot(_LUMA_BGR, color))
        y_ref = float(np.dot(_LUMA_BGR, self.per.ref))
        if abs(y_color - y_ref) < LUMA_LEVELS:
            return None
        lum = cv2.transform(self.norm.astype(np.float32), _LUMA_BGR.reshape(1, 3))
        alpha = (lum - np.float32(y_ref)) * np.float32(1.0 / (y_color - y_ref))
        return np.maximum(alpha, np.float32(0.0), out=alpha)

    def _measure_piece(
        self,
        alpha: np.ndarray,
        color: np.ndarray,
        depth: float,
        contact: np.ndarray | None,
        neck: bool = True,
        valley: bool = True,
        sever: bool = True,
        half: np.ndarray | None = None,
    ) -> list[_Pending]:
        """The objects of one piece's coverage `alpha` (`half`: alpha >= 1/2, if known).

        `neck`, `valley` and `sever` say which splits are still allowed.
        """
        m = cv2.moments(alpha)
        if m["m00"] <= 0:
            return []
        outline = trace(_unalias(alpha, half), MIN_PIXELS if sever else math.inf)
        if outline is not None and outline.others:
            parts = _outline_split(outline)
            return self._measure_parts(alpha, parts, color, depth, contact, neck, valley, False)
        dent = self.per.dent
        notch = notch_features(outline, contact, dent) if outline is not None else (0.0, 0.0)
        if valley and outline is not None:
            # Before necks: the fully covered cores leave only the rim to assign,
            # a cleaner cut than a neck's; and even a convex piece may split
            # (two squares side by side make a rectangle).
            parts = self._valley_split(alpha, depth)
            if len(parts) > 1:
                return self._measure_parts(alpha, parts, color, depth, contact, neck, False)
        uncertain = False
        if (
            neck
            and outline is not None
            and notch[0] >= 2
            and outline.area < NECK_SOLIDITY * outline.hull_area
        ):
            parts, uncertain = _neck_split(outline)
            if len(parts) > 1:
                return self._measure_parts(alpha, parts, color, depth, contact, False, False)
        if m["m00"] < MIN_PIXELS / 2:
            return []
        cx, cy = m["m10"] / m["m00"], m["m01"] / m["m00"]
        bgr = (float(color[0]), float(color[1]), float(color[2]))
        x, y = cx + self.x0, cy + self.y0
        return [_Pending(x, y, bgr, outline, m, cx, cy, notch, float(m["m00"]), uncertain)]

    def _valley_split(self, alpha: np.ndarray, depth: float) -> list[np.ndarray]:
        """ROI masks of same-color shapes a sub-pixel gap apart along a seam, or [].

        Where two shapes of one color are less than a pixel apart, the pixels
        of the gap are partly covered by both and the pair reads as one piece
        at half coverage; but no pixel of the gap is fully covered, so the
        fully covered cores (coverage VALLEY_LEVEL, eroded by a pixel,
        4-connected) fall apart along the seam, where a person sees a fine
        light line. Only in a clean picture: noise or compression ringing
        makes interiors dip too.
        """
        if self.per.dent or self.per.noise > VALLEY_NOISE * depth:
            return []
        full = cv2.compare(alpha, VALLEY_LEVEL, cv2.CMP_GE)
        # Cores that the full pixels still join are one shape whose thin part
        # (an arrow's shaft) eroded away, not shapes apart along a seam: when
        # the full pixels are one piece (the common case), so is the shape.
        n_whole, whole = cv2.connectedComponents(full, connectivity=4)
        if n_whole <= 2:
            return []
        # Eroded: a shape's core has an inside, a row of full pixels along an
        # edge (some rasterisers' coverage steps) does not.
        core = cv2.erode(full, _KERNEL)
        n, lab = cv2.connectedComponents(core, connectivity=4)
        if n <= 2:  # one core or none: one shape (without sizes)
            return []
        sizes = np.bincount(lab.ravel(), minlength=n)
        big = [j for j in range(1, n) if sizes[j] >= MIN_PIXELS][:255]
        if len(big) < 2:
            return []
        group: dict[int, int] = {}
        cores = np.zeros(alpha.shape, np.uint8)
        for j in big:
            on = lab == j
            y, x = (int(v[0]) for v in np.nonzero(on))
            cores[on] = group.setdefault(int(whole[y, x]), len(group) + 1)
        if len(group) < 2:
            return []
        # The gap is where coverage dips: the cores are flooded down the
        # coverage (_flood), so the cut follows the light line between them.
        # Nearest-core assignment gave a thin part of one shape that erodes
        # out of its core (a moon's tip, a corner) to the other's core when
        # that was nearer, across the line.
        half = cv2.compare(alpha, 0.5, cv2.CMP_GE)
        levels = [*np.arange(VALLEY_LEVEL, 0.5, -VALLEY_STEP).tolist(), 0.5]
        labels = _flood(cores, alpha, levels)
        left = (half > 0) & (labels == 0)  # joined only diagonally: to the nearest label
        if left.any():
            known = labels > 0
            _, near = cv2.distanceTransformWithLabels(
                np.where(known, 0, 255).astype(np.uint8),
                cv2.DIST_L2,
                5,
                labelType=cv2.DIST_LABEL_PIXEL,
            )
            # DIST_LABEL_PIXEL numbers the zero pixels from 1 in row-major order.
            labels[left] = np.concatenate([[0], labels[known]])[near[left]]
        return _parts_of(labels, half, 1, list(range(1, len(group) + 1)))

    def _measure_parts(
        self,
        alpha: np.ndarray,
        parts: list[np.ndarray],
        color: np.ndarray,
        depth: float,
        contact: np.ndarray | None,
        neck: bool,
        valley: bool,
        sever: bool = True,
    ) -> list[_Pending]:
        """The objects of a piece split into parts (ROI masks).

        Each part touches the others along the cut, so the cut is contact for
        its notches: the corner of a neighbour left on one side of a cut makes
        a dent there, not a notch.
        """
        out: list[_Pending] = []
        cores = [(p >= 0.5).astype(np.uint8) for p in parts]
        for i, p in enumerate(parts):
            a = alpha * p
            if cv2.countNonZero(cv2.compare(a, 0.5, cv2.CMP_GE)) < MIN_PIXELS // 2:
                continue
            siblings = np.zeros_like(cores[i])
            for j, c in enumerate(cores):
                if j != i:
                    siblings |= c & (1 - cores[i])
            near = _with(contact, siblings)
            out += self._measure_piece(a, color, depth, near, neck, valley, sever)
        return out


def _coverage(contrast: np.ndarray, depth: float) -> np.ndarray:
    """min(contrast / depth, 1) in float32, for a contrast of whole levels (uint8) or float32."""
    if contrast.dtype == np.uint8:
        # Whole levels (flat paper): the coverage of each of the 256 levels, looked up.
        lut = np.divide(_LEVELS, np.float32(depth))
        return cv2.LUT(contrast, np.minimum(lut, np.float32(1.0), out=lut))
    alpha = np.divide(contrast, np.float32(depth), dtype=np.float32)
    return np.minimum(alpha, np.float32(1.0), out=alpha)


def _near(mask: np.ndarray) -> np.ndarray:
    """Pixels within CONTACT_REACH of a mask's (uint8): where a shape's outline meets another."""
    return cv2.dilate(mask, _CONTACT_KERNEL)


def _with(contact: np.ndarray | None, neighbour: np.ndarray) -> np.ndarray | None:
    """A contact mask grown by the pixels near a neighbour (uint8 masks)."""
    if not neighbour.any():
        return contact
    near = _near(neighbour)
    return near if contact is None else contact | near


def _unalias(alpha: np.ndarray, half: np.ndarray | None = None) -> np.ndarray:
    """The coverage to trace: an aliased (hard-edged) one smoothed by half a pixel.

    A shape drawn without anti-aliasing has a staircase outline, whose steps
    read as notches and extra corners at small sizes. Its edge pixels are all
    either covered or not: when fewer than ALIASED_SHARE of the pixels along
    the outline are partly covered, the coverage is smoothed (Gaussian,
    UNALIAS_SIGMA px), which puts the half-coverage line where the staircase's
    average lies. Anti-aliased outlines are traced as they are.
    """
    if half is None:
        half = cv2.compare(alpha, 0.5, cv2.CMP_GE)
    ring = cv2.countNonZero(half) - cv2.countNonZero(cv2.erode(half, _KERNEL))
    # 0.15 < alpha < 0.85 in float32, as inRange's inclusive bounds.
    partial = cv2.countNonZero(cv2.inRange(alpha, _PARTIAL_LOW, _PARTIAL_HIGH))
    if ring <= 0 or partial >= ALIASED_SHARE * ring:
        return alpha
    return cv2.GaussianBlur(alpha, (0, 0), UNALIAS_SIGMA)


#: The float32 values just inside (0.15, 0.85): partly covered pixels (see _unalias).
_PARTIAL_LOW = float(np.nextafter(np.float32(0.15), np.float32(1.0)))
_PARTIAL_HIGH = float(np.nextafter(np.float32(0.85), np.float32(0.0)))

#: Colors are clustered on at most this many of a blob's interior samples.
_CLUSTER_SAMPLES = 3000


def _color_clusters(samples: np.ndarray, flat: float, strays: bool = True) -> np.ndarray:
    """Distinct colors among a blob's interior samples (BGR rows), largest first.

    k-means with k = 2, 3, ... until every sample is within `flat` of a
    center (90th percentile, and fewer strays than a color's least samples),
    keeping clusters of at least MIN_PIXELS samples
    (and COLOR_PART_SHARE of a small blob) that lie DISTINCT_COLORS apart in
    CIELAB: closer ones are one color with shading, JPEG blocks or a seam.
    """
    data = samples.reshape(-1, 3).astype(np.float32)
    weight = 1.0
    if len(data) > _CLUSTER_SAMPLES:
        weight = len(data) / _CLUSTER_SAMPLES
        data = data[np.linspace(0, len(data) - 1, _CLUSTER_SAMPLES).astype(int)]
    best = _median(data)[None]
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.5)
    least = max(MIN_PIXELS / weight, COLOR_PART_SHARE * min(len(data), 200))
    for k in range(2, MAX_COLOR_PARTS + 1):
        if len(data) < 4 * k:
            break
        cv2.setRNGSeed(k)  # the same picture always gives the same clusters
        _, lab, centers = cv2.kmeans(data, k, None, criteria, 3, cv2.KMEANS_PP_CENTERS)
        lab = lab.ravel()
        counts = np.bincount(lab, minlength=k)
        keep: list[np.ndarray] = []
        kept_labs: list[np.ndarray] = []  # each kept color in CIELAB, converted once
        for j in np.argsort(-counts):
            if counts[j] < least:
                continue
            c = _median(data[lab == j])
            c_lab = _lab1(c)
            if all(delta_e(c_lab, o) >= DISTINCT_COLORS for o in kept_labs):
                keep.append(c)
                kept_labs.append(c_lab)
        if len(keep) > len(best):
            best = np.array(keep)
        near = _nearest_deviation(data, centers)
        if _quantile(near, 0.9) <= flat and (not strays or np.count_nonzero(near > flat) < least):
            break  # what no center explains is too little to be another color
    return best


def _median(samples: np.ndarray) -> np.ndarray:
    """Per-column median of (n, 3) samples (or of n values), as np.median(samples, axis=0) gives it.

    By partial sort: np.median's own machinery costs more than the sort on
    the few hundred samples of one shape.
    """
    n = len(samples)
    k = n // 2
    exact = not np.issubdtype(samples.dtype, np.floating)  # np.median's result type
    if n % 2:
        v = np.partition(samples, k, axis=0)[k]
        return v.astype(np.float64) if exact else v
    part = np.partition(samples, (k - 1, k), axis=0)
    if exact:
        return (part[k - 1].astype(np.float64) + part[k]) / 2
    return (part[k - 1] + part[k]) / 2


def histogram_percentile(counts: np.ndarray, q: float) -> float:
    """np.percentile(values, q) (its default, linear method) of the values 0, 1, 2, ...
    that occur counts[0], counts[1], ... times (counts whole numbers, at least one).

    The same arithmetic as numpy's: the two order statistics around the index
    q / 100 * (n - 1), interpolated as numpy's _lerp does, so the value is the
    same to the last bit.
    """
    cum = np.cumsum(counts, dtype=np.float64)
    n = int(cum[-1])
    virtual = (n - 1) * (q / 100)
    if virtual >= n - 1:
        return float(np.searchsorted(cum, n - 1, side="right"))
    below = math.floor(virtual)
    a, b = (int(v) for v in np.searchsorted(cum, [below, below + 1], side="right"))
    gamma = virtual - below
    diff = b - a
    if gamma >= 0.5:
        return b - diff * (1 - gamma)
    return a + diff * gamma


def _quantile(values: np.ndarray, q: float) -> float:
    """A quantile by partial sort (np.percentile sorts everything)."""
    k = min(len(values) - 1, int(q * len(values)))
    return float(np.partition(values, k)[k])


def _lab1(bgr: np.ndarray) -> np.ndarray:
    return bgr_to_lab(np.clip(np.asarray(bgr, dtype=np.float64), 0, 255)[None])[0]


def _nearest_deviation(samples: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Each sample's largest-channel distance to its nearest center."""
    # Channel by channel and center by center, on contiguous columns: the same
    # float32 differences as broadcasting all samples against all centers, and
    # maxima and minima over tiny axes, which numpy reduces slowly.
    cols = np.ascontiguousarray(samples.reshape(-1, 3).astype(np.float32).T)
    nearest = None
    for c in centers.reshape(-1, 3).astype(np.float32):
        d = np.abs(cols[0] - c[0])
        np.maximum(d, np.abs(cols[1] - c[1]), out=d)
        np.maximum(d, np.abs(cols[2] - c[2]), out=d)
        nearest = d if nearest is None else np.minimum(nearest, d, out=nearest)
    assert nearest is not None
    return nearest


def _nearest_center(image: np.ndarray, centers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's nearest center (the first of equally near ones) and its
    largest-channel distance to it, for a (h, w, 3) picture.

    As argmin and min over all centers' distances, computed center by center
    (see _nearest_deviation).
    """
    h, w = image.shape[:2]
    cols = np.ascontiguousarray(image.reshape(-1, 3).astype(np.float32, copy=False).T)
    nearest = np.zeros(h * w, np.intp)
    best = None
    for j, c in enumerate(centers.reshape(-1, 3).astype(np.float32)):
        d = np.abs(cols[0] - c[0])
        np.maximum(d, np.abs(cols[1] - c[1]), out=d)
        np.maximum(d, np.abs(cols[2] - c[2]), out=d)
        if best is None:
            best = d
            continue
        nearest[d < best] = j  # strictly nearer: ties keep the earlier center
        np.minimum(best, d, out=best)
    assert best is not None
    return nearest.reshape(h, w), best.reshape(h, w)


def _neck_split(outline: Outline) -> tuple[list[np.ndarray], bool]:
    """Split a blob at necks of its distance transform (see NECK_SPLIT).

    Returns the parts as ROI-resolution masks (uint8) and whether a neck was
    nearly, but not quite, narrow enough to split at (then one part).
    """
    # At twice the ROI's resolution: fine enough for necks, a quarter of the work.
    f = OUTLINE_UPSAMPLE // 2
    mask = np.ascontiguousarray(outline.mask[1::2, 1::2])
    dist = cv2.distanceTransform(mask, cv2.DIST_L2, 5)
    peak = cv2.dilate(dist, _KERNEL5)
    # Local maxima at least 2 px high, in row-major order (as np.argwhere lists them).
    maxima = cv2.bitwise_and(
        cv2.compare(dist, peak, cv2.CMP_GE), cv2.compare(dist, 2.0 * f, cv2.CMP_GE)
    )
    found = cv2.findNonZero(maxima)
    if found is None or len(found) < 2:
        return [np.ones((mask.shape[0] // f, mask.shape[1] // f), np.uint8)], False
    xy = found.reshape(-1, 2)
    heights = dist[xy[:, 1], xy[:, 0]]
    order = np.argsort(-heights, kind="stable")
    kept: list[tuple[int, int, float]] = []
    seen: list[tuple[int, int, float]] = []  # (row, column, squared height)
    uncertain = False
    levels: dict[int, np.ndarray] = {}

    def labels_at(level: float) -> np.ndarray:
        key = int(level)  # whole upsampled pixels: close levels share one labelling
        if key not in levels:
            _, levels[key] = cv2.connectedComponents(
                cv2.compare(dist, key, cv2.CMP_GE), connectivity=8
            )
        return levels[key]

    for y, x, r in zip(
        xy[order, 1].tolist(), xy[order, 0].tolist(), heights[order].tolist(), strict=True
    ):
        # Within the inscribed disc of a higher maximum: the same part.
        inside = False
        for sy, sx, sr2 in seen:  # a plain loop: any() over a generator costs twice as much
            if (y - sy) ** 2 + (x - sx) ** 2 <= sr2:
                inside = True
                break
        if inside:
            continue
        seen.append((y, x, r * r))
        if not kept:
            kept.append((y, x, r))
            continue
        lab = labels_at(NECK_SPLIT * r)
        if all(lab[ky, kx] != lab[y, x] for ky, kx, _ in kept):
            kept.append((y, x, r))
            if len(kept) >= 8:
                break
            continue
        lab = labels_at(NECK_UNCERTAIN * r)
        if all(lab[ky, kx] != lab[y, x] for ky, kx, _ in kept):
            uncertain = True
    if len(kept) < 2:
        return [np.ones((mask.shape[0] // f, mask.shape[1] // f), np.uint8)], uncertain
    # Each part's core: the region around its maximum above the lowest level at
    # which it is apart from every other kept maximum, the level of its neck
    # (disjoint: a core holds no other kept maximum, and a lower core's region
    # holds all of a higher one's). Grown down to the neck, the cores leave to
    # be assigned only a band along the outline as wide as the neck's
    # half-width, and the neck itself, where the nearest core is the right
    # one. Cores at the split level (half of r) left a shape's corners and
    # rim beside the neck far from its own core, and the nearest core, across
    # the neck, took them: a neighbour's corner on a shape made it misread.
    free = np.full(mask.shape, 255, np.uint8)
    for i, (y, x, r) in enumerate(kept):
        rivals = [(ky, kx) for j, (ky, kx, _) in enumerate(kept) if j != i]

        def apart(level: int, y: int = y, x: int = x, rivals: list = rivals) -> bool:
            lab = labels_at(level)
            return all(lab[ky, kx] != lab[y, x] for ky, kx in rivals)

        # Apart at the split level (each kept maximum is apart from the higher
        # ones there, and from the lower ones at theirs), and apart at every
        # level above one where it is: a bisection finds the lowest.
        lo, hi = 1, int(NECK_SPLIT * r)
        while lo < hi:
            mid = (lo + hi) // 2
            if apart(mid):
                hi = mid
            else:
                lo = mid + 1
        lab = labels_at(hi)
        free[lab == lab[y, x]] = 0
    return _parts_around(free, mask, f, [(y, x) for y, x, _ in kept]), False


def _outline_split(outline: Outline) -> list[np.ndarray]:
    """ROI masks of the shapes of a piece whose coverage has several outlines.

    Two shapes of one color less than a pixel apart can share pixels of half
    coverage at the pixel level (diagonally, or where the gap is narrower than
    a pixel) while the upsampled coverage separates them: each outline is a
    shape, and the rest of the piece goes to the nearest one.
    """
    f = OUTLINE_UPSAMPLE
    free = np.full(outline.mask.shape, 255, np.uint8)
    contours = [outline.contour, *outline.others]
    cv2.drawContours(free, contours, -1, 0, thickness=-1)
    seeds = [(int(c[0, 0, 1]), int(c[0, 0, 0])) for c in contours]
    return _parts_around(free, outline.mask, f, seeds)


def _parts_around(
    free: np.ndarray, mask: np.ndarray, f: int, seeds: list[tuple[int, int]]
) -> list[np.ndarray]:
    """ROI masks (float32) of a blob split around its cores, each pixel to the nearest.

    `free` is 0 on the cores and 255 elsewhere, `mask` the blob, both at f
    times the ROI's resolution; `seeds` holds one (row, column) in each core.
    """
    _, nearest = cv2.distanceTransformWithLabels(
        free, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_CCOMP
    )
    return _parts_of(nearest, mask, f, [int(nearest[y, x]) for y, x in seeds])


def _flood(cores: np.ndarray, height: np.ndarray, levels: list[float]) -> np.ndarray:
    """Labels (uint8) of the cores (uint8, 0 outside them) grown down through levels of height.

    A watershed by levels: at each level, the labels spread a pixel at a time
    (4-connected) over the pixels at least that high, until they reach no
    more; so two cores meet where the height is lowest between them, and a
    thin part of a shape (a tip, a corner) is reached along itself rather
    than across the gap from the nearer core. Where two labels reach a pixel
    at once the higher wins. Pixels below the last level, or never reached,
    stay 0.
    """
    labels = cores.copy()
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    for level in levels:
        allowed = cv2.compare(height, float(level), cv2.CMP_GE)
        while True:
            grown = cv2.dilate(labels, cross)
            new = (labels == 0) & (grown > 0) & (allowed > 0)
            if not new.any():
                break
            labels[new] = grown[new]
    return labels


def _parts_of(labels: np.ndarray, mask: np.ndarray, f: int, ids: list[int]) -> list[np.ndarray]:
    """ROI masks (float32) of the parts `ids` of a labelling at f times the ROI's resolution.

    Each part keeps the faint rim around it (2 px), never another part's pixels.
    """
    h, w = mask.shape[0] // f, mask.shape[1] // f
    # Back to ROI pixels: the upsampled pixels nearest each ROI pixel's center.
    small = labels[f // 2 :: f, f // 2 :: f][:h, :w]
    inside = mask[f // 2 :: f, f // 2 :: f][:h, :w] > 0
    parts = []
    for j in ids:
        p = ((small == j) & inside).astype(np.uint8)
        grown = cv2.dilate(p, _KERNEL5)
        others = inside & (small != j)
        parts.append((grown & (~others).astype(np.uint8)).astype(np.float32))
    return parts


# --- instances -----------------------------------------------------------------------


#: Up to this many objects, every pair is a candidate of the same color (a k-d tree
#: costs more to build than the pairs to test).
_ALL_PAIRS = 200


def _group_colors(values: list[tuple[float, ...]], tolerance: float = COLOR_TOLERANCE) -> list[int]:
    """Color instance of each value: connected components of CIE76 distance <= tolerance
    (at COLOR_TOLERANCE, of `same_color`).

    Candidate pairs are all pairs of a few objects, or else come from a k-d
    tree, so memory stays linear for 1,000 objects; each candidate is then
    confirmed with exactly the distance test (so both give the same pairs: the
    tree's margin is far wider than its rounding).
    """
    arr = np.array(values, dtype=float)
    if len(arr) <= _ALL_PAIRS:
        pairs = _all_pairs(len(arr))
    else:
        from scipy.spatial import cKDTree

        pairs = cKDTree(arr).query_pairs(tolerance * (1 + 1e-9), output_type="ndarray")
    ok = np.sqrt(((arr[pairs[:, 0]] - arr[pairs[:, 1]]) ** 2).sum(axis=1)) <= tolerance
    return _components(len(arr), pairs[ok])


@lru_cache(maxsize=8)
def _all_pairs(n: int) -> np.ndarray:
    """Every pair (i, j), i < j < n (read-only: shared between calls)."""
    pairs = np.stack(np.triu_indices(n, 1), axis=1)
    pairs.flags.writeable = False
    return pairs


def _group_shapes(descs: list[tuple[float, ...]]) -> list[int]:
    """Shape instance of each descriptor: its category, or legacy-feature likeness without one."""
    from scipy.spatial import cKDTree

    cats = [category(d) for d in descs]
    n = len(descs)
    pairs: list[tuple[int, int]] = []
    first: dict[str, int] = {}
    for i, c in enumerate(cats):
        if c is not None:
            j = first.setdefault(c, i)
            if j != i:
                pairs.append((j, i))
    loose = [i for i, c in enumerate(cats) if c is None]
    if len(loose) > 1:
        tol = np.array(SHAPE_TOLERANCES)
        arr = np.array([descs[i][: len(tol)] for i in loose], dtype=float)
        cand = cKDTree(arr / tol).query_pairs(1 + 1e-9, p=np.inf, output_type="ndarray")
        ok = (np.abs(arr[cand[:, 0]] - arr[cand[:, 1]]) <= tol).all(axis=1)
        pairs += [(loose[a], loose[b]) for a, b in cand[ok]]
    return _components(n, np.array(pairs, dtype=int).reshape(-1, 2))


def _components(n: int, pairs: np.ndarray) -> list[int]:
    """Connected components of n nodes joined by `pairs`, numbered by first appearance.

    A union-find in plain Python: the graph has as many nodes as the picture
    has objects, where building a sparse matrix costs more than the search.
    """
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]  # path halving
            i = parent[i]
        return i

    for a, b in pairs.tolist():
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    numbers: dict[int, int] = {}
    return [numbers.setdefault(root(i), len(numbers)) for i in range(n)]


def same_color(lab_a: tuple[float, ...], lab_b: tuple[float, ...]) -> bool:
    """Whether two Lab values are one color (the test perception groups instances by)."""
    return delta_e(lab_a, lab_b) <= COLOR_TOLERANCE


#: The shape descriptor lengths `same_shape` compares: curiobot 0.1's legacy ten
#: features (older knowledge files hold them) and today's full descriptor.
SHAPE_DESCRIPTOR_LENGTHS: tuple[int, ...] = (len(LEGACY_FEATURES), len(SHAPE_FEATURES))


def same_shape(desc_a: tuple[float, ...], desc_b: tuple[float, ...]) -> bool:
    """Whether two shape descriptors are one shape (the test perception groups instances by).

    Descriptors of one category match; so do two without a category whose
    legacy features agree. A legacy descriptor (curiobot 0.1's ten features,
    as older knowledge files hold) is compared on those ten features with the
    tolerances of then, so that such files keep recognising what they learned.
    """
    legacy = len(LEGACY_FEATURES)
    full = len(SHAPE_FEATURES)
    if {len(desc_a), len(desc_b)} - {legacy, full}:
        return False
    close = all(
        abs(a - b) <= t
        for a, b, t in zip(desc_a[:legacy], desc_b[:legacy], SHAPE_TOLERANCES, strict=True)
    )
    if len(desc_a) == legacy or len(desc_b) == legacy:
        return close
    ca, cb = category(desc_a), category(desc_b)
    if ca is not None or cb is not None:
        return ca == cb
    return close


def canonical_color_value(name: str) -> tuple[float, float, float]:
    """Lab value perception measures for a palette color (SceneError if unknown)."""
    from curiobot.scenes.palette import color_lab

    return color_lab(name)


@cache
def canonical_shape_descriptor(name: str) -> tuple[float, ...]:
    """Descriptor of a shape class drawn at CANONICAL_SCALE, unrotated, in black."""
    if name not in SHAPES:
        raise SceneError(f"unknown shape {name!r}")
    from curiobot.scenes.render import paint

    size = int(2 * CANONICAL_SCALE + 16)
    image = np.full((size, size, 3), 255, dtype=np.uint8)
    paint(image, outline(name, CANONICAL_SCALE, 0.0, size / 2, size / 2), color_bgr("black"))
    objects = perceive(image).objects
    return objects[0].shape_descriptor


def match_truth(perceived: PerceivedScene, truth: Scene) -> dict[int, int]:
    """Perceived object id -> id of the truth object with the nearest centroid."""
    if not perceived.objects or not truth.objects:
        return {}
    p = np.array([(o.x, o.y) for o in perceived.objects])
    t = np.array([(o.x, o.y) for o in truth.objects])
    d = ((p[:, None, :] - t[None, :, :]) ** 2).sum(-1)
    nearest = d.argmin(axis=1)
    return {o.id: truth.objects[int(j)].id for o, j in zip(perceived.objects, nearest, strict=True)}
