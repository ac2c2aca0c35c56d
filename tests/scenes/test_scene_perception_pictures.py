"""Perception of pictures unlike the project's renders: paper, light, touching shapes,
categories across proportions, and pictures that are not flat shapes at all."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from curiobot.scenes.categories import category
from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.model import PerceivedScene, SceneError, load_scene, save_scene
from curiobot.scenes.palette import bgr_to_lab, color_bgr
from curiobot.scenes.perception import (
    PROCESS_MAX_PIXELS,
    canonical_shape_descriptor,
    match_truth,
    perceive,
    same_shape,
)
from curiobot.scenes.render import paint, render
from curiobot.scenes.shapes import outline


def _poly(points: list[tuple[float, float]], scale: float, angle: float, cx: float, cy: float):
    p = np.array(points, dtype=float)
    p = p - p.mean(axis=0)
    t = np.radians(angle)
    rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
    return p @ rot.T * scale + (cx, cy)


def _rect(aspect: float) -> list[tuple[float, float]]:
    return [(-1, -aspect), (1, -aspect), (1, aspect), (-1, aspect)]


def _paragram(shear: float, height: float) -> list[tuple[float, float]]:
    return [(-1, -height), (1 - shear, -height), (1, height), (-1 + shear, height)]


def _star(inner: float) -> list[tuple[float, float]]:
    t = np.pi / 2 + np.pi * np.arange(10) / 5
    r = np.where(np.arange(10) % 2 == 0, 1.0, inner)
    return list(zip(r * np.cos(t), r * np.sin(t), strict=True))


def test_a_class_of_any_proportions_is_one_shape_instance() -> None:
    # Rectangles from 2:1 to 3:1, parallelograms of several slants, stars fat
    # and thin: one instance each, three in all, and the known "star" matches.
    image = np.full((480, 640, 3), 255, np.uint8)
    kinds = {
        "rectangle": [_rect(a) for a in (0.5, 0.4, 0.33)],
        "parallelogram": [_paragram(s, h) for s, h in ((0.5, 0.45), (0.7, 0.35), (0.9, 0.5))],
        "star": [_star(r) for r in (0.38, 0.5, 0.6)],
    }
    truth = []
    for row, (name, shapes) in enumerate(kinds.items()):
        for col, pts in enumerate(shapes):
            cx, cy = 110 + 200 * col, 80 + 150 * row
            paint(image, _poly(pts, 34 + 8 * col, 37 * col + 11 * row, cx, cy), (40, 90, 200))
            truth.append((cx, cy, name))
    seen = perceive(image)
    assert len(seen.objects) == 9
    name = {}
    for o in seen.objects:
        name[o.id] = min(truth, key=lambda t: (t[0] - o.x) ** 2 + (t[1] - o.y) ** 2)[2]
    for a in seen.objects:
        assert category(a.shape_descriptor) == name[a.id]
        for b in seen.objects:
            assert (a.shape_instance == b.shape_instance) == (name[a.id] == name[b.id])
    star = next(o for o in seen.objects if name[o.id] == "star")
    assert same_shape(star.shape_descriptor, canonical_shape_descriptor("star"))


def _shapes_on(paper: tuple[int, int, int], light: np.ndarray | None = None) -> tuple:
    """A generated scene painted on colored paper, then lit by `light` (shapes too)."""
    truth = scene_for_seed(20, 3)
    image = np.empty((truth.height, truth.width, 3), np.uint8)
    image[:] = paper
    for o in truth.objects:
        paint(image, outline(o.shape, o.scale, o.rotation, o.x, o.y), color_bgr(o.color))
    if light is not None:
        image = np.clip(np.rint(image * light[..., None]), 0, 255).astype(np.uint8)
    return image, truth


def _assert_perfect(image: np.ndarray, truth) -> None:
    seen = perceive(image)
    assert len(seen.objects) == len(truth.objects)
    match = match_truth(seen, truth)
    assert sorted(match.values()) == [o.id for o in truth.objects]
    for a in seen.objects:
        ta = truth.object(match[a.id])
        for b in seen.objects:
            tb = truth.object(match[b.id])
            assert (a.color_instance == b.color_instance) == (ta.color == tb.color)
            assert (a.shape_instance == b.shape_instance) == (ta.shape == tb.shape)


@pytest.mark.parametrize("paper", [(205, 205, 205), (214, 232, 246), (250, 250, 250)])
def test_grey_and_cream_paper(paper: tuple[int, int, int]) -> None:
    _assert_perfect(*_shapes_on(paper))


def test_light_falling_off_across_the_picture() -> None:
    _, xx = np.mgrid[0:480, 0:640]
    light = 1.0 - 0.3 * xx / 639.0  # 30% darker on the right, shapes included
    _assert_perfect(*_shapes_on((255, 255, 255), light))


def test_pale_shapes_and_no_objects_in_noise() -> None:
    image = np.full((240, 320, 3), 255, np.uint8)
    pale = [(230, 234, 255), (255, 232, 232), (232, 255, 236)]  # contrast 21-25
    for i, color in enumerate(pale):
        cv2.circle(image, (60 + 100 * i, 80), 26, color, -1, cv2.LINE_AA)
        cv2.rectangle(image, (40 + 100 * i, 150), (85 + 100 * i, 190), color, -1)
    seen = perceive(image)
    assert len(seen.objects) == 6
    assert len({o.color_instance for o in seen.objects}) == 3
    assert len({o.shape_instance for o in seen.objects}) == 2
    # The same paper with noise of sigma 9 and no shapes: nothing is an object.
    rng = np.random.default_rng(5)
    noisy = np.clip(np.full((240, 320, 3), 200.0) + rng.normal(0, 9, (240, 320, 3)), 0, 255)
    with pytest.raises(SceneError, match="no objects"):
        perceive(noisy.astype(np.uint8))


def test_touching_shapes_of_different_colors_are_separated() -> None:
    image = np.full((200, 300, 3), 255, np.uint8)
    cv2.rectangle(image, (40, 60), (120, 140), (200, 60, 30), -1)
    cv2.circle(image, (160, 100), 40, (30, 30, 210), -1, cv2.LINE_AA)  # touches the square
    cv2.circle(image, (241, 100), 41, (30, 180, 60), -1, cv2.LINE_AA)  # and this one it
    seen = perceive(image)
    assert len(seen.objects) == 3
    assert len({o.color_instance for o in seen.objects}) == 3
    cats = sorted(category(o.shape_descriptor) or "?" for o in seen.objects)
    assert cats == ["circle", "circle", "square"]


def test_touching_shapes_of_one_color_split_at_the_neck() -> None:
    image = np.full((200, 300, 3), 255, np.uint8)
    for x in (80, 158):  # two discs touching at one point
        cv2.circle(image, (x, 100), 39, (40, 40, 180), -1, cv2.LINE_AA)
    cv2.rectangle(image, (200, 30), (260, 90), (40, 40, 180), -1)
    seen = perceive(image)
    assert len(seen.objects) == 3
    assert not any(o.uncertain for o in seen.objects)
    discs = [o for o in seen.objects if o.y > 95]
    assert len(discs) == 2 and discs[0].shape_instance == discs[1].shape_instance
    assert all(category(o.shape_descriptor) == "circle" for o in discs)


def test_an_uncertain_blob_is_kept_whole_and_said_so(tmp_path: Path) -> None:
    # Two squares sharing 55% of a side: a neck, but not a clear one.
    image = np.full((200, 300, 3), 255, np.uint8)
    cv2.rectangle(image, (60, 40), (140, 120), (40, 120, 40), -1)
    cv2.rectangle(image, (141, 76), (221, 156), (40, 120, 40), -1)
    seen = perceive(image)
    assert len(seen.objects) == 1 and seen.objects[0].uncertain
    assert any("may be several touching shapes" in n for n in seen.notes)
    path = tmp_path / "p.json"
    save_scene(seen, path)
    doc = json.loads(path.read_text())
    assert doc["objects"][0]["uncertain"] is True and doc["notes"] == list(seen.notes)
    back = load_scene(path)
    assert isinstance(back, PerceivedScene) and back.notes == seen.notes
    assert [o.uncertain for o in back.objects] == [True]


def test_a_photograph_is_not_flat_shapes() -> None:
    cbook = pytest.importorskip("matplotlib.cbook")
    with cbook.get_sample_data("grace_hopper.jpg") as fh:
        data = np.frombuffer(fh.read(), np.uint8)
    photo = cv2.imdecode(data, cv2.IMREAD_COLOR)
    with pytest.raises(SceneError, match="does not look like flat shapes"):
        perceive(photo)


def test_a_noise_field_and_specks_are_not_flat_shapes() -> None:
    rng = np.random.default_rng(2)
    with pytest.raises(SceneError, match="does not look like flat shapes"):
        perceive(rng.integers(0, 256, (300, 400, 3), dtype=np.uint8))
    specks = np.full((600, 800, 3), 255, np.uint8)
    ys, xs = rng.integers(2, 598, 3000), rng.integers(2, 798, 3000)
    specks[ys, xs] = (20, 20, 20)
    with pytest.raises(SceneError, match="specks"):
        perceive(specks)
    # Compressed, the specks ring, and they still are specks (no shapes to ring beside).
    ok, data = cv2.imencode(".jpg", specks, [cv2.IMWRITE_JPEG_QUALITY, 40])
    assert ok
    with pytest.raises(SceneError, match="more than 1100 specks"):
        perceive(cv2.imdecode(data, cv2.IMREAD_COLOR))


def test_very_large_pictures_are_perceived_at_a_bounded_resolution() -> None:
    truth = scene_for_seed(12, 8)
    big = render(truth, width=5120, height=3840)
    assert big.shape[0] * big.shape[1] > PROCESS_MAX_PIXELS
    seen = perceive(big)
    assert (seen.width, seen.height) == (5120, 3840)
    assert len(seen.objects) == 12
    assert any("reduced from 5120x3840" in n for n in seen.notes)
    k = 5120 / 640
    pts = sorted((round(o.x / k), round(o.y / k)) for o in seen.objects)
    assert pts == sorted((round(o.x), round(o.y)) for o in truth.objects)


def test_an_upright_rectangle_has_no_enclosing_triangle() -> None:
    # A traced upright rectangle's hull (corners trimmed by anti-aliasing). Its
    # parallel sides never meet: OpenCV's contraction to three corners fails and
    # returns a polygon through (-1, -1) whose area is by chance the hull's.
    from curiobot.scenes.descriptor import MAX_EXCESS, _corner_fits

    hull = np.array(
        [(37.125, 39.125), (37.125, 49.125), (36.625, 58.875), (36.375, 59.125),
         (3.875, 59.125), (3.375, 58.875), (3.375, 48.375), (3.625, 39.125),
         (3.875, 38.875), (36.875, 38.875)], np.float32,
    )  # fmt: skip
    excess, quad = _corner_fits(hull)
    assert excess[0] == MAX_EXCESS  # no triangle encloses it
    assert excess[1] < 0.01 and quad is not None  # a 4-gon does, closely


@pytest.mark.parametrize("apex", [(130, 100), (320, 240), (600, 60), (20, 460)])
def test_light_falling_off_from_a_point_is_paper_everywhere(apex: tuple[int, int]) -> None:
    # A spotlight: brightness falls off linearly with the distance from its
    # apex, a cone that no quadratic fits at its cusp; the paper there is
    # still paper, not a faint object.
    yy, xx = np.mgrid[0:480, 0:640].astype(np.float64)
    r = np.hypot(xx - apex[0], yy - apex[1])
    canvas = np.full((480, 640, 3), 245.0)
    cv2.rectangle(canvas, (300, 200), (340, 240), (120, 40, 20), -1)
    cv2.circle(canvas, (500, 380), 25, (30, 140, 230), -1, lineType=cv2.LINE_AA)
    canvas *= (1 - 0.3 * r / r.max())[..., None]
    seen = perceive(np.clip(np.rint(canvas), 0, 255).astype(np.uint8))
    assert sorted((round(o.x), round(o.y)) for o in seen.objects) == [(320, 220), (500, 380)]


def _plus(arm: float) -> list[tuple[float, float]]:
    a, b = arm, 1.0  # arms `arm` of the span wide
    return [
        (a, -b), (a, -a), (b, -a), (b, a), (a, a), (a, b),
        (-a, b), (-a, a), (-b, a), (-b, -a), (-a, -a), (-a, -b),
    ]  # fmt: skip


def _four_star(inner: float) -> list[tuple[float, float]]:
    t = np.pi / 4 * np.arange(8)
    r = np.where(np.arange(8) % 2 == 0, 1.0, inner)
    return list(zip(r * np.cos(t), r * np.sin(t), strict=True))


def test_thin_crosses_are_crosses_and_four_sharp_tips_a_star() -> None:
    # A plus sign with thin arms has a hull that is nearly a square through its
    # arm ends, as a four-pointed star's is through its tips; the flat arm ends
    # tell them apart, from 28 px (arms of 3.4 px) to 88 px.
    image = np.full((480, 640, 3), 255, np.uint8)
    truth = []
    for row, (name, shapes) in enumerate(
        (("cross", [_plus(w) for w in (0.12, 0.16, 0.24, 0.4)]),
         ("star", [_four_star(r) for r in (0.25, 0.4, 0.5, 0.35)]))
    ):  # fmt: skip
        for col, pts in enumerate(shapes):
            cx, cy = 90 + 150 * col, 120 + 220 * row
            paint(image, _poly(pts, 14 + 10 * col, 23 * col + 7, cx, cy), (40, 90, 200))
            truth.append((cx, cy, name))
    seen = perceive(image)
    assert len(seen.objects) == 8
    for o in seen.objects:
        name = min(truth, key=lambda t: (t[0] - o.x) ** 2 + (t[1] - o.y) ** 2)[2]
        assert category(o.shape_descriptor) == name, (o.x, o.y)


def test_pale_colors_a_person_tells_apart_are_two_colors() -> None:
    # Two pale tints 9 CIELAB units apart, on clean paper: their medians measure
    # exactly, so they are two colors; with noise of sigma 6 colors measure
    # less exactly, and the same two are one.
    pale = [(228, 232, 255), (240, 226, 250)]  # BGR: a pale peach and a pale pink
    lab = bgr_to_lab(np.array(pale, dtype=float))
    assert 8.0 < float(np.linalg.norm(np.subtract(lab[0], lab[1]))) < 10.0
    image = np.full((240, 320, 3), 255, np.uint8)
    for i, color in enumerate(pale * 2):
        cv2.circle(image, (50 + 70 * i, 120), 24, color, -1, cv2.LINE_AA)
    seen = perceive(image)
    assert len(seen.objects) == 4
    assert len({o.color_instance for o in seen.objects}) == 2
    rng = np.random.default_rng(3)
    noisy = np.clip(image + rng.normal(0, 6, image.shape), 0, 255).astype(np.uint8)
    seen = perceive(noisy)
    assert len(seen.objects) == 4
    assert len({o.color_instance for o in seen.objects}) == 1
