"""`curiobot study export`: a study's logs as two CSV files, for R, pandas or a spreadsheet.

- FILE.csv, one row per question (QUESTION_COLUMNS): who, which condition
  and session, the question, the reply, the outcome, knowledge after it,
  when it was asked and how long the reply took;
- FILE-sessions.csv beside it, one row per session (SESSION_COLUMNS): the
  questions, failures, knowledge at the start and the end, the time, and the
  median, mean and max reply latency.

Cells are the logged values as they are (a reply "=1+1" stays "=1+1"; a
spreadsheet may read such a cell as a formula). Empty cells are missing
values: a latency of a question left open, the figures of a session that was
cut short before its end row. Both files are written atomically.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from curiobot.chat.study.sessions import Session, Study, finite

#: The columns of FILE.csv, one row per question.
QUESTION_COLUMNS: tuple[str, ...] = (
    "participant",
    "condition",
    "session",
    "strategy",
    "scene",
    "n",
    "question",
    "type",
    "target",
    "level",
    "matches",
    "semantics",
    "reask",
    "reply",
    "intent",
    "outcome",
    "knowledge",
    "asked_at",
    "latency",
)

#: The columns of FILE-sessions.csv, one row per session.
SESSION_COLUMNS: tuple[str, ...] = (
    "participant",
    "condition",
    "session",
    "file",
    "strategy",
    "scene",
    "objects",
    "semantics",
    "seed",
    "version",
    "started",
    "ended",
    "questions",
    "answered",
    "failures",
    "ambiguous",
    "dont_know",
    "skipped",
    "unusable",
    "withdrawn",
    "knowledge_start",
    "knowledge",
    "complete",
    "stop_reason",
    "seconds",
    "latency_median",
    "latency_mean",
    "latency_max",
)


def sessions_path(out: Path) -> Path:
    """FILE.csv's companion: FILE-sessions.csv."""
    return out.with_name(f"{out.stem}-sessions{out.suffix or '.csv'}")


def _iso(t: float | None) -> str | None:
    if t is None:
        return None
    return datetime.fromtimestamp(t, UTC).isoformat(timespec="seconds").replace("+00:00", "Z")


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        v = finite(value)
        return "" if v is None else round(v, 4)
    return value


def question_rows(study: Study) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for s in study.sessions:
        for q in s.questions:
            rows.append(
                {
                    "participant": s.participant,
                    "condition": s.condition,
                    "session": s.id,
                    "strategy": s.setting("strategy"),
                    "scene": s.setting("scene"),
                    "n": q.n,
                    "question": q.question,
                    "type": q.type,
                    "target": q.target,
                    "level": q.level,
                    "matches": q.matches,
                    "semantics": q.semantics,
                    "reask": q.reask,
                    "reply": q.reply,
                    "intent": q.intent,
                    "outcome": q.outcome,
                    "knowledge": q.knowledge,
                    "asked_at": _iso(q.time),
                    "latency": q.latency,
                }
            )
    return rows


def session_row(s: Session) -> dict[str, Any]:
    return {
        "participant": s.participant,
        "condition": s.condition,
        "session": s.id,
        "file": s.file,
        "strategy": s.setting("strategy"),
        "scene": s.setting("scene"),
        "objects": s.setting("objects"),
        "semantics": s.setting("semantics"),
        "seed": s.setting("seed"),
        "version": s.setting("version"),
        "started": _iso(s.started),
        "ended": s.ended,
        "questions": len(s.questions),
        "answered": s.count("answered"),
        "failures": s.failures,
        "ambiguous": s.count("ambiguous"),
        "dont_know": s.count("dont_know"),
        "skipped": s.count("skipped"),
        "unusable": s.count("unusable"),
        "withdrawn": s.count("withdrawn"),
        "knowledge_start": s.knowledge_start,
        "knowledge": s.knowledge,
        "complete": s.complete,
        "stop_reason": s.stop_reason,
        "seconds": s.seconds,
        "latency_median": s.latency("median"),
        "latency_mean": s.latency("mean"),
        "latency_max": s.latency("max"),
    }


def csv_bytes(columns: Sequence[str], rows: Sequence[dict[str, Any]]) -> bytes:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _cell(row[k]) for k in columns})
    return buffer.getvalue().encode("utf-8")


def write_export(study: Study, out: Path) -> tuple[Path, Path]:
    """Write FILE.csv and FILE-sessions.csv; their paths."""
    from curiobot.chat.safeio import atomic_write_bytes

    companion = sessions_path(out)
    atomic_write_bytes(out, csv_bytes(QUESTION_COLUMNS, question_rows(study)))
    atomic_write_bytes(
        companion, csv_bytes(SESSION_COLUMNS, [session_row(s) for s in study.sessions])
    )
    return out, companion
