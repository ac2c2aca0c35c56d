"""The user docs are true: their commands run, their transcripts replay, their paths exist.

Every fenced block of README.md and docs/*.md tagged `sh` (or bash, shell,
console) is a list of commands: each line that is not blank or a comment (a
line ending in a backslash continues on the next), without a leading `$ `.
Each document's commands run in the order they are written, in one fresh
folder, so that a command that reads a file an earlier one has not written
fails here as it would for a reader. The folder holds links to the
repository's top-level folders (`tests/transcripts/*.txt`, `bench/...` are
found as in a checkout) and `.venv`, a link to the environment running the
tests, so `.venv/bin/curiobot` is the curiobot under test; `curiobot` and
`python` on the PATH are that environment's too.

A command passes when it exits 0, or N when its comment says "exits N", and
prints no traceback. A command that reads stdin and is given none on its line
(`curiobot chat`) reads REPLIES. A `curiobot ...` command, alone or after one
`producer |`, is forked from a warm process (tests/faults/_zygote.py: the
real program without seconds of import time); any other line runs in bash.

The only change made to a command is the one declared here, so that a
100-scene batch takes seconds: a `curiobot batch` runs only its smallest
scene size (its `--objects` list cut to its smallest number, or
`--objects 12`, the smallest of the defaults and of the bundled scenes, when
it gives none) and at most CURIOBOT_DOCS_SCENES scenes (default 1; with
`--shard i/n`, n, so that no shard is empty); any other command's
`--scenes K` is cut the same way. `-rP` shows every command as it ran, and how
long it took. CURIOBOT_DOCS_SCENES=all runs every command exactly as written
(the docs' full experiments: far longer than a test). A command this test
cannot run is listed in NOT_RUN with the reason; a listed command that the
docs no longer have fails the test, so the list cannot go stale. What a
command prints is not checked here: the commands have tests of their own.

Blocks tagged `transcript` are scripted transcripts (docs/transcripts.md) and
must replay green. Blocks tagged `python` run, except README.md's and
docs/api.md's (tests/batch/test_api_example.py runs those); a bare expression
with a Python literal as its comment (`p.intent  # 'answer'`) must equal it.
"""

from __future__ import annotations

import ast
import importlib.util
import io
import os
import re
import signal
import subprocess
import sys
import time
import tokenize
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))
SHELL = frozenset({"sh", "bash", "shell", "console"})
#: Python blocks run by another test module.
PYTHON_ELSEWHERE = {"README.md": "tests/batch/test_api_example.py", "api.md": "the same"}

#: Seconds a command may take (a daemon such as a scheduler would never end).
TIMEOUT = 240
#: The status reported for a command that took longer.
TIMED_OUT = -1

#: What a command that reads replies from stdin is given when its line gives it none.
REPLIES = "a red circle\nno idea\nblue star\n"

#: Commands the test cannot run: a pattern (matched against the whole command) and why.
NOT_RUN: dict[str, str] = {
    r"python3 -m venv \.venv && \.venv/bin/pip install .*": (
        "the quick start makes a venv and installs curiobot from the package index "
        "(minutes, and the network); these tests run in such an install, and the "
        "chat it starts runs here as `curiobot chat` with piped replies"
    ),
    r"dask (scheduler|worker)( .*)?": (
        "starting a Dask scheduler and its workers is the cluster's side, on other "
        "machines; tests/batch/test_batch_executors.py runs a LocalCluster and a "
        "scheduler started by the test"
    ),
    r"curiobot batch .*--scheduler tcp://HOST:\d+ .*": (
        "needs the cluster of the two lines before it (HOST stands for its address); "
        "the --scheduler path is tested against a cluster the test starts"
    ),
    r"python bench/batch\.py": (
        "the batch benchmark runs the full paper experiment for minutes; benchmarks "
        "print medians and are not tests"
    ),
}

