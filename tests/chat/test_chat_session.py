"""A chat session built in-process (build_session) with piped input: the loop's
commands as a piped user sees them, and the options that shape a session."""

from __future__ import annotations

import io
import json
import re
import tempfile
from pathlib import Path

import pytest

from curiobot.chat.conversation import QuietObserver
from curiobot.chat.messages import QuestionRecord
from curiobot.chat.session import ChatOptions, SessionContext, build_session


@pytest.fixture(autouse=True)
def _temp_in_tmp_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Pictures a session writes to its scratch folder stay in the test's folder."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))


def _run(
    replies: list[str], tmp_path: Path, **options: object
) -> tuple[list[str], object, list[QuestionRecord]]:
    """Run a plain session on the given replies; its output lines, summary and records."""
    records: list[QuestionRecord] = []

    class Collector(QuietObserver):
        def on_record(self, record: QuestionRecord) -> None:
            records.append(record)

    def factory(context: SessionContext) -> Collector:
        assert context.kb.m == len(context.scene.perceived.objects)
        return Collector()

    stdin = io.BufferedReader(io.BytesIO("".join(r + "\n" for r in replies).encode()))
    stdout = io.StringIO()
    session = build_session(
        ChatOptions(**options),  # type: ignore[arg-type]
        stdin=stdin,
        stdout=stdout,
        interactive=False,
        extra_observers=[factory],
    )
    summary = session.run()
    return stdout.getvalue().splitlines(), summary, records


def test_loop_commands_in_a_session(tmp_path: Path) -> None:
    lines, summary, records = _run(
        ["/undo", "/forget", "/forget mauve", "/skip", "/forget pink", "/quit"], tmp_path
    )
    assert "There is nothing to undo." in lines
    assert "Usage: /forget LABEL, for example /forget red." in lines
    assert any("mauve" in line and "nothing to forget" in line for line in lines)
    assert "Skipped; let's look at another object." in lines
    assert any(line.startswith('Forgot "pink"') for line in lines)
    # The extra observer saw every question posed, with its outcome.
    assert [r.outcome for r in records] == ["skipped", "withdrawn", "quit"]
    assert summary.questions == 3  # type: ignore[attr-defined]
    # After /forget pink the knowledge dropped, and the display said so.
    knowledge = [line for line in lines if line.startswith("Knowledge: ")]
    assert len(knowledge) == 1


def test_knows_empty_means_only_white_and_black(tmp_path: Path) -> None:
    lines, _, _ = _run([], tmp_path, knows="")
    assert lines[0].startswith("Scene image: ")  # a pipe shows no drawing, but its path
    # It knows black from the start, and this scene has a black object: it says so.
    assert lines[1] == (
        "I don't know the name of anything in this scene yet, apart from black: "
        "every other color and every shape here is new to me (knowledge 3%)."
    )


def test_max_level_1_asks_only_level_1_questions(tmp_path: Path) -> None:
    # Failing every question walks down the ranking, into higher levels by default.
    _, _, default = _run(["no idea"] * 8, tmp_path)
    _, _, capped = _run(["no idea"] * 8, tmp_path, max_level=1)
    assert any(r.selection.query.level > 1 for r in default)
    # A question about a marked object has no context, so no level above 1 either.
    asked = [r for r in capped if r.pointed is None]
    assert asked and all(r.selection.query.level == 1 for r in asked)
    assert all(r.selection.query.level == 0 for r in capped if r.pointed is not None)


def test_no_reask_moves_on_after_which_one(tmp_path: Path) -> None:
    # The paper reading can rephrase a question about the same object; the human
    # reading bars every question about it, so there the chat marks the object in
    # the picture instead (without re-asking, it moves on either way).
    _, _, reasked = _run(["which one?", "/quit"], tmp_path, semantics="paper")
    _, _, moved_on = _run(["which one?", "/quit"], tmp_path, reask=False, semantics="paper")
    _, _, human = _run(["which one?", "/quit"], tmp_path)
    assert (
        reasked[1].reask is True
        and reasked[1].selection.query.target == reasked[0].selection.query.target
    )
    assert moved_on[1].reask is False
    assert human[1].pointed == "which_one"
    assert human[1].selection.query.target == human[0].selection.query.target


