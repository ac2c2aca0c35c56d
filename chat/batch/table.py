"""The terminal tables of a batch: one row per strategy and size, then the paired tests.

Built as rich Tables so that a terminal gets colors and a pipe gets plain text
from the same code (the console decides).
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.table import Table

from curiobot.chat.batch.stats import GroupStats, PairedTest


def _fmt(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


#: The table's legend, printed under it (a caption would wrap inside narrow tables).
LEGEND = (
    "N: objects per scene; mean/std/med: questions to full knowledge (all runs); "
    "amb: ambiguous questions per run; done: % of runs that learned every label; "
    "LB: mean lower bound; xLB: mean questions/bound over complete runs; "
    "@LB: % of runs that ended exactly at the bound; "
    "AUC: mean knowledge % over the first 2 x LB questions; wrong: wrong final labels (total)"
)


def results_table(
    rows: Sequence[GroupStats], *, title: str = "Questions to full knowledge"
) -> Table:
    table = Table(title=title, title_justify="left")
    for name, justify in (
        ("strategy", "left"),
        ("N", "right"),
        ("runs", "right"),
        ("mean", "right"),
        ("std", "right"),
        ("med", "right"),
        ("amb", "right"),
        ("done", "right"),
        ("LB", "right"),
        ("xLB", "right"),
        ("@LB", "right"),
        ("AUC", "right"),
        ("wrong", "right"),
    ):
        table.add_column(name, justify=justify, no_wrap=True)  # type: ignore[arg-type]
    last_size: int | None = None
    for row in rows:
        if last_size is not None and row.objects != last_size:
            table.add_section()
        last_size = row.objects
        table.add_row(
            row.strategy,
            str(row.objects),
            str(row.runs),
            _fmt(row.mean),
            _fmt(row.std),
            _fmt(row.median),
            f"{row.ambiguous_mean:.1f}",
            f"{row.complete_pct:.0f}%",
            _fmt(row.bound_mean),
            _fmt(row.ratio_mean, 3),
            f"{row.at_bound_pct:.0f}%",
            _fmt(row.auc_mean),
            str(row.wrong_labels_total),
        )
    return table


def _p(t: PairedTest | None) -> str:
    if t is None or t.p_value is None:
        return "-"
    return f"{t.p_value:.2g}" if t.p_value >= 1e-4 else "<1e-4"


def paired_table(tests: Sequence[PairedTest]) -> Table:
    """One row per pair of strategies: pooled figures, then the p-value per size."""
    sizes = sorted({t.objects for t in tests if t.objects is not None})
    table = Table(
        title="Paired Wilcoxon signed-rank tests on questions (same scenes)", title_justify="left"
    )
    for name in ("a", "b", "pairs", "mean a-b", "a fewer", "b fewer", "p"):
        table.add_column(name, justify="left" if name in ("a", "b") else "right", no_wrap=True)
    for m in sizes:
        table.add_column(f"p {m}", justify="right", no_wrap=True)
    pooled = [t for t in tests if t.objects is None]
    for t in pooled:
        per_size = {
            u.objects: u for u in tests if u.objects is not None and (u.a, u.b) == (t.a, t.b)
        }
        table.add_row(
            t.a,
            t.b,
            str(t.pairs),
            f"{t.mean_diff:+.2f}",
            str(t.a_fewer),
            str(t.b_fewer),
            _p(t),
            *(_p(per_size.get(m)) for m in sizes),
        )
    return table


# --------------------------------------------------------------------------- markdown

_MD_HEAD = (
    "| strategy | N | runs | mean | std | med | amb | done | LB | xLB | @LB | AUC | wrong |",
    "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|",
)


def markdown_results(rows: Sequence[GroupStats]) -> str:
    """The results table as GitHub markdown (summary.md, docs/results.md)."""
    lines = list(_MD_HEAD)
    for r in rows:
        lines.append(
            f"| {r.strategy} | {r.objects} | {r.runs} | {_fmt(r.mean)} | {_fmt(r.std)} "
            f"| {_fmt(r.median)} | {r.ambiguous_mean:.1f} | {r.complete_pct:.0f}% "
            f"| {_fmt(r.bound_mean)} | {_fmt(r.ratio_mean, 3)} | {r.at_bound_pct:.0f}% "
            f"| {_fmt(r.auc_mean)} | {r.wrong_labels_total} |"
        )
    return "\n".join(lines) + "\n"


def markdown_paired(tests: Sequence[PairedTest]) -> str:
    """The paired tests (pooled over sizes, then p per size) as GitHub markdown."""
    sizes = sorted({t.objects for t in tests if t.objects is not None})
    head = "| a | b | pairs | mean a-b | a fewer | b fewer | p |" + "".join(
        f" p {m} |" for m in sizes
    )
    lines = [head, "|---|---|--:|--:|--:|--:|--:|" + "--:|" * len(sizes)]
    for t in (t for t in tests if t.objects is None):
        per_size = {
            u.objects: u for u in tests if u.objects is not None and (u.a, u.b) == (t.a, t.b)
        }
        cells = [_p(per_size.get(m)) for m in sizes]
        lines.append(
            f"| {t.a} | {t.b} | {t.pairs} | {t.mean_diff:+.2f} | {t.a_fewer} | {t.b_fewer} "
            f"| {_p(t)} |" + "".join(f" {c} |" for c in cells)
        )
    return "\n".join(lines) + "\n"
