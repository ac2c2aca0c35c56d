"""Replay scripted transcripts, and record live sessions as transcripts.

`replay_file` runs a transcript (chat/transcript.py) through the chat's own
conversation loop: the same scene loading and perception, knowledge base,
engine, NLU and knowledge file as `curiobot chat`, with a `ScriptedHuman`
in place of the keyboard. `Recorder` is the observer behind
`curiobot chat --record FILE`, which writes what it sees as a transcript that
replays green.
"""

from __future__ import annotations

import shlex
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from curiobot.chat.conversation import Conversation, Policy, QuietObserver, Robot
from curiobot.chat.messages import Reply, RobotLine, Summary
from curiobot.chat.persistence import KnowledgeSaver
from curiobot.chat.transcript import (
    HEADER_DEFAULTS,
    ScriptedHuman,
    State,
    Transcript,
    TranscriptError,
    TranscriptMismatch,
    feature_list,
    parse_transcript,
)

if TYPE_CHECKING:
    from curiobot.chat.conversation import ConversationEngine
    from curiobot.chat.session import ChatOptions, SessionContext
    from curiobot.core.engine import Engine


@dataclass(frozen=True, slots=True)
class ReplayResult:
    """The outcome of one transcript: passed, or the report of what went wrong."""

    path: Path
    ok: bool
    report: str
    summary: Summary | None = None


