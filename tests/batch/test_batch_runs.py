"""Batch runs end to end: determinism, NLU vs structured, strategies, noise, the bound."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from curiobot.chat.batch.config import BatchConfig, SceneTask, random_tasks
from curiobot.chat.batch.results import RunResult
from curiobot.chat.batch.runner import PreparedScene, play, prepare, run_batch
from curiobot.chat.cli import main
from curiobot.scenes.model import PerceivedScene, Scene

SPEC_RUN_KEYS = {
    "scene_seed",
    "objects",
    "strategy",
    "initial",
    "questions",
    "ambiguous",
    "complete",
    "lower_bound",
    "wrong_labels",
    "curve",
}


def assert_respects_bound(runs: list[RunResult] | tuple[RunResult, ...]) -> None:
    """No run ever learns everything with fewer questions than its lower bound."""
    for r in runs:
        if r.complete:
            assert r.questions >= r.lower_bound, r
        assert r.curve[0] <= r.curve[-1] or r.relabeled, r  # knowledge only grows


@pytest.fixture(scope="module")
def twenty_scenes() -> tuple[RunResult, ...]:
    """proposed, random and ours on 20 fixed-seed scenes of 20 objects (structured: fast)."""
    config = BatchConfig(strategies=("proposed", "random", "cover"), structured=True)
    return run_batch(random_tasks([20], 20, 0), config, jobs=1).runs


def test_same_seed_same_results_for_any_jobs(tmp_path: Path) -> None:
    outs = []
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}"
        argv = ["batch", "--scenes", "2", "--objects", "12,20", "--seed", "7"]
        argv += ["--strategies", "all", "--jobs", str(jobs), "--out", str(out)]
        assert main([*argv, "--no-plots", "--quiet"]) == 0
        outs.append(out)
    first, second = ((o / "results.json").read_bytes() for o in outs)
    assert first == second
    doc = json.loads(first)
    assert len(doc["runs"]) == 2 * 2 * 5
    for run in doc["runs"]:
        assert set(run) >= SPEC_RUN_KEYS
        assert len(run["curve"]) == run["questions"] + 1
    # Timings live apart, and differ in how the work was spread.
    timings = [json.loads((o / "timings.json").read_text()) for o in outs]
    assert [t["jobs"] for t in timings] == [1, 2]
    assert "jobs" not in doc["settings"] and str(tmp_path) not in first.decode()


def test_structured_and_nlu_give_identical_runs() -> None:
    tasks = random_tasks([12, 30], 2, 40)
    strategies = ("proposed", "random", "cover")
    nlu = run_batch(tasks, BatchConfig(strategies=strategies)).runs
    structured = run_batch(tasks, BatchConfig(strategies=strategies, structured=True)).runs
    assert [r.to_json() for r in nlu] == [r.to_json() for r in structured]
    assert all(r.unusable == 0 for r in nlu)
    assert_respects_bound(nlu)


def test_proposed_beats_random_and_ours_matches_proposed(
    twenty_scenes: tuple[RunResult, ...],
) -> None:
    by = {s: [r for r in twenty_scenes if r.strategy == s] for s in ("proposed", "random", "cover")}
    assert all(len(v) == 20 for v in by.values())
    mean = {s: float(np.mean([r.questions for r in v])) for s, v in by.items()}
    assert mean["proposed"] < mean["random"]
    assert mean["cover"] <= mean["proposed"]
    # The paper's claim for proposed, and ours by design: no ambiguous question
    # (in a scene with an object that no question can single out, every strategy
    # ends up asking ambiguous ones; see docs/results.md).
    complete = [r for r in by["proposed"] + by["cover"] if r.complete]
    assert len(complete) >= 38
    assert sum(r.ambiguous for r in complete) == 0
    assert sum(r.ambiguous for r in by["random"]) > 0
    assert_respects_bound(twenty_scenes)


def test_ours_reaches_the_bound(twenty_scenes: tuple[RunResult, ...]) -> None:
    ours = [r for r in twenty_scenes if r.strategy == "cover" and r.complete]
    ratios = [r.questions / r.lower_bound for r in ours]
    assert len(ours) >= 19
    assert float(np.mean(ratios)) <= 1.01
    assert sum(r.questions == r.lower_bound for r in ours) >= len(ours) - 1


def nearest_truth(perceived: PerceivedScene, truth: Scene) -> dict[int, int]:
    """Perceived id -> truth id by nearest centroid, written here, apart from scenes/."""
    out = {}
    for p in perceived.objects:
        d = [(p.x - t.x) ** 2 + (p.y - t.y) ** 2 for t in truth.objects]
        out[p.id] = truth.objects[int(np.argmin(d))].id
    return out


def count_wrong(prepared: PreparedScene, kb) -> int:  # type: ignore[no-untyped-def]
    mapping = nearest_truth(prepared.perceived, prepared.truth)
    wrong = 0
    for pid, tid in mapping.items():
        t = prepared.truth.object(tid)
        said = (kb.feature_label(pid, "color"), kb.feature_label(pid, "shape"))
        if any(
            s is not None and s != want for s, want in zip(said, (t.color, t.shape), strict=True)
        ):
            wrong += 1
    return wrong


def test_noise_reports_wrong_labels_checked_against_ground_truth() -> None:
    scenes = [prepare(SceneTask("random", 20, seed)) for seed in range(6)]
    totals = {}
    for verify in (False, True):
        config = BatchConfig(structured=True, noise=0.1, verify=verify)
        total = 0
        for prepared in scenes:
            played = play(prepared, "proposed", config)
            assert played.result.wrong_labels == count_wrong(prepared, played.kb)
            total += played.result.wrong_labels
            # A wrong label is something the oracle said: its audit trail agrees.
            if not verify and played.result.wrong_labels:
                assert any(r.corrupted for r in played.human.replies)
        totals[verify] = total
    assert totals[False] > 0  # noise does reach the labels without a policy ...
    assert totals[True] < totals[False]  # ... and the confirmation policy repairs them


def test_noise_from_the_command_line(tmp_path: Path) -> None:
    argv = ["batch", "--scenes", "2", "--objects", "12", "--seed", "1", "--noise", "0.1"]
    argv += ["--strategies", "proposed", "--out", str(tmp_path), "--no-plots", "--quiet"]
    assert main([*argv, "--structured"]) == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["settings"]["noise"] == 0.1 and doc["settings"]["verify"] is True
    config = BatchConfig(strategies=("proposed",), structured=True, noise=0.1, verify=True)
    for run in doc["runs"]:
        # The file's count is the objects whose final labels are not the truth.
        prepared = prepare(SceneTask("random", 12, run["scene_seed"]))
        kb = play(prepared, "proposed", config).kb
        wrong = 0
        for pid, tid in prepared.to_truth.items():
            t = prepared.truth.object(tid)
            said = (kb.feature_label(pid, "color"), kb.feature_label(pid, "shape"))
            if any(g not in (None, true) for g, true in zip(said, (t.color, t.shape), strict=True)):
                wrong += 1
        assert run["wrong_labels"] == wrong
        # Confirmation questions are questions posed: the run pays for them.
        assert run["verifications"] > 0
        assert run["questions"] >= run["lower_bound"] + run["verifications"] // 2


def test_log_dir_keeps_every_event_log(tmp_path: Path) -> None:
    logs = tmp_path / "logs"
    argv = ["batch", "--scenes", "1", "--objects", "12", "--strategies", "proposed,random"]
    argv += ["--out", str(tmp_path / "out"), "--log-dir", str(logs), "--no-plots", "--quiet"]
    assert main(argv) == 0
    files = sorted(p.name for p in logs.iterdir())
    assert files == ["random12_seed0_proposed.jsonl", "random12_seed0_random.jsonl"]
    runs = json.loads((tmp_path / "out" / "results.json").read_text())["runs"]
    for name, run in zip(files, runs, strict=True):
        rows = [json.loads(line) for line in (logs / name).read_text().splitlines()]
        assert len(rows) == run["questions"]
        keys = {"question", "type", "target", "context", "level", "matches", "beta", "gamma"}
        keys |= {"alpha", "delta", "reply", "parse", "outcome", "knowledge", "time", "latency"}
        assert keys <= set(rows[0])
        assert [round(r["knowledge"], 2) for r in rows] == [round(v, 2) for v in run["curve"][1:]]


def test_bundled_scenes(tmp_path: Path) -> None:
    argv = ["batch", "--bundled", "--strategies", "proposed", "--out", str(tmp_path)]
    assert main([*argv, "--structured", "--quiet"]) == 0
    runs = json.loads((tmp_path / "results.json").read_text())["runs"]
    assert [(r["scene"], r["objects"]) for r in runs] == [
        ("scene12", 12),
        ("scene20", 20),
        ("scene30", 30),
    ]
    # The paper's initial knowledge (Sec. 4.2) by default for the bundled scenes.
    assert runs[0]["initial"]["objects"] == [
        "pink star",
        "green arrow",
        "blue heart",
        "yellow cross",
    ]
    assert all(r["complete"] for r in runs)
    for name in ("knowledge.png", "ambiguous.png", "sizes.png", "results.csv"):
        assert (tmp_path / name).stat().st_size > 0


def test_initial_subset_comes_from_the_scene_seed() -> None:
    config = BatchConfig(strategies=("proposed",), structured=True, initial=3)
    a = run_batch([SceneTask("random", 12, 5)], config).runs[0]
    b = run_batch([SceneTask("random", 12, 5)], config).runs[0]
    c = run_batch([SceneTask("random", 12, 6)], config).runs[0]
    assert a.initial == b.initial
    assert len(a.initial.objects) == 3
    assert a.initial != c.initial


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["batch", "--objects", "12"], "--scenes"),
        (["batch", "--scenes", "1", "--strategies", "nope"], "nope"),
        (["batch", "--scenes", "1", "--bundled"], "--bundled"),
        (["batch", "--scenes", "1", "--objects", "12,x"], "sizes"),
        (["batch", "--scenes", "1", "--noise", "2"], "probability"),
        (["batch", "--scenes", "0"], "positive"),
        (["batch", "--scenes", "1", "--objects", "100000"], "maximum"),
    ],
)
def test_bad_usage_is_one_line_and_exit_2(
    argv: list[str], needle: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    try:
        code = main([*argv, "--out", str(tmp_path), "--quiet"])
    except SystemExit as exc:  # argparse's own errors exit from inside parsing
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and needle in err, err
    assert "Traceback" not in err
