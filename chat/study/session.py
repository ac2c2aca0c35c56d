"""What --study adds to a chat session: who, which condition, the intro, a log per session.

- `--participant ID` and `--condition NAME` go into the session_start row
  (chat.study.log) and into the name of the session's log file;
- `--intro FILE`, instructions or a consent text, is shown before the first
  question and must be acknowledged (Enter) before the robot asks anything;
  the start row records the file's name, its SHA-256 (which text was shown)
  and when it was shown and acknowledged. Leaving instead (Ctrl-D, /quit)
  ends the session with no question asked;
- without --log, each session writes its own file in the study folder
  (`--study-dir`, default DEFAULT_STUDY_DIR), named from the participant,
  the condition, the start time and the session id, so that no session can
  overwrite another.

The chat (chat.session) calls `check_study_options` while it checks its
options, `read_intro` and `study_log_path` while it builds the session, and
`StudySession.begin` before the conversation starts.
"""

from __future__ import annotations

import hashlib
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from curiobot.chat.errors import UsageError

if TYPE_CHECKING:
    from curiobot.chat.conversation import Conversation, Human
    from curiobot.chat.session import SessionContext
    from curiobot.chat.study.log import StudyLog

#: Where study sessions write their logs without --log or --study-dir (relative to the
#: current folder).
DEFAULT_STUDY_DIR = Path("study-logs")
#: An intro text is read into memory and shown whole: a page, not a book.
MAX_INTRO_BYTES = 200_000
#: Participant IDs and condition names: they name files, so letters, digits, ".", "_", "-".
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")


def check_name(value: str | None, option: str) -> None:
    """A participant ID or condition name must be usable in a file name, and short."""
    if value is not None and not _NAME.fullmatch(value):
        raise UsageError(
            f"{option} must be 1 to 64 letters, digits, '.', '_' or '-', starting with a "
            f"letter or digit; got {value!r}"
        )


def check_study_options(
    *,
    study: bool,
    participant: str | None,
    condition: str | None,
    intro: Path | None,
    study_dir: Path | None,
    log: Path | None,
) -> None:
    """The study options make sense together (a one-line UsageError otherwise)."""
    given = [
        name
        for name, value in (
            ("--participant", participant),
            ("--condition", condition),
            ("--intro", intro),
            ("--study-dir", study_dir),
        )
        if value is not None
    ]
    if given and not study:
        raise UsageError(f"{', '.join(given)} need{'s' if len(given) == 1 else ''} --study")
    if study_dir is not None and log is not None:
        raise UsageError("choose one of --log and --study-dir: both say where the log goes")
    check_name(participant, "--participant")
    check_name(condition, "--condition")


@dataclass(frozen=True, slots=True)
class Intro:
    """The intro text of a study, as read before the session starts."""

    path: Path
    text: str
    sha256: str

    @property
    def lines(self) -> list[str]:
        """The text's lines, each terminal-safe (a file must not drive the terminal)."""
        from curiobot.chat.sanitize import terminal_safe

        return [terminal_safe(line.rstrip()) for line in self.text.strip("\n").splitlines()]


def read_intro(path: Path) -> Intro:
    """Read --intro FILE now, before anything is shown; a bad file is one line (exit 2)."""
    from curiobot.chat.safeio import read_regular

    try:
        data = read_regular(path, "--intro", MAX_INTRO_BYTES)
    except FileNotFoundError:
        raise UsageError(f"--intro {path} does not exist") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise UsageError(f"--intro {path} is not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise UsageError(f"--intro {path} is empty")
    return Intro(Path(path), text, hashlib.sha256(data).hexdigest())


def study_log_path(
    study_dir: Path | None,
    participant: str | None,
    condition: str | None,
    session_id: str,
    now: float | None = None,
) -> Path:
    """The log file of one study session: STUDY_DIR/PARTICIPANT_CONDITION_TIME_SESSION.jsonl.

    The folder is made if needed. The session id, random for every session,
    keeps two sessions of the same participant and condition in the same
    second apart; the time (UTC) sorts a folder's files by start.
    """
    from curiobot.chat.safeio import check_output_path, make_parent

    folder = DEFAULT_STUDY_DIR if study_dir is None else Path(study_dir).expanduser()
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime(time.time() if now is None else now))
    parts = [participant or "anonymous", condition or "none", stamp, session_id]
    path = folder / ("_".join(parts) + ".jsonl")
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"--study-dir {folder} is not a folder")
    check_output_path(path, "study log", make_parents=True)
    make_parent(path, "study log")
    return path


Notice = Callable[[str], None]


@dataclass
class StudySession:
    """The study side of one chat session: its start row, and the intro before the questions."""

    context: SessionContext
    log: StudyLog
    intro: Intro | None = None
    participant: str | None = None
    condition: str | None = None
    #: The simulated human (--oracle) acknowledges the intro without being asked.
    automatic: bool = False

    def start_row(self, intro: dict[str, Any] | None, now: float) -> dict[str, Any]:
        from curiobot.chat.study.log import curiobot_version

        options = self.context.options
        return {
            "time": now,
            "participant": self.participant,
            "condition": self.condition,
            "scene": self.context.scene.source,
            "objects": len(self.context.scene.perceived.objects),
            "strategy": options.strategy,
            "semantics": options.semantics,
            "seed": self.context.scene.seed,
            "features": list(options.features),
            "knows": options.knows,
            "max_level": options.max_level,
            "reask": options.reask,
            "knowledge": round(self.context.kb.percent, 4),
            "version": curiobot_version(),
            "intro": intro,
        }

    def begin(self, conversation: Conversation, human: Human, notice: Notice) -> bool:
        """Show the intro and wait for its acknowledgement; write the start row.

        False when the participant left instead: the session is then wound
        up with no question asked (its end row says so). An interrupt
        (Ctrl-C, SIGTERM) winds it up too, and is raised again.
        """
        from curiobot.chat.study.text import line

        clock = conversation.clock
        if self.intro is None:
            self.log.begin(self.start_row(None, clock()))
            return True
        shown = clock()
        for text in self.intro.lines:
            notice(text)
        acknowledged: float | None = None
        try:
            if self.automatic:
                notice(line("intro_acknowledged_by_oracle"))
                acknowledged = clock()
            else:
                notice(line("intro_acknowledge"))
                reply = human.act()
                if reply is not None and reply.text.strip().lower() != "/quit":
                    acknowledged = clock()
        except KeyboardInterrupt:
            self._started(shown, None)
            conversation.interrupt()
            raise
        self._started(shown, acknowledged)
        if acknowledged is None:
            notice(line("intro_declined"))
            conversation.interrupt()
            return False
        return True

    def _started(self, shown: float, acknowledged: float | None) -> None:
        """The start row of a session with an intro: it started when the intro was shown."""
        assert self.intro is not None
        intro = {
            "file": self.intro.path.name,
            "sha256": self.intro.sha256,
            "shown": shown,
            "acknowledged": acknowledged,
        }
        self.log.begin(self.start_row(intro, shown))


def study_session(context: SessionContext, log: StudyLog, intro: Intro | None) -> StudySession:
    """The StudySession of a built chat session (chat.session calls it)."""
    options = context.options
    return StudySession(
        context,
        log,
        intro,
        participant=options.participant,
        condition=options.condition,
        automatic=options.oracle,
    )
