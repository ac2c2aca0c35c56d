"""The study kit end to end: study sessions through the real chat, then export and report.

The mock study runs the installed `curiobot chat --study` through pipes, as
a participant's terminal would, with the simulated human (chat.sim.oracle)
answering each question from its text and the ground truth: three
participants, each in both conditions (the proposed and the random
strategy), each acknowledging the intro first. `curiobot study export` and
`curiobot study report` then read the study folder, and their rows and
statistics are checked against what the driver saw and against scipy
computed here.
"""

from __future__ import annotations

import csv
import itertools
import json
import re
from pathlib import Path

import numpy as np
import pytest
from chat_driver import QUESTION, PipedChat, chat_env, is_check, run_curiobot
from scipy.stats import mannwhitneyu, wilcoxon

from curiobot.chat.cli import main
from curiobot.chat.sim.oracle import Oracle
from curiobot.chat.sim.readers import DEFAULT_PANEL
from curiobot.chat.study.log import CHECK_OUTCOMES, END_KEYS, INTRO_KEYS, OUTCOMES, START_KEYS
from curiobot.scenes.bundled import load_bundled

DOCS = Path(__file__).resolve().parents[2] / "docs"
INTRO = "Welcome, and thank you for taking part.\nName the shapes the robot asks about.\n"
ACK = "Press Enter when you have read this"
CONDITIONS = {"A": "proposed", "B": "random"}


def _session(tmp_path: Path, study: Path, participant: str, condition: str, seed: int) -> int:
    """One study session answered by the oracle; the number of questions it was asked."""
    truth = load_bundled("scene12")
    oracle = Oracle(truth, np.random.default_rng(seed), panel=DEFAULT_PANEL)
    intro = tmp_path / "intro.txt"
    intro.write_text(INTRO)
    args = ["chat", "--scene", "scene12", "--study", "--participant", participant,
            "--condition", condition, "--strategy", CONDITIONS[condition],
            "--intro", str(intro), "--study-dir", str(study)]  # fmt: skip
    chat = PipedChat(args, tmp_path, chat_env(tmp_path / "state"))
    # The intro comes first, and no question before it is acknowledged.
    before = chat.until(lambda s: s.startswith(ACK) or s.startswith(QUESTION))
    assert before.startswith(ACK)
    assert "Welcome, and thank you for taking part." in chat.lines
    chat.send("")
    asked = 0
    question = ""
    while (line := chat.next_line()) is not None:
        if line.startswith(QUESTION):
            asked += 1
            assert asked < 60
            question = line
            chat.send(oracle.answer(line).text)
        elif is_check(line):  # a hedged answer's confirmation: the answer again
            chat.send(oracle.answer(question).text)
    code, err = chat.finish()
    assert code == 0, err
    return asked


@pytest.fixture(scope="module")
def mock_study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[tuple[str, str], int]]:
    tmp = tmp_path_factory.mktemp("study")
    study = tmp / "study-logs"
    asked: dict[tuple[str, str], int] = {}
    for k, participant in enumerate(("P1", "P2", "P3")):
        for condition in CONDITIONS:
            asked[participant, condition] = _session(tmp, study, participant, condition, 10 + k)
    return study, asked


def test_mock_study_writes_one_log_per_session(
    mock_study: tuple[Path, dict[tuple[str, str], int]],
) -> None:
    study, asked = mock_study
    files = sorted(study.glob("*.jsonl"))
    assert len(files) == 6
    for path in files:
        rows = [json.loads(line) for line in path.read_text().splitlines()]
        start, *middle, end = rows
        questions = [r for r in middle if r["event"] == "question"]
        assert {r["event"] for r in middle} <= {"question", "check"}
        for before, row in itertools.pairwise(middle):
            if row["event"] == "check":  # right after the question whose reply it checked
                assert row["n"] == before["n"] and row["question"] == before["question"]
        assert len({r["session"] for r in rows}) == 1
        assert start["event"] == "session_start" and end["event"] == "session_end"
        assert path.name.startswith(f"{start['participant']}_{start['condition']}_")
        assert path.name.endswith(f"_{start['session']}.jsonl")
        assert start["strategy"] == CONDITIONS[start["condition"]]
        assert start["scene"] == "bundled scene12" and start["seed"] == 0
        assert start["intro"]["acknowledged"] >= start["intro"]["shown"]
        assert len(start["intro"]["sha256"]) == 64
        assert {q["event"] for q in questions} == {"question"}
        assert len(questions) == asked[start["participant"], start["condition"]]
        assert end["summary"]["questions"] == len(questions)
        assert not {"beta", "gamma", "alpha", "delta"} & set().union(*questions)


