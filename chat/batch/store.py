"""A batch's folder on disk: the stream of runs, resuming, sharding, and merging folders.

`DIR/runs.jsonl` is written as the batch goes, one JSON object per line:

- line 1: `{"version": 1, "settings": {...}}`, the settings of results.json;
- `{"session": {...}}` each time a batch starts or resumes in DIR (its
  command, start time, versions: see `chat.batch.provenance`), and
  `{"session_end": {...}}` when one is interrupted;
- one line per run (the run's results.json entry), all runs of a scene
  appended at once when that scene finishes.

A killed batch loses at most the scene being written: a torn last line is
dropped on resume. `--resume` reads the file, checks that the settings are the
same, rewrites it without any unfinished scene, and runs only the scenes not
in it; the final results.json is sorted as always, so it is byte-identical to
an uninterrupted run's.

`--shard i/n` runs every n-th scene, starting with the i-th (1-based), and
records `"shard": {"index": i, "count": n}` in the settings. `merge_folders`
(behind `curiobot report`) puts result folders of the same settings back
together; when the shards cover every scene, the merged results.json is the
one a single run writes.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from curiobot.chat.batch.provenance import Session
from curiobot.chat.batch.results import (
    MAX_RESULTS_BYTES,
    RunResult,
    check_settings,
    results_from_json,
    sort_runs,
)
from curiobot.chat.errors import UsageError
from curiobot.scenes.jsonfile import Fields, JsonError, decode_json, shown

if TYPE_CHECKING:
    from filelock import BaseFileLock

    from curiobot.chat.batch.config import SceneTask

RUNS_FILE = "runs.jsonl"
RUNS_VERSION = 1
PROVENANCE_FILE = "provenance.json"
PARTIAL_FILE = "results.partial.json"
#: Files whose presence means a folder holds results: a new batch there needs
#: --force (start afresh) or --resume (continue).
RESULT_FILES = ("results.json", PARTIAL_FILE, RUNS_FILE, "results.csv", "summary.md")
#: Staging folders of a batch (chat.cli.batch); a killed batch leaves one.
STAGING_PREFIX = ".curiobot-batch-"

SceneKey = tuple[int, str, int]  # (objects, scene, scene_seed)
RunKey = tuple[int, str, int, str]  # ... and the strategy


def scene_key(run: RunResult) -> SceneKey:
    return (run.objects, run.scene, run.scene_seed)


def task_key(task: SceneTask) -> SceneKey:
    return (task.objects, task.scene, task.seed)


def run_key(run: RunResult) -> RunKey:
    return (*scene_key(run), run.strategy)


def _canonical(doc: Any) -> Any:
    """A document as JSON gives it back (tuples become lists), for comparing settings."""
    return json.loads(json.dumps(doc))


# --------------------------------------------------------------------------- the folder


def held_results(out: Path) -> list[str]:
    """The result files in `out`, by name ([] for a fresh or missing folder)."""
    return [name for name in RESULT_FILES if (out / name).exists()]


def refuse_unless_allowed(out: Path, *, force: bool, resume: bool) -> None:
    """An --out that holds results is refused unless --force or --resume says what to do."""
    held = held_results(out)
    if held and not force and not resume:
        raise UsageError(
            f"{out} already holds results ({', '.join(held)}); use --force to replace them, "
            "or --resume to continue the batch"
        )


def lock_folder(out: Path) -> BaseFileLock:
    """One batch at a time in a folder (`DIR/.runs.jsonl.lock`, held until the process ends)."""
    from filelock import FileLock, Timeout

    from curiobot.chat.safeio import lock_path, reason

    lock = FileLock(str(lock_path(out / RUNS_FILE)), timeout=0)
    try:
        lock.acquire()
    except Timeout:
        raise UsageError(
            f"another curiobot batch is writing in {out}; wait for it to end, or use another --out"
        ) from None
    except OSError as exc:
        raise UsageError(f"cannot lock the output directory {out}: {reason(exc)}") from None
    return lock


def remove_stale_staging(out: Path) -> None:
    """Staging folders left by a killed batch (safe under the folder's lock: none is live)."""
    for entry in out.glob(f"{STAGING_PREFIX}*"):
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)


