"""Files a chat session keeps: the knowledge file (--kb) and the event log (--log).

The knowledge file is what a person's teaching is worth, so it is treated
carefully (`KnowledgeFile`):

- it is read once, before the session starts, and a file that cannot be read
  or does not parse (or is not a regular file) stops the session before
  anything could overwrite it;
- it is locked for the session (a hidden ".NAME.lock" beside it), so that a
  second session on the same file is refused at its start;
- every save is atomic (temp file, fsync, rename), written through a symlink
  to its target, and happens *before* the robot acknowledges what it learned;
- before each save the file is read again: if someone else changed it, what
  both sides learned is merged (our additions and removals applied to their
  file); if it is no longer a knowledge file it is left alone, and the save
  is reported as failed;
- a failed save is said at once, and at the end of the session what was not
  saved is named (and kept in a recovery file when one can be written).

Its content is core's `Memory.to_json()` as it is: core owns and versions the
format, this module only moves it to and from disk.

The event log is JSONL, one `QuestionRecord` per line (docs/event-log.md
documents every key), written per line so that a session cut short still
leaves every question it posed. It is opened
for appending: a resumed session (or a second participant of a study) never
erases earlier rows. A write that fails (a full disk) is warned about once;
the rows are kept and written when the disk has room again, and the session
goes on.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from curiobot.chat import safeio
from curiobot.chat.commands import Command
from curiobot.chat.conversation import QuietObserver
from curiobot.chat.errors import UsageError

if TYPE_CHECKING:
    from filelock import BaseFileLock

    from curiobot.chat.conversation import Conversation
    from curiobot.chat.messages import QuestionRecord, Summary
    from curiobot.chat.outputs import SessionFiles
    from curiobot.core.memory import Memory
    from curiobot.scenes.model import PerceivedScene

#: Knowledge files are small; anything bigger is not one of ours.
MAX_KB_BYTES = 50_000_000

Notice = Callable[[str], None]


def atomic_write_text(path: Path, text: str) -> None:
    """Replace `path` with `text` so that readers see the old file or the new one, never half."""
    safeio.atomic_write_bytes(Path(path), text.encode("utf-8"))


def check_writable_target(path: Path, what: str) -> None:
    """Fail early, with one line, when `path` could never be written."""
    safeio.check_output_path(Path(path), what)


def knowledge_bytes(memory: Memory) -> bytes:
    return (json.dumps(memory.to_json(), indent=2, sort_keys=True) + "\n").encode("utf-8")


def _read_bytes(path: Path) -> bytes | None:
    try:
        return safeio.read_regular(path, "knowledge file", MAX_KB_BYTES)
    except FileNotFoundError:
        return None


def parse_knowledge(path: Path, raw: bytes) -> Memory:
    """The memory in a knowledge file's bytes; a one-line error names what is wrong."""
    from curiobot.core.errors import KnowledgeError
    from curiobot.core.memory import Memory

    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise UsageError(f"knowledge file {path} is corrupt (not UTF-8 text)") from None
    try:
        return Memory.from_text(text)  # core owns the format; this module only moves bytes
    except KnowledgeError as exc:
        raise KnowledgeError(f"knowledge file {path} is corrupt: {_one_line(exc)}") from None
    except (KeyError, TypeError, ValueError, AttributeError, RecursionError) as exc:
        # Memory.from_json should raise KnowledgeError; a slip there must still be one line.
        raise KnowledgeError(f"knowledge file {path} is corrupt: {_one_line(exc)}") from None


def read_knowledge_file(path: Path) -> Memory | None:
    """The memory a knowledge file holds; None when the file does not exist yet.

    Anything else that goes wrong (unreadable, not a regular file, not UTF-8,
    not JSON, not a knowledge document) is a one-line error, raised before the
    session starts, so that the file is never overwritten.
    """
    path = Path(path)
    raw = _read_bytes(path)
    return None if raw is None else parse_knowledge(path, raw)


def _ours_to_write(path: Path) -> bool:
    """Whether /save may replace `path`: it does not exist, or it is a knowledge file."""
    try:
        existing = _read_bytes(path)
        if existing is not None:
            parse_knowledge(path, existing)
    except Exception:  # any reason it is not ours to overwrite
        return False
    return True


