"""Checks of the fourth drawer itself (photos of paper cut-outs), not of perception.

Its truth must be sound before it can score anything: the same picture for the
same seed, outlines inside the frame and where the paint is, sizes in range, one
paint per colour name, and seams 0.5-2 px wide.
"""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest
from foreign_drawer import Drawn, Picture
from fourth_drawer import CONDITIONS, PALETTE, SHAPES, draw
from matplotlib.path import Path

SHAPE_NAMES = {
    "arrow",
    "circle",
    "cross",
    "heart",
    "hexagon",
    "moon",
    "octagon",
    "oval",
    "parallelogram",
    "pentagon",
    "rectangle",
    "square",
    "star",
    "trapezoid",
    "triangle",
}
SIZES = {"phone": (960, 1280), "phone_large": (1440, 1920)}


@pytest.fixture(scope="module")
def pictures() -> dict[str, Picture]:
    return {name: draw(name, 11) for name in CONDITIONS}


def _gap(a: np.ndarray, b: np.ndarray) -> float:
    """Least distance between two outlines, 0 when one reaches into the other
    (written afresh here rather than reusing the drawer's)."""
    if Path(b).contains_points(a).any() or Path(a).contains_points(b).any():
        return 0.0

    def to_segments(p: np.ndarray, q: np.ndarray) -> float:
        s0, s1 = q, np.roll(q, -1, axis=0)
        d = s1 - s0
        t = np.clip(((p[:, None] - s0[None]) * d[None]).sum(-1) / (d**2).sum(-1)[None], 0, 1)
        return float(
            np.linalg.norm(p[:, None] - (s0[None] + t[..., None] * d[None]), axis=-1).min()
        )

    return min(to_segments(a, b), to_segments(b, a))


def _mask(o: Drawn, shape: tuple[int, int], grow: int = 0) -> np.ndarray:
    m = np.zeros(shape, np.uint8)
    cv2.fillPoly(m, [np.round(o.polygon * 16).astype(np.int32)], 1, cv2.LINE_8, 4)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * abs(grow) + 1, 2 * abs(grow) + 1))
    if grow > 0:
        m = cv2.dilate(m, k)
    elif grow < 0:
        m = cv2.erode(m, k)
    return m.astype(bool)


def _lab(bgr: np.ndarray) -> np.ndarray:
    lab = cv2.cvtColor(np.uint8(np.clip(bgr, 0, 255)).reshape(1, 1, 3), cv2.COLOR_BGR2LAB)
    return lab.reshape(3).astype(np.float64) * [100 / 255, 1, 1]


def test_palette_names_and_shapes() -> None:
    assert set(SHAPES) == SHAPE_NAMES
    assert 10 <= len(PALETTE) <= 14
    labs = {name: _lab(np.array(rgb[::-1], dtype=np.float64)) for name, rgb in PALETTE.items()}
    for a, b in itertools.combinations(labs, 2):
        assert np.linalg.norm(labs[a] - labs[b]) > 25, (a, b)


@pytest.mark.parametrize("name", ["seams", "phone"])
def test_deterministic_per_seed(pictures: dict[str, Picture], name: str) -> None:
    first, again = pictures[name], draw(name, 11)
    assert np.array_equal(first.image, again.image)
    assert [(o.shape, o.color, o.x, o.y, o.size) for o in first.objects] == [
        (o.shape, o.color, o.x, o.y, o.size) for o in again.objects
    ]
    assert all(
        np.array_equal(a.polygon, b.polygon)
        for a, b in zip(first.objects, again.objects, strict=True)
    )


def test_seeds_and_conditions_differ(pictures: dict[str, Picture]) -> None:
    a, b, c = pictures["photo"], draw("photo", 12), pictures["shadows"]
    assert not np.array_equal(a.image, b.image)
    assert not np.array_equal(a.image, c.image)


def test_conditions_draw_pictures_with_sound_truth(pictures: dict[str, Picture]) -> None:
    for name, pic in pictures.items():
        h, w = SIZES.get(name, (480, 640))
        assert pic.image.shape == (h, w, 3) and pic.image.dtype == np.uint8, name
        assert pic.condition == name and pic.seed == 11
        assert 8 <= len(pic.objects) <= 30, name
        scale = w / 640
        for o in pic.objects:
            assert o.shape in SHAPE_NAMES and o.color in PALETTE
            p = o.polygon
            assert p.ndim == 2 and p.shape[1] == 2 and len(p) >= 4
            # A margin from the edge (the drawer keeps 12 px at 640).
            assert (
                p.min() >= 10 * scale
                and (p.max(0) <= [w - 1 - 10 * scale, h - 1 - 10 * scale]).all()
            )
            hull = cv2.convexHull(p.astype(np.float32)).reshape(-1, 2)
            extent = float(np.linalg.norm(hull[:, None] - hull[None], axis=-1).max())
            assert o.size == pytest.approx(extent, abs=0.05)
            assert 29 * scale <= o.size <= 91 * scale, (name, o.shape, o.size / scale)
            m = cv2.moments(p.astype(np.float32))
            assert (o.x, o.y) == pytest.approx((m["m10"] / m["m00"], m["m01"] / m["m00"]), abs=0.05)


