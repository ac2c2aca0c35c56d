"""Perception from pixels: the 200-scene round trip, descriptors, open vocabulary, bad input."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from curiobot.scenes.categories import category
from curiobot.scenes.generator import scale_range, scene_for_seed
from curiobot.scenes.model import Scene, SceneError, SceneObject
from curiobot.scenes.palette import EXTENDED_COLORS, color_bgr, color_lab, delta_e
from curiobot.scenes.perception import (
    SHAPE_FEATURES,
    SHAPE_TOLERANCES,
    canonical_color_value,
    canonical_shape_descriptor,
    match_truth,
    perceive,
    perceive_file,
    same_color,
    same_shape,
)
from curiobot.scenes.relations import regions, relations
from curiobot.scenes.render import paint, render, write_png
from curiobot.scenes.shapes import SHAPES, outline


def _round_trip_failures(seed: int) -> tuple[list[str], float]:
    m = 12 + seed % 19  # 12..30 objects
    truth = scene_for_seed(m, seed, palette="extended" if seed % 2 else "default")
    seen = perceive(render(truth))
    problems: list[str] = []
    if len(seen.objects) != m:
        return [f"seed {seed}: found {len(seen.objects)} of {m} objects"], float("inf")
    match = match_truth(seen, truth)
    if sorted(match.values()) != list(range(m)):
        problems.append(f"seed {seed}: nearest-centroid match is not one to one")
    by_id = {o.id: o for o in truth.objects}
    worst = max(
        np.hypot(o.x - by_id[match[o.id]].x, o.y - by_id[match[o.id]].y) for o in seen.objects
    )
    for a, b in itertools.combinations(seen.objects, 2):
        ta, tb = by_id[match[a.id]], by_id[match[b.id]]
        if (a.color_instance == b.color_instance) != (ta.color == tb.color):
            problems.append(
                f"seed {seed}: color grouping of {ta.color} {ta.id} / {tb.color} {tb.id}"
            )
        if (a.shape_instance == b.shape_instance) != (ta.shape == tb.shape):
            problems.append(
                f"seed {seed}: shape grouping of {ta.shape} {ta.id} / {tb.shape} {tb.id}"
            )
    # With the generator's margins, the robot's geometry equals the human's.
    pxy = np.array([(o.x, o.y) for o in seen.objects])
    txy = np.array([(by_id[match[o.id]].x, by_id[match[o.id]].y) for o in seen.objects])
    if relations(pxy) != relations(txy):
        problems.append(f"seed {seed}: relations differ from the truth")
    if regions(pxy, 640, 480).tolist() != regions(txy, 640, 480).tolist():
        problems.append(f"seed {seed}: regions differ from the truth")
    return problems, float(worst)


def test_round_trip_on_200_generated_scenes() -> None:
    failures: list[str] = []
    worst = 0.0
    for seed in range(200):
        problems, err = _round_trip_failures(seed)
        failures += problems
        worst = max(worst, err)
    assert not failures, failures[:10]
    assert worst <= 1.5
    # Measured: about 0.1 px; a regression to half a pixel would show here first.
    assert worst <= 0.3


def _single(shape: str, scale: float, rotation: float, bgr: tuple[int, int, int]) -> np.ndarray:
    size = int(2 * scale + 24)
    image = np.full((size, size, 3), 255, dtype=np.uint8)
    c = size / 2 + 0.37  # off the pixel grid on purpose
    paint(image, outline(shape, scale, rotation, c, c - 0.21), bgr)
    return image


def test_descriptors_recognise_every_class_at_any_scale_and_rotation() -> None:
    lo, _ = scale_range(30, 640, 480)
    _, hi = scale_range(12, 640, 480)
    rng = np.random.default_rng(11)
    canon = {s: canonical_shape_descriptor(s) for s in SHAPES}
    for shape in SHAPES:
        for scale in np.linspace(lo, hi, 4):
            rotation = float(rng.uniform(0, 360))
            color = color_bgr(EXTENDED_COLORS[int(rng.integers(len(EXTENDED_COLORS)))])
            (obj,) = perceive(_single(shape, float(scale), rotation, color)).objects
            matches = [s for s in SHAPES if same_shape(obj.shape_descriptor, canon[s])]
            assert matches == [shape], (shape, scale, rotation, matches)


def test_canonical_descriptors_are_pairwise_distinct() -> None:
    canon = [canonical_shape_descriptor(s) for s in SHAPES]
    assert all(len(d) == len(SHAPE_FEATURES) for d in canon)
    assert [category(d) for d in canon] == list(SHAPES)
    for (i, a), (j, b) in itertools.combinations(enumerate(canon), 2):
        assert not same_shape(a, b), (SHAPES[i], SHAPES[j])
    assert same_shape(canon[0], canon[0])
    assert not same_shape(canon[0], canon[0][:-1])
    with pytest.raises(SceneError):
        canonical_shape_descriptor("blob")


def test_legacy_descriptors_compare_as_they_did() -> None:
    # Knowledge files of curiobot 0.1 hold ten-feature descriptors: they still
    # recognise the shape they were learned from, by the old tolerances.
    for shape in SHAPES:
        full = canonical_shape_descriptor(shape)
        legacy = full[: len(SHAPE_TOLERANCES)]
        assert same_shape(legacy, full) and same_shape(full, legacy)
        others = [s for s in SHAPES if s != shape]
        assert not any(same_shape(legacy, canonical_shape_descriptor(o)) for o in others), shape
    nudged = tuple(v + t * 1.5 for v, t in zip(legacy, SHAPE_TOLERANCES, strict=True))
    assert not same_shape(nudged, canonical_shape_descriptor(SHAPES[-1]))


def test_canonical_color_values_are_what_perception_measures() -> None:
    for name in EXTENDED_COLORS:
        (obj,) = perceive(_single("circle", 20.0, 0.0, color_bgr(name))).objects
        assert delta_e(obj.color_value, canonical_color_value(name)) < 0.5, name
        assert same_color(obj.color_value, color_lab(name))
    for a, b in itertools.combinations(EXTENDED_COLORS, 2):
        assert not same_color(color_lab(a), color_lab(b)), (a, b)


def _polygon(n_points: int, inner: float) -> np.ndarray:
    t = np.pi / 2 + np.pi * np.arange(2 * n_points) / n_points
    r = np.where(np.arange(2 * n_points) % 2 == 0, 1.0, inner)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def test_open_vocabulary_shapes_and_colors_get_consistent_instances() -> None:
    # Shapes and colors outside the bundled vocabulary, each drawn three times at
    # different sizes and rotations: a seven-point star, an L, and a ring.
    ell = np.array([(0, 0), (3, 0), (3, 1), (1, 1), (1, 2.4), (0, 2.4)], dtype=float) - (1, 0.9)
    star7 = _polygon(7, 0.6)
    kinds = {"star7": star7, "ell": ell / 1.9}
    colors = {"star7": (40, 200, 150), "ell": (180, 60, 90), "ring": (10, 120, 230)}
    image = np.full((420, 640, 3), 255, dtype=np.uint8)
    expected: list[tuple[float, float, str]] = []
    for row, name in enumerate(("star7", "ell", "ring")):
        for col, (scale, rot) in enumerate([(30.0, 0.0), (42.0, 100.0), (55.0, 230.0)]):
            cx, cy = 110 + 200 * col, 70 + 140 * row
            if name == "ring":
                cv2.circle(image, (cx, cy), round(scale * 0.9), colors[name], -1, cv2.LINE_AA)
                cv2.circle(image, (cx, cy), round(scale * 0.45), (255, 255, 255), -1, cv2.LINE_AA)
            else:
                t = np.radians(rot)
                rotm = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
                paint(image, kinds[name] @ rotm.T * scale * 0.9 + (cx, cy), colors[name])
            expected.append((cx, cy, name))
    seen = perceive(image)
    assert len(seen.objects) == 9
    name_of = {}
    for o in seen.objects:
        cx, cy, name = min(expected, key=lambda e: (e[0] - o.x) ** 2 + (e[1] - o.y) ** 2)
        name_of[o.id] = name
    for a, b in itertools.combinations(seen.objects, 2):
        same = name_of[a.id] == name_of[b.id]
        assert (a.shape_instance == b.shape_instance) == same, (name_of[a.id], name_of[b.id])
        assert (a.color_instance == b.color_instance) == same
    # A ring is not a circle: its hole lowers the `fill` feature.
    ring = next(o for o in seen.objects if name_of[o.id] == "ring")
    assert not same_shape(ring.shape_descriptor, canonical_shape_descriptor("circle"))


def test_objects_are_numbered_in_reading_order() -> None:
    objects = (
        SceneObject(0, 500, 400, "red", "circle", 20, 0),
        SceneObject(1, 100, 400, "red", "square", 20, 0),
        SceneObject(2, 300, 80, "blue", "circle", 20, 0),
    )
    seen = perceive(render(Scene(640, 480, objects)))
    assert [(round(o.x), round(o.y)) for o in seen.objects] == [(300, 80), (100, 400), (500, 400)]
    assert [o.id for o in seen.objects] == [0, 1, 2]
    # Instances are numbered by first appearance: blue first, then red.
    assert [o.color_instance for o in seen.objects] == [0, 1, 1]
    assert [o.shape_instance for o in seen.objects] == [0, 1, 0]
    assert match_truth(seen, Scene(640, 480, objects)) == {0: 2, 1: 1, 2: 0}
    assert all(o.area > 0 for o in seen.objects)


def test_gray_and_transparent_images() -> None:
    scene = scene_for_seed(12, 2)
    image = render(scene)
    gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    assert len(perceive(gray).objects) == 12
    # A transparent background counts as white.
    bgra = cv2.cvtColor(image, cv2.COLOR_BGR2BGRA)
    bgra[(image == 255).all(axis=2)] = (0, 0, 0, 0)
    assert len(perceive(bgra).objects) == 12


def test_bad_images(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="empty"):
        perceive(np.zeros((0, 0, 3), dtype=np.uint8))
    with pytest.raises(SceneError, match="no objects"):
        perceive(np.full((50, 60, 3), 255, dtype=np.uint8))
    text = tmp_path / "notes.png"
    text.write_text("not an image at all")
    with pytest.raises(SceneError, match="not an image"):
        perceive_file(text)
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    with pytest.raises(SceneError, match="not an image"):
        perceive_file(empty)
    with pytest.raises(SceneError, match="not found"):
        perceive_file(tmp_path / "missing.png")
    white = tmp_path / "white.png"
    write_png(np.full((40, 40, 3), 255, dtype=np.uint8), white)
    with pytest.raises(SceneError, match="no objects") as info:
        perceive_file(white)
    assert "\n" not in str(info.value)


def test_defect_depth_survives_wrapped_hull_indices() -> None:
    # Regression: cv2.convexityDefects raises when the hull indices wrap around
    # the start of the outline, which once cost a small moon its defect feature.
    from curiobot.scenes.descriptor import defect_depths

    def _deepest_defect(points: np.ndarray, idx: np.ndarray) -> float:
        depths = defect_depths(points, idx)
        return float(depths.max()) if depths.size else 0.0

    # An integer outline, as findContours gives (convexityDefects needs int32).
    contour = np.round(outline("moon", 160.0, 30.0, 240.0, 240.0)).astype(np.int32)
    idx = cv2.convexHull(contour.reshape(-1, 1, 2), returnPoints=False)
    d = cv2.convexityDefects(contour.reshape(-1, 1, 2), idx)
    expected = float(d.reshape(-1, 4)[:, 3].max()) / 256.0  # OpenCV 5: shape (N, 4)
    assert expected > 50  # the crescent's hollow
    assert _deepest_defect(contour, idx) == pytest.approx(expected, abs=0.05)
    shift = int(np.sort(idx.ravel())[1]) + 1  # start the outline between two hull vertices
    rolled = np.roll(contour, -shift, axis=0)
    ridx = cv2.convexHull(rolled.reshape(-1, 1, 2), returnPoints=False)
    assert _deepest_defect(rolled, ridx) == pytest.approx(expected, abs=0.05)
    assert _deepest_defect(contour, np.array([[0], [1]])) == 0.0


def test_knowledge_files_with_legacy_shape_models_still_recognise(tmp_path: Path) -> None:
    # A knowledge file of curiobot 0.1 stores ten-feature shape descriptors. One
    # is made by learning a scene and keeping ten features of each shape model;
    # it loads, and in another scene it recognises what it learned, never wrongly.
    from curiobot.core import KnowledgeBase
    from curiobot.core.memory import Memory, Model

    first = scene_for_seed(30, 21)
    seen = perceive(render(first))
    to_truth = match_truth(seen, first)
    models = []
    done: set[str] = set()
    for o in seen.objects:
        t = first.object(to_truth[o.id])
        if t.shape not in done:
            done.add(t.shape)
            legacy = o.shape_descriptor[: len(SHAPE_TOLERANCES)]
            models.append(Model("shape", t.shape, legacy))
    path = tmp_path / "old.json"
    path.write_text(json.dumps(Memory(tuple(models)).to_json()))
    memory = Memory.from_json(json.loads(path.read_text()))
    assert all(len(m.value) == len(SHAPE_TOLERANCES) for m in memory.models)
    second = scene_for_seed(30, 22)
    seen2 = perceive(render(second))
    to_truth2 = match_truth(seen2, second)
    kb = KnowledgeBase.from_scene(seen2, knows="", memory=memory)
    recognised = 0
    for o in seen2.objects:
        t = second.object(to_truth2[o.id])
        known = kb.feature_label(o.id, "shape")
        assert known in (None, t.shape)
        if t.shape in done:
            assert known == t.shape
            recognised += 1
    assert recognised >= 10