def test_study_mode_log_rows(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    lines, _, _ = _run(["/why", "no idea", "/quit"], tmp_path, study=True, log=log)
    assert "Scores are not shown in this session." in lines
    session_line = next(line for line in lines if line.startswith("Session: "))
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert {r["session"] for r in rows} == {session_line.removeprefix("Session: ")}
    assert all("delta" not in r for r in rows)


def test_options_are_checked(tmp_path: Path) -> None:
    from curiobot.chat.errors import UsageError

    with pytest.raises(UsageError, match="--pace"):
        ChatOptions(pace=-1.0)
    with pytest.raises(UsageError, match="choose one of"):
        ChatOptions(scene="scene12", image=tmp_path / "x.png")


def test_rich_display_draws_bars_and_tables(tmp_path: Path) -> None:
    from rich.console import Console

    from curiobot.chat.messages import RobotLine
    from curiobot.chat.ui.display import Display
    from curiobot.chat.ui.render import RichDisplay

    stdin = io.BufferedReader(io.BytesIO(b""))
    session = build_session(ChatOptions(), stdin=stdin, stdout=io.StringIO(), interactive=False)
    conversation = session.conversation
    conversation.last_selection = conversation.engine.ask()
    out = io.StringIO()
    console = Console(file=out, width=120, height=40, color_system="truecolor", force_terminal=True)
    display = Display(session.display.view, RichDisplay(console))
    display.bind(conversation)
    display.start()
    display.on_line(RobotLine("known", "I already know pink star."))
    commands = {c.name: c for c in display.commands()}
    for command in ("help", "known", "why", "scene"):
        assert commands[command].run(conversation, "") is None  # the question still stands
    assert "skip" not in commands  # the loop's, not the display's
    raw = out.getvalue()
    text = re.sub(r"\x1b\[[0-9;]*m", "", raw)
    drawn = [line for line in text.splitlines() if "▀" in line]
    # Drawn twice (start and /scene), each at most half the terminal's 40 rows high,
    # and as large as that allows: 20 rows, 4:3 like the scene, centered in 120 columns.
    assert len(drawn) == 2 * 20
    widths = {line.count("▀") for line in drawn}
    assert widths == {round(20 * 2 * 4 / 3)}
    assert all(line.index("▀") == (120 - 53) // 2 for line in drawn)
    assert "\x1b[38;2;" in raw  # truecolor
    assert "━" in text and "31%" in text  # the knowledge bar
    assert "┃ label" in text and "names a" in text  # /known table
    assert "beta" in text and "gamma" in text and "delta" in text  # /why table
    assert "/forget LABEL" in text  # /help
    assert (session.display.view.known_png).exists()


def test_features_add_size_to_what_the_chat_learns(tmp_path: Path) -> None:
    sizes = Path(__file__).resolve().parents[1] / "transcripts" / "sizes.json"
    knows = "red circle, blue square, blue octagon, green hexagon, yellow star"
    lines, summary, records = _run(
        ["small", "it's big"], tmp_path, scene=str(sizes), features=("color", "shape", "size"),
        knows=knows,
    )  # fmt: skip
    assert "What is the size of the object in the top right corner of the scene?" in lines
    assert "Learned: large red circle. I also know the size of 2 other objects now." in lines
    assert summary.complete  # type: ignore[attr-defined]
    assert [r.parse.label("size") for r in records if r.parse] == ["small", "large"]
    from curiobot.chat.errors import UsageError

    with pytest.raises(UsageError, match="--features: unknown feature 'weight'"):
        ChatOptions(features=("color", "weight"))


# --------------------------------------------------------------------------- words that explain


def test_help_why_and_known_end_with_the_pending_question(tmp_path: Path) -> None:
    lines, _, _ = _run(["/help", "/why", "/known", "/quit"], tmp_path, semantics="paper")
    question = next(line for line in lines if line.startswith("What is the"))
    again = [i for i, line in enumerate(lines) if line == f"My question: {question}"]
    assert len(again) == 3  # once after each of the three
    # /why says which object it means, in words, and offers to mark it.
    why = lines.index("Type /point and I will mark it in the picture.")
    assert lines[why - 1] == "I mean the object in the center of the scene."
    assert lines[why + 1] == f"My question: {question}"
    # Pipes keep "What is the" lines for questions posed: the repeat is worded apart.
    assert sum(line == question for line in lines) == 1


def test_why_stays_hidden_in_study_mode(tmp_path: Path) -> None:
    lines, _, _ = _run(["/why", "/quit"], tmp_path, study=True)
    assert "Scores are not shown in this session." in lines
    assert not any(line.startswith("I mean the") for line in lines)


def test_the_log_records_each_pointing(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    replies = ["/point", "red octagon", "which one?", "which one?", "pink pentagon", "/quit"]
    lines, summary, _ = _run(replies, tmp_path, semantics="paper", log=log)
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert rows[0]["pointed"] == "asked" and rows[0]["outcome"] == "answered"
    assert [r["pointed"] for r in rows[1:3]] == [None, None]  # words, twice
    assert rows[3]["pointed"] == "which_one"
    assert rows[3]["question"] == "What is the label of the object I marked?"
    assert rows[3]["target"] == rows[2]["target"] == rows[1]["target"]
    assert summary.pointed == 2  # type: ignore[attr-defined]
    assert summary.questions == len(rows)  # type: ignore[attr-defined]
    marked = [line for line in lines if line.startswith("The marked picture: ")]
    assert len(marked) == 2


def test_no_point_never_points(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    replies = ["which one?", "which one?", "which one?", "/quit"]
    lines, summary, _ = _run(replies, tmp_path, semantics="paper", log=log, pointing=False)
    assert not any("marked" in line for line in lines)
    assert all(json.loads(r)["pointed"] is None for r in log.read_text().splitlines())
    assert summary.pointed == 0  # type: ignore[attr-defined]
