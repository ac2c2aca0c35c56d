"""Hostile scene files and images: each is refused with one line and exit 2, never a hang.

Every case runs the installed console script in a subprocess with a timeout,
so that a regression to hanging (a FIFO) or to filling memory (/dev/zero) fails
the test instead of stalling the suite.
"""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest

from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.model import MAX_IMAGE_PIXELS, SceneError, load_scene, save_scene
from curiobot.scenes.perception import perceive, perceive_file

CURIOBOT = Path(sys.executable).parent / "curiobot"
pytestmark = pytest.mark.skipif(not CURIOBOT.exists(), reason="no installed console script")


def _refused(tmp_path: Path, argv: list[str], needle: str) -> None:
    """The command exits 2 within the timeout with one error line naming the problem."""
    res = subprocess.run(
        [str(CURIOBOT), *argv],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
        stdin=subprocess.DEVNULL,
    )
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2, res.stderr
    assert len(lines) == 1 and lines[0].startswith("curiobot: error: "), res.stderr
    assert needle in lines[0], lines[0]
    assert "Traceback" not in res.stderr


def _png_header_only(width: int, height: int) -> bytes:
    """A PNG whose header promises width x height pixels, with one tiny compressed row."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(b"\x00" * (1 + 3 * min(width, 64))))
        + chunk(b"IEND", b"")
    )


@pytest.mark.parametrize("size", [(1, 1), (5, 1), (1, 40), (3, 200)])
def test_images_a_pixel_or_so_wide_are_refused(tmp_path: Path, size: tuple[int, int]) -> None:
    w, h = size
    png = tmp_path / "thin.png"
    assert cv2.imwrite(str(png), np.zeros((h, w, 3), np.uint8))
    _refused(tmp_path, ["scene", "perceive", str(png), "--out", "o.json"], "too small")
    assert not (tmp_path / "o.json").exists()
    with pytest.raises(SceneError, match="too small"):
        perceive(np.zeros((h, w, 3), np.uint8))


def test_a_huge_canvas_in_a_scene_file_is_refused(tmp_path: Path) -> None:
    doc = scene_for_seed(3, 1).to_json()
    doc["width"] = doc["height"] = 100_000
    path = tmp_path / "huge.json"
    path.write_text(json.dumps(doc))
    _refused(tmp_path, ["scene", "show", str(path)], "too large")
    _refused(tmp_path, ["chat", "--scene", str(path)], "too large")
    # A perceived scene may be as large as an image may be, and no larger.
    perceived = perceive(np.full((60, 60, 3), 255, np.uint8) - _dot())
    big = perceived.to_json()
    big["width"] = big["height"] = 9000
    path.write_text(json.dumps(big))
    with pytest.raises(SceneError, match="too large"):
        load_scene(path)


def _dot() -> np.ndarray:
    img = np.zeros((60, 60, 3), np.uint8)
    cv2.circle(img, (30, 30), 12, (200, 120, 40), -1, cv2.LINE_AA)
    return img


def test_generating_a_huge_canvas_is_refused(tmp_path: Path) -> None:
    argv = ["scene", "new", "--objects", "3", "--seed", "1", "--out", "s.json"]
    _refused(tmp_path, [*argv, "--width", "100000", "--height", "100000"], "too large")
    assert not (tmp_path / "s.json").exists()


def test_a_decompression_bomb_is_refused_before_decoding(tmp_path: Path) -> None:
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(_png_header_only(100_000, 100_000))
    _refused(tmp_path, ["scene", "perceive", str(bomb), "--out", "o.json"], "too large")
    # Just over the limit is refused too, and the message gives the limit.
    over = tmp_path / "over.png"
    side = int(MAX_IMAGE_PIXELS**0.5) + 10
    over.write_bytes(_png_header_only(side, side))
    with pytest.raises(SceneError, match=f"{MAX_IMAGE_PIXELS:,}"):
        perceive_file(over)


@pytest.mark.parametrize("kind", ["scene", "image"])
def test_dev_zero_is_not_a_regular_file(tmp_path: Path, kind: str) -> None:
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    argv = (
        ["scene", "show", "/dev/zero"]
        if kind == "scene"
        else ["scene", "perceive", "/dev/zero", "--out", "o.json"]
    )
    _refused(tmp_path, argv, "not a regular file")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("kind", ["scene", "image", "chat-image"])
def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path: Path, kind: str) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    argv = {
        "scene": ["scene", "show", str(fifo)],
        "image": ["scene", "perceive", str(fifo), "--out", "o.json"],
        "chat-image": ["chat", "--image", str(fifo)],
    }[kind]
    _refused(tmp_path, argv, "not a regular file")


def test_a_directory_is_not_an_image_or_a_scene(tmp_path: Path) -> None:
    (tmp_path / "d.png").mkdir()
    _refused(tmp_path, ["scene", "perceive", "d.png", "--out", "o.json"], "not a regular file")
    (tmp_path / "d.json").mkdir()
    _refused(tmp_path, ["scene", "show", "d.json"], "not a regular file")


def test_deeply_nested_scene_json_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    _refused(tmp_path, ["scene", "show", str(path)], "nested too deeply")


def test_scene_files_still_round_trip(tmp_path: Path) -> None:
    # The guards refuse only what they should: an ordinary file still loads.
    path = tmp_path / "s.json"
    save_scene(scene_for_seed(12, 4), path)
    assert load_scene(path) == scene_for_seed(12, 4)