def remove_outputs(out: Path, names: Iterable[str]) -> None:
    for name in names:
        with contextlib.suppress(FileNotFoundError, IsADirectoryError):
            (out / name).unlink()


# --------------------------------------------------------------------------- runs.jsonl


@dataclass(frozen=True, slots=True)
class RunsFile:
    """What a runs.jsonl holds: its settings, its sessions, and the runs of finished scenes."""

    settings: dict[str, Any]
    sessions: tuple[Session, ...]
    runs: tuple[RunResult, ...]
    #: Lines left out: a torn last line, and runs of scenes that did not finish.
    dropped: int


def read_runs_file(path: Path, strategies: Sequence[str] | None = None) -> RunsFile:
    """Parse runs.jsonl; a bad line other than a torn last one is a UsageError.

    With `strategies`, only scenes that have a run of every one of them count
    as finished (a scene's runs are written at once, so this only drops a
    torn write).
    """
    from curiobot.chat.safeio import read_regular

    try:
        data = read_regular(path, "runs file", MAX_RESULTS_BYTES)
    except FileNotFoundError:
        raise UsageError(f"cannot read {path}: file not found") from None
    lines = data.split(b"\n")
    torn = 0
    if lines and lines[-1] == b"":
        lines.pop()
    elif lines:
        lines.pop()  # no newline at the end: a write cut short
        torn = 1
    docs: list[Any] = []
    for n, raw in enumerate(lines, start=1):
        try:
            doc = decode_json(raw)
            if not isinstance(doc, dict):
                raise JsonError("not a JSON object")
        except JsonError as exc:
            if n == len(lines) and not torn:
                torn = 1  # a last line cut short that still ended with a newline
                break
            raise UsageError(f"{path}:{n}: not a line of a curiobot runs file ({exc})") from None
        docs.append(doc)
    if not docs or "settings" not in docs[0]:
        raise UsageError(f"{path}: not a curiobot runs file (its first line holds no settings)")
    if docs[0].get("version") != RUNS_VERSION:
        raise UsageError(
            f"{path}: runs file version {shown(docs[0].get('version'))} is not supported"
        )
    sessions: list[Session] = []
    runs: dict[RunKey, RunResult] = {}
    try:
        settings = check_settings(docs[0]["settings"])
        for n, doc in enumerate(docs[1:], start=2):
            where = f"line {n}"
            if "session" in doc:
                sessions.append(Session.from_json(doc["session"], f"{where}: session"))
            elif "session_end" in doc:
                end = Fields(doc["session_end"], f"{where}: session_end")
                ended = end.text("ended", None, optional=True)
                by = end.text("interrupted_by", None, optional=True)
                if sessions:
                    sessions[-1].ended = ended
                    sessions[-1].execution["interrupted_by"] = by
            else:
                run = RunResult.from_json(doc, f"{where}: run")
                runs[run_key(run)] = run  # a scene run again after a torn write: the last counts
    except JsonError as exc:
        raise UsageError(f"{path}: not a curiobot runs file: {exc}") from None
    finished = list(runs.values())
    if strategies is not None:
        have: dict[SceneKey, set[str]] = {}
        for r in finished:
            have.setdefault(scene_key(r), set()).add(r.strategy)
        whole = {k for k, names in have.items() if set(strategies) <= names}
        finished = [r for r in finished if scene_key(r) in whole]
    dropped = torn + len(runs) - len(finished)
    return RunsFile(settings, tuple(sessions), tuple(finished), dropped)


def _line(doc: Mapping[str, Any]) -> bytes:
    return (json.dumps(doc, separators=(",", ":")) + "\n").encode("utf-8")