def replay_file(path: str | Path) -> ReplayResult:
    """Replay one transcript. A malformed one raises TranscriptError.

    A transcript is untrusted input: everything the replay writes (its
    knowledge file, /save) stays inside a scratch folder that is removed
    afterwards.
    """
    import shutil
    import uuid

    from curiobot.chat.safeio import remove_stale_scratch, scratch_folder

    transcript = parse_transcript(path)
    remove_stale_scratch()  # the scratch folders of replays killed outright (SIGKILL)
    work = scratch_folder(f"replay-{uuid.uuid4().hex[:12]}")  # marked as this process's
    try:
        return _replay(transcript, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _replay(transcript: Transcript, work: Path) -> ReplayResult:
    from curiobot.chat import transcript as transcripts

    header = dict(transcript.header)
    kb_path = _knowledge_file(transcript, header, work)
    human: ScriptedHuman | None = None
    summary: Summary | None = None
    deadline = time.monotonic() + transcripts.TRANSCRIPT_BUDGET
    try:
        while True:
            if human is not None:  # a restart: its scene may be the slow part
                assert human.restart is not None
                human.check_budget(human.restart.line)
            engine, conversation = _session(transcript, header, kb_path, work)
            state = _state_of(engine, conversation.engine)
            if human is None:
                human = ScriptedHuman(transcript, state, deadline=deadline)
            else:
                human.resume(state)
            summary = conversation.run(human)
            human.finish()  # checks what follows; stops at a restart line
            if human.restart is None:
                break
            header.update(_overrides(human.restart.text))
    except TranscriptMismatch as exc:
        return ReplayResult(transcript.path, False, exc.mismatch.render(), summary)
    return ReplayResult(transcript.path, True, f"PASS {transcript.name}", summary)


def _overrides(text: str) -> dict[str, str]:
    out = {}
    for item in filter(None, (part.strip() for part in text.split(";"))):
        key, _, value = item.partition("=")
        out[key.strip()] = value.strip()
    return out


def _knowledge_file(transcript: Transcript, header: dict[str, str], work: Path) -> Path | None:
    """The replay's knowledge file: always in the scratch folder, never beside the transcript."""
    name = header.get("kb", "")
    start = header.get("kb-start", "")
    if not name and not start:
        return None
    base = Path(name).name
    path = work / (base if base not in ("", ".", "..") else "knowledge.json")
    if start:
        source = transcript.path.parent / start
        if not source.exists():
            line = transcript.header_lines.get("kb-start", 1)
            raise TranscriptError(f"{transcript.path}:{line}: kb-start file not found: {source}")
        from curiobot.chat.errors import UsageError
        from curiobot.chat.persistence import MAX_KB_BYTES
        from curiobot.chat.safeio import read_regular

        try:
            path.write_bytes(read_regular(source, "kb-start file", MAX_KB_BYTES))
        except UsageError as exc:
            line = transcript.header_lines.get("kb-start", 1)
            raise TranscriptError(f"{transcript.path}:{line}: {exc}") from None
    return path


def _options(transcript: Transcript, header: dict[str, str], kb: Path | None) -> ChatOptions:
    from curiobot.chat.errors import UsageError
    from curiobot.chat.session import ChatOptions

    line = transcript.header_lines.get("scene", 1)
    scene = header["scene"].strip()
    kwargs: dict[str, object] = {}
    if scene.startswith("--"):
        try:
            words = shlex.split(scene)
            pairs = dict(zip(words[::2], words[1::2], strict=True))
            kwargs = {"objects": int(pairs.pop("--objects")), "seed": int(pairs.pop("--seed", "0"))}
        except (KeyError, ValueError):
            pairs = {"?": "?"}
        if pairs:
            msg = f"scene must be a name, a file or '--objects N --seed S', got {scene!r}"
            raise TranscriptError(f"{transcript.path}:{line}: {msg}")
    elif scene.endswith(".png"):
        kwargs = {"image": transcript.path.parent / scene}
    elif scene.endswith(".json"):
        kwargs = {"scene": str(transcript.path.parent / scene)}
    else:
        kwargs = {"scene": scene}
    try:
        return ChatOptions(
            knows=header["knows"],
            features=feature_list(header["features"]),
            strategy=header["strategy"],
            kb=kb,
            max_level=int(header["max-level"]),
            reask=header["reask"] == "on",
            verify=header["verify"] == "on",
            pointing=header["point"] == "on",
            semantics=header["semantics"],
            **kwargs,  # type: ignore[arg-type]
        )
    except UsageError as exc:
        raise TranscriptError(f"{transcript.path}:{line}: {exc}") from None


def _session(
    transcript: Transcript, header: dict[str, str], kb_path: Path | None, work: Path
) -> tuple[Engine, Conversation]:
    """Build the engine and the conversation exactly as the chat does."""
    from curiobot.chat.errors import UsageError
    from curiobot.chat.persistence import KnowledgeFile, check_fits
    from curiobot.chat.session import knowledge_base, load_scene_for_chat
    from curiobot.core.engine import Engine
    from curiobot.core.errors import KnowledgeError
    from curiobot.scenes.model import SceneError

    options = _options(transcript, header, kb_path)
    kb_file: KnowledgeFile | None = None
    try:
        kb_file = KnowledgeFile.open(kb_path) if kb_path is not None else None
        memory = kb_file.memory if kb_file is not None else None
        scene = load_scene_for_chat(options)
        if memory is not None and kb_path is not None:
            check_fits(memory, kb_path, scene.perceived)
        kb = knowledge_base(scene.perceived, options, memory)
        engine = Engine(
            kb,
            options.strategy,
            seed=int(header["seed"]),
            max_level=options.max_level,
            reading=options.semantics,
        )
    except (SceneError, KnowledgeError, UsageError) as exc:
        if kb_file is not None:
            kb_file.close()
        raise TranscriptError(f"{transcript.path}:1: {exc}") from None
    saver = _ClosingSaver(kb_file, confine=work)
    conversing: ConversationEngine = engine
    if options.verify:
        from curiobot.chat.batch.verify import VerifyingEngine

        conversing = VerifyingEngine(engine, max_level=options.max_level)
    policy = Policy(reask=options.reask, point=options.pointing)
    return engine, Conversation(Robot(conversing), [saver], policy)


class _ClosingSaver(KnowledgeSaver):
    """The replay's saver: confined to the scratch folder, and unlocks the file at the end."""

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        super().on_end(conversation, summary)
        self.close()


def _state_of(engine: Engine, conversing: ConversationEngine) -> Callable[[], State]:
    def state() -> State:
        kb = engine.kb
        return State(
            knowledge=kb.percent,
            known_labels=frozenset(kb.known_labels()),
            asked=conversing.questions,  # verification questions included
            ambiguous=sum(1 for o in engine.outcomes if o == "ambiguous"),
            complete=kb.complete,
        )

    return state


# --------------------------------------------------------------------------- recording

#: Robot lines that vary from run to run (times, the file system's state), so a
#: recording leaves them out.
_UNRECORDED = ("summary", "learned_list", "save")


#: The first line of every recording: how a transcript is known to be one.
RECORDED_HEADER = "# Recorded by curiobot chat --record; replay: curiobot replay."


def kb_copy_path(record: Path) -> Path:
    """Where --record FILE copies the knowledge file the session started from."""
    return record.with_name(record.stem + ".kb.json")


def check_record_target(record: Path, kb: Path | None) -> None:
    """Refuse, before the session starts, a --record whose knowledge copy would destroy a file.

    With --kb, `--record notes.txt` copies the knowledge file to notes.kb.json.
    A file there is replaced only when it is that copy from an earlier
    recording to the same name: notes.txt is a recording and names it
    (`kb-start: notes.kb.json`). Anything else there is someone's file.
    """
    from curiobot.chat.errors import UsageError

    if kb is None:
        return
    from curiobot.chat.safeio import same_file

    copy = kb_copy_path(record)
    if not (copy.exists() or copy.is_symlink()) or _records_copy(record, copy):
        return
    if same_file(copy, kb):
        return  # the copy would be the --kb file itself: refused as the same file, later

    raise UsageError(
        f"--record {record} would overwrite {copy}, which is not the knowledge copy of an "
        f"earlier recording to {record.name}; move it, or record to another name "
        "(nothing was written)"
    )


def _records_copy(record: Path, copy: Path) -> bool:
    from curiobot.chat.errors import UsageError
    from curiobot.chat.safeio import read_regular
    from curiobot.chat.transcript import MAX_TRANSCRIPT_BYTES

    try:
        text = read_regular(record, "transcript", MAX_TRANSCRIPT_BYTES).decode("utf-8")
    except (FileNotFoundError, UsageError, UnicodeDecodeError):
        return False
    lines = text.splitlines()
    return bool(lines) and lines[0] == RECORDED_HEADER and f"kb-start: {copy.name}" in lines


def recording_recovery_path(record: Path, session_id: str) -> Path:
    """Where a transcript that could not be written to `record` is kept (the state folder)."""
    from curiobot.chat.persistence import state_dir

    return state_dir() / "unsaved" / f"{record.stem}-{session_id}{record.suffix or '.txt'}"


class Recorder(QuietObserver):
    """Writes a live session as a transcript (`curiobot chat --record FILE`).

    The header pins down everything the session depends on (scene, initial
    knowledge, strategy, tie-break seed, policy); a knowledge file the session
    started from is copied beside the transcript, so the replay starts from it too.
    The file is written when the session ends, whichever way it ends; if it
    cannot be (a full disk), the transcript is kept in the state folder and
    the end of the session says where (`lost_lines`).
    """

    def __init__(self, path: Path, context: SessionContext) -> None:
        self.path = Path(path)
        self.session_id = context.session_id
        self.lines: list[str] = [RECORDED_HEADER]
        self.lines += [f"{key}: {value}" for key, value in _header_for(context).items()]
        #: Whether the transcript has been written (or tried and kept elsewhere).
        self.kept = False
        self.failure: str | None = None
        self.recovered: Path | None = None
        kb = context.options.kb
        if kb is not None and kb.is_file():
            from curiobot.chat.errors import UsageError
            from curiobot.chat.persistence import MAX_KB_BYTES
            from curiobot.chat.safeio import atomic_write_bytes, read_regular, reason

            copy = kb_copy_path(self.path)
            try:
                atomic_write_bytes(copy, read_regular(kb, "knowledge file", MAX_KB_BYTES))
            except OSError as exc:
                raise UsageError(f"cannot write {copy} for --record: {reason(exc)}") from None
            self.lines.append(f"kb-start: {copy.name}")
        self.lines.append("")

    def on_line(self, line: RobotLine) -> None:
        if line.kind not in _UNRECORDED:
            self.lines.append(f"robot: {line.text}")

    def on_reply(self, reply: Reply) -> None:
        self.lines.append(f"human: {reply.text}")

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        self.keep_files(conversation)

    def keep_files(self, conversation: Conversation) -> None:
        """Write the transcript, once; on a failure keep it in the state folder."""
        if self.kept:
            return
        self.kept = True
        summary = conversation.summary
        if summary is not None:
            self.lines.append(f"expect asked {summary.questions}")
            self.lines.append(f"expect knowledge {summary.knowledge:.1f}%")
            if summary.complete:
                self.lines.append("expect complete")
        from curiobot.chat.interrupts import deferred
        from curiobot.chat.safeio import atomic_write_bytes, reason

        data = ("\n".join(self.lines) + "\n").encode("utf-8")
        try:
            with deferred():
                atomic_write_bytes(self.path, data)
            return
        except OSError as exc:
            self.failure = reason(exc)
        recovery = recording_recovery_path(self.path, self.session_id)
        try:
            recovery.parent.mkdir(parents=True, exist_ok=True)
            with deferred():
                atomic_write_bytes(recovery, data)
            self.recovered = recovery
        except OSError:
            self.recovered = None

    def lost_lines(self) -> list[str]:
        """What the end of the session says when the transcript could not be written."""
        from curiobot.chat.ui import text as ui_text

        if self.failure is None:
            return []
        line = ui_text.line("record_not_saved", path=self.path, reason=self.failure)
        if self.recovered is not None:
            return [line, ui_text.line("record_recovery", path=self.recovered)]
        return [line, ui_text.line("record_lost")]


def _header_for(context: SessionContext) -> dict[str, str]:
    options = context.options
    if options.objects is not None:
        seed = 0 if options.seed is None else options.seed
        scene = f"--objects {options.objects} --seed {seed}"
    elif options.image is not None:
        scene = str(options.image.resolve())
    elif options.scene is not None and (options.scene.endswith(".json")):
        scene = str(Path(options.scene).resolve())
    else:
        scene = options.scene or HEADER_DEFAULTS["scene"]
    return {
        "scene": scene,
        "knows": options.knows,
        "features": ", ".join(options.features),
        "strategy": options.strategy,
        "seed": str(context.scene.seed),
        "reask": "on" if options.reask else "off",
        "verify": "on" if options.verify else "off",
        "point": "on" if options.pointing else "off",
        "max-level": str(options.max_level),
        "semantics": options.semantics,
    }


def recorder_factory(path: Path) -> Callable[[SessionContext], Recorder]:
    """An observer factory for `build_session(extra_observers=...)`."""

    def build(context: SessionContext) -> Recorder:
        return Recorder(path, context)

    return build
