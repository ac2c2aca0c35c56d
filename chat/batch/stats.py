"""Aggregate figures over runs, and paired tests between strategies.

Every figure here is a function of the runs alone (never of timings), so the
table, the CSV and docs/results.md can be rebuilt from results.json.

Area under the knowledge curve (`auc`): the mean knowledge % over questions
0..H, with H = 2 x the run's lower bound (at least 1) and the curve held at its
last value once the run has ended. H depends only on the scene and the initial
knowledge, never on the strategy or on the rest of the batch, so AUCs of
different strategies on the same scene compare directly. A strategy that
learns fast in the intermediate stages (the paper's Fig. 4 claim) has the
higher AUC even when two strategies end at the same total.

Paired tests (`paired_tests`): Wilcoxon signed-rank on the questions of two
strategies over the same scenes, with the matched-pairs rank-biserial
correlation as the effect size and Holm's step-down correction over the pairs
of strategies (the family: all pairs in one column of the table, pooled or one
size). Bootstrap 95% confidence intervals (`confidence_intervals`, BCa,
`scipy.stats.bootstrap`) for each strategy's mean questions and mean
questions / bound, seeded from the group's name so that the same runs always
give the same interval.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from itertools import combinations
from zlib import crc32

import numpy as np

from curiobot.chat.batch.results import RunResult

#: H = AUC_HORIZON_FACTOR x lower bound (see the module docstring).
AUC_HORIZON_FACTOR = 2


def padded_curve(curve: Sequence[float], length: int) -> np.ndarray:
    """The curve over questions 0..length-1, held at its last value after it ends."""
    values = np.asarray(curve, dtype=float)
    if len(values) == 0:
        return np.zeros(length)
    if len(values) >= length:
        return values[:length]
    return np.concatenate([values, np.full(length - len(values), values[-1])])


def auc_horizon(run: RunResult) -> int:
    return max(1, AUC_HORIZON_FACTOR * run.lower_bound)


def auc(run: RunResult) -> float:
    """Mean knowledge % over questions 0..H (see the module docstring)."""
    return float(padded_curve(run.curve, auc_horizon(run) + 1).mean())


@dataclass(frozen=True, slots=True)
class GroupStats:
    """The table row for one strategy on one scene size."""

    strategy: str
    objects: int
    runs: int
    mean: float
    std: float
    median: float
    ambiguous_mean: float
    ambiguous_total: int
    complete_pct: float
    bound_mean: float
    ratio_mean: float | None
    at_bound_pct: float
    auc_mean: float
    wrong_labels_total: int
    #: Human reading only: the mean describable bound (the edge cover over the
    #: objects some clear question can name); None when the runs do not record it.
    describable_mean: float | None = None
    #: With --point only: the mean questions asked about a marked object per run.
    pointed_mean: float | None = None

    @property
    def key(self) -> tuple[str, int]:
        return (self.strategy, self.objects)


def group_stats(runs: Sequence[RunResult]) -> GroupStats:
    """Figures for runs of one strategy and one size (std is the sample std, ddof=1)."""
    if not runs:
        raise ValueError("group_stats needs at least one run")
    q = np.array([r.questions for r in runs], dtype=float)
    ratios = [r.ratio for r in runs if r.ratio is not None]
    at_bound = [r.questions == r.lower_bound for r in runs if r.complete]
    return GroupStats(
        strategy=runs[0].strategy,
        objects=runs[0].objects,
        runs=len(runs),
        mean=float(q.mean()),
        std=float(q.std(ddof=1)) if len(q) > 1 else 0.0,
        median=float(np.median(q)),
        ambiguous_mean=float(np.mean([r.ambiguous for r in runs])),
        ambiguous_total=sum(r.ambiguous for r in runs),
        complete_pct=100.0 * sum(r.complete for r in runs) / len(runs),
        bound_mean=float(np.mean([r.lower_bound for r in runs])),
        ratio_mean=float(np.mean(ratios)) if ratios else None,
        at_bound_pct=100.0 * sum(at_bound) / len(runs),
        auc_mean=float(np.mean([auc(r) for r in runs])),
        wrong_labels_total=sum(r.wrong_labels for r in runs),
        describable_mean=_mean_of([r.describable_bound for r in runs]),
        pointed_mean=_mean_of([r.pointed for r in runs]),
    )


def _mean_of(values: Sequence[int | None]) -> float | None:
    """The mean of a figure that every run records, else None."""
    if not values or any(v is None for v in values):
        return None
    return float(np.mean([float(v) for v in values if v is not None]))


def by_group(
    runs: Iterable[RunResult], strategies: Sequence[str]
) -> dict[tuple[str, int], list[RunResult]]:
    """Runs grouped by (strategy, objects), strategies in the order asked, sizes ascending."""
    groups: dict[tuple[str, int], list[RunResult]] = {}
    for r in runs:
        groups.setdefault((r.strategy, r.objects), []).append(r)
    order = {name: i for i, name in enumerate(strategies)}
    return dict(sorted(groups.items(), key=lambda kv: (kv[0][1], order.get(kv[0][0], 99))))


def summarize(runs: Iterable[RunResult], strategies: Sequence[str]) -> list[GroupStats]:
    return [group_stats(g) for g in by_group(runs, strategies).values()]


@dataclass(frozen=True, slots=True)
class PairedTest:
    """Wilcoxon signed-rank test of questions between two strategies on the same scenes.

    `p_value` is two-sided; None when there are too few pairs to test, and 1.0
    when every pair is equal (no difference to detect). `mean_diff` is
    mean(a - b): negative means `a` asks fewer questions. `effect` is the
    matched-pairs rank-biserial correlation of a - b (see `rank_biserial`).
    `p_holm` is `p_value` adjusted by Holm's method over the family of tests
    it was run with (`paired_tests`); a test run on its own is its own family.
    """

    a: str
    b: str
    objects: int | None
    pairs: int
    mean_diff: float
    a_fewer: int
    b_fewer: int
    p_value: float | None
    effect: float | None = None
    p_holm: float | None = None

    @property
    def significant(self) -> bool:
        """Significant at 0.05 after the correction for multiple comparisons."""
        p = self.p_value if self.p_holm is None else self.p_holm
        return p is not None and p < 0.05


def paired_questions(
    runs: Iterable[RunResult], a: str, b: str, objects: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Questions of a and b on the scenes both ran (matched by size, scene and seed)."""
    qa: dict[tuple[int, str, int], int] = {}
    qb: dict[tuple[int, str, int], int] = {}
    for r in runs:
        if objects is not None and r.objects != objects:
            continue
        key = (r.objects, r.scene, r.scene_seed)
        if r.strategy == a:
            qa[key] = r.questions
        elif r.strategy == b:
            qb[key] = r.questions
    keys = sorted(qa.keys() & qb.keys())
    return (
        np.array([qa[k] for k in keys], dtype=float),
        np.array([qb[k] for k in keys], dtype=float),
    )


