"""A size-feature batch: `--features color,shape,size` end to end, the oracle answering in words."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from curiobot.chat.cli import main


def _batch(tmp_path: Path, name: str, *extra: str) -> dict:
    out = tmp_path / name
    argv = ["batch", "--scenes", "3", "--objects", "12", "--seed", "1", "--quiet", "--no-plots"]
    argv += ["--features", "color,shape,size", "--strategies", "proposed,cover"]
    argv += ["--out", str(out), "--log-dir", str(out / "logs"), *extra]
    assert main(argv) == 0
    return json.loads((out / "results.json").read_text())


def test_a_size_batch_learns_every_size_in_words(tmp_path: Path) -> None:
    doc = _batch(tmp_path, "nlu")
    assert doc["settings"]["features"] == ["color", "shape", "size"]
    runs = doc["runs"]
    assert len(runs) == 6
    for run in runs:
        assert run["complete"] and run["wrong_labels"] == 0
        assert run["unusable"] == 0  # the NLU read every "it's big", "Small." ...
        assert run["questions"] >= run["lower_bound"] > 0
        assert "sizes" in run["initial"] and run["curve"][-1] == 100.0
    assert any(run["questions"] == run["lower_bound"] for run in runs if run["strategy"] == "cover")
    rows = [
        json.loads(line)
        for log in sorted((tmp_path / "nlu" / "logs").glob("*.jsonl"))
        for line in log.read_text().splitlines()
    ]
    # Every answer to an object question named the size too, and the parser read it.
    answers = [r for r in rows if r["type"] == "object" and r["outcome"] == "answered"]
    assert answers and all(r["parse"]["size"] in ("small", "medium", "large") for r in answers)
    assert len({r["parse"]["size"] for r in answers}) >= 2  # sizes differ in these scenes

    # Size as context: a head or a landmark that names a size.
    def names_size(context: dict) -> bool:
        items = context["self"] + [pair for item in context["local"] for pair in item[1]]
        return any(name == "size" for name, _ in items)

    assert any(names_size(r["context"]) for r in rows)
    # The parser read exactly what the simulated human meant.
    structured = _batch(tmp_path, "structured", "--structured")
    assert [r["questions"] for r in structured["runs"]] == [r["questions"] for r in runs]


def test_two_features_leave_the_settings_as_they_were(tmp_path: Path) -> None:
    argv = ["batch", "--scenes", "1", "--objects", "12", "--seed", "1", "--quiet", "--no-plots"]
    argv += ["--strategies", "proposed", "--out", str(tmp_path)]
    assert main(argv) == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert "features" not in doc["settings"]
    assert list(doc["runs"][0]["initial"]) == ["colors", "shapes", "objects"]
    with pytest.raises(SystemExit) as refused:
        main([*argv[:-2], "--features", "color,weight", "--out", str(tmp_path)])
    assert refused.value.code == 2
