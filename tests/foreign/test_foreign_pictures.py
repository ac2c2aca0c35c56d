"""Perception on pictures from three independent drawers, per condition.

A quick regression guard: SCENES pictures per condition (fewer at 1920 x 1080),
seeds apart from the ones the sweep script reports on. The full measurement,
hundreds of pictures per condition, is `python tests/foreign/sweep.py
[--drawer second]`.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import second_drawer
import third_drawer
from foreign_drawer import CONDITIONS, draw, polygon_distance
from foreign_score import judge

from curiobot.scenes.perception import perceive

#: Pictures per condition in this test, and how many of them must be perfect.
SCENES = 10
PERFECT = 9
#: The seeds used here (the sweep's start at 0).
FIRST_SEED = 5000


@pytest.mark.parametrize("condition", [c for c in CONDITIONS if c != "large"])
def test_condition(condition: str) -> None:
    results = {
        seed: judge(draw(condition, seed)) for seed in range(FIRST_SEED, FIRST_SEED + SCENES)
    }
    bad = {seed: problems[:3] for seed, problems in results.items() if problems}
    assert SCENES - len(bad) >= PERFECT, bad


def test_large_pictures() -> None:
    results = {seed: judge(draw("large", seed)) for seed in range(FIRST_SEED, FIRST_SEED + 3)}
    bad = {seed: problems[:3] for seed, problems in results.items() if problems}
    assert not bad, bad


#: The drawers written later, blind to perception and to the drawers before them.
LATER_DRAWERS = {"second": second_drawer, "third": third_drawer}


@pytest.mark.parametrize(
    ("drawer", "condition"),
    [(d, c) for d, m in LATER_DRAWERS.items() for c in m.CONDITIONS if c != "large"],
)
def test_condition_of_a_later_drawer(drawer: str, condition: str) -> None:
    draw_later = LATER_DRAWERS[drawer].draw
    results = {
        seed: judge(draw_later(condition, seed)) for seed in range(FIRST_SEED, FIRST_SEED + SCENES)
    }
    bad = {seed: problems[:3] for seed, problems in results.items() if problems}
    assert SCENES - len(bad) >= PERFECT, bad


@pytest.mark.parametrize("drawer", list(LATER_DRAWERS))
def test_large_pictures_of_a_later_drawer(drawer: str) -> None:
    draw_later = LATER_DRAWERS[drawer].draw
    results = {seed: judge(draw_later("large", seed)) for seed in range(FIRST_SEED, FIRST_SEED + 2)}
    bad = {seed: problems[:3] for seed, problems in results.items() if problems}
    assert not bad, bad


def test_the_drawer_draws_what_it_says() -> None:
    # The drawer itself: every condition gives objects, deterministic pictures,
    # and touching neighbours only in the gaps condition.
    for condition in CONDITIONS:
        a, b = draw(condition, 3), draw(condition, 3)
        assert (a.image == b.image).all() and len(a.objects) >= 8
    big = draw("large", 1)
    assert big.image.shape == (1080, 1920, 3) and len(big.objects) == 60
    for later in LATER_DRAWERS.values():
        for condition in later.CONDITIONS:
            a, b = later.draw(condition, 3), later.draw(condition, 3)
            assert (a.image == b.image).all() and len(a.objects) >= 8
        assert later.draw("large", 1).image.shape == (1080, 1920, 3)


@pytest.mark.parametrize("seed", [8, 11, 30, 33, 50, 52, 71, 92])
def test_touching_shapes_keep_their_shapes(seed: int) -> None:
    # Pictures of the sweep where touching neighbours once changed a shape's
    # notches (a neighbour's corner left at a cut, a seam's bite) or where two
    # shapes of one color a fraction of a pixel apart were read as one.
    assert judge(draw("gaps", seed)) == []


@pytest.mark.parametrize("seed", [108, 143, 178, 280, 451, 499])
def test_jpeg_ringing_is_neither_specks_nor_objects(seed: int) -> None:
    # Low-quality JPEGs whose edges ring in hundreds of faint specks, once
    # counted as "specks, not shapes" and refused (143, 280); whose ringing
    # halo was an object of its own (178); whose blurred tip came off its
    # shape as an object (108); whose small ringing blobs beside a strong
    # edge were a little above the ringing margin (451, 499).
    assert judge(draw("jpeg", seed)) == []


@pytest.mark.parametrize("seed", [23, 54, 533, 547, 577])
def test_jpeg_outlines_are_read_from_luma(seed: int) -> None:
    # JPEGs whose yellow, orange or pink shapes had outlines dented by the
    # subsampled color's blocks (trapezoids and parallelograms read as hearts)
    # while traced from the largest channel; luma keeps them sharp.
    assert judge(draw("jpeg", seed)) == []


def _pale_shapes_in_a_poor_jpeg(
    quality: int, seed: int
) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Lavender, light blue and light pink boxes beside a navy square and a red disc,
    JPEG-compressed; and the pale boxes' centers."""
    rng = np.random.default_rng(seed)
    image = np.full((240, 320, 3), 255, np.uint8)
    cv2.rectangle(image, (20, 20), (70, 70), (90, 30, 20), -1, cv2.LINE_AA)
    cv2.circle(image, (260, 190), 26, (30, 30, 200), -1, cv2.LINE_AA)
    centers = [(160, 60), (110, 170), (230, 80)]
    pale = [(235, 190, 215), (240, 200, 170), (200, 190, 245)]
    for center, color in zip(centers, pale, strict=True):
        size = (int(rng.integers(40, 70)), int(rng.integers(25, 45)))
        box = cv2.boxPoints((center, size, float(rng.uniform(0, 180))))
        cv2.fillPoly(image, [np.round(box * 16).astype(np.int32)], color, cv2.LINE_AA, shift=4)
    _, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, quality])
    return cv2.imdecode(data, cv2.IMREAD_COLOR), centers