SCENES_LIMIT = os.environ.get("CURIOBOT_DOCS_SCENES", "1")
_SCENES = re.compile(r"(?<!\S)--scenes(=|\s+)(\d+)\b")
_OBJECTS = re.compile(r"(?<!\S)--objects(=|\s+)(\d+(?:,\d+)+)\b")
_ANY_OBJECTS = re.compile(r"(?<!\S)--objects(=|\s)")
_SHARD = re.compile(r"(?<!\S)--shard(?:=|\s+)\d+/(\d+)\b")
_BATCH = re.compile(r"(?:^|[\s|])(?:\.venv/bin/curiobot|curiobot|python3? -m curiobot) batch\b")
#: The smallest size of a batch's defaults (12,20,30) and of the bundled scenes.
SMALLEST_SIZE = 12
_CURIOBOT = re.compile(r"^(?:\.venv/bin/curiobot|curiobot|python3? -m curiobot)(?=\s|$)")
_EXITS = re.compile(r"#.*\bexits? (\d+)\b")
_FENCE = re.compile(r"^\s*(```+|~~~+)\s*([\w+-]*)")


@dataclass(frozen=True)
class Block:
    path: Path
    line: int  # of the block's first content line
    lang: str
    text: str


@dataclass(frozen=True)
class Command:
    path: Path
    line: int
    text: str

    @property
    def where(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def blocks(path: Path) -> Iterator[Block]:
    """The fenced blocks of a Markdown file, with their info strings."""
    lines = path.read_text("utf-8").splitlines()
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, lang, start = m[1], m[2].lower(), i + 1
        i += 1
        while i < len(lines) and not lines[i].strip().startswith(fence):
            i += 1
        yield Block(path, start + 1, lang, "\n".join(lines[start:i]) + "\n")
        i += 1


def commands(block: Block) -> Iterator[Command]:
    """The logical lines of a shell block that are commands."""
    pending: list[str] = []
    first = 0
    for k, raw in enumerate(block.text.splitlines()):
        if not pending:
            first = block.line + k
        line = raw.strip()
        if line.endswith("\\"):
            pending.append(line[:-1].strip())
            continue
        text = " ".join([*pending, line]).strip()
        pending = []
        text = text[2:] if text.startswith("$ ") else text
        if text and not text.startswith("#"):
            yield Command(block.path, first, text)


def documented_commands(path: Path) -> list[Command]:
    return [c for b in blocks(path) if b.lang in SHELL for c in commands(b)]


def not_run_reason(command: Command) -> str | None:
    for pattern, reason in NOT_RUN.items():
        if re.fullmatch(pattern, _without_comment(command.text)):
            return reason
    return None


def _without_comment(text: str) -> str:
    """The command without a trailing `# comment` (a # inside quotes stays)."""
    quote = None
    for i, ch in enumerate(text):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or text[i - 1].isspace()):
            return text[:i].rstrip()
    return text


def shrunk(text: str) -> str:
    """The command as this test runs it: a sweep made small, as the module says."""
    if SCENES_LIMIT == "all":
        return text
    limit = int(SCENES_LIMIT)
    command = _without_comment(text)
    batch = _BATCH.search(command)
    if not batch and not _SCENES.search(command):
        return text
    shard = _SHARD.search(command)
    if batch and shard:
        limit = max(limit, int(shard[1]))  # a scene for every shard, so that none is empty
    command = _SCENES.sub(lambda m: f"--scenes{m[1]}{min(int(m[2]), limit)}", command)
    if not batch:
        return command
    if _ANY_OBJECTS.search(command):
        smallest = lambda m: f"--objects{m[1]}{min(int(n) for n in m[2].split(','))}"  # noqa: E731
        return _OBJECTS.sub(smallest, command)
    return f"{command} --objects {SMALLEST_SIZE}"


def split_pipe(text: str) -> list[str] | None:
    """The parts of a simple pipeline `a | b`, or None for anything more than that.

    Quotes and backslashes are respected; `&&`, `;`, `||`, redirections,
    substitutions and background jobs make it "more" (bash runs those).
    """
    parts, current, quote, i = [], [], None, 0
    while i < len(text):
        ch = text[i]
        if quote:
            current.append(ch)
            if ch == "\\" and quote == '"' and i + 1 < len(text):
                current.append(text[i + 1])
                i += 1
            elif ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
            current.append(ch)
        elif ch == "\\" and i + 1 < len(text):
            current.extend(text[i : i + 2])
            i += 1
        elif ch == "#" and (i == 0 or text[i - 1].isspace()):
            break
        elif ch == "|" and text[i + 1 : i + 2] != "|":
            parts.append("".join(current).strip())
            current = []
        elif ch in "&;<>`(){}" or text[i : i + 2] in ("$(", "||"):
            return None
        else:
            current.append(ch)
        i += 1
    parts.append("".join(current).strip())
    return parts if all(parts) else None


