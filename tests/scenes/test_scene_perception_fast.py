"""The fast paths of perception compute exactly what the plain numpy code they replace does."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from curiobot.scenes.background import Background, to_levels
from curiobot.scenes.descriptor import (
    CONTACT_PIXELS,
    OUTLINE_UPSAMPLE,
    SMOOTH_PIXELS,
    Outline,
    _between,
    _encloses_each,
    _quad_angles,
    _round6,
    notch_features,
    notches,
    polygon_defects,
    trace,
)
from curiobot.scenes.perception import (
    _PARTIAL_HIGH,
    _PARTIAL_LOW,
    COLOR_TOLERANCE,
    _channel_max,
    _components,
    _coverage,
    _nearest_center,
    _nearest_deviation,
    histogram_percentile,
)


@pytest.mark.parametrize("q", [0.0, 12.3, 50.0, 90.0, 99.5, 100.0])
def test_histogram_percentile_is_numpys_to_the_last_bit(q: float) -> None:
    rng = np.random.default_rng(int(q * 10))
    for _ in range(300):
        n = int(rng.integers(1, 2000))
        values = rng.integers(0, int(rng.integers(1, 256)), n).astype(np.uint8)
        got = histogram_percentile(np.bincount(values, minlength=256), q)
        assert type(got) is float
        assert got == float(np.percentile(values, q))


def test_histogram_percentile_interpolates_between_levels() -> None:
    counts = np.zeros(256, np.int64)
    counts[[10, 20]] = 1  # two values: the median lies half way
    assert histogram_percentile(counts, 50.0) == 15.0
    assert histogram_percentile(counts, 75.0) == 17.5


@pytest.mark.parametrize("dtype", [np.uint8, np.float32])
def test_channel_max_is_numpys_max_over_channels(dtype: type) -> None:
    rng = np.random.default_rng(3)
    for h, w in [(1, 1), (1, 7), (5, 1), (13, 17), (480, 640)]:
        image = (rng.random((h, w, 3)) * 255).astype(dtype)
        got = _channel_max(image)
        assert got.dtype == image.dtype and got.shape == (h, w)
        assert np.array_equal(got, image.max(axis=2))
    # A view with strides (a slice of a larger picture) reads the same.
    big = (rng.random((30, 40, 3)) * 255).astype(dtype)
    assert np.array_equal(_channel_max(big[3:20, 5:33]), big[3:20, 5:33].max(axis=2))


def test_bbdt_components_are_the_default_ones() -> None:
    """Perception labels components with BBDT for its faster stats: same labels, same stats."""
    rng = np.random.default_rng(4)
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)  # as perception runs it
    try:
        for i in range(400):
            h, w = (int(v) for v in rng.integers(1, 70, 2))
            mask = (rng.random((h, w)) < rng.uniform(0.05, 0.7)).astype(np.uint8)
            if i % 2:
                mask = cv2.dilate(mask, np.ones((2, 2), np.uint8))
            n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
            n2, labels2, stats2, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
                mask, 8, cv2.CV_32S, cv2.CCL_BBDT
            )
            assert n2 == n
            assert np.array_equal(labels2, labels)
            assert np.array_equal(stats2, stats)
    finally:
        cv2.setNumThreads(threads)


def test_partial_coverage_bounds_are_numpys_strict_float32_ones() -> None:
    rng = np.random.default_rng(5)
    edges = np.array([0.15, 0.85], np.float32)
    near = np.concatenate(
        [edges, np.nextafter(edges, np.float32(0)), np.nextafter(edges, np.float32(1))]
    )
    alpha = rng.random((60, 70)).astype(np.float32)
    pick = rng.random(alpha.shape) < 0.5
    alpha[pick] = rng.choice(near, int(pick.sum()))
    want = int(np.count_nonzero((alpha > 0.15) & (alpha < 0.85)))
    assert cv2.countNonZero(cv2.inRange(alpha, _PARTIAL_LOW, _PARTIAL_HIGH)) == want


def _numpy_notch_features(
    outline: Outline, contact: np.ndarray | None, dent: float
) -> tuple[float, float]:
    """notch_features as numpy arrays compute it (polygon_defects, then notches)."""
    f = OUTLINE_UPSAMPLE
    simple = cv2.approxPolyDP(outline.contour, SMOOTH_PIXELS * f, True)
    if len(simple) < 4:
        return 0.0, 0.0
    idx = cv2.convexHull(simple, returnPoints=False)
    depths, areas, deepest = polygon_defects(simple, idx)
    depths, areas = depths / f, areas / (f * f)
    if contact is not None and len(depths):
        r = np.clip(np.rint((deepest[:, 1] + 0.5) / f - 0.5).astype(int), 0, contact.shape[0] - 1)
        c = np.clip(np.rint((deepest[:, 0] + 0.5) / f - 0.5).astype(int), 0, contact.shape[1] - 1)
        shallow = depths < CONTACT_PIXELS + dent
        depths = np.where((contact[r, c] > 0) & shallow, 0.0, depths)
    count = notches(depths, areas, outline.hull_area, dent)
    return float(count), float(areas.max(initial=0.0)) / outline.hull_area


def test_notch_features_are_the_numpy_computation() -> None:
    rng = np.random.default_rng(6)
    checked = 0
    for i in range(300):
        # A wobbly star of 3..9 points, rendered as a coverage map.
        k = int(rng.integers(3, 10))
        size = int(rng.integers(24, 90))
        ang = np.sort(rng.uniform(0, 2 * np.pi, 2 * k))
        rad = np.where(
            np.arange(2 * k) % 2, rng.uniform(0.2, 0.5, 2 * k), rng.uniform(0.6, 1.0, 2 * k)
        )
        poly = np.stack([np.cos(ang) * rad, np.sin(ang) * rad], axis=1) * size * 0.45 + size / 2
        canvas = np.zeros((size * 8, size * 8), np.uint8)
        cv2.fillPoly(canvas, [np.rint(poly * 8).astype(np.int32)], 255)
        alpha = (
            cv2.resize(canvas, (size, size), interpolation=cv2.INTER_AREA).astype(np.float32) / 255
        )
        outline = trace(alpha)
        if outline is None:
            continue
        contact = None
        if i % 2:
            contact = (rng.random((size, size)) < 0.3).astype(np.uint8)
        dent = [0.0, 0.7, 2.0][i % 3]
        assert notch_features(outline, contact, dent) == _numpy_notch_features(
            outline, contact, dent
        )
        checked += 1
    assert checked > 250


def test_components_are_scipys_numbered_by_first_appearance() -> None:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    rng = np.random.default_rng(7)
    for _ in range(200):
        n = int(rng.integers(1, 60))
        pairs = rng.integers(0, n, (int(rng.integers(0, 2 * n)), 2))
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        _, labels = connected_components(graph, directed=False)
        numbers: dict[int, int] = {}
        want = [numbers.setdefault(int(label), len(numbers)) for label in labels]
        assert _components(n, pairs) == want
    assert _components(4, np.array([[3, 1], [2, 0]])) == [0, 1, 0, 1]
    assert _components(3, np.zeros((0, 2), int)) == [0, 1, 2]


def test_background_field_is_rounded_half_to_even_and_saturated() -> None:
    rng = np.random.default_rng(8)
    blocks = (rng.random((6, 9, 3)) * 300 - 20).astype(np.float32)
    blocks[0, 0] = (0.5, 1.5, 254.5)  # halves round to even
    bg = Background((255.0, 255.0, 255.0), blocks, 16, 1.0, 1.0, 0.0)
    field = bg.field(90, 140)
    full = cv2.resize(blocks, (9 * 16, 6 * 16), interpolation=cv2.INTER_LINEAR)
    want = np.clip(np.rint(full[:90, :140]), 0, 255).astype(np.uint8)
    assert field.dtype == np.uint8 and field.flags["C_CONTIGUOUS"]
    assert np.array_equal(field, want)
    assert (field == 0).any() and (field == 255).any()  # both ends saturate


def _loop_quad_angles(quad: np.ndarray) -> tuple[float, float, float]:
    """The 4-gon's angles as a loop over its sides computes them."""
    pts = [(float(x), float(y)) for x, y in quad]
    ang = [
        math.degrees(math.atan2(pts[(i + 1) % 4][1] - pts[i][1], pts[(i + 1) % 4][0] - pts[i][0]))
        for i in range(4)
    ]

    def between(a: float, b: float) -> float:
        d = abs(a - b) % 180.0
        return min(d, 180.0 - d)

    pa, pb = between(ang[0], ang[2]), between(ang[1], ang[3])
    skew = max(abs(90.0 - between(ang[i], ang[(i + 1) % 4])) for i in range(4))
    return (min(pa, pb), max(pa, pb), skew)


