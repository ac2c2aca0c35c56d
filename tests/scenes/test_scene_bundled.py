"""Bundled scenes: canonical files of the right sizes, and the paper's Fig. 3 set-ups hold."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from curiobot.scenes.bundled import BUNDLED, DEFAULT_SCENE, PALETTE_OF, bundled_path, load_bundled
from curiobot.scenes.generator import ambiguous_objects, check_layout
from curiobot.scenes.model import Scene, SceneError, save_scene
from curiobot.scenes.palette import palette
from curiobot.scenes.perception import match_truth, perceive
from curiobot.scenes.relations import regions, relations
from curiobot.scenes.render import render


def test_names_and_default() -> None:
    assert BUNDLED == ("scene12", "scene20", "scene30")
    assert DEFAULT_SCENE == "scene12"
    with pytest.raises(SceneError, match="unknown bundled scene"):
        bundled_path("scene99")


@pytest.mark.parametrize("name", BUNDLED)
def test_files_are_canonical_scenes_of_their_size(name: str, tmp_path: Path) -> None:
    scene = load_bundled(name)
    # Written back, a file is itself byte for byte: no hand edit hides in it.
    save_scene(scene, tmp_path / "again.json")
    assert bundled_path(name).read_bytes() == (tmp_path / "again.json").read_bytes()
    assert len(scene.objects) == int(name.removeprefix("scene"))
    assert [o.id for o in scene.objects] == list(range(len(scene.objects)))
    assert {o.color for o in scene.objects} <= set(palette(PALETTE_OF[name]))


@pytest.mark.parametrize("name", BUNDLED)
def test_clean_layout_and_perception_agrees_with_truth(name: str) -> None:
    scene = load_bundled(name)
    check_layout(scene)
    xy = np.array([(o.x, o.y) for o in scene.objects])
    assert ambiguous_objects(xy, 640, 480) == []
    # Every centroid is well inside its grid cell, so every region is phrase-able.
    for k in (1, 2):
        assert np.abs(xy[:, 0] - k * 640 / 3).min() >= 12
        assert np.abs(xy[:, 1] - k * 480 / 3).min() >= 12
    seen = perceive(render(scene))
    match = match_truth(seen, scene)
    assert sorted(match.values()) == [o.id for o in scene.objects]
    pxy = np.array([(o.x, o.y) for o in seen.objects])
    txy = np.array(
        [(scene.object(match[o.id]).x, scene.object(match[o.id]).y) for o in seen.objects]
    )
    assert relations(pxy) == relations(txy)
    assert regions(pxy, 640, 480).tolist() == regions(txy, 640, 480).tolist()


def _find(scene: Scene, color: str, shape: str) -> int:
    (obj,) = [o for o in scene.objects if (o.color, o.shape) == (color, shape)]
    return obj.id


def _rel(scene: Scene) -> set[tuple[int, str, int]]:
    xy = np.array([(o.x, o.y) for o in scene.objects])
    ids = [o.id for o in scene.objects]
    return {(ids[a], r, ids[b]) for a, r, b in relations(xy)}


def test_scene12_is_like_fig_3a() -> None:
    scene = load_bundled("scene12")
    trapezoid = _find(scene, "orange", "trapezoid")
    para = _find(scene, "red", "parallelogram")
    octagon = _find(scene, "red", "octagon")
    cells = regions(np.array([(o.x, o.y) for o in scene.objects]), 640, 480)
    reg = {o.id: int(r) for o, r in zip(scene.objects, cells, strict=True)}
    assert reg[trapezoid] == 8 and [i for i, r in reg.items() if r == 8] == [trapezoid]
    rel = _rel(scene)
    assert {a for a, r, b in rel if (r, b) == ("left of", trapezoid)} == {para}
    assert {r for a, r, b in rel if (a, b) == (para, trapezoid)} == {"left of"}
    assert {a for a, r, b in rel if (r, b) == ("above", para)} == {octagon}
    assert {r for a, r, b in rel if (a, b) == (octagon, para)} == {"above"}
    pairs = {(o.color, o.shape) for o in scene.objects}
    assert {("pink", "star"), ("green", "arrow")} <= pairs
    assert not {("blue", "heart"), ("yellow", "cross")} & pairs


def test_scene20_is_like_fig_3b() -> None:
    scene = load_bundled("scene20")
    cross = _find(scene, "pink", "cross")
    square = _find(scene, "purple", "square")
    heart = _find(scene, "green", "heart")
    rel = _rel(scene)
    assert {a for a, r, b in rel if (r, b) == ("left of", cross)} == {square}
    assert {r for a, r, b in rel if (a, b) == (square, cross)} == {"left of"}
    assert {a for a, r, b in rel if (r, b) == ("above", square)} == {heart}
    pairs = {(o.color, o.shape) for o in scene.objects}
    assert {("yellow", "cross"), ("blue", "heart")} <= pairs


def test_scene30_is_varied() -> None:
    scene = load_bundled("scene30")
    shapes = [o.shape for o in scene.objects]
    assert all(shapes.count(s) == 2 for s in set(shapes)) and len(set(shapes)) == 15
    assert len({o.color for o in scene.objects}) == 9
