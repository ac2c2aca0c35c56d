"""Hostile data files, round 2 (issue 24): each reproduction is one line and exit 2, or safe output.

Very long integers, NaN and Infinity, deep nesting, wrong types, FIFOs and
/dev/zero in every JSON input; a results.json that plans 10^9 scenes; a regex
compile bomb and a transcript without end; Ctrl-C while the program starts;
and names from data files (strategies, conditions, --out) that hold escape
codes or rich markup.
"""

from __future__ import annotations

import io
import json
import os
import signal
from collections.abc import Iterator
from pathlib import Path

import pytest
from _hostile_data import (
    BIG,
    DEEP,
    ESC,
    HUGE,
    kb_doc,
    log_rows,
    provenance_doc,
    results_doc,
    results_folder,
    run_doc,
    runs_lines,
    with_raw,
    write_log,
)

from curiobot.chat.cli import main


@pytest.fixture(autouse=True)
def _no_hang() -> Iterator[None]:
    """A reader that blocks (a FIFO) fails its test instead of hanging the suite."""

    def hung(signum: int, frame: object) -> None:
        raise TimeoutError("hung instead of refusing")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(60)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def _status(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def _refused(capsys: pytest.CaptureFixture[str], argv: list[str], *messages: str) -> str:
    """Run `argv`: exit 2, one line on stderr holding every message, no traceback."""
    assert _status(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("curiobot: error: "), err
    assert "Traceback" not in err and ESC not in err
    for message in messages:
        assert message in err, err
    return err


# --------------------------------------------------------------------------- very long integers


def _scene_doc() -> dict:
    from curiobot.scenes.bundled import load_bundled

    return load_bundled("scene12").to_json()


@pytest.mark.parametrize("digits", [BIG, HUGE], ids=["401 digits", "5001 digits"])
def test_very_long_integers_in_scene_and_knowledge_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], digits: str
) -> None:
    scene = tmp_path / "scene.json"
    scene.write_text(with_raw(_scene_doc(), ["objects", 0, "x"], digits))
    kb = tmp_path / "kb.json"
    kb.write_text(with_raw(kb_doc(), ["models", 0, "value", 0], digits))
    before = kb.read_bytes()
    too_long = "a number has more than 40 digits"
    _refused(capsys, ["scene", "show", str(scene)], str(scene), too_long)
    _refused(capsys, ["chat", "--scene", str(scene)], too_long)
    _refused(capsys, ["kb", "show", str(kb)], str(kb), too_long)
    _refused(capsys, ["chat", "--kb", str(kb)], too_long)
    assert kb.read_bytes() == before


def test_replay_refuses_long_integers_and_goes_on_to_the_next_transcript(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "scene.json").write_text(with_raw(_scene_doc(), ["objects", 0, "x"], BIG))
    (tmp_path / "kb.json").write_text(with_raw(kb_doc(), ["models", 0, "value", 0], BIG))
    scene = tmp_path / "scene.txt"
    scene.write_text(f"scene: {tmp_path / 'scene.json'}\n\nhuman: /quit\n")
    kb = tmp_path / "kb.txt"
    kb.write_text("scene: scene12\nkb-start: kb.json\n\nhuman: /quit\n")
    good = tmp_path / "good.txt"
    good.write_text("scene: scene12\n\nrobot ~ What is the\nhuman: /quit\n")
    assert main(["replay", str(scene), str(kb), str(good)]) == 2
    captured = capsys.readouterr()
    assert captured.out.splitlines()[-1] == "1 passed, 0 failed, 2 malformed"
    errors = captured.err.splitlines()
    assert len(errors) == 2 and all("a number has more than 40 digits" in e for e in errors)
    assert "Traceback" not in captured.err


