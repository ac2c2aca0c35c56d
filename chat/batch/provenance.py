"""Where a result folder came from: `DIR/provenance.json`, and its lines atop summary.md.

results.json holds what the runs gave and the settings that decide them, and
nothing else, so that it is byte-identical for any --jobs, executor, shard
merge or resume. Everything else a reader needs to trace a result goes here:
the curiobot version and git commit, the versions of the libraries that
shape a run (Python, numpy, OpenCV, spaCy, scipy, and matplotlib for the
figures), the command line, the start and end times, the CPU count and how
the work was spread. A resumed batch lists each of its sessions; a merged
report lists the provenance of every folder it merged.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import json
import os
import platform
import shlex
import subprocess
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from curiobot.scenes.jsonfile import Fields, JsonError, decode_json

#: provenance.json layout version.
PROVENANCE_VERSION = 1

#: Distributions whose versions are recorded, as (shown name, distribution name).
LIBRARIES: tuple[tuple[str, str], ...] = (
    ("numpy", "numpy"),
    ("opencv", "opencv-python-headless"),
    ("spacy", "spacy"),
    ("scipy", "scipy"),
    ("matplotlib", "matplotlib"),
)


def _version_of(distribution: str) -> str | None:
    try:
        return version(distribution)
    except PackageNotFoundError:
        return None


@cache
def versions() -> dict[str, str | None]:
    """curiobot's version, Python's, and those of the libraries that shape a run."""
    out: dict[str, str | None] = {
        "curiobot": _version_of("curiobot"),
        "python": platform.python_version(),
    }
    for shown, dist in LIBRARIES:
        found = _version_of(dist)
        if found is None and shown == "opencv":  # another OpenCV wheel than ours
            with contextlib.suppress(ImportError):
                import cv2

                found = str(cv2.__version__)
        out[shown] = found
    return out


def source_root() -> Path:
    """The folder holding curiobot's source (the repository, for an editable install)."""
    return Path(__file__).resolve().parents[2]


@cache
def git_state(root: Path | None = None) -> dict[str, Any] | None:
    """The commit curiobot's source is at, and whether it has changes; None outside git."""
    root = source_root() if root is None else root
    if not (root / ".git").exists():  # an installed wheel: no repository to ask
        return None

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(
                ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10,
                check=False,
            )  # fmt: skip
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    if commit is None:
        return None
    status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": bool(status) if status is not None else None}


def now() -> str:
    """The time now, in UTC, to the second (ISO 8601)."""
    return dt.datetime.now(dt.UTC).replace(microsecond=0).isoformat()


def cpu_count() -> int:
    """The CPUs this process may use (its affinity), else the machine's."""
    with contextlib.suppress(AttributeError, OSError):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def command_line(argv: Sequence[str] | None = None) -> str:
    """The command as typed: `curiobot batch ...` (shell-quoted)."""
    args = list(sys.argv[1:] if argv is None else argv)
    return shlex.join(["curiobot", *args])


@dataclass(slots=True)
class Session:
    """One run of a command on a result folder: what ran, where, when, spread how."""

    command: str
    started: str
    ended: str | None = None
    cpus: int = field(default_factory=cpu_count)
    platform: str = field(default_factory=platform.platform)
    #: How the work was spread: {"executor": "process", "jobs": 2}, {"executor": "dask", ...}.
    execution: dict[str, Any] = field(default_factory=dict)
    versions: dict[str, str | None] = field(default_factory=versions)
    git: dict[str, Any] | None = field(default_factory=git_state)
    #: Runs this session did (a resumed batch's earlier sessions did the rest).
    runs: int | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "command": self.command,
            "started": self.started,
            "ended": self.ended,
            "cpus": self.cpus,
            "platform": self.platform,
            "execution": dict(self.execution),
            "versions": dict(self.versions),
            "git": None if self.git is None else dict(self.git),
            "runs": self.runs,
        }

    @classmethod
    def from_json(cls, doc: Any, where: str = "session") -> Session:
        """A session of runs.jsonl or provenance.json; a wrong type is a JsonError naming it."""
        f = Fields(doc, where)
        versions = f.object("versions", None, optional=True)
        git = f.object("git", None, optional=True)
        if git is not None:
            git.text("commit", None, optional=True)
        execution = f.object("execution", None, optional=True)
        return cls(
            command=f.text("command", ""),
            started=f.text("started", ""),
            ended=f.text("ended", None, optional=True),
            cpus=f.integer("cpus", 0, minimum=0, optional=True) or 0,
            platform=f.text("platform", ""),
            execution={} if execution is None else dict(execution.doc),
            versions={}
            if versions is None
            else {k: versions.text(k, optional=True) for k in versions.doc},
            git=None if git is None else dict(git.doc),
            runs=f.integer("runs", None, minimum=0, optional=True),
        )


