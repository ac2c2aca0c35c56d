"""The background of a picture, estimated rather than assumed white.

A picture of flat shapes is paper (white, grey, cream, any plain color) under
light that may fall off smoothly across it, with shapes on top. The paper is
what most of the picture is, and it changes only slowly; the shapes are small
patches of other colors. So the background is estimated from coarse blocks:

1. The picture is cut into about BLOCKS_ALONG blocks along its longer side.
   Each block's per-channel median of a fixed sample grid (8 x 8 pixels) is
   its color: a shape covering less than half a block does not move it.
2. A median filter over the block grid (MEDIAN_WINDOW blocks, wider than the
   largest shapes) gives a first guess of the paper everywhere; blocks more
   than INLIER_LEVELS from it hold shapes and are left out.
3. A quadratic surface per channel is fitted to the remaining blocks, twice,
   each time dropping blocks that stray from it by more than 4 robust sigmas
   (at least INLIER_LEVELS / 3). A quadratic models linear falloff and
   vignetting. Plain blocks that continue the background where the quadratic
   does not fit (a spotlight's cusp, a vignette's corners) join it; what the
   quadratic misses there (a light spot) is added back as the residual,
   smoothed over neighbouring blocks.
4. The noise level is the median over background blocks of each block's
   spread (its samples' half-width from median to 16th or 84th percentile),
   so that block-to-block light changes do not count as noise.

The result is a field of background colors (or one color when the fit is flat
to within a level, as for the project's own renders), the paper's reference
color (its brightest part: colors are read as if lit like that), the noise
level, and the fraction of blocks that are background, which tells whether
the picture has a plain background at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

#: Blocks along the picture's longer side (so blocks are 16 px on a 640 px picture).
BLOCKS_ALONG = 40
#: Smallest block side, in pixels.
MIN_BLOCK = 8
#: Samples per block side: each block's color is the median of SAMPLES^2 pixels.
SAMPLES = 8
#: The first guess's median filter spans this many blocks (wider than any shape).
MEDIAN_WINDOW = 11
#: Blocks this far (largest channel difference, levels) from a guess hold a shape.
INLIER_LEVELS = 12.0
#: A fitted field whose blocks all lie within this of one color is taken as flat,
#: and so is a picture where FLAT_SHARE of the blocks lie this close to their median.
FLAT_LEVELS = 1.0
FLAT_SHARE = 0.6
#: A block this close (levels) to a background block beside it, and plain (its
#: spread within PLAIN_SPREAD times the paper's, plus a level), is paper too.
GROW_LEVELS = 5.0
PLAIN_SPREAD = 2.0
#: Gaussian factor turning a median absolute deviation into a standard deviation.
_MAD_TO_SIGMA = 1.4826


@dataclass(frozen=True, slots=True)
class Background:
    """A picture's estimated background (see the module docstring)."""

    #: The brightest background color, per channel (BGR): colors are normalised to it.
    reference: tuple[float, float, float]
    #: Background color per block (gh, gw, 3) float32, or None when it is flat.
    blocks: np.ndarray | None
    #: Block side in pixels.
    block: int
    #: Noise standard deviation of the background, largest over channels (levels).
    noise: float
    #: Fraction of blocks that are background.
    coverage: float
    #: Median, over background blocks, of the fitted field's error there (levels).
    misfit: float

    @property
    def flat(self) -> bool:
        return self.blocks is None

    def field(self, height: int, width: int) -> np.ndarray:
        """The background at every pixel, BGR uint8 (height, width, 3)."""
        if self.blocks is None:
            ref = np.array(self.reference, dtype=np.float64)
            return np.broadcast_to(np.rint(ref).astype(np.uint8), (height, width, 3))
        gh, gw = self.blocks.shape[:2]
        full = cv2.resize(
            self.blocks, (gw * self.block, gh * self.block), interpolation=cv2.INTER_LINEAR
        )
        return to_levels(full[:height, :width])