def paired_test(
    runs: Sequence[RunResult], a: str, b: str, objects: int | None = None
) -> PairedTest:
    xa, xb = paired_questions(runs, a, b, objects)
    diff = xa - xb
    n = len(diff)
    p = signed_rank_p(xa, xb)
    return PairedTest(
        a=a,
        b=b,
        objects=objects,
        pairs=n,
        mean_diff=float(diff.mean()) if n else 0.0,
        a_fewer=int(np.sum(diff < 0)),
        b_fewer=int(np.sum(diff > 0)),
        p_value=p,
        effect=rank_biserial(diff),
        p_holm=p,
    )


def signed_rank_p(xa: np.ndarray, xb: np.ndarray) -> float | None:
    """Two-sided p of the Wilcoxon signed-rank test of paired values (zero differences
    left out); 1.0 when every pair is equal, None when fewer than two pairs differ."""
    diff = np.asarray(xa, dtype=float) - np.asarray(xb, dtype=float)
    if len(diff) == 0:
        return None
    if not np.any(diff):
        return 1.0
    if np.count_nonzero(diff) < 2:
        return None  # one differing pair says nothing either way
    from scipy.stats import wilcoxon  # deferred: scipy.stats is slow to import

    p = float(wilcoxon(xa, xb, zero_method="wilcox").pvalue)
    return None if math.isnan(p) else p


def rank_sum_test(xa: np.ndarray, xb: np.ndarray) -> tuple[float | None, float | None]:
    """Mann-Whitney U test of two independent samples: (two-sided p, rank-biserial r).

    r = 2 U / (n_a n_b) - 1, with U the Mann-Whitney statistic of `xa` (pairs
    where a's value is higher, ties counted half): +1 when every value of a is
    above every value of b, -1 when below, 0 for no tendency. p is 1.0 when
    all values are equal, None (and r None) when a sample is empty.
    """
    a = np.asarray(xa, dtype=float)
    b = np.asarray(xb, dtype=float)
    if len(a) == 0 or len(b) == 0:
        return None, None
    from scipy.stats import mannwhitneyu

    if float(np.ptp(np.concatenate([a, b]))) == 0.0:
        return 1.0, 0.0
    res = mannwhitneyu(a, b, alternative="two-sided")
    p = float(res.pvalue)
    r = 2.0 * float(res.statistic) / (len(a) * len(b)) - 1.0
    return (None if math.isnan(p) else p), r


def rank_biserial(diff: np.ndarray) -> float | None:
    """Matched-pairs rank-biserial correlation of the differences a - b.

    (R+ - R-) / (R+ + R-), with R+ and R- the summed ranks of |a - b| over the
    positive and the negative differences; zero differences are left out, as
    the Wilcoxon test (zero_method="wilcox") leaves them. -1: a asks fewer
    questions on every scene that differs; +1: b does; 0: no tendency.
    None when no pair differs.
    """
    from scipy.stats import rankdata

    d = np.asarray(diff, dtype=float)
    d = d[d != 0]
    if len(d) == 0:
        return None
    ranks = rankdata(np.abs(d))
    total = float(ranks.sum())
    return float((ranks[d > 0].sum() - ranks[d < 0].sum()) / total)


