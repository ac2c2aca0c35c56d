"""A folder of event logs read back as study sessions (for `curiobot study export|report`).

Every `*.jsonl` file directly in the folder is read (one file per session by
default; a shared --log holds several, told apart by their session ids).
Rows are grouped by `session`, in the order of the files' names and lines.
A session's start row gives its participant, condition and setting; its end
row its summary. A session without an end row was cut short (the machine
went down): its figures come from its question rows, and `ended` is False.

Bad input is a one-line UsageError (exit 2): a folder that does not exist,
one with no sessions, a line that is not a JSON object of the log. The one
exception is a torn last line (no newline at its end, not valid JSON): a
process killed mid-write leaves it, so it is skipped with a warning.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from statistics import mean, median
from typing import Any

from curiobot.chat.errors import UsageError
from curiobot.chat.study.log import CHECK, EVENTS, FAILURES, QUESTION, SESSION_END, SESSION_START
from curiobot.scenes.jsonfile import Fields, JsonError, decode_json, shown

#: A log file bigger than this is not one study's sessions.
MAX_LOG_BYTES = 500_000_000

#: The latest time a log may hold (the end of year 9999, as seconds since 1970): a
#: later one has no date to export.
MAX_TIME = 253_402_300_799

Warn = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class QuestionRow:
    """One question row of the log, the fields the analysis uses."""

    n: int
    question: str
    type: str
    target: int | None
    level: int | None
    matches: int | None
    semantics: str | None
    reask: bool
    reply: str | None
    intent: str | None
    outcome: str
    knowledge: float
    time: float
    latency: float | None

    @classmethod
    def from_row(cls, row: Any) -> QuestionRow:
        """A question (or check) row, each key typed; a JsonError names the wrong one."""
        f = Fields(row)
        parse = f.object("parse", None, optional=True)
        return cls(
            n=f.integer("n", minimum=0),
            question=f.text("question"),
            type=f.text("type"),
            target=f.integer("target", None, optional=True),
            level=f.integer("level", None, optional=True),
            matches=f.integer("matches", None, optional=True),
            semantics=f.text("semantics", None, optional=True),
            reask=f.flag("reask", False),
            reply=f.text("reply", None, optional=True),
            intent=None if parse is None else parse.text("intent", None, optional=True),
            outcome=f.text("outcome"),
            knowledge=f.number("knowledge", minimum=0, maximum=100),
            time=f.number("time", minimum=0, maximum=MAX_TIME),
            latency=f.number("latency", None, minimum=0, maximum=MAX_TIME, optional=True),
        )


@dataclass(frozen=True, slots=True)
class Session:
    """One chat session of a study: its start row, question rows and end row."""

    id: str
    file: str
    start: dict[str, Any] | None
    questions: tuple[QuestionRow, ...]
    end: dict[str, Any] | None = None

    def setting(self, key: str) -> Any:
        """A value of the session_start row (None without one)."""
        return None if self.start is None else self.start.get(key)

    @property
    def participant(self) -> str | None:
        return self.setting("participant")

    @property
    def condition(self) -> str | None:
        return self.setting("condition")

    @property
    def ended(self) -> bool:
        """Whether the session's end row is in the log (else it was cut short)."""
        return self.end is not None

    @property
    def summary(self) -> dict[str, Any]:
        return {} if self.end is None else dict(self.end.get("summary") or {})

    def count(self, *outcomes: str) -> int:
        return sum(q.outcome in outcomes for q in self.questions)

    @property
    def failures(self) -> int:
        """Questions the participant could not or would not answer (messages.Summary.failed)."""
        return sum(q.outcome in FAILURES for q in self.questions)

    @property
    def knowledge_start(self) -> float | None:
        value = self.setting("knowledge")
        return None if value is None else float(value)

    @property
    def knowledge(self) -> float | None:
        """Knowledge % at the end: the summary's, else the last question's, else the start's."""
        if "knowledge" in self.summary:
            return float(self.summary["knowledge"])
        if self.questions:
            return self.questions[-1].knowledge
        return self.knowledge_start

    @property
    def complete(self) -> bool | None:
        return self.summary.get("complete")

    @property
    def stop_reason(self) -> str | None:
        return self.summary.get("stop_reason")

    @property
    def started(self) -> float | None:
        value = self.setting("time")
        if value is None and self.questions:
            return self.questions[0].time
        return None if value is None else float(value)

    @property
    def seconds(self) -> float | None:
        """How long the session took: the summary's, else from the start to the last reply."""
        if "seconds" in self.summary:
            return float(self.summary["seconds"])
        start = self.started
        if start is None or not self.questions:
            return None
        last = self.questions[-1]
        return last.time + (last.latency or 0.0) - start

    @property
    def latencies(self) -> list[float]:
        """Seconds from each question to its reply (questions left open have none)."""
        return [q.latency for q in self.questions if q.latency is not None]

    def latency(self, statistic: str) -> float | None:
        """ "median", "mean" or "max" of the latencies; None when no question was answered."""
        values = self.latencies
        if not values:
            return None
        return float({"median": median, "mean": mean, "max": max}[statistic](values))


