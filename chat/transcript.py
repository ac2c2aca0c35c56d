"""Scripted transcripts: conversations written down as tests (docs/transcripts.md).

A transcript is plain text. A header says which scene, what the robot knows,
the strategy and the seed; then come the human's lines, what the robot must
(or must not) say, and assertions about what it knows. `replay` runs it
through the same conversation loop as the chat, with a `ScriptedHuman`
speaking the human lines and checking everything else as it goes.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import regex

from curiobot.chat.messages import Reply, RobotLine
from curiobot.scenes.bundled import DEFAULT_SCENE, PAPER_KNOWS

#: Seconds one `robot /regex/` may take to match a line. A transcript is
#: untrusted input, and a pattern such as ^(\w+\s?)*$ can take exponential time.
REGEX_TIMEOUT = 1.0
#: The largest `robot /regex/` by `regex_size`: nested counted repeats multiply
#: what the pattern compiles to ((?:(?:a{1000}){1000}){1000} is 10^9 and took
#: 2.2 GB before a MemoryError), while this limit compiles in a few milliseconds.
MAX_REGEX_SIZE = 20_000
#: Transcripts are hand-written text; anything bigger is not one.
MAX_TRANSCRIPT_BYTES = 5_000_000
#: Seconds one transcript may run, restarts and all (a 5 MB transcript could
#: restart on 1,000-object scenes 100,000 times). Checked before each session
#: and each human line, so a run stops within one step of its budget.
TRANSCRIPT_BUDGET = 120.0
_NUMBER = re.compile(r"[0-9]{1,18}")

#: Header keys and their defaults (the chat's defaults, SPEC section 3).
HEADER_DEFAULTS: dict[str, str] = {
    "scene": DEFAULT_SCENE,
    "knows": PAPER_KNOWS,
    "features": "color, shape",
    "strategy": "proposed",
    "seed": "0",
    "reask": "on",
    "verify": "off",
    "point": "on",
    "max-level": "3",
    "semantics": "human",
    "kb": "",
    "kb-start": "",
}


class TranscriptError(ValueError):
    """A malformed transcript; the message names the file and line."""


@dataclass(frozen=True, slots=True)
class Step:
    """One line of a transcript's body."""

    line: int
    kind: Literal["human", "robot", "assert", "restart"]
    #: robot: "exact" | "contains" | "regex" | "not"; assert: the assertion's name.
    mode: str
    text: str
    #: A `regex` pattern (matched with a time limit).
    pattern: Any = None
    number: float | None = None
    op: str = "=="


@dataclass(frozen=True, slots=True)
class Transcript:
    path: Path
    header: dict[str, str]
    header_lines: dict[str, int]
    steps: tuple[Step, ...]

    @property
    def name(self) -> str:
        return self.path.stem


@dataclass(frozen=True, slots=True)
class Mismatch:
    """A failed expectation: where, what was expected, what happened."""

    path: Path
    line: int
    expected: str
    actual: tuple[str, ...]
    note: str = ""

    def render(self) -> str:
        out = [
            f"{self.path}:{self.line}: {self.note or 'mismatch'}",
            f"- expected: {self.expected}",
        ]
        if not self.actual:
            out.append("+ actual:   (the robot said nothing here)")
        for i, text in enumerate(self.actual):
            out.append(f"+ {'actual:  ' if i == 0 else '         '} {text}")
        return "\n".join(out)


class TranscriptMismatch(Exception):
    """Raised inside the conversation to stop it at the first failed expectation."""

    def __init__(self, mismatch: Mismatch) -> None:
        super().__init__(mismatch.render())
        self.mismatch = mismatch


# --------------------------------------------------------------------------- parsing

