"""Files a chat session keeps: the knowledge file (--kb) and the event log (--log).

The knowledge file is what a person's teaching is worth, so it is treated
carefully: it is written atomically (a temp file in the same directory, then
`os.replace`, so that a crash or Ctrl-C mid-write leaves the old file whole),
and a file that cannot be read or does not parse stops the session before
anything could overwrite it. Its content is core's `Memory.to_json()` as it
is: core owns and versions the format, this module only moves it to and from
disk.

The event log is JSONL, one `QuestionRecord` per line, flushed per line so
that a session cut short still leaves every question it posed. It is opened
for appending: a resumed session (or a second participant of a study) never
erases earlier rows.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from curiobot.chat.conversation import QuestionRecord, QuietObserver
from curiobot.chat.errors import UsageError

if TYPE_CHECKING:
    from curiobot.chat.conversation import Conversation, Summary
    from curiobot.core.memory import Memory

#: Knowledge files are small; anything bigger is not one of ours.
MAX_KB_BYTES = 50_000_000


def atomic_write_text(path: Path, text: str) -> None:
    """Replace `path` with `text` so that readers see the old file or the new one, never half.

    The temp file lives in the target's directory because `os.replace` is only
    atomic within one file system. A new file gets the usual umask permissions
    (mkstemp's 0600 would surprise a user); an existing file keeps its mode.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp_name = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".tmp")
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        try:
            mode = path.stat().st_mode & 0o777
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def _umask() -> int:
    # The only portable way to read the umask is to set it and put it back.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def read_knowledge_file(path: Path) -> Memory | None:
    """The memory a knowledge file holds; None when the file does not exist yet.

    Anything else that goes wrong (unreadable, not UTF-8, not JSON, not a
    knowledge document) is a one-line error, raised before the session starts,
    so that the file is never overwritten.
    """
    from curiobot.core.errors import KnowledgeError
    from curiobot.core.memory import Memory

    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_KB_BYTES:
            raise UsageError(f"knowledge file {path} is too large to be one ({size} bytes)")
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except IsADirectoryError:
        raise UsageError(f"knowledge file {path} is a directory") from None
    except OSError as exc:
        raise UsageError(f"cannot read knowledge file {path}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise UsageError(f"knowledge file {path} is corrupt (not UTF-8 text)") from None
    try:
        return Memory.from_text(text)  # core owns the format; this module only moves bytes
    except KnowledgeError as exc:
        raise KnowledgeError(f"knowledge file {path} is corrupt: {_one_line(exc)}") from None
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        # Memory.from_json should raise KnowledgeError; a slip there must still be one line.
        raise KnowledgeError(f"knowledge file {path} is corrupt: {_one_line(exc)}") from None


def check_writable_target(path: Path, what: str) -> None:
    """Fail early, with one line, when `path` could never be written."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise UsageError(f"{what} {path} is a directory")
    if not parent.is_dir():
        raise UsageError(f"cannot write {what} {path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"cannot write {what} {path}: directory {parent} is not writable")


def write_knowledge_file(path: Path, memory: Memory) -> None:
    atomic_write_text(Path(path), json.dumps(memory.to_json(), indent=2, sort_keys=True) + "\n")


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


class KnowledgeSaver(QuietObserver):
    """Saves the knowledge base after every change, and handles /save [FILE].

    With no --kb file it still answers /save FILE. A failed save is reported
    and the session goes on: the knowledge is still in memory, and the user can
    /save elsewhere.
    """

    def __init__(self, path: Path | None) -> None:
        self.path = None if path is None else Path(path)
        self.saves = 0
        self._dirty = False

    def on_knowledge(self, conversation: Conversation) -> None:
        self._dirty = True
        if self.path is not None:
            self._save(conversation, self.path, announce=False)

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        # Saved after every update already; this catches a file deleted meanwhile.
        if self.path is not None and (self._dirty or not self.path.exists()):
            self._save(conversation, self.path, announce=False)

    def on_command(self, conversation: Conversation, name: str, argument: str) -> bool:
        if name != "save":
            return False
        from curiobot.chat import ui_text

        target = Path(argument).expanduser() if argument else self.path
        if target is None:
            conversation.say("info", ui_text.line("save_usage"))
            return True
        self._save(conversation, target, announce=True)
        return True

    def _save(self, conversation: Conversation, path: Path, *, announce: bool) -> None:
        from curiobot.chat import ui_text

        try:
            write_knowledge_file(path, conversation.engine.kb.memory())
        except OSError as exc:
            conversation.say(
                "info", ui_text.line("save_failed", path=path, reason=exc.strerror or exc)
            )
            return
        self.saves += 1
        if path == self.path:
            self._dirty = False
        if announce:
            conversation.say("info", ui_text.line("saved", path=path))


class EventLog(QuietObserver):
    """Writes one JSON object per posed question (SPEC section 3), flushed per line.

    In study mode the scores are left out and every row carries the session id,
    so that rows from several participants appended to one file stay apart.
    """

    def __init__(self, path: Path, *, study: bool = False, session_id: str | None = None) -> None:
        self.path = Path(path)
        self.study = study
        self.session_id = session_id
        self.rows = 0
        try:
            self._file: IO[str] | None = self.path.open("a", encoding="utf-8", newline="\n")
        except OSError as exc:
            raise UsageError(f"cannot open log file {path}: {exc.strerror or exc}") from None

    def row(self, record: QuestionRecord) -> dict[str, Any]:
        doc = record.to_json(scores=not self.study)
        if self.study and self.session_id is not None:
            doc = {"session": self.session_id, **doc}
        return doc

    def on_record(self, record: QuestionRecord) -> None:
        if self._file is None:
            return
        self._file.write(json.dumps(self.row(record)) + "\n")
        self._file.flush()
        self.rows += 1

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        self.close()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