def test_a_negative_scene_seed_is_refused_before_the_oracle_uses_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from curiobot.scenes.generator import scene_for_seed
    from curiobot.scenes.model import save_scene

    path = tmp_path / "scene.json"
    save_scene(scene_for_seed(5, 1), path)
    doc = json.loads(path.read_text())
    doc["seed"] = -7
    path.write_text(json.dumps(doc))
    _refused(
        capsys,
        ["chat", "--scene", str(path), "--oracle"],
        "scene seed must be a whole number from 0 up, got -7",
    )


# --------------------------------------------------------------------------- report


def _doc_with(path: list, raw: str) -> str:
    return with_raw(results_doc(), path, raw)


REPORT_CASES = {
    "bigint in curve": (_doc_with(["runs", 0, "curve", 0], BIG), "more than 40 digits"),
    "bigint in questions": (_doc_with(["runs", 0, "questions"], BIG), "more than 40 digits"),
    "5000 digits": (_doc_with(["runs", 0, "questions"], HUGE), "more than 40 digits"),
    "Infinity as scene_seed": (_doc_with(["runs", 0, "scene_seed"], "Infinity"), "Infinity"),
    "NaN in curve": (_doc_with(["runs", 0, "curve", 1], "NaN"), "NaN"),
    "1e999 in curve": (_doc_with(["runs", 0, "curve", 1], "1e999"), "too large"),
    "settings.seed abc": (_doc_with(["settings", "seed"], '"abc"'), "settings.seed must be"),
    "settings.shard a list": (_doc_with(["settings", "shard"], "[1, 2]"), "settings.shard must"),
    "settings.shard.index 0": (
        _doc_with(["settings", "shard"], '{"index": 0, "count": 2}'),
        "settings.shard.index must be a whole number from 1 to 2",
    ),
    "settings a list": (_doc_with(["settings"], "[]"), "settings must be an object"),
    "settings.objects text": (_doc_with(["settings", "objects"], '"abc"'), "settings.objects"),
    "settings.strategies a number": (
        _doc_with(["settings", "strategies"], "5"),
        "settings.strategies must be a list",
    ),
    "runs an object": (_doc_with(["runs"], "{}"), "runs must be a list"),
    "a run a list": (_doc_with(["runs", 1], "[1]"), "runs[1] must be an object"),
    "initial.colors numbers": (
        _doc_with(["runs", 0, "initial", "colors"], "[1, 2]"),
        "runs[0].initial.colors[0] must be text",
    ),
    "negative questions": (_doc_with(["runs", 0, "questions"], "-5"), "runs[0].questions"),
    "complete as text": (_doc_with(["runs", 0, "complete"], '"yes"'), "runs[0].complete"),
    "missing strategy": (
        json.dumps(
            {**results_doc(), "runs": [{k: v for k, v in run_doc("x").items() if k != "strategy"}]}
        ),
        "runs[0].strategy is missing",
    ),
    "deep nesting": (DEEP, "nested too deeply"),
    "deep nesting in settings": (_doc_with(["settings", "x"], "[" * 500 + "]" * 500), "nested"),
    "10^9 scenes planned": (
        _doc_with(["settings", "scenes"], "1000000000"),
        "settings.scenes must be a whole number from 0 to 1,000,000",
    ),
    "10^6 scenes of 100 sizes": (
        with_raw(
            {**results_doc(), "settings": {**results_doc()["settings"], "scenes": 10**6}},
            ["settings", "objects"],
            json.dumps(list(range(1, 101))),
        ),
        "more than the 1,000,000 a batch may run",
    ),
    "version 2": (_doc_with(["version"], "2"), "version must be 1"),
}


@pytest.mark.parametrize("case", REPORT_CASES)
def test_report_on_a_hostile_results_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    text, message = REPORT_CASES[case]
    folder = results_folder(tmp_path / "in", results=text)
    out = tmp_path / "out"
    _refused(capsys, ["report", str(folder), "--out", str(out), "--no-plots"], message)
    assert not (out / "results.json").exists()