_ROBOT = re.compile(r"^robot\s*(?P<mode>[:~/!])\s?(?P<text>.*)$")
_HUMAN = re.compile(r"^human\s*:\s?(?P<text>.*)$")
_EXPECT = re.compile(r"^expect\s+(?P<text>.+)$")
_HEADER = re.compile(r"^(?P<key>[a-z][a-z-]*)\s*:\s*(?P<value>.*)$")
_KNOWLEDGE = re.compile(r"^knowledge\s*(?P<op>>=|<=|==|=|>|<)?\s*(?P<n>\d+(?:\.\d+)?)\s*%?$")
_ASKED = re.compile(r"^asked\s*(?P<op>>=|<=|==|=|>|<)?\s*(?P<n>\d+)(?:\s+questions?)?$")
_RESTART = re.compile(r"^restart(?:\s*:\s*(?P<text>.*))?$")
_MODES = {":": "exact", "~": "contains", "/": "regex", "!": "not"}
#: Header keys a restart may change (the knowledge file always carries over).
RESTART_KEYS = (
    "scene", "knows", "features", "strategy", "seed", "reask", "verify", "point", "max-level",
    "semantics",
)  # fmt: skip


def parse_transcript(path: str | Path, text: str | None = None) -> Transcript:
    """Read a transcript; a malformed line raises TranscriptError naming it."""
    p = Path(path)
    if text is None:
        text = _read(p)
    header: dict[str, str] = dict(HEADER_DEFAULTS)
    header_lines: dict[str, int] = {}
    steps: list[Step] = []
    for n, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        step = _parse_step(p, n, stripped)
        if step is not None:
            steps.append(step)
            continue
        m = _HEADER.match(stripped)
        if m and not steps and m["key"] in HEADER_DEFAULTS:
            header[m["key"]] = m["value"].strip()
            header_lines[m["key"]] = n
            continue
        if m and m["key"] in HEADER_DEFAULTS:
            raise TranscriptError(
                f"{p}:{n}: header line '{m['key']}:' after the conversation began"
            )
        raise TranscriptError(
            f"{p}:{n}: cannot read this line (expected 'human:', 'robot:', 'robot ~', "
            f"'robot /', 'robot !', 'expect ...', a header such as 'scene:' or a # comment)"
        )
    if not any(s.kind == "human" for s in steps) and not any(s.kind == "robot" for s in steps):
        raise TranscriptError(f"{p}:1: the transcript has no human or robot lines")
    for key in ("seed", "max-level", "reask", "verify", "point", "semantics", "features"):
        problem = _bad_setting(key, header[key])
        if problem:
            raise TranscriptError(f"{p}:{header_lines.get(key, 1)}: {problem}")
    return Transcript(p, header, header_lines, tuple(steps))