def check_fits(memory: Memory, path: Path, perceived: PerceivedScene) -> None:
    """Refuse a knowledge file whose vectors could never be compared with this scene's values."""
    from curiobot.core.errors import KnowledgeError
    from curiobot.core.features import FEATURES

    if not perceived.objects:
        return
    from curiobot.scenes.perception import SHAPE_DESCRIPTOR_LENGTHS

    dims: dict[str, tuple[int, ...]] = {
        name: (len(f.values(perceived)[0]),) for name, f in FEATURES.items()
    }
    # Perception still compares the shorter descriptors of earlier versions.
    dims["shape"] = tuple(sorted({*dims["shape"], *SHAPE_DESCRIPTOR_LENGTHS}))
    try:
        memory.check_dimensions(dims)
    except KnowledgeError as exc:
        raise KnowledgeError(f"knowledge file {path} is corrupt: {_one_line(exc)}") from None


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


# --------------------------------------------------------------------------- merging


def _normal(memory: Memory) -> Memory:
    """A memory as it reads back from a file (values rounded as the file stores them)."""
    from curiobot.core.memory import Memory

    return Memory.from_json(memory.to_json())


def labels_of(memory: Memory) -> set[str]:
    return {m.label for m in memory.models} | {o.label for o in memory.objects}


def merge(base: Memory, ours: Memory, theirs: Memory) -> Memory:
    """`theirs` with our changes since `base` applied: what both sides learned survives.

    A model we added is added, a model we forgot (in `base`, not in `ours`) is
    removed; whatever else `theirs` holds, added by someone else, stays.
    All three are compared as the file stores them.
    """
    from curiobot.core.memory import Memory

    base, ours, theirs = _normal(base), _normal(ours), _normal(theirs)

    def combine(b: Iterable[Any], o: Iterable[Any], t: Iterable[Any]) -> tuple[Any, ...]:
        b_set, o_list = set(b), list(o)
        o_set = set(o_list)
        removed = b_set - o_set
        kept = [x for x in t if x not in removed]
        added = [x for x in o_list if x not in b_set]
        return tuple(dict.fromkeys([*kept, *added]))

    return Memory(
        combine(base.models, ours.models, theirs.models),
        combine(base.objects, ours.objects, theirs.objects),
    )


# --------------------------------------------------------------------------- the --kb file


@dataclass(frozen=True, slots=True)
class SaveResult:
    """What one save did: written or not (and why), and what it found on disk."""

    ok: bool
    reason: str | None = None
    #: Labels someone else had added to the file, kept by the merge.
    merged: tuple[str, ...] = ()
    #: The file had been deleted under us and was written anew.
    recreated: bool = False
    #: Nothing needed writing: the file already held exactly this.
    unchanged: bool = False