def test_the_hand_made_results_folder_is_a_valid_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The documents the cases above break are accepted whole (else they prove nothing)."""
    folder = results_folder(tmp_path / "in")
    out = tmp_path / "out"
    assert main(["report", str(folder), "--out", str(out), "--no-plots", "--quiet"]) == 0
    assert json.loads((out / "results.json").read_text())["runs"] == results_doc()["runs"]
    capsys.readouterr()


PROVENANCE_CASES = {
    "deep nesting": (DEEP, "nested too deeply"),
    "deep in versions": (
        with_raw(provenance_doc(), ["versions"], "[" * 500 + "]" * 500),
        "nested too deeply",
    ),
    "bigint cpus": (with_raw(provenance_doc(), ["cpus"], BIG), "more than 40 digits"),
    "versions a list": (with_raw(provenance_doc(), ["versions"], "[1]"), "provenance.versions"),
    "git text": (with_raw(provenance_doc(), ["git"], '"abc"'), "provenance.git must be"),
    "earlier sessions a number": (
        with_raw(provenance_doc(), ["started"], "5"),
        "provenance.started must be text",
    ),
    "NaN": (with_raw(provenance_doc(), ["runs"], "NaN"), "NaN"),
}


@pytest.mark.parametrize("case", PROVENANCE_CASES)
def test_report_on_a_hostile_provenance_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    text, message = PROVENANCE_CASES[case]
    folder = results_folder(tmp_path / "in", provenance=text)
    _refused(capsys, ["report", str(folder), "--out", str(tmp_path / "out"), "--no-plots"], message)


@pytest.mark.parametrize("name", ["results.json", "provenance.json"])
@pytest.mark.parametrize("kind", ["fifo", "/dev/zero"])
def test_report_refuses_fifos_and_dev_zero_unread(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, kind: str
) -> None:
    folder = results_folder(tmp_path / "in")
    (folder / name).unlink()
    if kind == "fifo":
        os.mkfifo(folder / name)
    else:
        (folder / name).symlink_to("/dev/zero")
    what = "a FIFO (named pipe)" if kind == "fifo" else "a character device"
    _refused(
        capsys,
        ["report", str(folder), "--out", str(tmp_path / "out"), "--no-plots"],
        f"{folder / name} is {what}, not a regular file",
    )


# --------------------------------------------------------------------------- names printed


NAME = f"{ESC}[2J{ESC}]0;PWNED\x07[/][bold]x"


def _named_folder(folder: Path, name: str) -> Path:
    doc = results_doc()
    doc["settings"]["strategies"] = ["proposed", name]
    doc["runs"][1]["strategy"] = name
    return results_folder(folder, results=json.dumps(doc))


def test_report_shows_strategy_names_with_escapes_visible(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = _named_folder(tmp_path / "in", NAME)
    out = tmp_path / f"out{ESC}]0;title\x07"
    assert main(["report", str(folder), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert ESC not in captured.out and ESC not in captured.err and "\x07" not in captured.err
    assert "\\x1b[2J\\x1b]0;PWNED\\x07[/][bold]x" in captured.out  # shown, markup and all
    assert "out\\x1b]0;title\\x07" in captured.err  # the --out name in "wrote ..."
    summary = (out / "summary.md").read_text()
    assert ESC not in summary and "\\x1b[2J" in summary


def test_rich_markup_in_a_strategy_name_is_shown_in_a_terminal(tmp_path: Path) -> None:
    from rich.console import Console

    from curiobot.chat.batch.report import print_report
    from curiobot.chat.batch.results import RunResult

    runs = [RunResult.from_json(run_doc("proposed")), RunResult.from_json(run_doc("[/]"))]
    console = Console(file=io.StringIO(), force_terminal=True, width=200, color_system=None)
    print_report(console, runs, ["proposed", "[/]"])  # rich's MarkupError before
    assert "[/]" in console.file.getvalue()  # type: ignore[attr-defined]


def test_figures_take_strategy_names_with_control_characters_and_dollars(
    tmp_path: Path, recwarn: pytest.WarningsRecorder
) -> None:
    from curiobot.chat.batch.plots import write_plots
    from curiobot.chat.batch.results import RunResult

    names = ["proposed", f"{ESC}x\x07", "$\\frac$"]
    runs = [RunResult.from_json(run_doc(n)) for n in names]
    written = write_plots(runs, names, tmp_path)
    assert written and all(p.stat().st_size > 0 for p in written)
    assert not [w for w in recwarn if ESC in str(w.message) or "\x07" in str(w.message)]


# --------------------------------------------------------------------------- batch --resume


def _runs_file(folder: Path, lines: list[str]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "runs.jsonl").write_text("".join(f"{line}\n" for line in lines))


def _lines(index: int | None = None, raw: str | None = None, path: list | None = None) -> list[str]:
    """runs.jsonl's lines, one of them replaced (raw) or broken at a key (path)."""
    docs = runs_lines()
    lines = [json.dumps(d) for d in docs]
    if index is not None and raw is not None:
        lines[index] = raw if path is None else with_raw(docs[index], path, raw)
    return lines