def estimate(bgr: np.ndarray) -> Background:
    """Estimate the background of a BGR uint8 picture (see the module docstring)."""
    h, w = bgr.shape[:2]
    step = max(1, math.ceil(max(h, w) / (BLOCKS_ALONG * SAMPLES)))
    block = max(MIN_BLOCK, step * SAMPLES)
    step = block // SAMPLES
    gh, gw = -(-h // block), -(-w // block)
    # The sample grid: SAMPLES x SAMPLES pixels per block; edge blocks repeat the border.
    sub = bgr[step // 2 :: step, step // 2 :: step]
    pad_y, pad_x = gh * SAMPLES - sub.shape[0], gw * SAMPLES - sub.shape[1]
    if pad_y or pad_x:
        sub = cv2.copyMakeBorder(sub, 0, pad_y, 0, pad_x, cv2.BORDER_REPLICATE)
    cells = sub.reshape(gh, SAMPLES, gw, SAMPLES, 3).transpose(0, 2, 4, 1, 3)
    # Sorted as 32-bit integers, which numpy sorts with SIMD (up to 7 times
    # faster than bytes on a noisy picture); sorted integers are the same values.
    cells = np.sort(cells.reshape(gh, gw, 3, SAMPLES * SAMPLES).astype(np.int32), axis=-1)
    cells = cells.astype(np.uint8)
    n = SAMPLES * SAMPLES
    med = (cells[..., n // 2 - 1].astype(np.float32) + cells[..., n // 2]) / 2  # (gh, gw, 3)
    # One-sigma half-widths (16th and 84th percentiles) of every block, for the noise.
    lo = med - cells[..., round(0.1587 * (n - 1))]
    hi = cells[..., round(0.8413 * (n - 1))] - med
    halfwidth = np.maximum(lo, hi)

    window = min(MEDIAN_WINDOW, 2 * ((min(gh, gw) - 1) // 2) + 1)
    guess = med
    if window >= 3:
        guess = cv2.medianBlur(np.rint(med).astype(np.uint8), window).astype(np.float32)
    inliers = np.abs(med - guess).max(axis=2) <= INLIER_LEVELS
    if inliers.sum() < 6:
        inliers = np.ones((gh, gw), dtype=bool)

    ref = np.median(med[inliers], axis=0)
    near = np.abs(med - ref).max(axis=2) <= FLAT_LEVELS
    if near.mean() >= FLAT_SHARE:
        # One color to within a level: no fit needed (the project's own renders land here).
        return Background(
            _triple(ref), None, block, _noise(halfwidth, near), float(near.mean()), 0.0
        )

    yy, xx = np.mgrid[0:gh, 0:gw].astype(np.float64)
    u, v = (xx + 0.5) / gw - 0.5, (yy + 0.5) / gh - 0.5
    design = np.stack([np.ones_like(u), u, v, u * u, u * v, v * v], axis=-1).reshape(-1, 6)
    values = med.reshape(-1, 3).astype(np.float64)
    fitted = guess.reshape(-1, 3).astype(np.float64)
    for _ in range(3):
        sel = inliers.ravel()
        if sel.sum() >= 12:
            a = design[sel]
            coef = np.linalg.solve(a.T @ a + 1e-9 * np.eye(6), a.T @ values[sel])
            fitted = design @ coef
        err = np.abs(values - fitted).max(axis=1)
        spread = _MAD_TO_SIGMA * float(np.median(err[sel])) if sel.any() else 0.0
        limit = max(INLIER_LEVELS / 3, 4.0 * spread)
        inliers = (err <= limit).reshape(gh, gw)
        if inliers.sum() < 6:
            # Keep the six best-fitting blocks (all of them on a tiny picture).
            k = min(5, err.size - 1)
            inliers = (err <= np.partition(err, k)[k]).reshape(gh, gw)
    field = fitted.reshape(gh, gw, 3).astype(np.float32)
    inliers = _grow_paper(med, halfwidth, inliers)
    # What the quadratic misses (a spot of light), smoothed over neighbouring background blocks.
    m = inliers.astype(np.float32)
    resid = (med - field) * m[..., None]
    weight = cv2.GaussianBlur(m, (0, 0), 1.0, borderType=cv2.BORDER_REPLICATE)
    smooth = cv2.GaussianBlur(resid, (0, 0), 1.0, borderType=cv2.BORDER_REPLICATE)
    fade = np.clip(weight / 0.5, 0.0, 1.0)[..., None]
    field = field + smooth / np.maximum(weight, 1e-6)[..., None] * fade

    misfit = float(np.median(np.abs(med - field).max(axis=2)[inliers]))
    noise = _noise(halfwidth, inliers)
    reference = np.percentile(field[inliers], 95, axis=0)
    if np.ptp(field[inliers], axis=0).max() <= FLAT_LEVELS:
        ref = np.median(med[inliers], axis=0)
        return Background(_triple(ref), None, block, noise, float(inliers.mean()), misfit)
    return Background(_triple(reference), field, block, noise, float(inliers.mean()), misfit)


def _grow_paper(med: np.ndarray, halfwidth: np.ndarray, inliers: np.ndarray) -> np.ndarray:
    """The background blocks, grown by the plain blocks that continue them.

    Light need not fall off as a quadratic: the cusp of a spotlight, a
    vignette's corners. Blocks there stray from the fit and would be left out,
    and then their paper would read as a faint object. A block is paper all
    the same when it is plain (its spread no wider than PLAIN_SPREAD noise
    sigmas, plus a level: no edge crosses it) and its color is within
    GROW_LEVELS of a background block beside it; a shape's block differs from
    the paper beside it by its contrast, 20 levels or more for a shape a
    person sees easily. Growing repeats until no block joins.
    """
    spread = halfwidth.max(axis=2)
    noise = float(np.median(spread[inliers])) if inliers.any() else 0.0
    plain = spread <= PLAIN_SPREAD * noise + 1.0
    # Per axis: the blocks before and after each neighbour pair, and whether the
    # pair's colors are close (they do not change while growing).
    pairs = []
    for lo, hi, axis in (
        ((slice(None, -1), slice(None)), (slice(1, None), slice(None)), 0),
        ((slice(None), slice(None, -1)), (slice(None), slice(1, None)), 1),
    ):
        step = np.abs(np.diff(med, axis=axis)).max(axis=2) <= GROW_LEVELS
        pairs.append((lo, hi, plain[lo] & step, plain[hi] & step))
    grown = inliers.copy()
    for _ in range(sum(inliers.shape)):
        new = grown.copy()
        for lo, hi, joins_lo, joins_hi in pairs:
            new[lo] |= joins_lo & grown[hi]
            new[hi] |= joins_hi & grown[lo]
        if (new == grown).all():
            break
        grown = new
    return grown


def to_levels(values: np.ndarray) -> np.ndarray:
    """Float values as 8-bit levels: rounded half to even and saturated to 0..255.

    What np.clip(np.rint(values), 0, 255).astype(np.uint8) gives, in one pass:
    OpenCV's saturating conversion of the weighted sum 1 * values + 0 * values
    (exactly the values), three times faster than numpy's three passes (and
    cv2.add with a scalar, which takes a slow path).
    """
    return cv2.addWeighted(values, 1.0, values, 0.0, 0.0, dtype=cv2.CV_8U)


def _noise(spread: np.ndarray, inliers: np.ndarray) -> float:
    """Noise sigma of the background blocks (see the module docstring).

    Each block's spread is the wider of its two half-widths (median to the 16th
    and to the 84th percentile, one sigma each for Gaussian noise): noise on
    white paper is clipped at 255, which empties the upper half and would make
    a median absolute deviation read zero.
    """
    if not inliers.any():
        return 0.0
    return float(np.median(spread[inliers], axis=0).max())


def _triple(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))