def _read(p: Path) -> str:
    from curiobot.chat.errors import UsageError
    from curiobot.chat.safeio import read_regular

    try:
        raw = read_regular(p, "transcript", MAX_TRANSCRIPT_BYTES)
    except FileNotFoundError:
        raise TranscriptError(f"{p}: cannot read transcript: file not found") from None
    except UsageError as exc:
        raise TranscriptError(f"{p}: {exc}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise TranscriptError(f"{p}: cannot read transcript: not UTF-8 text") from None


def _bad_setting(key: str, value: str) -> str | None:
    """What is wrong with a header (or restart) setting that must be a number or on/off."""
    if key in ("seed", "max-level") and not _NUMBER.fullmatch(value):
        return f"'{key}:' must be a whole number from 0 up, got {value!r}"
    if key in ("reask", "verify", "point") and value not in ("on", "off"):
        return f"'{key}:' must be on or off, got {value!r}"
    if key == "semantics" and value not in ("human", "paper"):
        return f"'semantics:' must be human or paper, got {value!r}"
    if key == "features":
        from curiobot.core.errors import KnowledgeError
        from curiobot.core.features import features_named

        try:
            features_named(feature_list(value))
        except KnowledgeError as exc:
            return f"'features:' {exc}"
    return None


def feature_list(value: str) -> tuple[str, ...]:
    """ "color, shape, size" -> ("color", "shape", "size")."""
    return tuple(name for name in (part.strip() for part in value.split(",")) if name)


def _parse_step(path: Path, n: int, line: str) -> Step | None:
    if m := _HUMAN.match(line):
        return Step(n, "human", "say", m["text"])
    if m := _ROBOT.match(line):
        mode = _MODES[m["mode"]]
        body = m["text"].strip()
        if not body:
            raise TranscriptError(f"{path}:{n}: empty robot expectation")
        pattern = None
        if mode == "regex":
            if body.endswith("/") and len(body) > 1:
                body = body[:-1]
            pattern = compile_pattern(path, n, body)
        return Step(n, "robot", mode, body, pattern)
    if m := _EXPECT.match(line):
        return _parse_assertion(path, n, m["text"].strip())
    if m := _RESTART.match(line):
        overrides = (m["text"] or "").strip()
        for item in filter(None, (part.strip() for part in overrides.split(";"))):
            key, sep, value = item.partition("=")
            if not sep or key.strip() not in RESTART_KEYS:
                keys = ", ".join(RESTART_KEYS)
                raise TranscriptError(f"{path}:{n}: restart takes 'key=value; ...', keys: {keys}")
            problem = _bad_setting(key.strip(), value.strip())
            if problem:
                raise TranscriptError(f"{path}:{n}: restart: {problem}")
        return Step(n, "restart", "restart", overrides)
    return None


def compile_pattern(path: Path, n: int, body: str) -> regex.Pattern[str]:
    """A `robot /regex/` compiled within its budgets: a size limit, then the match timeout.

    The size is checked before compiling (the compiler has no limit of its own);
    a pattern under it that still takes longer than REGEX_TIMEOUT to compile is
    refused as one that takes too long to match is.
    """
    size = regex_size(body)
    if size > MAX_REGEX_SIZE:
        raise TranscriptError(
            f"{path}:{n}: the regular expression is too large (its repeats make about "
            f"{size:,} steps; at most {MAX_REGEX_SIZE:,}); simplify it"
        )
    started = time.monotonic()
    try:
        pattern = regex.compile(body)
    except (regex.error, ValueError, OverflowError, RecursionError, MemoryError) as exc:
        raise TranscriptError(f"{path}:{n}: bad regular expression: {exc}") from None
    if time.monotonic() - started > REGEX_TIMEOUT:
        raise TranscriptError(
            f"{path}:{n}: the regular expression took over {REGEX_TIMEOUT:g} s to compile; "
            "simplify it"
        )
    return pattern


_REPEAT = re.compile(r"\{([0-9]*)(?:,([0-9]*))?\}")


def regex_size(pattern: str) -> int:
    """An upper estimate of what a pattern compiles to: atoms, times their counted repeats.

    Each atom (a character, an escape, a class) counts 1, a group the sum of
    its parts, and a counted repeat {m,n} multiplies what it repeats by its
    largest count; * + ? do not multiply (they loop). Alternatives add up. It
    over-counts rather than under-counts, and stops counting past the limit.
    """
    cap = MAX_REGEX_SIZE + 1
    totals = [0]  # the size of each open group so far
    lasts = [0]  # the size of the last atom or group in it (what a repeat repeats)
    i = 0
    while i < len(pattern):
        ch = pattern[i]
        if ch == "\\":
            i += 2
            if pattern[i - 1 : i] in ("p", "P", "N", "x", "u", "U", "g", "k") and pattern[
                i : i + 1
            ] in ("{", "<"):
                close = pattern.find("}" if pattern[i] == "{" else ">", i)
                i = len(pattern) if close < 0 else close + 1
            atom = 1
        elif ch == "[":
            i = _class_end(pattern, i)
            atom = 1
        elif ch == "(":
            totals.append(0)
            lasts.append(0)
            i += 1
            continue
        elif ch == ")" and len(totals) > 1:
            atom = totals.pop()
            lasts.pop()
            i += 1
        elif ch == "{" and (m := _REPEAT.match(pattern, i)):
            count = max(int(m[1] or 0), int(m[2] or 0), 1)
            grown = min(lasts[-1] * count, cap)
            totals[-1] = min(totals[-1] + grown - lasts[-1], cap)
            lasts[-1] = grown
            i = m.end()
            continue
        else:
            atom = 1
            i += 1
        totals[-1] = min(totals[-1] + atom, cap)
        lasts[-1] = atom
    return min(sum(totals), cap)


def _class_end(pattern: str, start: int) -> int:
    """The index just past the character class that opens at `start`."""
    i = start + 1
    if pattern[i : i + 1] == "^":
        i += 1
    if pattern[i : i + 1] == "]":
        i += 1  # a leading ] is a literal
    while i < len(pattern) and pattern[i] != "]":
        i += 2 if pattern[i] == "\\" else 1
    return i + 1


def _parse_assertion(path: Path, n: int, text: str) -> Step:
    low = text.lower()
    if m := _KNOWLEDGE.match(low):
        op = "==" if m["op"] in (None, "=") else m["op"]
        return Step(n, "assert", "knowledge", text, number=float(m["n"]), op=op)
    if m := _ASKED.match(low):
        op = "==" if m["op"] in (None, "=") else m["op"]
        return Step(n, "assert", "asked", text, number=float(m["n"]), op=op)
    if low.startswith("knows "):
        return Step(n, "assert", "knows", text[6:].strip().lower())
    if low.startswith("not knows ") or low.startswith("does not know "):
        return Step(n, "assert", "not_knows", low.split(" ", 2)[-1].removeprefix("know ").strip())
    if low in ("no ambiguous question so far", "no ambiguous questions so far", "no ambiguous"):
        return Step(n, "assert", "no_ambiguous", text)
    if low == "complete":
        return Step(n, "assert", "complete", text)
    raise TranscriptError(
        f"{path}:{n}: unknown assertion {text!r} (known: knowledge N%, knows LABEL, "
        f"not knows LABEL, asked N, no ambiguous question so far, complete)"
    )


# --------------------------------------------------------------------------- checking


@dataclass(frozen=True, slots=True)
class State:
    """What assertions look at: the robot's knowledge and question counts."""

    knowledge: float
    known_labels: frozenset[str]
    asked: int
    ambiguous: int
    complete: bool


_OPS: dict[str, Callable[[float, float], bool]] = {
    "==": lambda a, b: abs(a - b) < 0.5,
    ">=": lambda a, b: a >= b - 1e-9,
    "<=": lambda a, b: a <= b + 1e-9,
    ">": lambda a, b: a > b,
    "<": lambda a, b: a < b,
}


def check_block(path: Path, steps: Sequence[Step], said: Sequence[str]) -> Mismatch | None:
    """Match a block's robot expectations against what the robot said in it.

    Positive expectations match distinct lines in order (other lines may come
    between them); a negated one must match no line of the block.
    """
    pos = 0
    for step in steps:
        if step.mode == "not":
            hits = [s for s in said if step.text in s]
            if hits:
                return Mismatch(
                    path, step.line, f"(not) {step.text}", tuple(hits), "said what it must not"
                )
            continue
        for i in range(pos, len(said)):
            if _matches(path, step, said[i]):
                pos = i + 1
                break
        else:
            return Mismatch(
                path, step.line, _describe(step), tuple(said[pos:]), "robot line not found"
            )
    return None


def _matches(path: Path, step: Step, text: str) -> bool:
    if step.mode == "exact":
        return text == step.text
    if step.mode == "contains":
        return step.text in text
    assert step.pattern is not None
    try:
        return step.pattern.search(text, timeout=REGEX_TIMEOUT) is not None
    except TimeoutError:
        raise TranscriptError(
            f"{path}:{step.line}: the regular expression /{step.text}/ took over "
            f"{REGEX_TIMEOUT:g} s to match; simplify it"
        ) from None


def _describe(step: Step) -> str:
    return {"exact": step.text, "contains": f"(contains) {step.text}", "regex": f"/{step.text}/"}[
        step.mode
    ]


def check_assertion(path: Path, step: Step, state: State) -> Mismatch | None:
    ok: bool
    actual: str
    if step.mode == "knowledge":
        assert step.number is not None
        ok = _OPS[step.op](state.knowledge, step.number)
        actual = f"knowledge {state.knowledge:.1f}%"
    elif step.mode == "asked":
        assert step.number is not None
        ok = _OPS[step.op](state.asked, step.number)
        actual = f"asked {state.asked}"
    elif step.mode == "knows":
        ok = step.text in state.known_labels
        actual = "knows " + (", ".join(sorted(state.known_labels)) or "nothing")
    elif step.mode == "not_knows":
        ok = step.text not in state.known_labels
        actual = f"knows {step.text}"
    elif step.mode == "no_ambiguous":
        ok = state.ambiguous == 0
        actual = f"{state.ambiguous} ambiguous question(s)"
    else:
        ok = state.complete
        actual = f"not complete (knowledge {state.knowledge:.1f}%)"
    if ok:
        return None
    expected = {"knows": f"knows {step.text}", "not_knows": f"not knows {step.text}"}
    what = expected.get(step.mode, step.text)
    return Mismatch(path, step.line, f"expect {what}", (actual,), "assertion failed")


# --------------------------------------------------------------------------- the scripted human


@dataclass
class ScriptedHuman:
    """Speaks a transcript's human lines and checks everything between them.

    `state` is asked for the robot's knowledge whenever an assertion comes up.
    A failed expectation raises TranscriptMismatch, which ends the conversation.
    """

    transcript: Transcript
    state: Callable[[], State]
    #: Set when the human left at a `restart` line; the runner starts a new session.
    restart: Step | None = None
    #: time.monotonic() past which the transcript is over its budget (TRANSCRIPT_BUDGET).
    deadline: float | None = None
    _index: int = 0
    _said: list[str] = field(default_factory=list)
    lines_heard: list[RobotLine] = field(default_factory=list)

    def observe(self, line: RobotLine) -> None:
        self._said.append(line.text)
        self.lines_heard.append(line)

    def act(self) -> Reply | None:
        if self.restart is not None:
            return None  # still leaving: the session ends before the restart
        human = self._run_until_human()
        if human is None:
            return None
        self.check_budget(human.line)
        return Reply(human.text)

    def check_budget(self, line: int) -> None:
        """A TranscriptError once the transcript has run past its time budget."""
        if self.deadline is not None and time.monotonic() > self.deadline:
            raise TranscriptError(
                f"{self.transcript.path}:{line}: the transcript ran past its time budget "
                f"of {TRANSCRIPT_BUDGET:g} s; split it into shorter ones"
            )

    def resume(self, state: Callable[[], State]) -> None:
        """Continue after a restart, in a new session."""
        self.restart = None
        self.state = state
        self._said = []

    def finish(self) -> None:
        """Check what is left after the conversation ended."""
        if self.restart is not None:
            return
        rest = self._run_until_human()
        if rest is not None:
            raise TranscriptMismatch(
                Mismatch(
                    self.transcript.path,
                    rest.line,
                    f"human: {rest.text}",
                    ("(the conversation ended before this line)",),
                    "conversation ended early",
                )
            )

    def _run_until_human(self) -> Step | None:
        steps = self.transcript.steps
        block: list[Step] = []
        while self._index < len(steps):
            step = steps[self._index]
            self._index += 1
            if step.kind == "robot":
                block.append(step)
                continue
            self._check(block)
            block = []
            if step.kind == "human":
                self._said = []
                return step
            if step.kind == "restart":
                self._said = []
                self.restart = step
                return None
            mismatch = check_assertion(self.transcript.path, step, self.state())
            if mismatch:
                raise TranscriptMismatch(mismatch)
        self._check(block)
        return None

    def _check(self, block: list[Step]) -> None:
        if not block:
            return
        mismatch = check_block(self.transcript.path, block, self._said)
        if mismatch:
            raise TranscriptMismatch(mismatch)