class RunStore:
    """DIR/runs.jsonl, open for appending; one write per finished scene."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd: int | None = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CLOEXEC)

    @classmethod
    def create(
        cls,
        path: Path,
        settings: Mapping[str, Any],
        session: Session,
        *,
        earlier: Sequence[Session] = (),
        runs: Sequence[RunResult] = (),
    ) -> RunStore:
        """A new runs.jsonl (atomically), holding `earlier` sessions and `runs` if resuming."""
        from curiobot.chat.safeio import atomic_write_bytes

        parts = [_line({"version": RUNS_VERSION, "settings": dict(settings)})]
        parts += [_line({"session": s.to_json()}) for s in earlier]
        parts += [_line(r.to_json()) for r in runs]
        parts.append(_line({"session": session.to_json()}))
        atomic_write_bytes(path, b"".join(parts))
        return cls(path)

    def append(self, runs: Sequence[RunResult]) -> None:
        """One scene's runs, in one write: a kill leaves the scene whole or torn, never mixed."""
        if self._fd is None or not runs:
            return
        data = b"".join(_line(r.to_json()) for r in runs)
        view = memoryview(data)
        try:
            while view:
                written = os.write(self._fd, view)
                view = view[written:]
        except OSError as exc:  # a full disk: say which file (a torn line is dropped on resume)
            raise OSError(exc.errno, exc.strerror, str(self.path)) from None

    def end_session(self, ended: str, interrupted_by: str | None) -> None:
        """Mark the session's end (an interrupted one; a finished one is in provenance.json)."""
        with contextlib.suppress(OSError):
            if self._fd is not None:
                os.write(self._fd, _line(
                    {"session_end": {"ended": ended, "interrupted_by": interrupted_by}}
                ))  # fmt: skip

    def close(self) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.fsync(self._fd)
            os.close(self._fd)
            self._fd = None