class KnowledgeFile:
    """The --kb file of one session: locked, read once, saved by merging with what is on disk."""

    def __init__(self, path: Path, memory: Memory | None, raw: bytes | None, lock: BaseFileLock):
        from curiobot.core.memory import Memory

        self.path = Path(path)
        #: What the file held when the session started (None: it did not exist).
        self.memory = memory
        self._lock: BaseFileLock | None = lock
        self._on_disk = raw  # the bytes we last read or wrote
        self._file_memory = memory if memory is not None else Memory()
        self._base = self._file_memory  # our memory as of the last save
        self.stale_removed = 0

    @classmethod
    def open(cls, path: Path) -> KnowledgeFile:
        """Check, lock and read a knowledge file; every problem is one line, before any write.

        The file is read before the lock is taken, so that a corrupt file is
        refused without even a lock file appearing beside it, and again under
        the lock, which is the read that counts.
        """
        path = Path(path)
        raw = _read_bytes(path)
        if raw is not None:
            parse_knowledge(path, raw)
        check_writable_target(path, "knowledge file")
        target = safeio.write_target(path)
        lock = safeio.lock_file(target, "knowledge file", shown=path)
        try:
            raw = _read_bytes(path)
            memory = None if raw is None else parse_knowledge(path, raw)
            removed = safeio.remove_stale_temps(target)  # left by a save that was killed
        except BaseException:
            lock.release()
            raise
        kb_file = cls(path, memory, raw, lock)
        kb_file.stale_removed = removed
        return kb_file

    @property
    def file_memory(self) -> Memory:
        """What the file holds as far as this session knows (after its last save)."""
        return self._file_memory

    def pending(self, memory: Memory) -> bool:
        """Whether `memory` holds changes that no completed save has put in the file."""
        return _normal(memory) != self._base

    def save(self, memory: Memory) -> SaveResult:
        """Write `memory` to the file, merged with any change made to it meanwhile.

        SIGINT and SIGTERM wait while it runs (`interrupts.deferred`): the read,
        the merge, the write and the note of what is now on disk happen whole
        or not at all. A signal that came meanwhile is acted on once the save
        is done, as a KeyboardInterrupt raised from here: the save is then
        complete, but the caller never sees its result, so it is never said
        to be saved.
        """
        from curiobot.chat.interrupts import deferred

        with deferred():
            return self._save(memory)

    def _save(self, memory: Memory) -> SaveResult:
        from curiobot.core.errors import KnowledgeError

        try:
            current = _read_bytes(self.path)
        except UsageError as exc:
            return SaveResult(False, f"it can no longer be read ({_one_line(exc)})")
        theirs = self._file_memory
        merged: tuple[str, ...] = ()
        recreated = False
        if current != self._on_disk:
            if current is None:
                recreated = self._on_disk is not None
            else:
                try:
                    theirs = parse_knowledge(self.path, current)
                except (KnowledgeError, UsageError):
                    return SaveResult(
                        False,
                        "someone else changed it and it is no longer a knowledge file, "
                        "so I did not overwrite it",
                    )
                merged = tuple(sorted(labels_of(theirs) - labels_of(self._file_memory)))
        try:
            result = merge(self._base, memory, theirs)
            data = knowledge_bytes(result)
        except (KnowledgeError, ValueError, OverflowError, TypeError) as exc:
            # What is on disk (or ours with it) no longer makes a knowledge file: say so,
            # keep the session going; the recovery file at the end keeps what was taught.
            return SaveResult(False, f"what it holds cannot be merged ({_one_line(exc)})")
        if data == current:
            self._commit(memory, result, data)
            return SaveResult(True, merged=merged, unchanged=True)
        try:
            safeio.atomic_write_bytes(self.path, data)
        except OSError as exc:
            return SaveResult(False, safeio.reason(exc))
        self._commit(memory, result, data)
        return SaveResult(True, merged=merged, recreated=recreated)

    def _commit(self, ours: Memory, written: Memory, data: bytes) -> None:
        self._on_disk = data
        self._file_memory = _normal(written)
        self._base = _normal(ours)

    def close(self) -> None:
        if self._lock is not None:
            with contextlib.suppress(OSError):
                self._lock.release()
            self._lock = None


