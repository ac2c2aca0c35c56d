"""Valid documents of every JSON format curiobot reads, to be broken by the hostile-data tests.

Each is small and made by hand (no batch or chat runs), so that a test can
write a folder in milliseconds, break one key, and check that the reader
refuses it with one line. `HOSTILE` holds JSON texts that are valid JSON (or
nearly) and hostile all the same; `with_raw` puts one of them at a key.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

BIG = "1" + "0" * 400  # a 401-digit integer: valid JSON, and no float holds it
HUGE = "1" + "0" * 5000  # more digits than Python converts to an int by default
DEEP = "[" * 100_000 + "]" * 100_000
ESC = "\x1b"

#: JSON texts that a reader must refuse (or survive) at any key.
HOSTILE: dict[str, str] = {
    "bigint": BIG,
    "5000 digits": HUGE,
    "negative bigint": "-" + BIG,
    "NaN": "NaN",
    "Infinity": "Infinity",
    "-Infinity": "-Infinity",
    "1e999": "1e999",
    "deep list": "[" * 5000 + "]" * 5000,
    "deep object": '{"a":' * 200 + "1" + "}" * 200,
    "text": '"abc"',
    "list": "[1, 2]",
    "object": '{"x": 1}',
    "null": "null",
    "true": "true",
    "negative": "-7",
}

_MARK = "\u0000hostile\u0000"


def with_raw(doc: Any, path: Sequence[str | int], raw: str) -> str:
    """`doc` as JSON text, with the value at `path` replaced by the text `raw`."""
    doc = copy.deepcopy(doc)
    target = doc
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = _MARK
    return json.dumps(doc).replace(json.dumps(_MARK), raw, 1)


SETTINGS: dict[str, Any] = {
    "scenes": 1,
    "objects": [5],
    "seed": 0,
    "bundled": False,
    "strategies": ["proposed", "random"],
    "initial": 4,
    "knows": None,
}


def run_doc(strategy: str, questions: int = 3) -> dict[str, Any]:
    return {
        "scene": "random",
        "scene_seed": 0,
        "objects": 5,
        "strategy": strategy,
        "initial": {"colors": ["red"], "shapes": ["star"], "objects": ["red star"]},
        "questions": questions,
        "ambiguous": 0,
        "dont_know": 0,
        "complete": True,
        "stop_reason": "complete",
        "lower_bound": 2,
        "wrong_labels": 0,
        "conflicts": 0,
        "unusable": 0,
        "verifications": 0,
        "relabeled": 0,
        "unverified": 0,
        "curve": [40.0, 70.0, 90.0, 100.0][: questions + 1],
    }


def results_doc() -> dict[str, Any]:
    return {
        "version": 1,
        "settings": dict(SETTINGS),
        "runs": [run_doc("proposed"), run_doc("random")],
    }


def session_doc() -> dict[str, Any]:
    return {
        "command": "curiobot batch --scenes 1 --objects 5",
        "started": "2026-01-01T00:00:00+00:00",
        "ended": "2026-01-01T00:00:01+00:00",
        "cpus": 2,
        "platform": "Linux",
        "execution": {"executor": "process", "jobs": 1, "scheduler": None},
        "versions": {"curiobot": "0.1.0", "python": "3.11.7"},
        "git": {"commit": "0" * 40, "dirty": False},
        "runs": 2,
    }


def provenance_doc() -> dict[str, Any]:
    return {"version": 1, **session_doc()}


def runs_lines() -> list[dict[str, Any]]:
    """runs.jsonl of a finished one-scene batch, line by line."""
    return [
        {"version": 1, "settings": dict(SETTINGS)},
        {"session": session_doc()},
        run_doc("proposed"),
        run_doc("random"),
    ]


def results_folder(folder: Path, results: str | None = None, provenance: str | None = None) -> Path:
    """A result folder holding results.json and provenance.json (valid unless given)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "results.json").write_text(results or json.dumps(results_doc()))
    (folder / "provenance.json").write_text(provenance or json.dumps(provenance_doc()))
    return folder


def log_rows(condition: str = "A", participant: str = "P1") -> list[dict[str, Any]]:
    """One study session's event log: start, one question, end."""
    sid = f"s-{participant}-{condition}"
    return [
        {"session": sid, "event": "session_start", "time": 1_798_158_035.0,
         "participant": participant, "condition": condition, "scene": "bundled scene12",
         "objects": 12, "strategy": "proposed", "seed": 0, "knowledge": 30.5},
        {"session": sid, "event": "question", "n": 1, "question": "What is the color of it?",
         "type": "color", "target": 4, "level": 1, "matches": 1, "semantics": "human",
         "reask": False, "reply": "red", "parse": {"intent": "answer"}, "outcome": "answered",
         "knowledge": 40.0, "time": 1_798_158_036.0, "latency": 1.5},
        {"session": sid, "event": "session_end", "time": 1_798_158_040.0,
         "summary": {"questions": 1, "answered": 1, "complete": False, "stop_reason": "quit",
                     "knowledge": 40.0, "seconds": 5.0}},
    ]  # fmt: skip


def write_log(path: Path, lines: Sequence[str | dict[str, Any]]) -> Path:
    """A .jsonl log from rows (dicts) and raw lines (str)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "".join((line if isinstance(line, str) else json.dumps(line)) + "\n" for line in lines)
    path.write_text(text)
    return path


def kb_doc() -> dict[str, Any]:
    return {
        "format": "curiobot-knowledge",
        "version": 1,
        "models": [{"feature": "color", "label": "crimson", "value": [50.0, 60.0, 40.0]}],
        "objects": [],
    }