# --------------------------------------------------------------------------- running


@dataclass(frozen=True)
class Outcome:
    status: int
    stdout: str
    stderr: str


def _ignored_folders() -> set[str]:
    """Top-level names the repository's .gitignore ignores (plain names, as it lists them)."""
    names = {"build"}
    ignore = ROOT / ".gitignore"
    if ignore.is_file():
        for line in ignore.read_text(encoding="utf-8").splitlines():
            name = line.strip().strip("/")
            if name and not name.startswith("#") and not any(c in name for c in "*?[/!"):
                names.add(name)
    return names


class Runner:
    """Runs one document's commands in one folder, as a reader would, one after another."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        # The project's folders only: a generated one (study-logs/, out/, any
        # the .gitignore names) linked here would catch what the commands write.
        ignored = _ignored_folders()
        for top in ROOT.iterdir():
            if top.is_dir() and not top.name.startswith(".") and top.name not in ignored:
                (folder / top.name).symlink_to(top, target_is_directory=True)
        (folder / ".venv").symlink_to(sys.prefix, target_is_directory=True)
        self.env = {k: v for k, v in os.environ.items() if k not in ("COLORTERM", "FORCE_COLOR")}
        self.env.update(
            PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
            CURIOBOT_STATE_DIR=str(folder / ".state"),
            PYTHONUNBUFFERED="1",
        )
        self.count = 0

    def run(self, text: str) -> Outcome:
        self.count += 1
        out, err = (self.folder / f".out{self.count}", self.folder / f".err{self.count}")
        parts = split_pipe(text)
        if parts and _CURIOBOT.match(parts[-1]) and len(parts) <= 2:
            status = self._fork(parts, out, err)
        else:
            status = self._bash(text, out, err)
        return Outcome(status, out.read_text("utf-8", "replace"), err.read_text("utf-8", "replace"))

    def _bash(self, text: str, out: Path, err: Path) -> int:
        with out.open("wb") as o, err.open("wb") as e:
            proc = subprocess.Popen(
                ["bash", "-c", text],
                cwd=self.folder,
                env=self.env,
                stdin=subprocess.PIPE,
                stdout=o,
                stderr=e,
                start_new_session=True,  # its own group, so that a timeout ends all of it
            )
            try:
                proc.communicate(REPLIES.encode(), timeout=TIMEOUT)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                return TIMED_OUT
        return proc.returncode

    def _fork(self, parts: list[str], out: Path, err: Path) -> int:
        stdin = self.folder / f".in{self.count}"
        if len(parts) == 2:
            status = self._bash(f"{parts[0]} > {stdin.name}", out, err)
            if status != 0:
                return status
        else:
            stdin.write_text(REPLIES)
        # bash expands the words (quotes, globs, ~) exactly as it would for the command.
        words = _CURIOBOT.sub(lambda _: "printf '%s\\0'", parts[-1])
        argv = subprocess.run(
            ["bash", "-c", words], cwd=self.folder, env=self.env, capture_output=True, check=True
        ).stdout.decode()
        zygote = _zygote()
        pid = zygote.spawn(
            argv.split("\0")[:-1], self.folder, self.env, stdin=stdin, stdout=out, stderr=err
        )
        try:
            return zygote.wait(pid, timeout=TIMEOUT)
        except AssertionError:  # no "exited" in time: end it, and keep the spawner usable
            os.kill(pid, signal.SIGKILL)
            zygote.wait(pid, timeout=60)
            return TIMED_OUT


def _zygote():  # -> _reliability_support.Zygote
    """The fault tests' warm spawner, shared with them when they run in the same session."""
    name = "_reliability_support"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            name, ROOT / "tests" / "faults" / f"{name}.py"
        )
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name].shared_zygote()


def expected_status(text: str) -> int:
    m = _EXITS.search(text)
    return int(m[1]) if m else 0


def _report(command: Command, ran: str, outcome: Outcome, expected: int) -> str:
    lines = [f"{command.where}: {command.text}"]
    if ran != command.text:
        lines.append(f"  ran as: {ran}")
    status = f"killed after {TIMEOUT} s" if outcome.status == TIMED_OUT else outcome.status
    lines.append(f"  exit {status}, expected {expected}")
    for name, text in (("stdout", outcome.stdout), ("stderr", outcome.stderr)):
        tail = text.strip().splitlines()[-8:]
        lines.extend(f"  {name}| {t}" for t in tail)
    return "\n".join(lines)