RUNS_CASES = {
    "session a number": (_lines(1, '{"session": 5}'), "line 2: session must be an object"),
    "session a list": (_lines(1, '{"session": []}'), "session must be an object"),
    "session_end a number": (
        [*_lines(), '{"session_end": 5}', json.dumps(run_doc("proposed"))],
        "line 5: session_end must be an object",
    ),
    "settings a list": (_lines(0, '{"version": 1, "settings": []}'), "settings must be"),
    "settings text": (_lines(0, '{"version": 1, "settings": "x"}'), "settings must be"),
    "version a bigint": (_lines(0, BIG, ["version"]), "more than 40 digits"),
    "Infinity": (_lines(2, "Infinity", ["questions"]), "Infinity"),
    "a bigint": (_lines(2, BIG, ["questions"]), "more than 40 digits"),
    "NaN in a curve": (_lines(2, "NaN", ["curve", 0]), "NaN"),
    "a run that is a list": (_lines(2, "[1, 2]"), "not a JSON object"),
    "scene_seed text": (_lines(2, '"x"', ["scene_seed"]), "run.scene_seed must be"),
    "a deep line": (_lines(2, DEEP), "nested too deeply"),
    "cpus text": (_lines(1, '"x"', ["session", "cpus"]), "session.cpus must be"),
    "versions a list": (_lines(1, "[1]", ["session", "versions"]), "session.versions"),
    "git text": (_lines(1, '"abc"', ["session", "git"]), "session.git must be"),
    "initial a list": (_lines(2, "[1]", ["initial"]), "run.initial must be an object"),
}