def test_quad_angles_are_the_loop_over_sides() -> None:
    rng = np.random.default_rng(9)
    for _ in range(500):
        quad = (rng.random((4, 2)) * 100).astype(np.float32)
        assert _quad_angles(quad) == _loop_quad_angles(quad)
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], np.float32)
    assert _quad_angles(square) == (0.0, 0.0, 0.0)
    assert _quad_angles(None) == (90.0, 90.0, 90.0)
    assert _between(10.0, 190.0) == 0.0 and _between(0.0, 100.0) == 80.0


def test_color_groups_of_few_objects_are_those_of_the_tree() -> None:
    import curiobot.scenes.perception as perception

    rng = np.random.default_rng(10)
    for _ in range(100):
        n = int(rng.integers(1, 60))
        # Clusters of colors, some pairs right at the tolerance.
        centers = rng.uniform(-60, 60, (max(1, n // 4), 3))
        values = centers[rng.integers(0, len(centers), n)] + rng.normal(0, 5, (n, 3))
        values[0] = values[-1] + (COLOR_TOLERANCE, 0.0, 0.0)
        rows = [tuple(v) for v in values.tolist()]
        few = perception._group_colors(rows)
        saved = perception._ALL_PAIRS
        perception._ALL_PAIRS = 0  # the k-d tree's candidates
        try:
            assert perception._group_colors(rows) == few
        finally:
            perception._ALL_PAIRS = saved
    lab = [(50.0, 0.0, 0.0), (80.0, 0.0, 0.0), (50.0, 9.9, 0.0), (50.0, 20.0, 0.0)]
    assert perception._group_colors(lab) == [0, 1, 0, 2]


def test_nearest_deviation_is_the_broadcast_one() -> None:
    rng = np.random.default_rng(11)
    for n, k, dtype in [
        (1, 1, np.uint8),
        (50, 2, np.uint8),
        (3000, 6, np.float32),
        (7, 3, np.float32),
    ]:
        samples = (rng.random((n, 3)) * 255).astype(dtype)
        centers = (rng.random((k, 3)) * 255).astype(np.float32)
        d = np.abs(samples.reshape(-1, 1, 3).astype(np.float32) - centers[None])
        want = d.max(axis=2).min(axis=1)
        got = _nearest_deviation(samples, centers)
        assert got.dtype == np.float32 and np.array_equal(got, want)


def test_nearest_center_is_argmin_and_min_over_centers() -> None:
    rng = np.random.default_rng(12)
    for h, w, k in [(1, 1, 1), (9, 13, 2), (40, 50, 6)]:
        image = (rng.random((h, w, 3)) * 255).astype(np.float32)
        centers = (rng.random((k, 3)) * 255).astype(np.float32)
        if k > 1:
            centers[1] = centers[0]  # a tie: the first center wins, as argmin's
        d = np.abs(image[:, :, None, :] - centers[None, None]).max(axis=3)
        nearest, deviation = _nearest_center(image, centers)
        assert np.array_equal(nearest, d.argmin(axis=2))
        assert deviation.dtype == np.float32 and np.array_equal(deviation, d.min(axis=2))
        if k > 1:
            assert not (nearest == 1).any()


def test_to_levels_rounds_half_to_even_and_saturates() -> None:
    x = np.array(
        [[[0.5, 1.5, 2.5], [254.5, 255.5, -0.5]], [[-3.2, 300.0, 127.49999], [7.5, 1e6, -1e6]]],
        np.float32,
    )
    assert np.array_equal(to_levels(x), np.clip(np.rint(x), 0, 255).astype(np.uint8))
    assert to_levels(x).ravel().tolist() == [0, 2, 2, 254, 255, 0, 0, 255, 127, 8, 255, 0]
    rng = np.random.default_rng(13)
    y = (rng.random((37, 53, 3)) * 300 - 20).astype(np.float32)
    assert np.array_equal(to_levels(y), np.clip(np.rint(y), 0, 255).astype(np.uint8))


def _plain_encloses(polygon: np.ndarray, points: np.ndarray, slack: float = 0.01) -> bool:
    """One polygon against its points, vertex by vertex and edge by edge."""
    a = polygon.reshape(-1, 2).astype(np.float64)
    area2 = sum(
        a[i, 0] * a[i - len(a) + 1, 1] - a[i - len(a) + 1, 0] * a[i, 1] for i in range(len(a))
    )
    sign = 1.0 if area2 >= 0 else -1.0
    for px, py in points.reshape(-1, 2).astype(np.float64):
        for i in range(len(a)):
            (ax, ay), (bx, by) = a[i], a[(i + 1) % len(a)]
            ex, ey = bx - ax, by - ay
            inside = sign * ((py - ay) * ex - (px - ax) * ey) / max(math.hypot(ex, ey), 1e-12)
            if inside < -slack:
                return False
    return True


def test_batched_enclosure_is_the_plain_test_polygon_by_polygon() -> None:
    """Many k-gon fits against their hulls at once: the same answers as one at a time."""
    rng = np.random.default_rng(5)
    polygons, points, expected = [], [], []
    for _ in range(400):
        pts = (rng.normal(size=(int(rng.integers(3, 30)), 2)) * rng.uniform(2, 40)).astype(
            np.float32
        )
        hull = cv2.convexHull(pts)
        k = int(rng.integers(3, 9))
        fit = hull if len(hull) <= k else cv2.approxPolyN(hull, k)
        if rng.random() < 0.3:  # a polygon that leaves points out
            fit = (fit.astype(np.float64) * 0.95).astype(np.float32)
        if rng.random() < 0.2:  # the other orientation
            fit = fit[::-1]
        polygons.append(fit.reshape(-1, 2))
        points.append(hull)
        expected.append(_plain_encloses(fit, hull))
    assert 50 < sum(expected) < 350  # both answers are exercised
    assert _encloses_each(polygons, points) == expected
    # One hull's fits share its points (as the corner fits pass them): the same answers.
    shared, fits, expected = [], [], []
    for hull in points[:100]:
        for k in range(3, 9):
            fit = hull if len(hull) <= k else cv2.approxPolyN(hull, k)
            if rng.random() < 0.3:
                fit = (fit.astype(np.float64) * 0.95).astype(np.float32)
            shared.append(hull)
            fits.append(fit.reshape(-1, 2))
            expected.append(_plain_encloses(fit, hull))
    assert 50 < sum(expected) < len(expected) - 50
    assert _encloses_each(fits, shared) == expected


def test_rounding_all_descriptors_at_once_is_pythons_round() -> None:
    rng = np.random.default_rng(6)
    # Values of every magnitude a descriptor has, and values a hair either side of
    # a half in the sixth decimal, where numpy's rint(v * 1e6) / 1e6 can differ.
    wide = rng.uniform(-2.0, 2.0, 4000) * 10.0 ** rng.integers(-8, 4, 4000)
    k = rng.integers(0, 10**7, 4000)
    halves = (k + 0.5) / 1e6
    edges = np.concatenate([halves, np.nextafter(halves, 0), np.nextafter(halves, 1)])
    values = np.concatenate([wide, edges, -edges, [0.0, -0.0, 1.0, 0.786637500000001]])
    rows = values[: len(values) // 8 * 8].reshape(-1, 8).tolist()
    got = _round6([tuple(r) for r in rows])
    want = [[round(v, 6) for v in r] for r in rows]
    assert got == want
    # numpy alone is not Python's round here: the test covers the near-half fallback.
    assert (np.rint(np.array(rows) * 1e6) / 1e6).tolist() != want


def test_a_square_morphology_twice_is_one_by_the_wider_square() -> None:
    """Perception erodes and dilates by 5 x 5 and 7 x 7 squares where it means 3 x 3
    two or three times (OpenCV's `iterations`, at twice the cost)."""
    rng = np.random.default_rng(7)
    square = np.ones((3, 3), np.uint8)
    for _ in range(300):
        h, w = (int(v) for v in rng.integers(1, 40, 2))
        mask = (rng.random((h, w)) < rng.random()).astype(np.uint8)
        for times in (2, 3):
            wide = np.ones((2 * times + 1,) * 2, np.uint8)
            assert np.array_equal(cv2.erode(mask, square, iterations=times), cv2.erode(mask, wide))
            assert np.array_equal(
                cv2.dilate(mask, square, iterations=times), cv2.dilate(mask, wide)
            )


def test_coverage_looked_up_per_level_is_the_division() -> None:
    rng = np.random.default_rng(8)
    for depth in [12.0, 37.25, 99.9, 173.4, 254.0, *rng.uniform(12, 255, 20).tolist()]:
        levels = rng.integers(0, 256, (31, 17)).astype(np.uint8)[:, 2:]  # a view, as a box is
        want = np.minimum(np.divide(levels, np.float32(depth), dtype=np.float32), np.float32(1.0))
        got = _coverage(levels, depth)
        assert got.dtype == np.float32 and np.array_equal(got, want)
        smooth = levels.astype(np.float32) * np.float32(0.97)  # a lit picture's float contrast
        want = np.minimum(np.divide(smooth, np.float32(depth)), np.float32(1.0))
        assert np.array_equal(_coverage(smooth, depth), want)
