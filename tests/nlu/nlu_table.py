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


# --------------------------------------------------------------------------- repairs.tsv

REPAIR_COLUMNS = ("expect", "question", "reply", "intent", "color", "shape", "object", "extras")


@dataclass(frozen=True)
class RepairRow:
    """One reply of repairs.tsv, with the question it answers and the extras it must show."""

    source: str
    expect: str | None
    question: str | None
    reply: str
    intent: str
    color: str | None
    shape: str | None
    object: str | None
    negated: frozenset[str] | None  # None: not checked
    unconfirmed: frozenset[tuple[str, str]]  # (kind, label)
    choices: frozenset[tuple[str, frozenset[str]]]  # (kind, candidates)
    polarity: str | None  # "yes" / "no"; None: not checked
    xfail: str | None = None  # reason, for a known failure


def read_repairs(name: str = "repairs.tsv") -> list[RepairRow]:
    path = HERE / name
    rows: list[RepairRow] = []
    header_seen = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        cells = line.split("\t")
        if not header_seen:
            if tuple(cells) != REPAIR_COLUMNS:
                raise ValueError(f"{name}:{number}: header must be {' '.join(REPAIR_COLUMNS)}")
            header_seen = True
            continue
        if len(cells) not in (len(REPAIR_COLUMNS), len(REPAIR_COLUMNS) + 1):
            raise ValueError(f"{name}:{number}: expected {len(REPAIR_COLUMNS)} cells (+ xfail)")
        expect, question, reply, intent, color, shape, obj, extras = cells[:8]
        negated: frozenset[str] | None = None
        unconfirmed: set[tuple[str, str]] = set()
        choices: set[tuple[str, frozenset[str]]] = set()
        polarity: str | None = None
        for extra in [] if extras == "-" else extras.split(";"):
            key, _, value = extra.partition(":")
            if key == "neg":
                negated = frozenset(value.split(","))
            elif key == "ask":
                kind, _, label = value.partition("=")
                unconfirmed.add((kind, label))
            elif key == "choose":
                kind, _, labels = value.partition("=")
                choices.add((kind, frozenset(labels.split("|"))))
            elif key in ("yes", "no") and not value:
                polarity = key
            else:
                raise ValueError(f"{name}:{number}: unknown extra {extra!r}")
        rows.append(
            RepairRow(
                source=f"{name}:{number}",
                expect=_null(expect),
                question=_null(question),
                reply=reply,
                intent=intent,
                color=_null(color),
                shape=_null(shape),
                object=_null(obj),
                negated=negated,
                unconfirmed=frozenset(unconfirmed),
                choices=frozenset(choices),
                polarity=polarity,
                xfail=cells[8] if len(cells) > 8 else None,
            )
        )
    return rows


def repair_mismatches(row: RepairRow, got: dict[str, object]) -> list[str]:
    """What differs between a repairs.tsv row and a parse's JSON, as readable lines."""
    out = [
        f"{k}: want {v!r}, got {got.get(k)!r}"
        for k, v in (
            ("intent", row.intent),
            ("color", row.color),
            ("shape", row.shape),
            ("object", row.object),
        )
        if got.get(k) != v
    ]
    negated = _by_kind(got.get("negated"))
    flat = {label for labels in negated.values() for label in labels}
    if row.negated is not None and flat != row.negated:
        out.append(f"negated: want {sorted(row.negated)}, got {sorted(flat)}")
    have_u = {(k, v) for k, vs in _by_kind(got.get("unconfirmed")).items() for v in vs}
    if have_u != row.unconfirmed:
        out.append(f"unconfirmed: want {sorted(row.unconfirmed)}, got {sorted(have_u)}")
    have_c = {(k, frozenset(vs)) for k, vs in _by_kind(got.get("choices")).items() if vs}
    if have_c != row.choices:
        want_c = sorted(f"{k}={sorted(v)}" for k, v in row.choices)
        out.append(f"choices: want {want_c}, got {sorted(f'{k}={sorted(v)}' for k, v in have_c)}")
    if row.polarity is not None and got.get("polarity") != row.polarity:
        out.append(f"polarity: want {row.polarity!r}, got {got.get('polarity')!r}")
    return out


def _by_kind(value: object) -> dict[str, list[str]]:
    """A parse's {"color": [...], ...} object, or {} when the key is absent."""
    return value if isinstance(value, dict) else {}