@pytest.mark.parametrize("case", RUNS_CASES)
def test_batch_resume_on_a_malformed_runs_jsonl(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    lines, message = RUNS_CASES[case]
    out = tmp_path / "out"
    _runs_file(out, lines)
    before = (out / "runs.jsonl").read_bytes()
    argv = ["batch", "--scenes", "1", "--objects", "5", "--strategies", "proposed,random",
            "--out", str(out), "--resume", "--no-plots", "--quiet"]  # fmt: skip
    _refused(capsys, argv, message)
    assert (out / "runs.jsonl").read_bytes() == before  # refused before anything was written


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero"])
def test_batch_resume_refuses_a_runs_jsonl_that_is_no_regular_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    if kind == "fifo":
        os.mkfifo(out / "runs.jsonl")
    else:
        (out / "runs.jsonl").symlink_to("/dev/zero")
    argv = ["batch", "--scenes", "1", "--objects", "5", "--out", str(out), "--resume",
            "--no-plots", "--quiet"]  # fmt: skip
    _refused(capsys, argv, "is a", "not a regular file")


def test_a_batch_that_plans_too_many_scenes_is_refused_before_it_plans(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["batch", "--scenes", "1000000000", "--objects", "5,6", "--out",
            str(tmp_path / "out"), "--no-plots"]  # fmt: skip
    _refused(capsys, argv, "plans 2,000,000,000 scenes", "at most 1,000,000")
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------- study logs


def _study(folder: Path, row: int, key: str, raw: str) -> Path:
    rows = log_rows()
    lines: list[str | dict] = list(rows)
    lines[row] = with_raw(rows[row], [key] if "." not in key else key.split("."), raw)
    write_log(folder / "s.jsonl", lines)
    return folder


STUDY_CASES = {
    "participant a number": (0, "participant", "5", "participant must be text"),
    "participant a list": (0, "participant", "[1]", "participant must be text"),
    "condition an object": (0, "condition", '{"a": 1}', "condition must be text"),
    "start knowledge abc": (0, "knowledge", '"abc"', "knowledge must be a finite number"),
    "start time 1e300": (0, "time", "1e300", "time must be a number from 0 to"),
    "question knowledge abc": (1, "knowledge", '"abc"', "line 2 is not a question row"),
    "question time 1e300": (1, "time", "1e300", "time must be a number from 0 to"),
    "question latency negative": (1, "latency", "-5", "latency must be a number from 0"),
    "question n text": (1, "n", '"x"', "n must be a whole number"),
    "question target a list": (1, "target", "[1]", "target must be a whole number"),
    "question parse a number": (1, "parse", "5", "parse must be an object"),
    "question intent a number": (1, "parse.intent", "5", "parse.intent must be text"),
    "question reply a number": (1, "reply", "5", "reply must be text"),
    "question outcome a number": (1, "outcome", "5", "outcome must be text"),
    "end summary a number": (2, "summary", "5", "summary must be an object"),
    "end knowledge abc": (2, "summary.knowledge", '"abc"', "summary.knowledge must be"),
    "end seconds text": (2, "summary.seconds", '"x"', "summary.seconds must be"),
    "end seconds 1e300": (2, "summary.seconds", "1e300", "summary.seconds must be"),
    "end complete text": (2, "summary.complete", '"x"', "summary.complete must be true"),
    "a bigint": (1, "knowledge", BIG, "more than 40 digits"),
    "5000 digits": (1, "n", HUGE, "more than 40 digits"),
    "Infinity": (1, "latency", "Infinity", "Infinity"),
    "deep nesting": (1, "parse", "[" * 5000 + "]" * 5000, "nested too deeply"),
    "event a list": (1, "event", '["question"]', 'unknown event ["question"]'),
}


@pytest.mark.parametrize("command", ["export", "report"])
@pytest.mark.parametrize("case", STUDY_CASES)
def test_study_commands_on_hostile_logs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, command: str
) -> None:
    row, key, raw, message = STUDY_CASES[case]
    folder = _study(tmp_path / "logs", row, key, raw)
    out = ["--out", str(tmp_path / ("study.csv" if command == "export" else "report"))]
    extra = ["--no-plots"] if command == "report" else []
    _refused(capsys, ["study", command, str(folder), *out, *extra], message)


def test_the_hand_made_study_log_is_a_valid_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    write_log(tmp_path / "logs" / "s.jsonl", log_rows())
    csv = tmp_path / "study.csv"
    assert main(["study", "export", str(tmp_path / "logs"), "--out", str(csv)]) == 0
    assert len(csv.read_text().splitlines()) == 2  # the header and the question
    capsys.readouterr()


def test_an_escape_in_a_study_condition_never_reaches_report_md_or_the_terminal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rows = log_rows(condition=f"{ESC}[2JA", participant="P1") + log_rows("B", "P1")
    write_log(tmp_path / "logs" / "s.jsonl", rows)
    out = tmp_path / "report"
    assert main(["study", "report", str(tmp_path / "logs"), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    report = (out / "report.md").read_text()
    assert ESC not in report and "\\x1b[2JA" in report
    assert ESC not in captured.out and ESC not in captured.err


# --------------------------------------------------------------------------- transcripts


def test_a_regex_compile_bomb_is_refused_before_it_compiles(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bomb = tmp_path / "bomb.txt"
    bomb.write_text("scene: scene12\n\nrobot / (?:(?:a{1000}){1000}){1000}\nhuman: /quit\n")
    good = tmp_path / "good.txt"
    good.write_text("scene: scene12\n\nrobot / ^What is the\nhuman: /quit\n")
    assert main(["replay", str(bomb), str(good)]) == 2
    captured = capsys.readouterr()
    assert captured.out.splitlines()[-1] == "1 passed, 0 failed, 1 malformed"
    assert captured.err == (
        f"curiobot: error: {bomb}:3: the regular expression is too large (its repeats make "
        "about 20,001 steps; at most 20,000); simplify it\n"
    )


def test_regex_size_counts_nested_repeats() -> None:
    from curiobot.chat.transcript import MAX_REGEX_SIZE, regex_size

    assert regex_size("abc") == 3
    assert regex_size("a{100}") == 100
    assert regex_size("(?:ab){100}") == 400  # "?:" counts too: an over-count is safe
    assert regex_size("[a-z]{10}x") == 11
    assert regex_size(r"\p{L}{5}") == 5
    assert regex_size("(?:a{1000}){1000}") == MAX_REGEX_SIZE + 1
    assert regex_size(r"^What is the \w+ of the (\w+ )?object\?$") < 100


def test_a_transcript_past_its_time_budget_is_malformed_and_the_next_one_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from curiobot.chat import transcript

    long = tmp_path / "long.txt"
    long.write_text("scene: scene12\n\nhuman: /quit\nrestart:\nhuman: /quit\n")
    good = tmp_path / "good.txt"
    good.write_text("scene: scene12\n\nhuman: /quit\n")
    monkeypatch.setattr(transcript, "TRANSCRIPT_BUDGET", -1.0)  # over budget from the start
    assert main(["replay", str(long)]) == 2
    captured = capsys.readouterr()
    assert captured.err == (
        f"curiobot: error: {long}:3: the transcript ran past its time budget of -1 s; "
        "split it into shorter ones\n"
    )
    monkeypatch.setattr(transcript, "TRANSCRIPT_BUDGET", 120.0)
    assert main(["replay", str(long), str(good)]) == 0
    capsys.readouterr()


def test_the_budget_is_checked_at_a_restart(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from curiobot.chat import transcript
    from curiobot.chat.replay import replay_file

    script = tmp_path / "restart.txt"
    script.write_text("scene: scene12\n\nrobot ~ What is the\nrestart: seed=1\nhuman: /quit\n")
    checked: list[int] = []
    real = transcript.ScriptedHuman.check_budget

    def spy(self: transcript.ScriptedHuman, line: int) -> None:
        checked.append(line)
        real(self, line)

    monkeypatch.setattr(transcript.ScriptedHuman, "check_budget", spy)
    assert replay_file(script).ok
    assert checked == [4, 5]  # the restart line, then the human line after it


# --------------------------------------------------------------------------- start-up


@pytest.mark.parametrize(
    ("signal_name", "status"), [("SIGINT", 130), ("SIGTERM", 143)]
)  # fmt: skip
def test_an_interrupt_while_starting_up_is_an_exit_status_not_a_traceback(
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    signal_name: str,
    status: int,
) -> None:
    import curiobot.chat.cli as cli
    from curiobot.chat.interrupts import Terminated

    def interrupted() -> None:
        raise Terminated if signal_name == "SIGTERM" else KeyboardInterrupt

    # Where a Ctrl-C lands while the libraries are imported: before the command runs.
    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert cli.main(["chat"]) == status
    assert capsys.readouterr().err == ""
