"""Fuzzing every file loader: no input gives anything but the loader's one-line error.

The knowledge file, transcript, scene and image loaders each get arbitrary
bytes and, to get past the first checks, structured documents that are
almost right. Each must either load the file or raise its own error type
(which the CLI turns into one line and exit 2): never another exception,
which would be a traceback. A knowledge file that loads must also be usable:
building the chat's knowledge base from it must not fail.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import cv2
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from curiobot.chat.errors import UsageError
from curiobot.core.errors import KnowledgeError
from curiobot.scenes.model import PerceivedScene, SceneError

FUZZ = settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow], deadline=None)
SCRATCH = Path(tempfile.mkdtemp(prefix="curiobot-fuzz-"))

json_leaf = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=12)
json_value = st.recursive(
    json_leaf,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=20,
)


def _file(name: str, data: bytes) -> Path:
    path = SCRATCH / name
    path.write_bytes(data)
    return path


# --------------------------------------------------------------------------- knowledge files

number = st.floats(allow_nan=True, allow_infinity=True) | st.integers(-(10**30), 10**30)
vector = st.lists(number, min_size=0, max_size=40) | json_value
label = st.text(max_size=20) | json_value
model = st.fixed_dictionaries(
    {"feature": st.sampled_from(["color", "shape", "size", ""]) | label, "label": label,
     "value": vector}
)  # fmt: skip
object_model = st.fixed_dictionaries(
    {"label": label,
     "values": st.dictionaries(st.sampled_from(["color", "shape", "x"]), vector, max_size=3)
     | json_value}
)  # fmt: skip
knowledge_doc = st.fixed_dictionaries(
    {
        "format": st.just("curiobot-knowledge") | label,
        "version": st.just(1) | json_value,
        "models": st.lists(model | json_value, max_size=6) | json_value,
        "objects": st.lists(object_model | json_value, max_size=3) | json_value,
    }
)


def _perceived() -> PerceivedScene:
    from curiobot.scenes.bundled import load_bundled
    from curiobot.scenes.perception import perceive
    from curiobot.scenes.render import render

    if not hasattr(_perceived, "scene"):
        _perceived.scene = perceive(render(load_bundled("scene12")))  # type: ignore[attr-defined]
    return _perceived.scene  # type: ignore[attr-defined]


def _load_knowledge(data: bytes) -> None:
    from curiobot.chat.persistence import check_fits, read_knowledge_file
    from curiobot.core.knowledge import KnowledgeBase

    path = _file("kb.json", data)
    try:
        memory = read_knowledge_file(path)
    except (UsageError, KnowledgeError) as exc:
        assert "\n" not in str(exc).strip()
        return
    assert memory is not None
    try:
        check_fits(memory, path, _perceived())
    except KnowledgeError:
        return
    # What loads is usable: the chat's knowledge base builds from it.
    kb = KnowledgeBase.from_scene(_perceived(), knows="", memory=memory)
    assert 0 <= kb.percent <= 100 and not math.isnan(kb.percent)


@FUZZ
@given(st.binary(max_size=300))
def test_knowledge_loader_on_any_bytes(data: bytes) -> None:
    _load_knowledge(data)


@FUZZ
@given(knowledge_doc)
def test_knowledge_loader_on_almost_right_documents(doc: dict) -> None:
    _load_knowledge(json.dumps(doc).encode("utf-8"))


# --------------------------------------------------------------------------- transcripts

line = st.one_of(
    st.text(max_size=40),
    st.builds(lambda k, v: f"{k}: {v}", st.sampled_from(
        ["scene", "knows", "strategy", "seed", "reask", "max-level", "kb", "kb-start", "bogus"]),
        st.text(max_size=20)),
    st.builds(lambda m, v: f"robot {m} {v}", st.sampled_from([":", "~", "/", "!"]),
              st.text(max_size=30)),
    st.builds(lambda v: f"human: {v}", st.text(max_size=30)),
    st.builds(lambda v: f"expect {v}", st.sampled_from(
        ["knowledge 50%", "knowledge >= 1e9", "asked 3", "knows ", "complete", "no ambiguous",
         "asked -1", "knowledge 9" * 40]) | st.text(max_size=20)),
    st.builds(lambda v: f"restart: {v}", st.text(max_size=30)),
)  # fmt: skip


@FUZZ
@given(st.lists(line, max_size=12))
def test_transcript_parser_on_any_text(lines: list[str]) -> None:
    from curiobot.chat.transcript import TranscriptError, parse_transcript

    try:
        parse_transcript(SCRATCH / "t.txt", "\n".join(lines))
    except TranscriptError as exc:
        assert "\n" not in str(exc)


@FUZZ
@given(st.binary(max_size=300))
def test_transcript_loader_on_any_bytes(data: bytes) -> None:
    from curiobot.chat.transcript import TranscriptError, parse_transcript

    try:
        parse_transcript(_file("t.txt", data))
    except TranscriptError as exc:
        assert "\n" not in str(exc)


# --------------------------------------------------------------------------- scenes and images

scene_object = st.fixed_dictionaries(
    {"id": st.integers(-3, 50) | json_value, "shape": st.sampled_from(["circle", "star", "x"]),
     "color": st.sampled_from(["red", "blue", "nope"]),
     "x": number | json_value, "y": number | json_value,
     "size": number | json_value, "rotation": number | json_value}
)  # fmt: skip
scene_doc = st.fixed_dictionaries(
    {"kind": st.sampled_from(["truth", "perceived"]) | label,
     "width": st.integers(-5, 5000) | json_value, "height": st.integers(-5, 5000) | json_value,
     "objects": st.lists(scene_object | json_value, max_size=4) | json_value}
)  # fmt: skip


def _load_scene(data: bytes) -> None:
    from curiobot.scenes.model import load_scene

    try:
        load_scene(_file("scene.json", data))
    except SceneError as exc:
        assert "\n" not in str(exc)


@FUZZ
@given(st.binary(max_size=300))
def test_scene_loader_on_any_bytes(data: bytes) -> None:
    _load_scene(data)


@FUZZ
@given(scene_doc)
def test_scene_loader_on_almost_right_documents(doc: dict) -> None:
    _load_scene(json.dumps(doc).encode("utf-8"))


def _perceive_bytes(data: bytes) -> None:
    from curiobot.scenes.perception import perceive_file

    try:
        perceive_file(_file("image.png", data))
    except SceneError as exc:
        assert "\n" not in str(exc)


@FUZZ
@given(st.binary(max_size=400))
def test_image_loader_on_any_bytes(data: bytes) -> None:
    _perceive_bytes(data)


@FUZZ
@given(
    st.integers(1, 60),
    st.integers(1, 60),
    st.sampled_from([1, 3, 4]),
    st.sampled_from([np.uint8, np.uint16]),
    st.integers(0, 2**32 - 1),
    st.integers(0, 64),
)
def test_image_loader_on_real_pictures_of_noise_and_shapes(
    w: int, h: int, channels: int, dtype: type, seed: int, cut: int
) -> None:
    """Valid PNGs of any size from 1 pixel and any content (noise, blobs), whole or cut short."""
    rng = np.random.default_rng(seed)
    top = 255 if dtype is np.uint8 else 65535
    image = np.full((h, w, channels), top, dtype=dtype)
    for _ in range(rng.integers(0, 4)):
        x, y = rng.integers(0, w), rng.integers(0, h)
        image[max(0, y - 5) : y + 5, max(0, x - 5) : x + 5] = rng.integers(0, top, channels)
    if rng.random() < 0.3:
        image = rng.integers(0, top, image.shape, dtype=dtype)
    ok, buf = cv2.imencode(".png", image.squeeze() if channels == 1 else image)
    assert ok
    data = buf.tobytes()
    _perceive_bytes(data[: len(data) - cut] if cut else data)


def test_scene_loader_on_deeply_nested_json() -> None:
    _load_scene(b"[" * 100_000 + b"]" * 100_000)
