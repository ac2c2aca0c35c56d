"""Generator, layout rules and scene files: determinism, limits, validation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from curiobot.scenes.generator import (
    BASE_CANVAS,
    MAX_OBJECTS,
    MIN_GAP,
    ambiguous_objects,
    canvas_for,
    check_layout,
    generate,
    polygon_gap,
    scene_for_seed,
)
from curiobot.scenes.model import Scene, SceneError, SceneObject, load_scene, save_scene
from curiobot.scenes.palette import DEFAULT_COLORS, EXTENDED_COLORS
from curiobot.scenes.render import render, write_png
from curiobot.scenes.shapes import SHAPES


def test_same_seed_gives_byte_identical_json_and_png(tmp_path: Path) -> None:
    for run in ("a", "b"):
        scene = scene_for_seed(20, 7, palette="extended")
        save_scene(scene, tmp_path / f"{run}.json")
        write_png(render(scene), tmp_path / f"{run}.png")
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    other = scene_for_seed(20, 8, palette="extended")
    save_scene(other, tmp_path / "c.json")
    assert (tmp_path / "c.json").read_bytes() != (tmp_path / "a.json").read_bytes()


def test_scene_for_seed_is_generate_with_default_rng() -> None:
    a = scene_for_seed(15, 3)
    b = generate(15, np.random.default_rng(3))
    assert a.objects == b.objects and a.seed == 3 and b.seed is None


def test_generated_scene_obeys_the_rules() -> None:
    for seed in range(5):
        scene = scene_for_seed(30, seed)
        assert (scene.width, scene.height) == BASE_CANVAS
        assert [o.id for o in scene.objects] == list(range(30))
        assert all(o.color in DEFAULT_COLORS and o.shape in SHAPES for o in scene.objects)
        check_layout(scene)  # no overlap, inside the canvas
        xy = np.array([(o.x, o.y) for o in scene.objects])
        assert ambiguous_objects(xy, scene.width, scene.height) == []


def test_extended_palette_is_opt_in() -> None:
    used = {o.color for s in range(10) for o in scene_for_seed(30, s).objects}
    assert used <= set(DEFAULT_COLORS)
    used = {o.color for s in range(10) for o in scene_for_seed(30, s, palette="extended").objects}
    assert used & (set(EXTENDED_COLORS) - set(DEFAULT_COLORS))


def test_canvas_grows_with_m_and_a_thousand_objects_fit() -> None:
    assert canvas_for(1) == canvas_for(30) == (640, 480)
    w100, h100 = canvas_for(100)
    w1000, h1000 = canvas_for(MAX_OBJECTS)
    assert 640 < w100 < w1000 and 480 < h100 < h1000
    scene = scene_for_seed(MAX_OBJECTS, 0)
    assert len(scene.objects) == MAX_OBJECTS
    assert (scene.width, scene.height) == (w1000, h1000)
    check_layout(scene)


@pytest.mark.parametrize("m", [0, -3, MAX_OBJECTS + 1])
def test_object_count_out_of_range(m: int) -> None:
    with pytest.raises(SceneError, match=f"between 1 and {MAX_OBJECTS}"):
        scene_for_seed(m, 0)


def test_too_many_objects_for_a_given_canvas() -> None:
    with pytest.raises(SceneError, match="do not fit"):
        scene_for_seed(200, 0, width=320, height=240)


def _obj(i: int, x: float, y: float, shape: str = "square", scale: float = 20.0) -> SceneObject:
    return SceneObject(i, x, y, "red", shape, scale, 0.0)


def test_check_layout_rejects_overlap_touching_and_outside() -> None:
    check_layout(Scene(640, 480, (_obj(0, 100, 100), _obj(1, 200, 100))))
    with pytest.raises(SceneError, match=r"objects 0 .* and 1 .* overlap"):
        check_layout(Scene(640, 480, (_obj(0, 100, 100), _obj(1, 120, 100))))
    # Squares of circumradius 20 at rotation 0 have half-width 14.14: 2 px apart is too close.
    half = 20 / np.sqrt(2)
    with pytest.raises(SceneError, match="closer than"):
        check_layout(Scene(640, 480, (_obj(0, 100, 100), _obj(1, 100 + 2 * half + 2, 100))))
    check_layout(Scene(640, 480, (_obj(0, 100, 100), _obj(1, 100 + 2 * half + MIN_GAP + 0.1, 100))))
    with pytest.raises(SceneError, match="outside"):
        check_layout(Scene(640, 480, (_obj(0, 5, 100),)))


def test_polygon_gap() -> None:
    a = np.array([(0, 0), (10, 0), (10, 10), (0, 10)], dtype=float)
    assert polygon_gap(a, a + np.array([15.0, 0.0])) == pytest.approx(5.0)
    assert polygon_gap(a, a + np.array([5.0, 5.0])) == 0.0  # edges cross
    assert polygon_gap(a, a * 0.2 + np.array([4.0, 4.0])) == 0.0  # one inside the other


def test_save_and_load_round_trip(tmp_path: Path) -> None:
    scene = scene_for_seed(12, 5)
    save_scene(scene, tmp_path / "s.json")
    back = load_scene(tmp_path / "s.json")
    assert isinstance(back, Scene)
    assert back.objects == scene.objects and back.seed == 5
    doc = json.loads((tmp_path / "s.json").read_text())
    assert doc["version"] == 1 and doc["kind"] == "truth"
    assert set(doc["objects"][0]) == {"id", "x", "y", "color", "shape", "scale", "rotation"}


def _write(tmp_path: Path, doc: object) -> Path:
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(doc))
    return p


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("width"), "missing the field 'width'"),
        (lambda d: d["objects"][0].pop("x"), "object 0 is missing the field 'x'"),
        (lambda d: d["objects"][1].update(shape="blob"), "unknown shape 'blob'"),
        (lambda d: d["objects"][1].update(x=d["objects"][0]["x"]), "overlap"),
        (lambda d: d.update(version=9), "unsupported scene file version"),
    ],
)
def test_bad_scene_files(tmp_path: Path, mutate, message: str) -> None:  # type: ignore[no-untyped-def]
    doc = scene_for_seed(5, 1).to_json()
    doc["objects"][1]["y"] = doc["objects"][0]["y"]
    mutate(doc)
    with pytest.raises(SceneError, match=message) as info:
        load_scene(_write(tmp_path, doc))
    assert "\n" not in str(info.value)
