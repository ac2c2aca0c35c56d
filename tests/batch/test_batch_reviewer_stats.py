"""The statistics a reviewer asks for: Holm's correction, effect sizes, bootstrap intervals."""

from __future__ import annotations

import numpy as np
import pytest
from test_batch_stats import run

from curiobot.chat.batch.stats import (
    bootstrap_mean,
    confidence_intervals,
    holm,
    paired_test,
    paired_tests,
    rank_biserial,
)
from curiobot.chat.batch.table import markdown_intervals, markdown_paired


def test_holm_by_hand() -> None:
    # sorted: 0.01 x 3 = 0.03; 0.03 x 2 = 0.06; 0.04 x 1 = 0.04, raised to 0.06 (monotone).
    assert holm([0.01, 0.04, 0.03, None]) == pytest.approx([0.03, 0.06, 0.06, None])
    assert holm([0.5, 0.9]) == [1.0, 1.0]  # capped at 1
    assert holm([0.02]) == [0.02]  # a family of one is not adjusted
    assert holm([]) == []


def test_holm_never_lowers_a_p_value_and_keeps_their_order() -> None:
    rng = np.random.default_rng(5)
    raw = [float(p) for p in rng.uniform(0, 0.2, size=12)]
    adjusted = holm(raw)
    assert all(a is not None and a >= p for a, p in zip(adjusted, raw, strict=True))
    by_raw = [a for _, a in sorted(zip(raw, adjusted, strict=True))]
    assert by_raw == sorted(by_raw)


@pytest.mark.parametrize(
    ("diff", "expected"),
    [
        ([-1, -2, 3], 0.0),  # R+ = 3, R- = 1 + 2
        ([-1, -2, -3, 4], -0.2),  # (4 - 6) / 10
        ([1, -1, 2], 0.5),  # ties share ranks: (1.5 + 3 - 1.5) / 6
        ([-5, -3, 0, -1], -1.0),  # a fewer on every scene that differs; the zero is left out
        ([2, 0, 7], 1.0),
    ],
)
def test_rank_biserial_by_hand(diff: list[int], expected: float) -> None:
    assert rank_biserial(np.array(diff, dtype=float)) == pytest.approx(expected)


def test_rank_biserial_of_no_difference_is_none() -> None:
    assert rank_biserial(np.zeros(4)) is None


def _three_strategies() -> list:
    runs = []
    for m in (12, 20):
        for seed in range(10):
            runs.append(run("proposed", seed, questions=8 + seed % 2, objects=m))
            runs.append(run("random", seed, questions=12 + seed % 4, objects=m))
            runs.append(run("slow", seed, questions=9 + seed % 3, objects=m))
    return runs


def test_paired_tests_carry_effect_sizes_and_holm_within_each_family() -> None:
    runs = _three_strategies()
    tests = paired_tests(runs, ["proposed", "random", "slow"])
    for family in (None, 12, 20):
        members = [t for t in tests if t.objects == family]
        assert len(members) == 3  # three pairs
        expected = holm([t.p_value for t in members])
        assert [t.p_holm for t in members] == pytest.approx(expected)
        assert all(t.p_holm >= t.p_value for t in members)  # type: ignore[operator]
    pooled = {(t.a, t.b): t for t in tests if t.objects is None}
    assert pooled["proposed", "random"].effect == pytest.approx(-1.0)  # proposed fewer always
    assert pooled["proposed", "random"].significant
    # A test on its own is its own family.
    alone = paired_test(runs, "proposed", "slow")
    assert alone.p_holm == alone.p_value


def test_the_tables_show_the_adjusted_p_value_and_the_effect() -> None:
    runs = _three_strategies()
    tests = paired_tests(runs, ["proposed", "random", "slow"])
    text = markdown_paired(tests)
    head = text.splitlines()[0]
    assert "| r |" in head and "p 12 (r)" in head and "p 20 (r)" in head
    t = next(t for t in tests if (t.a, t.b, t.objects) == ("random", "slow", None))
    assert t.p_holm is not None and t.p_holm != t.p_value
    row = next(line for line in text.splitlines() if line.startswith("| random | slow |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[6] == f"{t.effect:+.2f}" and cells[7] == f"{t.p_holm:.2g}"


def test_bootstrap_interval_is_seeded_and_sensible() -> None:
    values = list(np.random.default_rng(1).normal(10.0, 2.0, size=100))
    a = bootstrap_mean(values, seed=7)
    b = bootstrap_mean(values, seed=7)
    assert a == b and a is not None
    assert a.low < a.value < a.high and a.n == 100
    # About mean +- 1.96 x sd / sqrt(n) for normal data.
    half = 1.96 * float(np.std(values, ddof=1)) / 10.0
    assert (a.high - a.low) / 2 == pytest.approx(half, rel=0.2)


def test_bootstrap_of_constant_or_missing_values() -> None:
    same = bootstrap_mean([4.0, 4.0, 4.0], seed=0)
    assert same is not None and (same.low, same.value, same.high) == (4.0, 4.0, 4.0)
    assert bootstrap_mean([], seed=0) is None


def test_intervals_per_group_do_not_depend_on_the_other_groups() -> None:
    runs = _three_strategies()
    alone = [r for r in runs if r.strategy == "proposed"]
    full = {(g.strategy, g.objects): g for g in confidence_intervals(runs, ["proposed", "random"])}
    part = {(g.strategy, g.objects): g for g in confidence_intervals(alone, ["proposed"])}
    assert part["proposed", 12] == full["proposed", 12]
    g = full["random", 20]
    assert g.questions is not None and g.ratio is not None
    assert g.questions.low <= g.questions.value <= g.questions.high
    assert g.ratio.value == pytest.approx(
        np.mean([r.ratio for r in runs if (r.strategy, r.objects) == ("random", 20)])
    )
    table = markdown_intervals(list(full.values()))
    assert f"[{g.questions.low:.2f}, {g.questions.high:.2f}]" in table
