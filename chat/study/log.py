"""The event log's study rows and its schema, in one place (documented in docs/event-log.md).

Every row of a chat's --log is one JSON object with `session` (the session
id) and `event`. Question rows (`event` "question") are one per posed
question, as chat.messages.QuestionRecord writes them. A study session
(--study) adds a `session_start` row before its first question and a
`session_end` row after its last, so that a log file alone says who took
part, in which condition, on which scene, with which curiobot, and how it
ended; `curiobot study export|report` read them back (chat.study.sessions).

The key sets here are what the code writes; tests check that each is in
docs/event-log.md, so that the schema a researcher reads is the one on disk.
"""

from __future__ import annotations

from dataclasses import asdict
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

from curiobot.chat.persistence import EventLog

if TYPE_CHECKING:
    from curiobot.chat.conversation import Conversation
    from curiobot.chat.messages import Summary

#: The `event` of each kind of row: a question posed, a check the robot asked about a
#: reply before it learned from it (after its question's row), a session's start, its end.
QUESTION = "question"
CHECK = "check"
SESSION_START = "session_start"
SESSION_END = "session_end"
EVENTS: tuple[str, ...] = (QUESTION, CHECK, SESSION_START, SESSION_END)

#: Every outcome a question row can have (chat.conversation writes them).
OUTCOMES: tuple[str, ...] = (
    "answered",
    "ambiguous",
    "dont_know",
    "unusable",
    "skipped",
    "withdrawn",
    "quit",
    "retracted",
    "redirected",
)
#: The outcomes of a check row.
CHECK_OUTCOMES: tuple[str, ...] = ("confirmed", "denied")
#: Outcomes that count as a failure of the question (messages.Summary.failed).
FAILURES: frozenset[str] = frozenset({"ambiguous", "dont_know", "skipped", "unusable"})

#: The keys of a session_start row, in the order written.
START_KEYS: tuple[str, ...] = (
    "session",
    "event",
    "time",
    "participant",
    "condition",
    "scene",
    "objects",
    "strategy",
    "semantics",
    "seed",
    "features",
    "knows",
    "max_level",
    "reask",
    "knowledge",
    "version",
    "intro",
)
#: The keys of a session_start row's `intro` (null without --intro).
INTRO_KEYS: tuple[str, ...] = ("file", "sha256", "shown", "acknowledged")
#: The keys of a session_end row, and of its `summary`.
END_KEYS: tuple[str, ...] = ("session", "event", "time", "summary")


def curiobot_version() -> str:
    try:
        return version("curiobot")
    except PackageNotFoundError:
        return "unknown"


def summary_json(summary: Summary) -> dict[str, Any]:
    """A conversation's Summary as the `summary` of a session_end row (plus `failed`)."""
    doc = asdict(summary)
    doc["curve"] = [round(x, 4) for x in summary.curve]
    doc["knowledge"] = round(summary.knowledge, 4)
    doc["seconds"] = round(summary.seconds, 4)
    doc["failed"] = summary.failed
    return doc


class StudyLog(EventLog):
    """The event log of a study session: question rows between a start and an end row.

    The start row is written by `begin` (chat.study.session, once the intro is
    acknowledged or declined); the end row when the conversation ends, however
    it ends (finished, /quit, Ctrl-D, Ctrl-C or SIGTERM), before the file closes.
    """

    def begin(self, row: dict[str, Any]) -> None:
        """Write the session_start row (keys START_KEYS, session and event filled in here)."""
        self.write({"event": SESSION_START, **row})

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        self.write({"event": SESSION_END, "time": conversation.clock(),
                    "summary": summary_json(summary)})  # fmt: skip
        super().on_end(conversation, summary)
