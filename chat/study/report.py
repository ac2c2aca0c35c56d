"""`curiobot study report`: the per-condition table and tests, as text, and its files.

The text (printed, and written as OUT/report.md) says which test was used
for each comparison and why (paired or unpaired), and how the p-values
were corrected; the figure (OUT/conditions.png, or the formats asked) shows
every session (chat.study.plots). Numbers only; the reading is the
researcher's.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from curiobot.chat.batch.stats import Interval
from curiobot.chat.batch.table import markdown_name
from curiobot.chat.study.compare import (
    MEASURES,
    PAIRED_TEST,
    UNPAIRED_TEST,
    Comparison,
    ConditionSummary,
    comparisons,
    summarize,
)
from curiobot.chat.study.sessions import Study

#: The report's files in --out: the text, and the figure in each format asked.
REPORT_FILE = "report.md"
FIGURE_NAME = "conditions"


def _num(x: float | None, digits: int = 1) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _p(p: float | None) -> str:
    if p is None:
        return "-"
    return "<0.001" if p < 0.001 else f"{p:.3f}"


def _interval(iv: Interval | None) -> str:
    if iv is None:
        return "-"
    if iv.low == iv.high:
        return f"{iv.value:.1f}"
    return f"{iv.value:.1f} [{iv.low:.1f}, {iv.high:.1f}]"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    out = ["| " + " | ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)) + " |"]
    out.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in rows:
        out.append("| " + " | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) + " |")
    return out


def report_text(
    study: Study, summaries: Sequence[ConditionSummary], tests: Sequence[Comparison]
) -> str:
    n = len(study.sessions)
    people = len(study.participants)
    lines = [
        f"# Study report: {markdown_name(str(study.folder))}",
        "",
        f"{n} session{'' if n == 1 else 's'}, {people} participant"
        f"{'' if people == 1 else 's'}, {len(summaries)} condition"
        f"{'' if len(summaries) == 1 else 's'}. "
        f"{sum(not s.ended for s in study.sessions)} session(s) cut short before their end row.",
        "",
        "## Conditions",
        "",
        "Mean over the condition's sessions, with its BCa bootstrap 95% interval.",
        "",
    ]
    header = ["condition", "sessions", "participants", *(m.label for m in MEASURES)]
    rows = [
        [markdown_name(s.condition), str(s.sessions), str(s.participants),
         *(_interval(s.interval(m.name)) for m in MEASURES)]
        for s in summaries
    ]  # fmt: skip
    lines += _table(header, rows)
    lines += ["", "## Comparisons", ""]
    if not tests:
        lines.append("One condition only: nothing to compare.")
        return "\n".join(lines) + "\n"
    designs = {t.paired for t in tests}
    lines.append(
        f"Two-sided tests. Paired (every participant has one session in each condition): "
        f"{PAIRED_TEST} test on the participants' differences, matched-pairs rank-biserial r. "
        f"Unpaired (otherwise): {UNPAIRED_TEST} test (scipy.stats.mannwhitneyu), rank-biserial "
        f"r = 2U/(n_a n_b) - 1. r > 0: the first condition's values are higher. "
        f"p (Holm): Holm's correction over all {len(tests)} tests of this report."
    )
    if designs == {True}:
        lines.append("Here every comparison is paired (within-subjects).")
    elif designs == {False}:
        lines.append("Here every comparison is unpaired (between-subjects).")
    lines.append("")
    header = ["measure", "a vs b", "test", "n", "mean a", "mean b", "r", "p", "p (Holm)"]
    label = {m.name: m.label for m in MEASURES}
    rows = [
        [
            label[t.measure],
            f"{markdown_name(t.a)} vs {markdown_name(t.b)}",
            f"{t.test} ({'paired' if t.paired else 'unpaired'})",
            f"{t.n_a}" if t.paired else f"{t.n_a}/{t.n_b}",
            _num(t.mean_a, 2),
            _num(t.mean_b, 2),
            "-" if t.effect is None else f"{t.effect:+.2f}",
            _p(t.p_value),
            _p(t.p_holm) + (" *" if t.significant else ""),
        ]
        for t in tests
    ]
    lines += _table(header, rows)
    lines += ["", "n: participants (paired) or sessions a/b (unpaired); * p (Holm) < 0.05."]
    return "\n".join(lines) + "\n"


def build_report(study: Study) -> tuple[list[ConditionSummary], list[Comparison], str]:
    summaries = summarize(study)
    tests = comparisons(study)
    return summaries, tests, report_text(study, summaries, tests)


def write_report(
    study: Study,
    out: Path,
    summaries: Sequence[ConditionSummary],
    text: str,
    *,
    formats: Sequence[str] = ("png",),
    dpi: float = 100.0,
    plots: bool = True,
) -> list[Path]:
    """OUT/report.md and the figure in each format; the paths written."""
    from curiobot.chat.batch.plots import save_figure
    from curiobot.chat.safeio import atomic_write_bytes
    from curiobot.chat.study.plots import conditions_figure

    written = [atomic_write_bytes(out / REPORT_FILE, text.encode("utf-8"))]
    if plots:
        fig = conditions_figure(study, summaries, dpi=dpi)
        written += [save_figure(fig, out / f"{FIGURE_NAME}.{f}", dpi=dpi) for f in formats]
    return written
