"""Per-condition comparisons of a study's sessions, with the batch's statistics.

For each condition and measure (MEASURES: questions, failures, knowledge at
the end, session time, median reply latency): the mean over its sessions
with a BCa bootstrap 95% interval (chat.batch.stats.bootstrap_mean, seeded
from the condition's and the measure's names, so the same logs always give
the same interval).

For each pair of conditions and each measure, a two-sided test:

- paired (within-subjects) when every participant of the two conditions has
  exactly one session in each: the Wilcoxon signed-rank test on the
  participants' differences, with the matched-pairs rank-biserial r;
- unpaired otherwise (between-subjects, or sessions without a participant):
  the Mann-Whitney U test (scipy.stats.mannwhitneyu), with the rank-biserial
  r = 2U / (n_a n_b) - 1.

r > 0 means the first condition's values are higher. The p-values of all the
report's tests (every pair, every measure) form one family, adjusted by
Holm's step-down method, which controls the family-wise error rate.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from curiobot.chat.batch.stats import (
    Interval,
    bootstrap_mean,
    holm,
    rank_biserial,
    rank_sum_test,
    seed_of,
    signed_rank_p,
)
from curiobot.chat.study.sessions import Session, Study, condition_of


@dataclass(frozen=True, slots=True)
class Measure:
    """One figure of a session that conditions are compared on."""

    name: str
    label: str
    of: Callable[[Session], float | None]


MEASURES: tuple[Measure, ...] = (
    Measure("questions", "questions", lambda s: float(len(s.questions))),
    Measure("failures", "failed questions", lambda s: float(s.failures)),
    Measure("knowledge", "knowledge at the end (%)", lambda s: s.knowledge),
    Measure("seconds", "session time (s)", lambda s: s.seconds),
    Measure("latency_median", "median reply latency (s)", lambda s: s.latency("median")),
)

PAIRED_TEST = "Wilcoxon signed-rank"
UNPAIRED_TEST = "Mann-Whitney U"


@dataclass(frozen=True, slots=True)
class ConditionSummary:
    """A condition's sessions and each measure's mean with its 95% interval."""

    condition: str
    sessions: int
    participants: int
    #: (measure name, mean and interval or None when no session has a value), MEASURES' order.
    measures: tuple[tuple[str, Interval | None], ...]

    def interval(self, measure: str) -> Interval | None:
        return dict(self.measures)[measure]


@dataclass(frozen=True, slots=True)
class Comparison:
    """A two-sided test of one measure between conditions a and b."""

    measure: str
    a: str
    b: str
    paired: bool
    n_a: int
    n_b: int
    mean_a: float | None
    mean_b: float | None
    effect: float | None
    p_value: float | None
    p_holm: float | None = None

    @property
    def test(self) -> str:
        return PAIRED_TEST if self.paired else UNPAIRED_TEST

    @property
    def significant(self) -> bool:
        """Significant at 0.05 after Holm's correction."""
        return self.p_holm is not None and self.p_holm < 0.05


def by_condition(study: Study) -> dict[str, list[Session]]:
    groups: dict[str, list[Session]] = {c: [] for c in study.conditions}
    for s in study.sessions:
        groups[condition_of(s)].append(s)
    return groups


def summarize(study: Study) -> list[ConditionSummary]:
    out: list[ConditionSummary] = []
    for condition, sessions in by_condition(study).items():
        measures = []
        for m in MEASURES:
            values = [v for v in (m.of(s) for s in sessions) if v is not None]
            measures.append((m.name, bootstrap_mean(values, seed_of(condition, m.name))))
        participants = len({s.participant for s in sessions if s.participant is not None})
        out.append(ConditionSummary(condition, len(sessions), participants, tuple(measures)))
    return out


def is_paired(a: Sequence[Session], b: Sequence[Session]) -> bool:
    """Whether each participant has exactly one session in each of the two conditions."""
    pa = [s.participant for s in a]
    pb = [s.participant for s in b]
    if not pa or None in pa or None in pb:
        return False
    return len(set(pa)) == len(pa) and len(set(pb)) == len(pb) and set(pa) == set(pb)


def compare(
    study: Study, measure: Measure, a: str, b: str, groups: dict[str, list[Session]]
) -> Comparison:
    sa, sb = groups[a], groups[b]
    paired = is_paired(sa, sb)
    if paired:
        order = sorted(s.participant for s in sa if s.participant is not None)
        va = {s.participant: measure.of(s) for s in sa}
        vb = {s.participant: measure.of(s) for s in sb}
        both = [p for p in order if va[p] is not None and vb[p] is not None]
        xa = np.array([va[p] for p in both], dtype=float)
        xb = np.array([vb[p] for p in both], dtype=float)
        p = signed_rank_p(xa, xb)
        effect = rank_biserial(xa - xb)
    else:
        xa = np.array([v for v in map(measure.of, sa) if v is not None], dtype=float)
        xb = np.array([v for v in map(measure.of, sb) if v is not None], dtype=float)
        p, effect = rank_sum_test(xa, xb)
    return Comparison(
        measure=measure.name,
        a=a,
        b=b,
        paired=paired,
        n_a=len(xa),
        n_b=len(xb),
        mean_a=float(xa.mean()) if len(xa) else None,
        mean_b=float(xb.mean()) if len(xb) else None,
        effect=effect,
        p_value=p,
    )


def comparisons(study: Study) -> list[Comparison]:
    """Every pair of conditions on every measure; Holm over all of them (one family)."""
    from dataclasses import replace

    groups = by_condition(study)
    out = [
        compare(study, m, a, b, groups)
        for a, b in combinations(study.conditions, 2)
        for m in MEASURES
    ]
    adjusted = holm([c.p_value for c in out])
    return [replace(c, p_holm=p) for c, p in zip(out, adjusted, strict=True)]
