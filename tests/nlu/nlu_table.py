"""Reads the reply tables (heldout.tsv, tuning.tsv) that test_replies.py checks."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).parent
COLUMNS = ("expect", "reply", "intent", "color", "shape", "object", "flags")
FLAGS = ("hedged", "corrected")

# The paper's labels (Sec. 4.1): the tables must exercise every one.
PAPER_COLORS = (
    "blue",
    "brown",
    "grey",
    "green",
    "orange",
    "pink",
    "red",
    "yellow",
    "white",
    "black",
)
PAPER_SHAPES = (
    "arrow", "circle", "cross", "heart", "hexagon", "moon", "octagon", "oval",
    "parallelogram", "pentagon", "rectangle", "square", "star", "trapezoid", "triangle",
)  # fmt: skip


@dataclass(frozen=True)
class Row:
    """One reply and the parse it should get."""

    source: str  # file:line
    expect: str | None
    reply: str
    intent: str
    color: str | None
    shape: str | None
    object: str | None
    flags: frozenset[str]
    xfail: str | None  # reason, for a known failure


def _null(cell: str) -> str | None:
    return None if cell == "-" else cell


def read_table(name: str) -> list[Row]:
    path = HERE / name
    rows: list[Row] = []
    header_seen = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        cells = line.split("\t")
        if not header_seen:
            if tuple(cells) != COLUMNS:
                raise ValueError(f"{name}:{number}: header must be {' '.join(COLUMNS)}")
            header_seen = True
            continue
        if len(cells) not in (7, 8):
            raise ValueError(f"{name}:{number}: expected 7 or 8 tab-separated cells")
        expect, reply, intent, color, shape, obj, flags = cells[:7]
        if reply.startswith('"'):
            reply = json.loads(reply)
        flag_set = frozenset() if flags == "-" else frozenset(flags.split(","))
        if not flag_set <= set(FLAGS):
            raise ValueError(f"{name}:{number}: unknown flag in {flags!r}")
        rows.append(
            Row(
                source=f"{name}:{number}",
                expect=_null(expect),
                reply=reply,
                intent=intent,
                color=_null(color),
                shape=_null(shape),
                object=_null(obj),
                flags=flag_set,
                xfail=cells[7] if len(cells) == 8 else None,
            )
        )
    return rows


def mismatches(row: Row, got: dict[str, object]) -> list[str]:
    """What differs between a row and a parse's JSON, as readable lines."""
    want: dict[str, object] = {
        "intent": row.intent,
        "color": row.color,
        "shape": row.shape,
        "object": row.object,
        **{flag: flag in row.flags for flag in FLAGS},
    }
    return [f"{k}: want {v!r}, got {got[k]!r}" for k, v in want.items() if got[k] != v]