def _differing(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    a, b = _canonical(a), _canonical(b)
    return [k for k in dict.fromkeys([*a, *b]) if a.get(k) != b.get(k)]


def _show(value: Any) -> str:
    return json.dumps(value)


@dataclass(frozen=True, slots=True)
class Resumed:
    """What an earlier batch in the folder had finished."""

    runs: tuple[RunResult, ...]
    sessions: tuple[Session, ...]
    dropped: int


def load_for_resume(
    out: Path, settings: Mapping[str, Any], strategies: Sequence[str]
) -> Resumed | None:
    """The finished runs of the batch in `out`, or None when there is none to resume.

    Refuses (UsageError) when that batch had other settings: its runs would not
    belong in this one's results.
    """
    path = out / RUNS_FILE
    if not path.exists():
        return None
    found = read_runs_file(path, strategies)
    differ = _differing(found.settings, settings)
    if differ:
        key = differ[0]
        raise UsageError(
            f"--resume: {out} holds a batch with other settings ({key}: "
            f"{_show(found.settings.get(key))} there, {_show(dict(settings).get(key))} now); "
            "give the same options, or --force to start afresh"
        )
    return Resumed(found.runs, found.sessions, found.dropped)


# --------------------------------------------------------------------------- shards


def parse_shard(text: str) -> tuple[int, int]:
    """ "2/8" -> (2, 8): the 2nd of 8 shards (1-based)."""
    index, sep, count = text.partition("/")
    try:
        i, n = int(index), int(count)
    except ValueError:
        i = n = 0
    if not sep or n < 1 or not 1 <= i <= n:
        raise ValueError(f"expected a shard like 1/4 (the first of four), got {text!r}")
    return i, n


def shard_tasks(tasks: Sequence[SceneTask], index: int, count: int) -> list[SceneTask]:
    """Every count-th scene of the batch, from the index-th (1-based) on."""
    return list(tasks[index - 1 :: count])


def planned_tasks(settings: Mapping[str, Any]) -> list[SceneTask]:
    """The scenes a batch of these settings runs (all shards together)."""
    from curiobot.chat.batch.config import bundled_tasks, random_tasks

    # Typed (and the plan's size checked) by results.check_settings.
    sizes = [int(m) for m in settings.get("objects") or ()]
    seed = int(settings.get("seed") or 0)
    if settings.get("bundled"):
        return bundled_tasks(seed, sizes)
    return random_tasks(sizes, int(settings.get("scenes") or 0), seed)


# --------------------------------------------------------------------------- merging


@dataclass(frozen=True, slots=True)
class Merged:
    """Result folders put together: the settings of results.json, the runs, the sources."""

    settings: dict[str, Any]
    runs: tuple[RunResult, ...]
    strategies: tuple[str, ...]
    folders: tuple[Path, ...]
    scenes_planned: int
    scenes_present: int

    @property
    def complete(self) -> bool:
        return self.scenes_present == self.scenes_planned


def read_results(folder: Path) -> tuple[dict[str, Any], list[RunResult]]:
    """A finished batch's results.json: (settings, runs); a one-line UsageError otherwise."""
    path = folder / "results.json"
    if not folder.is_dir():
        raise UsageError(f"{folder} is not a directory")
    if not path.exists():
        hint = ""
        if (folder / RUNS_FILE).exists() or (folder / PARTIAL_FILE).exists():
            hint = " (its batch did not finish: run it again with --resume)"
        raise UsageError(f"{folder} holds no results.json{hint}")
    from curiobot.chat.safeio import read_regular

    data = read_regular(path, "results file", MAX_RESULTS_BYTES)
    try:
        return results_from_json(decode_json(data))
    except JsonError as exc:
        raise UsageError(f"{path} is not a results.json of curiobot batch: {exc}") from None


def merge_folders(folders: Sequence[Path]) -> Merged:
    """Put result folders of the same settings together (shards, or repeats of one batch).

    The settings must agree on everything except the shard; a run present in
    two folders must be the same in both. When the runs cover every scene of
    the settings, the settings are those of one unsharded run (so results.json
    is byte-identical to it); otherwise they record which shards are in: one
    as `"shard"`, as its batch wrote it (so a shard re-rendered in place is
    the same shard), several as `"shards"`. A folder of merged shards merges
    again with the others.
    """
    if not folders:
        raise UsageError("give at least one result folder")
    base: dict[str, Any] | None = None
    first: Path | None = None
    shards: set[tuple[int, int]] = set()
    runs: dict[RunKey, tuple[RunResult, Path]] = {}
    for folder in folders:
        settings, found = read_results(folder)
        # One shard ("shard") or several merged before ("shards"): typed by results_from_json.
        held = [settings.pop("shard")] if "shard" in settings else []
        held += settings.pop("shards", None) or []
        shards.update((shard["index"], shard["count"]) for shard in held)
        if base is None:
            base, first = settings, folder
        else:
            differ = _differing(base, settings)
            if differ:
                key = differ[0]
                raise UsageError(
                    f"{folder} was run with other settings than {first} ({key}: "
                    f"{_show(settings.get(key))} there, {_show(base.get(key))} in {first}); "
                    "only folders of the same settings merge"
                )
        for r in found:
            key = run_key(r)
            if key in runs and runs[key][0] != r:
                raise UsageError(
                    f"{runs[key][1]} and {folder} disagree on the run of {r.strategy} on scene "
                    f"seed {r.scene_seed} ({r.objects} objects): they were made by different "
                    "code (see their provenance.json)"
                )
            runs.setdefault(key, (r, folder))
    assert base is not None
    strategies = tuple(base.get("strategies") or sorted({k[3] for k in runs}))
    planned = {task_key(t) for t in planned_tasks(base)}
    present = {k[:3] for k in runs}
    extra = present - planned
    if extra:
        raise UsageError(f"a folder holds runs of a scene its settings do not plan: {min(extra)}")
    settings = dict(base)
    if present != planned:
        # Written as the batch wrote it: one shard as "shard" (a shard re-rendered, or
        # copies of one), so that it still merges as a shard; several as "shards".
        held = [{"index": i, "count": n} for i, n in sorted(shards)]
        if len(held) == 1:
            settings["shard"] = held[0]
        else:
            settings["shards"] = held
    merged = sort_runs((r for r, _ in runs.values()), strategies)
    return Merged(settings, tuple(merged), strategies, tuple(folders), len(planned), len(present))


# --------------------------------------------------------------------------- a batch's folder


class BatchFolder:
    """The --out of one `curiobot batch`: its lock, its runs.jsonl, what it resumes.

    `open` does everything that must happen before any work: the refusal of a
    folder that holds results (unless --force or --resume), the lock, the
    removal of a killed batch's staging folders, reading what is resumed, and
    a fresh runs.jsonl. The command then appends each finished scene, and at
    the end puts the earlier runs and the new ones together.
    """

    def __init__(
        self,
        out: Path,
        settings: Mapping[str, Any],
        strategies: Sequence[str],
        session: Session,
        lock: BaseFileLock,
        resumed: Resumed | None,
    ) -> None:
        self.out = out
        self.settings = dict(settings)
        self.strategies = tuple(strategies)
        self.session = session
        self._lock = lock
        self.resumed = resumed
        self.store: RunStore | None = None

    @classmethod
    def open(
        cls,
        out: Path,
        settings: Mapping[str, Any],
        strategies: Sequence[str],
        session: Session,
        *,
        force: bool,
        resume: bool,
    ) -> BatchFolder:
        refuse_unless_allowed(out, force=force, resume=resume)
        lock = lock_folder(out)
        try:
            remove_stale_staging(out)
            resumed = load_for_resume(out, settings, strategies) if resume else None
        except BaseException:
            lock.release()
            raise
        return cls(out, settings, strategies, session, lock, resumed)

    @property
    def earlier_runs(self) -> tuple[RunResult, ...]:
        return () if self.resumed is None else self.resumed.runs

    def remaining(self, tasks: Sequence[SceneTask]) -> list[SceneTask]:
        """The scenes still to run: all of them, less those a resumed batch finished."""
        done = {scene_key(r) for r in self.earlier_runs}
        return [t for t in tasks if task_key(t) not in done]

    def start(self, outputs: Iterable[str]) -> None:
        """Clear earlier outputs (runs.jsonl too, unless resuming) and start runs.jsonl."""
        remove_outputs(self.out, outputs)
        earlier = () if self.resumed is None else self.resumed.sessions
        self.store = RunStore.create(
            self.out / RUNS_FILE, self.settings, self.session, earlier=earlier,
            runs=sort_runs(self.earlier_runs, self.strategies),
        )  # fmt: skip

    def append(self, runs: Sequence[RunResult]) -> None:
        if self.store is not None:
            self.store.append(runs)

    def interrupted(self, signal_name: str) -> None:
        from curiobot.chat.batch.provenance import now

        if self.store is not None:
            self.store.end_session(now(), signal_name)

    def provenance(self, runs_now: int) -> dict[str, Any]:
        """provenance.json for the finished batch: this session, then the resumed ones."""
        from curiobot.chat.batch.provenance import now, provenance_document

        self.session.ended = now()
        self.session.runs = runs_now
        earlier = () if self.resumed is None else self.resumed.sessions
        return provenance_document(self.session, earlier=earlier)

    def version_warning(self) -> str | None:
        """One line when the resumed sessions ran other versions than this one."""
        if self.resumed is None:
            return None
        from curiobot.chat.batch.provenance import differences

        mine = self.session.to_json()
        for s in self.resumed.sessions:
            differ = differences(s.to_json(), mine)
            if differ:
                return (
                    f"curiobot: warning: resuming runs made with other versions "
                    f"({', '.join(differ)}); results may differ from a single run"
                )
        return None

    def close(self) -> None:
        if self.store is not None:
            self.store.close()
            self.store = None
        self._lock.release()


def ready_folder(folder: Path, what: str) -> None:
    """Make the folder and prove a file can be made in it, before any work starts."""
    from curiobot.chat.safeio import probe_directory, reason

    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{what} {folder} is not a directory")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot create the {what} {folder}: {reason(exc)}") from None
    probe_directory(folder, what)


def commit_staged(written: Sequence[Path], out: Path) -> list[Path]:
    """Move staged files into `out`, results.json last, with Ctrl-C held back meanwhile.

    Once they are in place the command's work is done: a signal after that
    point is ignored (`interrupts.settle`) until the program exits, as the
    files are complete and exit 130 would say they are not.
    """
    from curiobot.chat.interrupts import deferred, settle

    order = sorted(written, key=lambda p: p.name == "results.json")
    with deferred():
        for path in order:
            path.replace(out / path.name)
        settle()
    return [out / p.name for p in written]
