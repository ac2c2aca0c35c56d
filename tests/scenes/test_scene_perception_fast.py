"""The fast paths of perception compute exactly what the plain numpy code they replace does."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from curiobot.scenes.perception import (
    _PARTIAL_HIGH,
    _PARTIAL_LOW,
    _channel_max,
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