def holm(p_values: Sequence[float | None]) -> list[float | None]:
    """Holm's step-down adjustment of a family of p-values (None: not tested, left out).

    The k-th smallest of m p-values is multiplied by m - k + 1, capped at 1,
    and made monotone (never below the adjusted p-value before it). It
    controls the family-wise error rate under any dependence between the tests.
    """
    tested = sorted((p, i) for i, p in enumerate(p_values) if p is not None)
    m = len(tested)
    out: list[float | None] = [None] * len(p_values)
    running = 0.0
    for k, (p, i) in enumerate(tested):
        running = max(running, min(1.0, (m - k) * p))
        out[i] = running
    return out


def paired_tests(
    runs: Sequence[RunResult], strategies: Sequence[str], *, per_size: bool = True
) -> list[PairedTest]:
    """Every pair of strategies, pooled over sizes and, when asked, for each size.

    Holm's correction is applied within each family: the pooled tests of all
    pairs form one, the tests of all pairs at one size another.
    """
    sizes = sorted({r.objects for r in runs})
    present = [s for s in strategies if any(r.strategy == s for r in runs)]
    out: list[PairedTest] = []
    for a, b in combinations(present, 2):
        out.append(paired_test(runs, a, b))
        if per_size and len(sizes) > 1:
            out.extend(paired_test(runs, a, b, m) for m in sizes)
    families: dict[int | None, list[int]] = {}
    for k, t in enumerate(out):
        families.setdefault(t.objects, []).append(k)
    for members in families.values():
        adjusted = holm([out[k].p_value for k in members])
        for k, p in zip(members, adjusted, strict=True):
            out[k] = replace(out[k], p_holm=p)
    return out


# --------------------------------------------------------------------------- bootstrap

#: Resamples per bootstrap interval (scipy's default), and the level.
BOOTSTRAP_RESAMPLES = 9999
CONFIDENCE = 0.95


@dataclass(frozen=True, slots=True)
class Interval:
    """A statistic and its bootstrap confidence interval over `n` values."""

    value: float
    low: float
    high: float
    n: int


@dataclass(frozen=True, slots=True)
class GroupIntervals:
    """95% bootstrap intervals for one strategy on one size: questions, and questions / bound.

    `ratio` is over the complete runs with a positive bound (as the table's
    xLB); None when there are none.
    """

    strategy: str
    objects: int
    questions: Interval | None
    ratio: Interval | None


def bootstrap_mean(values: Sequence[float], seed: int) -> Interval | None:
    """The mean and its BCa 95% interval (scipy.stats.bootstrap); None for no values.

    Constant values (or a single one) have no spread: the interval is the value
    itself. Should BCa fail on a degenerate sample, the percentile interval
    stands in.
    """
    x = np.asarray(values, dtype=float)
    if len(x) == 0:
        return None
    mean = float(x.mean())
    if len(x) < 2 or float(np.ptp(x)) == 0.0:
        return Interval(mean, mean, mean, len(x))
    from scipy.stats import bootstrap

    # batch: a 10,000-scene sweep would otherwise resample 10^4 x 10^4 values at once.
    batch = max(1, min(BOOTSTRAP_RESAMPLES, 2_000_000 // len(x)))
    low = high = math.nan
    for method in ("BCa", "percentile"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # DegenerateDataWarning: handled just below
            res = bootstrap(
                (x,), np.mean, n_resamples=BOOTSTRAP_RESAMPLES, batch=batch,
                confidence_level=CONFIDENCE, method=method, vectorized=True,
                rng=np.random.default_rng(seed),
            )  # fmt: skip
        low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
        if not (math.isnan(low) or math.isnan(high)):
            break
    return Interval(mean, low, high, len(x))


def seed_of(*parts: object) -> int:
    """A seed from the group's name alone: the same runs give the same interval anywhere."""
    return crc32(repr(parts).encode("utf-8"))


def confidence_intervals(
    runs: Iterable[RunResult], strategies: Sequence[str]
) -> list[GroupIntervals]:
    """Bootstrap intervals per (strategy, size), in the table's order."""
    out: list[GroupIntervals] = []
    for (strategy, objects), group in by_group(runs, strategies).items():
        ordered = sorted(group, key=lambda r: (r.scene, r.scene_seed))
        questions = [float(r.questions) for r in ordered]
        ratios = [x for x in (r.ratio for r in ordered) if x is not None]
        out.append(
            GroupIntervals(
                strategy,
                objects,
                bootstrap_mean(questions, seed_of(strategy, objects, "questions")),
                bootstrap_mean(ratios, seed_of(strategy, objects, "ratio")),
            )
        )
    return out


def mean_curve(
    runs: Sequence[RunResult], length: int | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean knowledge curve over runs and its 25th-75th percentile band (Fig. 4)."""
    if not runs:
        raise ValueError("mean_curve needs at least one run")
    n = length if length is not None else max(len(r.curve) for r in runs)
    stack = np.stack([padded_curve(r.curve, n) for r in runs])
    return stack.mean(axis=0), np.percentile(stack, 25, axis=0), np.percentile(stack, 75, axis=0)