def start_session(argv: Sequence[str] | None = None, **execution: Any) -> Session:
    return Session(command=command_line(argv), started=now(), execution=dict(execution))


def provenance_document(
    session: Session,
    *,
    earlier: Sequence[Session] = (),
    sources: Sequence[Mapping[str, Any]] = (),
) -> dict[str, Any]:
    """provenance.json: this session at the top, earlier sessions and merged folders below."""
    doc: dict[str, Any] = {"version": PROVENANCE_VERSION, **session.to_json()}
    if earlier:
        doc["earlier_sessions"] = [s.to_json() for s in earlier]
    if sources:
        doc["sources"] = [dict(s) for s in sources]
    return doc


def write_provenance(path: Path, doc: Mapping[str, Any]) -> Path:
    path.write_text(json.dumps(dict(doc), indent=1) + "\n", encoding="utf-8")
    return path


#: provenance.json is a few kilobytes; a merge of merges nests its sources' files.
MAX_PROVENANCE_BYTES = 10_000_000


def read_provenance(folder: Path) -> dict[str, Any] | None:
    """A result folder's provenance.json, or None when it has none.

    It is read as every input is (bounded, a regular file, typed): one that
    is there but is not a provenance.json is a one-line UsageError.
    """
    from curiobot.chat.errors import UsageError
    from curiobot.chat.safeio import read_regular

    path = folder / "provenance.json"
    try:
        data = read_regular(path, "provenance file", MAX_PROVENANCE_BYTES)
    except FileNotFoundError:
        return None
    try:
        doc = decode_json(data)
        check_provenance(doc)
    except JsonError as exc:
        raise UsageError(f"{path} is not a provenance.json of curiobot: {exc}") from None
    return dict(doc)


def check_provenance(doc: Any) -> None:
    """The keys of provenance.json that are read back, typed (JsonError names the key)."""
    f = Fields(doc)
    f.integer("version", None, minimum=0, optional=True)
    Session.from_json(doc, "provenance")
    for where, earlier in f.items("earlier_sessions", []):
        Session.from_json(earlier, where)
    for where, source in f.items("sources", []):
        Fields(source, where).object("provenance", None, optional=True)


def _versions_line(v: Mapping[str, str | None]) -> str:
    names = {"python": "Python", "numpy": "numpy", "opencv": "OpenCV", "spacy": "spaCy",
             "scipy": "scipy", "matplotlib": "matplotlib"}  # fmt: skip
    return ", ".join(f"{shown} {v.get(key) or '?'}" for key, shown in names.items())


def _git_text(g: Mapping[str, Any] | None) -> str:
    if not g:
        return "no git commit"
    dirty = " with uncommitted changes" if g.get("dirty") else ""
    return f"git {str(g.get('commit', '?'))[:12]}{dirty}"


def markdown(doc: Mapping[str, Any]) -> str:
    """The lines atop summary.md: the short form of provenance.json."""
    v = doc.get("versions") or {}
    execution = doc.get("execution") or {}
    spread = ", ".join(f"{k} {val}" for k, val in execution.items() if val is not None)
    lines = [
        f"- curiobot {v.get('curiobot') or '?'} ({_git_text(doc.get('git'))}); "
        + _versions_line(v),
        f"- command: `{doc.get('command', '')}`",
        f"- started {doc.get('started')}, ended {doc.get('ended')}; {doc.get('cpus')} CPUs"
        + (f"; {spread}" if spread else ""),
    ]
    earlier = doc.get("earlier_sessions") or []
    if earlier:
        lines.append(
            f"- resumed: {len(earlier)} earlier session(s), the first started "
            f"{earlier[0].get('started')} (provenance.json lists them)"
        )
    sources = doc.get("sources") or []
    if sources:
        lines.append(f"- merged from {len(sources)} folders (provenance.json lists them)")
    from curiobot.chat.sanitize import terminal_safe

    # The command line and the versions come from files and argv: escapes shown, not sent.
    return (
        "Provenance (details in provenance.json):\n\n" + "\n".join(map(terminal_safe, lines)) + "\n"
    )


def differences(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    """Names of the versions (and the commit) that differ between two sessions' records."""
    out = [k for k in sorted({*a.get("versions", {}), *b.get("versions", {})})
           if a.get("versions", {}).get(k) != b.get("versions", {}).get(k)]  # fmt: skip
    ga, gb = a.get("git") or {}, b.get("git") or {}
    if ga.get("commit") != gb.get("commit"):
        out.append("git commit")
    return out