@pytest.mark.parametrize("doc", [d for d in DOCS if documented_commands(d)], ids=lambda d: d.name)
def test_every_documented_command_runs(doc: Path, tmp_path: Path) -> None:
    runner = Runner(tmp_path)
    failures, changed = [], []
    for command in documented_commands(doc):
        if not_run_reason(command):
            continue
        ran = shrunk(command.text)
        start = time.monotonic()
        outcome = runner.run(ran)
        took = f"{time.monotonic() - start:5.1f} s"
        changed.append(
            f"{took} {command.where}: " + (f"ran as {ran}" if ran != command.text else "as written")
        )
        expected = expected_status(command.text)
        if outcome.status != expected or "Traceback (most recent call last)" in outcome.stderr:
            failures.append(_report(command, ran, outcome, expected))
    print("\n".join(changed))  # shown with -rP, and with a failure
    assert not failures, "\n\n".join(failures)


def test_every_command_not_run_is_still_documented_and_the_rest_runs() -> None:
    documented = [c for d in DOCS for c in documented_commands(d)]
    for pattern in NOT_RUN:
        assert any(re.fullmatch(pattern, _without_comment(c.text)) for c in documented), (
            f"NOT_RUN lists {pattern!r}, which no doc has any more"
        )
    run = [c for c in documented if not not_run_reason(c)]
    # The docs' own examples, at least: a chat, a scene, a batch, a replay.
    for word in ("chat", "scene new", "batch", "replay", "kb show"):
        assert any(f"curiobot {word}" in c.text for c in run), word


def test_no_command_hides_outside_a_shell_block() -> None:
    """A command in an untagged or other block would never run: tag the block `sh`."""
    strays = [
        f"{b.path.relative_to(ROOT)}:{b.line}: {line}"
        for d in DOCS
        for b in blocks(d)
        if b.lang not in SHELL
        for line in b.text.splitlines()
        if _CURIOBOT.match(line.strip().removeprefix("$ "))
    ]
    assert strays == []


def test_the_command_reader_and_the_shrink() -> None:
    block = Block(
        ROOT / "README.md", 10, "sh",
        "# a comment\n\n$ curiobot chat   # talk\nPYTHON=x curiobot batch --scenes 100 \\\n"
        "    --objects 12,20,30 --out r\n",
    )  # fmt: skip
    found = list(commands(block))
    assert [(c.line, c.text) for c in found] == [
        (12, "curiobot chat   # talk"),
        (13, "PYTHON=x curiobot batch --scenes 100 --objects 12,20,30 --out r"),
    ]
    if SCENES_LIMIT != "all":
        k = int(SCENES_LIMIT)
        assert shrunk(found[1].text) == (
            f"PYTHON=x curiobot batch --scenes {min(100, k)} --objects 12 --out r"
        )
        assert shrunk("curiobot batch --bundled --out b  # all three") == (
            "curiobot batch --bundled --out b --objects 12"
        )
        assert shrunk("curiobot batch --scenes 100 --objects 20 --shard 2/4 --out s") == (
            f"curiobot batch --scenes {max(k, 4)} --objects 20 --shard 2/4 --out s"
        )
        assert shrunk("python bench/readers.py --scenes 40") == (
            f"python bench/readers.py --scenes {min(40, k)}"
        )
    assert shrunk("curiobot chat --objects 20 --seed 7") == "curiobot chat --objects 20 --seed 7"
    assert split_pipe('echo "a | b" | curiobot chat # x | y') == ['echo "a | b"', "curiobot chat"]
    assert split_pipe("curiobot chat && rm -rf x") is None
    assert split_pipe("curiobot scene show s.json > out.txt") is None
    assert expected_status("curiobot kb show nope.json  # refused: exits 2") == 2
    assert expected_status("curiobot chat  # the exit status is 0") == 0


# --------------------------------------------------------------------------- transcripts


def _transcript_blocks() -> list[Block]:
    return [b for d in DOCS for b in blocks(d) if b.lang == "transcript"]


def test_docs_have_transcript_examples() -> None:
    assert any(b.path.name == "transcripts.md" for b in _transcript_blocks())