@pytest.mark.parametrize(("quality", "seed"), [(35, 12), (35, 17), (38, 0), (41, 4), (41, 22)])
def test_a_pale_shapes_jpeg_fringe_is_not_an_object(quality: int, seed: int) -> None:
    # A pale shape rings in a fringe of the opposite hue (yellowish beside
    # lavender) 10-20 levels from the paper, where JPEG is poorest: no strong
    # edge is near, but the fringe is as faint beside the pale edge as the
    # ringing beside a strong one, in proportion; once 1-3 extra objects.
    image, centers = _pale_shapes_in_a_poor_jpeg(quality, seed)
    seen = perceive(image).objects
    assert len(seen) == 5, [(round(o.x), round(o.y)) for o in seen]
    for x, y in centers:  # the pale shapes themselves stay
        assert min(np.hypot(o.x - x, o.y - y) for o in seen) < 3


def test_a_pale_shapes_thin_parts_beside_strong_ones_are_not_ringing() -> None:
    # An uncompressed picture (the third drawer's gaps, seed 29) whose light
    # pink star points and moon tips, 3-15 px from yellow and purple shapes,
    # were 0.5% of the pixels there: they set a "ringing" level of 63, and
    # all three light pink shapes were dropped as ringing.
    assert judge(third_drawer.draw("gaps", 29)) == []


@pytest.mark.parametrize("seed", [16, 103, 152])
def test_shapes_of_medium_contrast_beside_strong_ones_are_not_ringing(seed: int) -> None:
    # Grey paper, where a slate shape (contrast about 90) lies within 15 px of
    # a strong edge: it once set the ringing level itself, and was dropped.
    assert judge(draw("paper", seed)) == []


def test_outlines_that_cross_overlap_though_no_vertex_is_inside() -> None:
    triangle = np.array([[0.0, 10.0], [10.0, -10.0], [20.0, 10.0]])
    bar = np.array([[-5.0, 0.0], [25.0, 0.0], [25.0, 3.0], [-5.0, 3.0]])
    assert polygon_distance(triangle, bar) < -3.0
    assert polygon_distance(triangle, bar + np.array([0.0, 30.0])) == pytest.approx(20.0)


@pytest.mark.parametrize(
    ("condition", "seed"), [("gradient", 210), ("gradient", 350), ("gradient", 241)]
)
def test_uneven_light_and_thin_parts(condition: str, seed: int) -> None:
    # A spotlight's cusp and a vignette's corner that no quadratic fits, once
    # faint objects (210, 350); a small arrow whose thin shaft erodes away
    # between its full pixels, once split in two along a "seam" (241).
    assert judge(draw(condition, seed)) == []


def test_neck_split_leaves_each_shape_its_corners() -> None:
    """Parts split at a neck keep the corners beside it: cores reach down to the neck's level."""
    # A parallelogram a pixel from a larger shape of its color: with cores at
    # half the inscribed radius, that shape's corner beside the neck went to
    # the parallelogram's nearer core, and the parallelogram read as an arrow.
    assert judge(draw("gaps", 193)) == []


@pytest.mark.parametrize("seed", [261])
def test_split_of_a_seam_keeps_each_shape_its_tip(seed: int) -> None:
    """Two same-color shapes a pixel apart: the cut follows the light line, not the nearest core."""
    # A moon's tip, too thin for its fully covered core, was given to the
    # pentagon beside it (its core was nearer), which then read with a notch.
    assert judge(draw("gaps", seed)) == []