@dataclass(frozen=True, slots=True)
class Study:
    """The sessions found in a study folder."""

    folder: Path
    sessions: tuple[Session, ...]
    #: Torn last lines that were skipped, as warnings ("FILE line N ...").
    skipped: tuple[str, ...] = ()

    @property
    def participants(self) -> list[str]:
        return sorted({s.participant for s in self.sessions if s.participant is not None})

    @property
    def conditions(self) -> list[str]:
        """Conditions in the order they first appear (sessions without one: "(none)")."""
        return list(dict.fromkeys(condition_of(s) for s in self.sessions))


def condition_of(session: Session) -> str:
    return session.condition if session.condition is not None else "(none)"


def read_study(folder: Path, warn: Warn | None = None) -> Study:
    """Every session of the logs in `folder` (see the module docstring for what is refused)."""
    folder = Path(folder)
    if not folder.exists():
        raise UsageError(f"study folder {folder} does not exist")
    if not folder.is_dir():
        raise UsageError(f"study folder {folder} is not a folder")
    files = sorted(p for p in folder.glob("*.jsonl") if p.is_file())
    rows: dict[str, list[tuple[str, dict[str, Any]]]] = {}
    skipped: list[str] = []
    for path in files:
        for row in _rows(path, skipped, warn):
            session = row["session"]
            rows.setdefault(session, []).append((path.name, row))
    if not rows:
        what = "no *.jsonl logs" if not files else "logs with no rows"
        raise UsageError(f"study folder {folder} holds no sessions ({what})")
    return Study(folder, tuple(_session(sid, parts) for sid, parts in rows.items()), tuple(skipped))


def _rows(path: Path, skipped: list[str], warn: Warn | None) -> list[dict[str, Any]]:
    from curiobot.chat.safeio import read_regular

    data = read_regular(path, "study log", MAX_LOG_BYTES)
    lines = data.split(b"\n")
    torn = lines[-1] != b""  # the last line has no newline: a write cut short
    if not torn:
        lines.pop()
    out: list[dict[str, Any]] = []
    for number, raw in enumerate(lines, start=1):
        if not raw.strip():
            continue
        try:
            row = decode_json(raw)  # bounded: depth, digits, no NaN (scenes.jsonfile)
        except JsonError as exc:
            if torn and number == len(lines):
                message = f"{path} line {number} is torn (cut short while written); skipped"
                skipped.append(message)
                if warn is not None:
                    warn(message)
                continue
            raise UsageError(f"{path} line {number} is not JSON: {_short(exc)}") from None
        out.append(_checked(row, path, number))
    return out


def _short(exc: Exception) -> str:
    return str(exc).split("\n")[0][:120]


def _checked(row: Any, path: Path, number: int) -> dict[str, Any]:
    """The row, if it is a row of an event log: an object with a session id and an event."""
    where = f"{path} line {number}"
    if not isinstance(row, dict):
        raise UsageError(f"{where} is not a JSON object")
    session = row.get("session")
    if not isinstance(session, str) or not session:
        raise UsageError(f"{where} has no session id: not a row of a curiobot event log")
    event = row.get("event", QUESTION)
    if not isinstance(event, str) or event not in EVENTS:
        raise UsageError(f"{where} has an unknown event {shown(event)}")
    try:
        if event in (QUESTION, CHECK):
            QuestionRow.from_row(row)
        elif event == SESSION_END:
            _check_end(Fields(row))
        elif event == SESSION_START:
            _check_start(Fields(row))
    except JsonError as exc:
        raise UsageError(f"{where} is not a {event} row of the event log ({exc})") from None
    return row


def _check_start(f: Fields) -> None:
    """The keys of a session_start row that the analysis reads, typed."""
    f.number("time", minimum=0, maximum=MAX_TIME)
    for key in ("participant", "condition", "strategy", "scene", "semantics", "version"):
        f.text(key, None, optional=True)
    f.number("knowledge", None, minimum=0, maximum=100, optional=True)
    f.integer("objects", None, minimum=0, optional=True)
    f.integer("seed", None, minimum=0, optional=True)


def _check_end(f: Fields) -> None:
    """A session_end row: its summary's figures typed."""
    f.number("time", None, minimum=0, maximum=MAX_TIME, optional=True)
    summary = f.object("summary")
    summary.number("knowledge", None, minimum=0, maximum=100, optional=True)
    summary.number("seconds", None, minimum=0, maximum=MAX_TIME, optional=True)
    summary.flag("complete", None, optional=True)
    summary.text("stop_reason", None, optional=True)
    for key in ("questions", "answered", "ambiguous", "dont_know", "skipped", "failed"):
        summary.integer(key, None, minimum=0, optional=True)


def _session(session_id: str, parts: Sequence[tuple[str, dict[str, Any]]]) -> Session:
    start = next((r for _, r in parts if r.get("event") == SESSION_START), None)
    end = next((r for _, r in reversed(parts) if r.get("event") == SESSION_END), None)
    questions = tuple(
        QuestionRow.from_row(r) for _, r in parts if r.get("event", QUESTION) == QUESTION
    )
    return Session(session_id, parts[0][0], start, questions, end)


def finite(value: float | None) -> float | None:
    """None for a missing or non-finite figure (a CSV cell left empty)."""
    return None if value is None or not math.isfinite(value) else value
