"""Pointing in batch mode (--point): when words fail, the robot marks the object.

The simulated human then answers about the object under the mark. Without
--point a batch writes the files it always did: no "point" setting, no
"pointed" key, the tables without their columns.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import numpy as np

from curiobot.chat.batch.config import BatchConfig, SceneTask
from curiobot.chat.batch.results import RunResult
from curiobot.chat.batch.runner import PreparedScene, play, prepare
from curiobot.chat.batch.stats import summarize
from curiobot.chat.batch.table import legend, markdown_results
from curiobot.chat.cli import main
from curiobot.chat.messages import Pointing, RobotLine
from curiobot.chat.sim.human import SimulatedHuman
from curiobot.chat.sim.oracle import Oracle

HUMAN = BatchConfig(strategies=("proposed",), semantics="human", structured=True)
POINT = BatchConfig(strategies=("proposed",), semantics="human", structured=True, point=True)


@cache
def stuck_scene() -> PreparedScene:
    """The first 12-object scene whose human-reading run ends with objects no clear
    question can name."""
    for seed in range(60):
        prepared = prepare(SceneTask("random", 12, seed))
        if play(prepared, "proposed", HUMAN).result.indescribable:
            return prepared
    raise AssertionError("no 12-object scene of seeds 0-59 leaves an object indescribable")


def test_pointing_completes_a_run_that_words_cannot() -> None:
    prepared = stuck_scene()
    without = play(prepared, "proposed", HUMAN)
    assert not without.result.complete and without.result.stop_reason == "no_candidates"
    assert without.result.pointed is None
    played = play(prepared, "proposed", POINT)
    result = played.result
    assert result.complete and result.wrong_labels == 0 and result.ambiguous == 0
    assert result.pointed is not None and result.pointed >= 1
    pointed = [r for r in played.records if r.pointed is not None]
    assert len(pointed) == result.pointed
    assert all(r.selection.query.text.endswith("the object I marked?") for r in pointed)
    assert all(r.outcome == "answered" for r in pointed)
    # A pointed question is a question posed: the run pays for it.
    assert result.questions >= result.lower_bound
    assert result.questions == len(played.records)


def test_pointed_runs_keep_a_pointed_key_and_others_do_not() -> None:
    prepared = stuck_scene()
    plain = play(prepared, "proposed", HUMAN).result
    pointed = play(prepared, "proposed", POINT).result
    assert "pointed" not in plain.to_json() and "point" not in HUMAN.to_json()
    assert pointed.to_json()["pointed"] == pointed.pointed and POINT.to_json()["point"] is True
    assert RunResult.from_json(pointed.to_json()).pointed == pointed.pointed
    assert RunResult.from_json(plain.to_json()).pointed is None


def test_the_tables_show_pointed_questions_and_the_describable_bound_with_point() -> None:
    prepared = stuck_scene()
    plain = play(prepared, "proposed", HUMAN).result
    pointed = play(prepared, "proposed", POINT).result
    text = markdown_results(summarize([plain], ("proposed",)))
    assert "pointed" not in text and "DLB" not in text
    rows = summarize([pointed], ("proposed",))
    text = markdown_results(rows)
    head, _, row = text.splitlines()
    columns = [c.strip() for c in head.strip("|").split("|")]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert columns.index("pointed") == columns.index("amb") + 1
    assert columns.index("DLB") == columns.index("LB") + 1
    assert cells[columns.index("pointed")] == f"{pointed.pointed:.2f}"
    assert cells[columns.index("DLB")] == f"{pointed.describable_bound:.1f}"
    assert "pointed:" in legend(rows) and "DLB:" in legend(rows)


def test_the_simulated_human_answers_about_the_object_under_the_mark() -> None:
    prepared = stuck_scene()
    oracle = Oracle(prepared.truth, np.random.default_rng(0), natural=False)
    human = SimulatedHuman(oracle, marked=prepared.to_truth)
    pid = prepared.perceived.objects[0].id
    truth = prepared.truth.object(prepared.to_truth[pid])
    human.observe(RobotLine("point", "I have marked it.", Pointing(pid, "indescribable")))
    human.observe(RobotLine("question", "What is the label of the object I marked?"))
    reply = human.act()
    assert reply is not None and reply.text == f"{truth.color} {truth.shape}"
    # The next question is asked in words: the mark is not carried over to it.
    human.observe(RobotLine("question", "What is the label of the object in the center?"))
    assert human.target is None


def test_batch_point_from_the_command_line(tmp_path: Path) -> None:
    seed = stuck_scene().task.seed
    argv = ["batch", "--scenes", "1", "--objects", "12", "--seed", str(seed), "--structured"]
    argv += ["--strategies", "proposed", "--semantics", "human", "--no-plots", "--quiet"]
    assert main([*argv, "--out", str(tmp_path / "words")]) == 0
    assert main([*argv, "--point", "--out", str(tmp_path / "point")]) == 0
    words = json.loads((tmp_path / "words" / "results.json").read_text())
    point = json.loads((tmp_path / "point" / "results.json").read_text())
    assert "point" not in words["settings"] and point["settings"]["point"] is True
    assert not words["runs"][0]["complete"] and "pointed" not in words["runs"][0]
    assert point["runs"][0]["complete"] and point["runs"][0]["pointed"] >= 1
    assert "| pointed |" in (tmp_path / "point" / "summary.md").read_text()
    assert "| pointed |" not in (tmp_path / "words" / "summary.md").read_text()