@pytest.mark.parametrize("block", _transcript_blocks(), ids=lambda b: f"{b.path.name}:{b.line}")
def test_documented_transcripts_replay_green(block: Block, tmp_path: Path) -> None:
    from curiobot.chat.replay import replay_file

    path = tmp_path / "example.txt"
    path.write_text(block.text, encoding="utf-8")
    result = replay_file(path)
    assert result.ok, result.report


#: The failure docs/transcripts.md shows: this line of its example, said otherwise.
FAILED_LINE = (13, "robot: What is the label of the grey square?")


def test_the_documented_failure_report_is_what_replay_prints(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from curiobot.chat.cli import main

    doc = ROOT / "docs" / "transcripts.md"
    example = next(b for b in blocks(doc) if b.lang == "transcript")
    lines = example.text.splitlines()
    number, said = FAILED_LINE
    lines[number - 1] = said
    (tmp_path / "example.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    shown = next(b for b in blocks(doc) if b.text.startswith("FAIL example.txt"))
    assert f"line {number} of the example said `{said}`" in " ".join(doc.read_text().split())
    monkeypatch.chdir(tmp_path)
    assert main(["replay", "example.txt"]) == 1
    assert capsys.readouterr().out == shown.text


# --------------------------------------------------------------------------- python blocks


def _python_blocks() -> list[Block]:
    return [
        b
        for d in DOCS
        if d.name not in PYTHON_ELSEWHERE
        for b in blocks(d)
        if b.lang in ("python", "py")
    ]


def _claims(code: str) -> list[tuple[int, str, object]]:
    """(line, expression, value) for each bare expression whose comment is a literal."""
    comments = {
        t.start[0]: t.string.lstrip("#").strip()
        for t in tokenize.generate_tokens(io.StringIO(code).readline)
        if t.type == tokenize.COMMENT
    }
    claims = []
    for node in ast.parse(code).body:
        if isinstance(node, ast.Expr) and node.end_lineno in comments:
            comment = comments[node.end_lineno]
            for literal in (comment, comment.split(": ")[0]):
                try:
                    value = ast.literal_eval(literal)
                except (ValueError, SyntaxError):
                    continue
                claims.append((node.lineno, ast.unparse(node.value), value))
                break
    return claims


def test_the_claims_reader() -> None:
    code = "x = 2  # two\nx + 1  # 3\nx  # 'no'\n(x, None)  # (2, None): a pair\nx  # about two\n"
    assert _claims(code) == [(2, "x + 1", 3), (3, "x", "no"), (4, "(x, None)", (2, None))]
    assert any(_claims(b.text) for b in _python_blocks())  # docs/nlu.md states values


@pytest.mark.parametrize("block", _python_blocks(), ids=lambda b: f"{b.path.name}:{b.line}")
def test_documented_python_runs_and_shows_what_it_says(block: Block) -> None:
    namespace: dict[str, object] = {"__name__": "__doc_example__"}
    exec(compile(block.text, f"{block.path.name}:{block.line}", "exec"), namespace)
    for line, expression, value in _claims(block.text):
        got = eval(expression, namespace)
        assert got == value, f"{block.path.name}:{block.line + line - 1}: {expression} is {got!r}"


# --------------------------------------------------------------------------- the prose


_PATH = re.compile(r"`((?:scenes|core|nlu|chat|tests|bench|docs|src)/[\w./-]*\w)`")
_LINK = re.compile(r"\]\((?!https?:|#|mailto:)([^)#\s]+)")


@pytest.mark.parametrize("doc", DOCS, ids=lambda d: d.name)
def test_paths_and_links_exist(doc: Path) -> None:
    text = doc.read_text("utf-8")
    missing = [p for p in _PATH.findall(text) if not (ROOT / p).exists()]
    missing += [p for p in _LINK.findall(text) if not (doc.parent / p).exists()]
    assert missing == []


@pytest.mark.parametrize("doc", DOCS, ids=lambda d: d.name)
def test_user_docs_explain_their_rules_themselves(doc: Path) -> None:
    """No pointer to an internal specification: the docs say the rule they rely on."""
    lines = [
        f"{doc.name}:{n}: {line.strip()}"
        for n, line in enumerate(doc.read_text("utf-8").splitlines(), 1)
        if re.search(r"\bSPEC", line)
    ]
    assert lines == []