def state_dir() -> Path:
    """Where per-user state (input history, recovery copies) lives.

    $CURIOBOT_STATE_DIR wins (tests point it at a temp dir), then the XDG base
    directory spec's $XDG_STATE_HOME, then its default ~/.local/state.
    """
    explicit = os.environ.get("CURIOBOT_STATE_DIR")
    if explicit:
        return Path(explicit)
    xdg = os.environ.get("XDG_STATE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".local" / "state"
    return base / "curiobot"


def recovery_path(kb: Path, session_id: str) -> Path:
    """Where knowledge that could not be saved to `kb` is kept instead (the state folder)."""
    return state_dir() / "unsaved" / f"{Path(kb).stem}-{session_id}.json"


class KnowledgeSaver(QuietObserver):
    """Saves the knowledge base after every change, before it is acknowledged; handles /save.

    With no --kb file it still answers /save FILE. A failed save is said at
    once and the session goes on: the knowledge is still in memory, the next
    change tries again, and the user can /save elsewhere. `unsaved_labels`
    tells, at the end, what never reached the file.

    `confine`, when set, is the only folder /save may write in (replay runs
    untrusted transcripts). `files`, when set, is the session's registry of
    files (chat.outputs): /save refuses any of them, and writes any other file
    under its lock, so that a file another session holds is never written.
    """

    def __init__(
        self,
        kb: KnowledgeFile | Path | None,
        *,
        confine: Path | None = None,
        files: SessionFiles | None = None,
    ) -> None:
        if isinstance(kb, str | Path):
            kb = KnowledgeFile.open(Path(kb))
        self.file = kb
        self.files = files
        self.path = None if kb is None else kb.path
        self.confine = None if confine is None else Path(os.path.realpath(confine))
        self.saves = 0
        #: The reason the last save to the --kb file failed; None once one succeeds.
        self.failure: str | None = None
        self._latest: Memory | None = None

    @property
    def unsaved(self) -> bool:
        """Whether the --kb file lacks something the robot knows: a save failed, or none
        completed since the last change (an interrupt came before it)."""
        if self.failure is not None:
            return True
        return (
            self.file is not None and self._latest is not None and self.file.pending(self._latest)
        )

    def unsaved_labels(self) -> list[str]:
        """Labels the robot knows that the --kb file does not hold, after a failed save."""
        if self.file is None or self._latest is None or not self.unsaved:
            return []
        return sorted(labels_of(self._latest) - labels_of(self.file.file_memory))

    def on_persist(self, conversation: Conversation) -> None:
        if self.file is not None:
            self._save_kb(conversation, announce=False)

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        self.keep(conversation)

    def keep(self, conversation: Conversation) -> None:
        """Make sure the --kb file holds what the robot knows, at the end (idempotent).

        Saved after every update already; this retries a failed save, saves a
        change an interrupt cut off before its save began, and catches a file
        deleted meanwhile.
        """
        if self.file is None:
            return
        memory = conversation.engine.kb.memory()
        self._latest = memory
        if self.unsaved or not self.file.path.exists():
            self._save_kb(conversation, announce=False)

    def commands(self) -> Sequence[Command]:
        return (Command("save", self._save),)

    def _save(self, conversation: Conversation, argument: str) -> None:
        """/save [FILE]: to the --kb file, or to another knowledge file."""
        from curiobot.chat.ui import text as ui_text

        if not argument:
            if self.file is None:
                conversation.say("info", ui_text.line("save_usage"))
            else:
                self._save_kb(conversation, announce=True)
            return
        target = self._save_target(conversation, argument)
        if target is None:
            return
        if self.file is not None and safeio.same_file(target, self.file.path):
            self._save_kb(conversation, announce=True)
            return
        own = None if self.files is None else self.files.use_of(target)
        if own is not None:  # written later by the session, or read by it: never /save's
            conversation.say("save", ui_text.line("save_own_file", path=target, option=own.option))
            return
        self._save_other(conversation, target)

    def _save_target(self, conversation: Conversation, argument: str) -> Path | None:
        from curiobot.chat.ui import text as ui_text

        if self.confine is None:
            return Path(argument).expanduser()
        inside = Path(os.path.realpath(self.confine / argument))
        named_outside = argument.startswith("~") or Path(argument).is_absolute()
        if not named_outside and inside != self.confine and self.confine in inside.parents:
            return inside
        conversation.say("save", ui_text.line("save_confined", path=argument))
        return None

    def _save_other(self, conversation: Conversation, target: Path) -> None:
        from curiobot.chat.interrupts import deferred
        from curiobot.chat.outputs import claimed
        from curiobot.chat.ui import text as ui_text

        if not _ours_to_write(target):  # before its lock: a person's file gets no lock beside it
            conversation.say("save", ui_text.line("save_not_kb", path=target))
            return
        data = knowledge_bytes(conversation.engine.kb.memory())
        try:
            # Under the target's lock: a file another session holds is not written.
            with claimed(target, "knowledge file"), deferred():
                ours = _ours_to_write(target)  # again, under the lock: it may have changed
                if ours:
                    safeio.atomic_write_bytes(target, data)  # a signal waits, acted on after
        except safeio.FileInUse:
            conversation.say("save", ui_text.line("save_in_use", path=target))
            return
        except (UsageError, OSError) as exc:
            reason = safeio.reason(exc) if isinstance(exc, OSError) else _one_line(exc)
            conversation.say("save", ui_text.line("save_failed", path=target, reason=reason))
            return
        if not ours:
            conversation.say("save", ui_text.line("save_not_kb", path=target))
            return
        self.saves += 1
        conversation.say("save", ui_text.line("saved", path=target))

    def _save_kb(self, conversation: Conversation, *, announce: bool) -> None:
        from curiobot.chat.ui import text as ui_text

        assert self.file is not None
        memory = conversation.engine.kb.memory()
        self._latest = memory
        result = self.file.save(memory)
        path = self.file.path
        if not result.ok:
            first = self.failure is None
            self.failure = result.reason
            if first or announce:
                conversation.say(
                    "save", ui_text.line("save_failed", path=path, reason=result.reason)
                )
            else:
                conversation.say("save", ui_text.line("save_still_failing", path=path))
            return
        if self.failure is not None:
            conversation.say("save", ui_text.line("save_recovered", path=path))
        self.failure = None
        if not result.unchanged:
            self.saves += 1
        if result.merged:
            labels = ", ".join(result.merged)
            conversation.say("save", ui_text.line("kb_merged", path=path, labels=labels))
        if result.recreated:
            conversation.say("save", ui_text.line("kb_recreated", path=path))
        if announce:
            conversation.say("save", ui_text.line("saved", path=path))

    def recover(self, conversation: Conversation, session_id: str) -> Path | None:
        """Write what could not be saved to a recovery file; its path, or None if that failed."""
        if self.file is None or not self.unsaved:
            return None
        from curiobot.chat.interrupts import deferred

        path = recovery_path(self.file.path, session_id)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with deferred():
                safeio.atomic_write_bytes(path, knowledge_bytes(conversation.engine.kb.memory()))
        except OSError:
            return None
        return path

    def close(self) -> None:
        if self.file is not None:
            self.file.close()


class EventLog(QuietObserver):
    """Writes one JSON object per posed question, per line, as it happens (docs/event-log.md).

    Every row carries the session id, so that the rows of several sessions
    appended to one file stay apart; in study mode the scores are left out
    (chat.study.log adds the study's session start and end rows).
    The file is written unbuffered: a row is on disk (or known not to be)
    when `on_record` returns, and a row a full disk refused is kept and
    written after the next one, never half twice.
    """

    def __init__(
        self,
        path: Path,
        *,
        study: bool = False,
        session_id: str | None = None,
        notice: Notice | None = None,
    ) -> None:
        self.path = Path(path)
        self.study = study
        self.session_id = session_id
        self.notice = notice
        self.rows = 0
        self.failure: str | None = None
        self._pending: list[bytes] = []
        try:
            self._file: IO[bytes] | None = self.path.open("ab", buffering=0)
        except OSError as exc:
            raise UsageError(f"cannot open log file {path}: {exc.strerror or exc}") from None

    @property
    def unwritten(self) -> int:
        """Rows not (wholly) written yet."""
        return len(self._pending)

    def row(self, record: QuestionRecord) -> dict[str, Any]:
        """A question row: the session id and event first, then the record (docs/event-log.md)."""
        event = "question" if record.check is None else "check"
        return {"event": event, **record.to_json(scores=not self.study)}

    def on_record(self, record: QuestionRecord) -> None:
        self.write(self.row(record))

    def write(self, doc: dict[str, Any]) -> None:
        """Write one row, with the session id first; kept for later if the disk refuses it."""
        if self._file is None:
            return
        if self.session_id is not None:
            doc = {"session": self.session_id, **doc}
        self._pending.append((json.dumps(doc) + "\n").encode("utf-8"))
        self._drain()

    def _drain(self) -> None:
        from curiobot.chat.interrupts import deferred

        with deferred():  # a row is written whole, or kept to be written again, never both
            self._write_pending()

    def _write_pending(self) -> None:
        from curiobot.chat.ui import text as ui_text

        assert self._file is not None
        while self._pending:
            try:
                written = self._file.write(self._pending[0])
            except OSError as exc:
                if self.failure is None and self.notice is not None:
                    self.notice(
                        ui_text.line("log_failed", path=self.path, reason=safeio.reason(exc))
                    )
                self.failure = safeio.reason(exc)
                return
            written = written or 0
            if written < len(self._pending[0]):
                self._pending[0] = self._pending[0][written:]
                continue
            self._pending.pop(0)
            self.rows += 1
        self.failure = None

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        self.close()

    def close(self) -> None:
        if self._file is not None:
            if self._pending:
                self._drain()
            with contextlib.suppress(OSError):
                self._file.close()
            self._file = None
