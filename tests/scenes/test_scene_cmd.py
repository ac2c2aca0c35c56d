"""`curiobot scene ...`: success paths and one-line errors with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from curiobot.chat.cli import main
from curiobot.scenes.generator import MAX_OBJECTS, scene_for_seed
from curiobot.scenes.model import Scene, load_scene, save_scene
from curiobot.scenes.render import render, write_png

# The console script of the environment running the tests (dev venv or CI's fresh one).
CURIOBOT = Path(sys.executable).parent / "curiobot"


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("curiobot: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_new_writes_the_seeded_scene_and_png(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out, png = tmp_path / "s.json", tmp_path / "s.png"
    assert (
        main(
            ["scene", "new", "--objects", "14", "--seed", "9", "--out", str(out), "--png", str(png)]
        )
        == 0
    )
    assert "14 objects" in capsys.readouterr().out
    scene = load_scene(out)
    assert isinstance(scene, Scene) and scene.objects == scene_for_seed(14, 9).objects
    expected = tmp_path / "expected.png"
    write_png(render(scene_for_seed(14, 9)), expected)
    assert png.read_bytes() == expected.read_bytes()


def test_new_with_palette_and_size(tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    argv = ["scene", "new", "--objects", "40", "--seed", "1", "--out", str(out)]
    assert main([*argv, "--palette", "extended", "--width", "900", "--height", "700"]) == 0
    scene = load_scene(out)
    assert (scene.width, scene.height) == (900, 700)
    assert scene.objects == scene_for_seed(40, 1, palette="extended", width=900, height=700).objects


def test_show_json_of_a_bundled_scene(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    png = tmp_path / "b.png"
    assert main(["scene", "show", "scene12", "--json", "--png", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["kind"] == "truth" and len(doc["objects"]) == 12
    trapezoid = next(o for o in doc["objects"] if o["shape"] == "trapezoid")
    assert trapezoid["region"] == 8 and trapezoid["region_name"] == "bottom right"
    para = next(o for o in doc["objects"] if o["shape"] == "parallelogram")["id"]
    assert [para, "left of", trapezoid["id"]] in doc["relations"]
    assert [trapezoid["id"], "right of", para] in doc["relations"]
    assert png.stat().st_size > 1000


def test_show_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scene", "show", "scene20"]) == 0
    out = capsys.readouterr().out
    assert "purple square" in out and "left of" in out and "bottom" in out


def test_perceive_then_show(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    image, out = tmp_path / "in.png", tmp_path / "p.json"
    write_png(render(scene_for_seed(20, 4)), image)
    assert main(["scene", "perceive", str(image), "--out", str(out)]) == 0
    assert "20 objects" in capsys.readouterr().out
    assert main(["scene", "show", str(out), "--json", "--png", str(tmp_path / "p.png")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["kind"] == "perceived" and len(doc["objects"]) == 20
    assert {"color_instance", "shape_instance", "region"} <= set(doc["objects"][0])
    # Perceived relations, mapped to truth ids, are the truth scene's relations.
    truth_path = tmp_path / "t.json"
    save_scene(scene_for_seed(20, 4), truth_path)
    assert main(["scene", "show", str(truth_path), "--json"]) == 0
    truth_doc = json.loads(capsys.readouterr().out)
    to_truth = {}
    for o in doc["objects"]:
        near = min(
            truth_doc["objects"], key=lambda t: (t["x"] - o["x"]) ** 2 + (t["y"] - o["y"]) ** 2
        )
        to_truth[o["id"]] = near["id"]
    mapped = {(to_truth[a], r, to_truth[b]) for a, r, b in doc["relations"]}
    assert mapped == {tuple(t) for t in truth_doc["relations"]}


def _bad_scene(tmp_path: Path, edit) -> str:  # type: ignore[no-untyped-def]
    doc = scene_for_seed(6, 2).to_json()
    edit(doc)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    return str(path)


def test_bad_input_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "o.json")
    new = ["scene", "new", "--seed", "1", "--out", out, "--objects"]
    assert "between 1 and" in _one_line_error(capsys, [*new, "0"])
    assert "between 1 and" in _one_line_error(capsys, [*new, str(MAX_OBJECTS + 1)])
    assert "--width and --height" in _one_line_error(capsys, [*new, "5", "--width", "300"])
    assert "not found" in _one_line_error(capsys, ["scene", "show", str(tmp_path / "nope.json")])
    notjson = tmp_path / "n.json"
    notjson.write_text("{oops")
    assert "not valid JSON" in _one_line_error(capsys, ["scene", "show", str(notjson)])
    missing = _bad_scene(tmp_path, lambda d: d["objects"][0].pop("shape"))
    assert "missing the field 'shape'" in _one_line_error(capsys, ["scene", "show", missing])
    unknown = _bad_scene(tmp_path, lambda d: d["objects"][0].update(shape="blob"))
    assert "unknown shape" in _one_line_error(capsys, ["scene", "show", unknown])

    def overlap(d: dict) -> None:  # type: ignore[type-arg]
        d["objects"][1].update(x=d["objects"][0]["x"] + 3, y=d["objects"][0]["y"])

    assert "overlap" in _one_line_error(capsys, ["scene", "show", _bad_scene(tmp_path, overlap)])
    text = tmp_path / "t.png"
    text.write_text("hello")
    assert "not an image" in _one_line_error(capsys, ["scene", "perceive", str(text), "--out", out])
    white = tmp_path / "w.png"
    write_png(np.full((30, 30, 3), 255, dtype=np.uint8), white)
    assert "all white" in _one_line_error(capsys, ["scene", "perceive", str(white), "--out", out])
    assert "needs an action" in _one_line_error(capsys, ["scene"])
    bad_out = str(tmp_path / "no" / "such" / "dir.json")
    assert "cannot write" in _one_line_error(
        capsys, [*new[:-3], "--out", bad_out, "--objects", "3"]
    )


@pytest.mark.skipif(not CURIOBOT.exists(), reason="the installed console script is not there")
@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["scene", "new", "--objects", "0", "--seed", "1", "--out", "x.json"], "between 1 and"),
        (["scene", "perceive", "missing.png", "--out", "x.json"], "not found"),
    ],
)
def test_installed_script_bad_input(tmp_path: Path, argv: list[str], needle: str) -> None:
    res = subprocess.run(
        [str(CURIOBOT), *argv], cwd=tmp_path, capture_output=True, text=True, check=False
    )
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and needle in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "x.json").exists()
