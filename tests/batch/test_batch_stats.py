"""Aggregates, paired tests, results files and plots, on hand-made runs."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from curiobot.chat.batch.results import (
    InitialKnowledge,
    RunResult,
    load_results,
    sort_runs,
    write_results_csv,
    write_results_json,
)
from curiobot.chat.batch.stats import (
    auc,
    group_stats,
    mean_curve,
    padded_curve,
    paired_test,
    paired_tests,
    summarize,
)

INITIAL = InitialKnowledge(("pink",), ("star",), ("pink star",))


def run(
    strategy: str = "proposed",
    seed: int = 0,
    questions: int = 4,
    bound: int = 4,
    *,
    objects: int = 12,
    ambiguous: int = 0,
    complete: bool = True,
    curve: tuple[float, ...] | None = None,
) -> RunResult:
    if curve is None:
        curve = tuple(50.0 + 50.0 * k / questions for k in range(questions + 1))
    return RunResult(
        scene="random",
        scene_seed=seed,
        objects=objects,
        strategy=strategy,
        initial=INITIAL,
        questions=questions,
        ambiguous=ambiguous,
        dont_know=0,
        complete=complete,
        stop_reason="complete" if complete else "no_candidates",
        lower_bound=bound,
        wrong_labels=0,
        conflicts=0,
        unusable=0,
        curve=curve,
    )


def test_padded_curve_holds_the_last_value() -> None:
    assert list(padded_curve([10.0, 20.0], 4)) == [10.0, 20.0, 20.0, 20.0]
    assert list(padded_curve([10.0, 20.0, 30.0], 2)) == [10.0, 20.0]


def test_auc_is_the_mean_over_twice_the_bound() -> None:
    # bound 2 -> questions 0..4; curve 0, 50, 100 then held at 100.
    r = run(questions=2, bound=2, curve=(0.0, 50.0, 100.0))
    assert auc(r) == pytest.approx((0 + 50 + 100 + 100 + 100) / 5)
    # A slower run on the same scene has the lower AUC, at the same total.
    slow = run(questions=2, bound=2, curve=(0.0, 10.0, 100.0))
    assert auc(slow) < auc(r)


def test_group_stats_by_hand() -> None:
    runs = [
        run(seed=0, questions=4, bound=4),
        run(seed=1, questions=6, bound=4, ambiguous=2),
        run(seed=2, questions=8, bound=4, complete=False),
    ]
    g = group_stats(runs)
    assert g.runs == 3
    assert g.mean == pytest.approx(6.0)
    assert g.std == pytest.approx(2.0)  # sample std of 4, 6, 8
    assert g.median == 6.0
    assert g.ambiguous_mean == pytest.approx(2 / 3)
    assert g.complete_pct == pytest.approx(200 / 3)
    # The ratio is over complete runs only: (4/4 + 6/4) / 2.
    assert g.ratio_mean == pytest.approx(1.25)
    assert g.at_bound_pct == pytest.approx(100 / 3)


def test_summarize_groups_by_size_then_strategy_order() -> None:
    runs = [run("random", objects=20), run("proposed", objects=20), run("random"), run("proposed")]
    rows = summarize(runs, ["proposed", "random"])
    assert [(g.objects, g.strategy) for g in rows] == [
        (12, "proposed"),
        (12, "random"),
        (20, "proposed"),
        (20, "random"),
    ]


def test_paired_test_sees_a_consistent_difference() -> None:
    runs = []
    for seed in range(12):
        runs.append(run("proposed", seed, questions=10))
        runs.append(run("random", seed, questions=15 + seed % 3))
    t = paired_test(runs, "proposed", "random")
    assert t.pairs == 12
    assert t.a_fewer == 12 and t.b_fewer == 0
    assert t.mean_diff == pytest.approx(-6.0)
    assert t.p_value is not None and t.p_value < 0.01


def test_paired_test_without_differences() -> None:
    runs = [run("a", s, questions=5) for s in range(5)] + [
        run("b", s, questions=5) for s in range(5)
    ]
    t = paired_test(runs, "a", "b")
    assert t.p_value == 1.0 and t.mean_diff == 0.0
    assert not t.significant


def test_paired_tests_only_pair_matching_scenes() -> None:
    # "b" lacks scene 2: only scenes 0 and 1 pair up.
    runs = [run("a", s) for s in range(3)] + [run("b", s) for s in range(2)]
    (pooled,) = paired_tests(runs, ["a", "b"])
    assert pooled.pairs == 2


def test_mean_curve_and_band() -> None:
    runs = [run(curve=(0.0, 100.0)), run(curve=(0.0, 50.0, 100.0))]
    mean, lo, hi = mean_curve(runs)
    assert list(mean) == [0.0, 75.0, 100.0]
    assert lo[1] <= mean[1] <= hi[1]


def test_results_json_round_trip_and_order(tmp_path: Path) -> None:
    runs = [run("random", 1), run("proposed", 1), run("proposed", 0, objects=20)]
    ordered = sort_runs(runs, ["proposed", "random"])
    assert [(r.objects, r.scene_seed, r.strategy) for r in ordered] == [
        (12, 1, "proposed"),
        (12, 1, "random"),
        (20, 0, "proposed"),
    ]
    path = tmp_path / "results.json"
    write_results_json(path, ordered, {"seed": 0})
    doc = json.loads(path.read_text())
    keys = {"scene_seed", "objects", "strategy", "initial", "questions", "ambiguous"}
    keys |= {"complete", "lower_bound", "wrong_labels", "curve"}
    assert keys <= set(doc["runs"][0])
    assert doc["runs"][0]["initial"] == {
        "colors": ["pink"],
        "shapes": ["star"],
        "objects": ["pink star"],
    }
    assert "seconds" not in json.dumps(doc) and str(tmp_path) not in path.read_text()
    assert load_results(path) == ordered


def test_results_csv(tmp_path: Path) -> None:
    path = tmp_path / "results.csv"
    write_results_csv(path, [run(questions=5, bound=4), run(complete=False)])
    rows = list(csv.DictReader(path.open()))
    assert rows[0]["ratio"] == "1.2500"
    assert rows[1]["ratio"] == ""
    assert math.isclose(float(rows[0]["auc"]), auc(run(questions=5, bound=4)), abs_tol=1e-4)


def test_plots_are_written(tmp_path: Path) -> None:
    from curiobot.chat.batch.plots import PLOT_FILES, write_plots

    runs = [
        run(s, seed, questions=q, objects=m, ambiguous=a)
        for m in (12, 20)
        for seed in range(3)
        for s, q, a in (("proposed", 6, 0), ("random", 12, 4))
    ]
    paths = write_plots(runs, ["proposed", "random"], tmp_path)
    assert [p.name for p in paths] == list(PLOT_FILES)
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert p.stat().st_size > 5_000