def test_mock_study_export(
    mock_study: tuple[Path, dict[tuple[str, str], int]], tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    study, asked = mock_study
    out = tmp_path / "export" / "study.csv"
    assert main(["study", "export", str(study), "--out", str(out)]) == 0
    questions = list(csv.DictReader(out.open()))
    sessions = list(csv.DictReader((tmp_path / "export" / "study-sessions.csv").open()))
    assert len(questions) == sum(asked.values())
    assert len(sessions) == 6
    for s in sessions:
        key = (s["participant"], s["condition"])
        mine = [q for q in questions if q["session"] == s["session"]]
        assert int(s["questions"]) == asked[key] == len(mine)
        assert [int(q["n"]) for q in mine] == list(range(1, asked[key] + 1))
        assert {q["participant"] for q in mine} == {key[0]}
        assert {q["condition"] for q in mine} == {key[1]}
        assert s["strategy"] == CONDITIONS[key[1]]
        failures = sum(q["outcome"] in {"ambiguous", "dont_know", "skipped", "unusable"}
                       for q in mine)  # fmt: skip
        assert int(s["failures"]) == failures
        assert float(s["knowledge_start"]) == pytest.approx(30.5556)
        assert float(s["knowledge"]) == 100.0 and s["complete"] == "true"
        assert s["ended"] == "true" and s["stop_reason"] == "complete"
        latencies = [float(q["latency"]) for q in mine if q["latency"]]
        assert float(s["latency_max"]) == pytest.approx(max(latencies), abs=1e-4)
        assert float(s["latency_median"]) == pytest.approx(np.median(latencies), abs=1e-4)
        assert float(s["latency_mean"]) == pytest.approx(np.mean(latencies), abs=1e-4)
        assert float(s["seconds"]) > 0
    printed = capsys.readouterr().out
    assert f"{sum(asked.values())} questions -> {out}" in printed


def _row(text: str, measure: str) -> list[str]:
    line = next(x for x in text.splitlines() if x.startswith(f"| {measure} "))
    return [c.strip() for c in line.strip("|").split("|")]


def test_mock_study_report(
    mock_study: tuple[Path, dict[tuple[str, str], int]], tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    study, asked = mock_study
    out = tmp_path / "report"
    assert main(["study", "report", str(study), "--out", str(out), "--format", "png,svg"]) == 0
    text = capsys.readouterr().out
    assert "6 sessions, 3 participants, 2 conditions" in text
    assert "Here every comparison is paired (within-subjects)." in text
    qa = np.array([asked[p, "A"] for p in ("P1", "P2", "P3")], dtype=float)
    qb = np.array([asked[p, "B"] for p in ("P1", "P2", "P3")], dtype=float)
    # The condition rows: sessions, participants and the mean questions.
    for condition, q in (("A", qa), ("B", qb)):
        row = _row(text, condition)
        assert row[1:3] == ["3", "3"]
        assert row[3].startswith(f"{q.mean():.1f}")
    # The questions comparison: a paired Wilcoxon signed-rank test, as scipy computes it.
    row = _row(text, "questions")
    assert row[1] == "A vs B" and row[2] == "Wilcoxon signed-rank (paired)" and row[3] == "3"
    diff = qa - qb
    if np.count_nonzero(diff) >= 2:
        expected = wilcoxon(qa, qb, zero_method="wilcox").pvalue
        assert row[7] == f"{expected:.3f}"
    if np.all(diff < 0):
        assert row[6] == "-1.00"  # the proposed strategy asked fewer for every participant
    assert (out / "report.md").read_text() == text.split("\nWrote ")[0].rstrip("\n") + "\n"
    assert (out / "conditions.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "conditions.svg").read_text().lstrip().startswith("<?xml")


# --------------------------------------------------------------------------- unpaired


def _write_log(path: Path, sessions: list[tuple[str, str | None, str, list[float]]]) -> None:
    """A study log by hand: (session id, participant, condition, replies' latencies)."""
    lines = []
    for sid, participant, condition, latencies in sessions:
        lines.append({"session": sid, "event": "session_start", "time": 1000.0,
                      "participant": participant, "condition": condition,
                      "strategy": "proposed", "scene": "bundled scene12",
                      "knowledge": 30.0})  # fmt: skip
        for n, latency in enumerate(latencies, start=1):
            outcome = "answered" if n % 2 else "dont_know"
            lines.append({"session": sid, "event": "question", "n": n, "question": "What?",
                          "type": "object", "outcome": outcome, "knowledge": 30.0 + n,
                          "time": 1000.0 + n, "latency": latency})  # fmt: skip
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))


def test_between_subjects_conditions_use_mann_whitney(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "study"
    study.mkdir()
    a = [[1.0, 2.0], [1.5, 2.5, 3.0], [2.0]]
    b = [[4.0, 5.0, 6.0, 7.0], [3.5, 4.5]]
    _write_log(study / "a.jsonl", [(f"a{i}", f"P{i}", "fast", x) for i, x in enumerate(a)])
    _write_log(study / "b.jsonl", [(f"b{i}", f"Q{i}", "slow", x) for i, x in enumerate(b)])
    assert main(["study", "report", str(study), "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "Here every comparison is unpaired (between-subjects)." in text
    row = _row(text, "questions")
    assert row[2] == "Mann-Whitney U (unpaired)" and row[3] == "3/2"
    qa, qb = [len(x) for x in a], [len(x) for x in b]
    res = mannwhitneyu(qa, qb, alternative="two-sided")
    assert row[6] == f"{2 * res.statistic / (3 * 2) - 1:+.2f}"
    assert row[7] == f"{res.pvalue:.3f}"
    medians = _row(text, "median reply latency (s)")
    ma, mb = [float(np.median(x)) for x in a], [float(np.median(x)) for x in b]
    res = mannwhitneyu(ma, mb, alternative="two-sided")
    assert medians[6] == "-1.00"  # every "fast" median is below every "slow" one
    assert medians[7] == f"{res.pvalue:.3f}"
    # Holm over the report's 5 tests: no adjusted p below the raw one.
    for measure in ("questions", "failed questions", "median reply latency (s)"):
        r = _row(text, measure)
        if r[7] != "-":
            assert float(r[8].rstrip(" *").lstrip("<")) >= float(r[7].lstrip("<"))
    assert (study / "report" / "report.md").exists()
    assert not (study / "report" / "conditions.png").exists()


# --------------------------------------------------------------------------- bad input


def _error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    return err


def test_bad_study_folders_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "x.csv")
    assert "does not exist" in _error(capsys, ["study", "export", str(tmp_path / "nope"),
                                               "--out", out])  # fmt: skip
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "holds no sessions" in _error(capsys, ["study", "report", str(empty)])
    bad = tmp_path / "bad"
    bad.mkdir()
    _write_log(bad / "s.jsonl", [("s1", "P1", "A", [1.0, 2.0])])
    lines = (bad / "s.jsonl").read_text().splitlines(keepends=True)
    lines[1] = '{"session": "s1", "event": "quest\n'  # a corrupt line, not the last
    (bad / "s.jsonl").write_text("".join(lines))
    err = _error(capsys, ["study", "export", str(bad), "--out", out])
    assert "s.jsonl line 2 is not JSON" in err
    lines[1] = '{"session": "s1", "event": "question", "n": 1}\n'  # JSON, but not a row
    (bad / "s.jsonl").write_text("".join(lines))
    assert "line 2 is not a question row" in _error(capsys, ["study", "export", str(bad),
                                                             "--out", out])  # fmt: skip
    assert not Path(out).exists()


def test_a_torn_last_line_is_skipped_with_a_warning(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "study"
    study.mkdir()
    _write_log(study / "s.jsonl", [("s1", "P1", "A", [1.0, 2.0, 3.0])])
    with (study / "s.jsonl").open("a") as f:
        f.write('{"session": "s1", "event": "question", "n": 4, "quest')  # killed mid-write
    out = tmp_path / "q.csv"
    assert main(["study", "export", str(study), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "s.jsonl line 5 is torn" in err
    assert len(list(csv.DictReader(out.open()))) == 3
    sessions = list(csv.DictReader((tmp_path / "q-sessions.csv").open()))
    assert sessions[0]["ended"] == "false" and sessions[0]["questions"] == "3"
    assert sessions[0]["failures"] == "1"  # the "dont_know" of question 2


# --------------------------------------------------------------------------- the chat side


@pytest.fixture(scope="module")
def every_outcome(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, object]]:
    """The rows of one study session whose replies give every outcome there is."""
    tmp = tmp_path_factory.mktemp("outcomes")
    log = tmp / "log.jsonl"
    (tmp / "intro.txt").write_text(INTRO)
    replies = ["", "which one?", "red circle", "/undo", "red circle", "/forget red",
               "hello", "hello", "hello", "no idea", "/skip",
               "I think it's a blue star", "no",  # an unsure answer, taken back: retracted
               "no, the last one was green", "yes",  # about the previous object: redirected
               "/quit"]  # fmt: skip
    args = ["chat", "--scene", "scene12", "--study", "--participant", "P9", "--condition",
            "A", "--intro", str(tmp / "intro.txt"), "--log", str(log)]  # fmt: skip
    stdin = "".join(r + "\n" for r in replies).encode()
    result = run_curiobot(args, tmp, chat_env(tmp / "state"), stdin)
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in log.read_text().splitlines()]


def test_undo_and_forget_rows_carry_the_knowledge_after_the_command(
    every_outcome: list[dict[str, object]],
) -> None:
    questions = [r for r in every_outcome if r["event"] == "question"]
    start = every_outcome[0]["knowledge"]
    answered, undo, again, forget = questions[1:5]
    assert (answered["reply"], undo["reply"]) == ("red circle", "/undo")
    assert answered["knowledge"] > start
    assert undo["knowledge"] == start  # undone: back to where it was
    assert (again["reply"], forget["reply"]) == ("red circle", "/forget red")
    assert forget["knowledge"] < again["knowledge"]
    assert questions[5]["knowledge"] == forget["knowledge"]  # nothing learned in between


def _documented_keys(text: str) -> set[str]:
    return set(re.findall(r"`([a-z_0-9]+)`", text))


def _keys(value: object) -> set[str]:
    """Every key of a row, its nested objects' too (not the context's relation lists)."""
    if isinstance(value, dict):
        return set(value) | set().union(*(_keys(v) for v in value.values()))
    return set()


def test_the_log_schema_documents_every_key_and_outcome(
    every_outcome: list[dict[str, object]], tmp_path: Path
) -> None:
    doc = (DOCS / "event-log.md").read_text()
    documented = _documented_keys(doc)
    # A session without --study too: its rows carry the scores.
    log = tmp_path / "plain.jsonl"
    result = run_curiobot(["chat", "--scene", "scene12", "--log", str(log)], tmp_path,
                          chat_env(tmp_path / "state"), b"red circle\n/quit\n")  # fmt: skip
    assert result.returncode == 0, result.stderr
    plain = [json.loads(line) for line in log.read_text().splitlines()]
    written = set().union(*(_keys(r) for r in [*every_outcome, *plain]))
    assert written - documented == set()
    assert set(START_KEYS) | set(INTRO_KEYS) | set(END_KEYS) <= documented
    outcomes = {r["outcome"] for r in every_outcome if r["event"] == "question"}
    assert outcomes == set(OUTCOMES)  # the session met every outcome the code writes
    assert set(OUTCOMES) <= documented
    checks = [r for r in every_outcome if r["event"] == "check"]
    assert {r["outcome"] for r in checks} == set(CHECK_OUTCOMES) <= documented
    assert {r["check"]["kind"] for r in checks} <= documented  # type: ignore[index]
    assert {"question", "check", "session_start", "session_end"} <= documented
    assert all("session" in r and r["event"] in ("question", "check") for r in plain)
    assert not any(r["event"].startswith("session_") for r in plain)  # study only
    assert "beta" in plain[0] and "delta" in plain[0]


# --------------------------------------------------------------------------- options


def test_study_options_are_checked_before_anything_runs(tmp_path: Path) -> None:
    env = chat_env(tmp_path / "state")
    cases = [
        (["--participant", "P1"], "--participant needs --study"),
        (["--study", "--intro", str(tmp_path / "missing.txt")], "does not exist"),
        (["--study", "--participant", "../etc"], "--participant must be"),
        (["--study", "--log", str(tmp_path / "l.jsonl"), "--study-dir", str(tmp_path)],
         "choose one of --log and --study-dir"),
    ]  # fmt: skip
    for extra, message in cases:
        result = run_curiobot(["chat", "--scene", "scene12", *extra], tmp_path, env)
        assert result.returncode == 2, (extra, result.stderr)
        assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1
    (tmp_path / "empty.txt").write_text("\n")
    result = run_curiobot(["chat", "--study", "--intro", str(tmp_path / "empty.txt")],
                          tmp_path, env)  # fmt: skip
    assert result.returncode == 2 and "is empty" in result.stderr
    assert not (tmp_path / "study-logs").exists() or not any((tmp_path / "study-logs").iterdir())


def test_leaving_at_the_intro_asks_nothing_and_logs_the_session(tmp_path: Path) -> None:
    (tmp_path / "intro.txt").write_text(INTRO)
    args = ["chat", "--study", "--intro", str(tmp_path / "intro.txt")]
    result = run_curiobot(args, tmp_path, chat_env(tmp_path / "state"), b"")  # Ctrl-D
    assert result.returncode == 0, result.stderr
    assert QUESTION not in result.stdout
    (path,) = (tmp_path / "study-logs").glob("anonymous_none_*.jsonl")  # the default folder
    start, end = (json.loads(line) for line in path.read_text().splitlines())
    assert start["intro"]["acknowledged"] is None
    assert end["summary"]["questions"] == 0 and end["summary"]["stop_reason"] == "quit"


def test_sessions_never_share_a_log_file(tmp_path: Path) -> None:
    env = chat_env(tmp_path / "state")
    for _ in range(2):
        args = ["chat", "--study", "--participant", "P1", "--condition", "A"]
        assert run_curiobot(args, tmp_path, env, b"/quit\n").returncode == 0
    files = sorted((tmp_path / "study-logs").glob("P1_A_*.jsonl"))
    assert len(files) == 2
    ids = [json.loads(f.read_text().splitlines()[0])["session"] for f in files]
    assert len(set(ids)) == 2


def test_a_study_session_keeps_no_input_history(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The keyboard human gets no history file in a study (prompt_toolkit then keeps the
    # session's replies in memory only); outside a study it gets the state dir's file.
    from types import SimpleNamespace

    from curiobot.chat import session as chat_session
    from curiobot.chat.commands import Commands
    from curiobot.chat.session import ChatOptions
    from curiobot.chat.ui import humans

    monkeypatch.setenv("CURIOBOT_STATE_DIR", str(tmp_path / "state"))
    given: list[object] = []

    def keyboard(completer: object, *, notice: object = None, history: object = None) -> object:
        given.append(history)
        return SimpleNamespace()

    monkeypatch.setattr(humans, "KeyboardHuman", keyboard)
    conversation = SimpleNamespace(commands=Commands(()))
    display = SimpleNamespace(notice=print)
    for study in (True, False):
        chat_session._human(ChatOptions(study=study), None, True, None, display, conversation)  # type: ignore[arg-type]
    assert given == [None, tmp_path / "state" / "history"]