def test_objects_apart_except_seams(pictures: dict[str, Picture]) -> None:
    for name, pic in pictures.items():
        scale = pic.image.shape[1] / 640
        for a, b in itertools.combinations(pic.objects, 2):
            if np.hypot(a.x - b.x, a.y - b.y) > (a.size + b.size) / 2 + 10 * scale:
                continue
            gap = _gap(a.polygon, b.polygon)
            if name == "seams" and gap < 3:
                continue  # checked below
            assert gap >= 5.5 * scale, (name, a.shape, b.shape, gap)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_seams_are_half_to_two_pixels_between_one_paint(seed: int) -> None:
    pic = draw("seams", seed)
    seams = 0
    for a, b in itertools.combinations(pic.objects, 2):
        if np.hypot(a.x - b.x, a.y - b.y) > (a.size + b.size) / 2 + 10:
            continue
        gap = _gap(a.polygon, b.polygon)
        if gap < 5.5:
            assert a.color == b.color, (a.shape, b.shape)
            assert 0.5 <= gap <= 2.0, (a.shape, b.shape, gap)
            seams += 1
    assert seams >= 3


@pytest.mark.parametrize("seed", [0, 1])
def test_one_paint_per_name_and_truth_on_the_paint(seed: int) -> None:
    """On the clean photo: same name, same colour inside; names clearly apart; and
    each outline encloses paint that differs from the paper just outside it."""
    pic = draw("photo", seed)
    hw = pic.image.shape[:2]
    img = pic.image.astype(np.float64)
    medians: dict[str, list[np.ndarray]] = {}
    for o in pic.objects:
        inner = _mask(o, hw, -2)
        ring = _mask(o, hw, 5) & ~_mask(o, hw, 2)
        if inner.sum() < 10:
            continue
        inside = np.median(img[inner], axis=0)
        medians.setdefault(o.color, []).append(inside)
        assert np.linalg.norm(_lab(inside) - _lab(np.median(img[ring], axis=0))) > 20, o.color
    for name, values in medians.items():
        spread = np.ptp(np.array(values), axis=0).max() if len(values) > 1 else 0.0
        assert spread <= 14, (name, spread)
    means = {name: np.mean(v, axis=0) for name, v in medians.items()}
    for a, b in itertools.combinations(means, 2):
        assert np.linalg.norm(_lab(means[a]) - _lab(means[b])) > 20, (a, b)


def test_perspective_truth_follows_the_warp(pictures: dict[str, Picture]) -> None:
    """The keystoned outlines still sit on the paint: inside is uniform, and the
    outline's edge is where the picture changes most."""
    pic = pictures["perspective"]
    hw = pic.image.shape[:2]
    img = pic.image.astype(np.float64)
    for o in pic.objects:
        inner, outer = _mask(o, hw, -2), _mask(o, hw, 5) & ~_mask(o, hw, 2)
        if inner.sum() < 10:
            continue
        inside, outside = np.median(img[inner], axis=0), np.median(img[outer], axis=0)
        assert np.linalg.norm(_lab(inside) - _lab(outside)) > 20
        # Mostly paint inside and paper outside (a misplaced outline would mix them).
        near_in = np.linalg.norm(img[inner] - inside, axis=1) < np.linalg.norm(
            img[inner] - outside, axis=1
        )
        near_out = np.linalg.norm(img[outer] - outside, axis=1) < np.linalg.norm(
            img[outer] - inside, axis=1
        )
        assert near_in.mean() > 0.97 and near_out.mean() > 0.97, o.shape


def test_casts_keep_names_apart() -> None:
    for seed in (0, 1):
        pic = draw("white_balance", seed)
        img = pic.image.astype(np.float64)
        by_name: dict[str, list[np.ndarray]] = {}
        for o in pic.objects:
            inner = _mask(o, img.shape[:2], -2)
            if inner.sum() >= 10:
                by_name.setdefault(o.color, []).append(np.median(img[inner], axis=0))
        means = {k: np.mean(v, axis=0) for k, v in by_name.items()}
        for a, b in itertools.combinations(means, 2):
            assert np.linalg.norm(_lab(means[a]) - _lab(means[b])) > 12, (seed, a, b)


def test_unknown_condition_is_refused() -> None:
    with pytest.raises(ValueError):
        draw("sketch", 0)
