"""The terminal tables of a batch: one row per strategy and size, then the paired tests.

Built as rich Tables so that a terminal gets colors and a pipe gets plain text
from the same code (the console decides).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from rich.markup import escape
from rich.table import Table

from curiobot.chat.batch.stats import (
    BOOTSTRAP_RESAMPLES,
    GroupIntervals,
    GroupStats,
    Interval,
    PairedTest,
)
from curiobot.chat.sanitize import terminal_safe


def cell_name(name: str) -> str:
    """A strategy name from a results file as a rich cell: escapes visible, markup inert."""
    return escape(terminal_safe(name))


def markdown_name(name: str) -> str:
    """A strategy name as a markdown cell: escapes visible, a "|" not a column break."""
    return terminal_safe(name).replace("|", "\\|")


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
#: Added to the legend for the columns of the human reading and of --point.
DLB_LEGEND = (
    "DLB: mean describable bound (the lower bound over the objects some clear question can name)"
)
POINTED_LEGEND = "pointed: questions per run about an object the robot marked in the picture"


def legend(rows: Sequence[GroupStats]) -> str:
    """The legend of a results table: LEGEND, and the columns only some batches have."""
    text = LEGEND
    if _has_dlb(rows):
        text += "; " + DLB_LEGEND
    if _has_pointed(rows):
        text += "; " + POINTED_LEGEND
    return text


def _has_dlb(rows: Sequence[GroupStats]) -> bool:
    # With the pointed column only, so that a batch that does not point prints the
    # table it always did (its results.json holds the bound all the same).
    return _has_pointed(rows) and any(r.describable_mean is not None for r in rows)


def _has_pointed(rows: Sequence[GroupStats]) -> bool:
    return any(r.pointed_mean is not None for r in rows)


def _columns(rows: Sequence[GroupStats]) -> list[str]:
    """The results table's columns: the paper's, with "pointed" after "amb" and "DLB"
    after "LB" where the runs record them."""
    names = ["strategy", "N", "runs", "mean", "std", "med", "amb"]
    names += ["pointed"] if _has_pointed(rows) else []
    names += ["done", "LB"]
    names += ["DLB"] if _has_dlb(rows) else []
    return [*names, "xLB", "@LB", "AUC", "wrong"]


def _cells(r: GroupStats, name: Callable[[str], str], columns: Sequence[str]) -> list[str]:
    cells = {
        "strategy": name(r.strategy),
        "N": str(r.objects),
        "runs": str(r.runs),
        "mean": _fmt(r.mean),
        "std": _fmt(r.std),
        "med": _fmt(r.median),
        "amb": f"{r.ambiguous_mean:.1f}",
        "pointed": _fmt(r.pointed_mean, 2),
        "done": f"{r.complete_pct:.0f}%",
        "LB": _fmt(r.bound_mean),
        "DLB": _fmt(r.describable_mean),
        "xLB": _fmt(r.ratio_mean, 3),
        "@LB": f"{r.at_bound_pct:.0f}%",
        "AUC": _fmt(r.auc_mean),
        "wrong": str(r.wrong_labels_total),
    }
    return [cells[c] for c in columns]


def results_table(
    rows: Sequence[GroupStats], *, title: str = "Questions to full knowledge"
) -> Table:
    table = Table(title=title, title_justify="left")
    columns = _columns(rows)
    for name in columns:
        justify = "left" if name == "strategy" else "right"
        table.add_column(name, justify=justify, no_wrap=True)  # type: ignore[arg-type]
    last_size: int | None = None
    for row in rows:
        if last_size is not None and row.objects != last_size:
            table.add_section()
        last_size = row.objects
        table.add_row(*_cells(row, cell_name, columns))
    return table


#: Printed under the paired tests, and under them in summary.md.
PAIRED_LEGEND = (
    "Wilcoxon signed-rank tests on the questions of a and b over the same scenes; "
    "mean a-b < 0: a asks fewer. r: matched-pairs rank-biserial correlation of a - b "
    "(-1: a fewer on every scene that differs, +1: b fewer). p: two-sided, Holm-adjusted "
    "over all pairs in the same column (pooled, or one size). Per size: p (r)."
)


def _p(t: PairedTest | None) -> str:
    """The Holm-adjusted p-value of a test, as the tables show it."""
    if t is None or t.p_holm is None:
        return "-"
    return f"{t.p_holm:.2g}" if t.p_holm >= 1e-4 else "<1e-4"


def _r(t: PairedTest | None) -> str:
    return "-" if t is None or t.effect is None else f"{t.effect:+.2f}"


def _p_r(t: PairedTest | None) -> str:
    return "-" if t is None else f"{_p(t)} ({_r(t)})"


def _paired_rows(
    tests: Sequence[PairedTest], name: Callable[[str], str]
) -> tuple[list[int], list[list[str]]]:
    """(sizes, cells): one row per pair of strategies, pooled figures then p (r) per size."""
    sizes = sorted({t.objects for t in tests if t.objects is not None})
    rows = []
    for t in (t for t in tests if t.objects is None):
        per_size = {
            u.objects: u for u in tests if u.objects is not None and (u.a, u.b) == (t.a, t.b)
        }
        rows.append(
            [
                name(t.a),
                name(t.b),
                str(t.pairs),
                f"{t.mean_diff:+.2f}",
                str(t.a_fewer),
                str(t.b_fewer),
                _r(t),
                _p(t),
                *(_p_r(per_size.get(m)) for m in sizes),
            ]
        )
    return sizes, rows


_PAIRED_HEAD = ("a", "b", "pairs", "mean a-b", "a fewer", "b fewer", "r", "p")


def paired_table(tests: Sequence[PairedTest]) -> Table:
    """One row per pair of strategies: pooled figures, then p (r) per size."""
    sizes, rows = _paired_rows(tests, cell_name)
    table = Table(
        title="Paired Wilcoxon signed-rank tests on questions (same scenes)", title_justify="left"
    )
    for name in _PAIRED_HEAD:
        table.add_column(name, justify="left" if name in ("a", "b") else "right", no_wrap=True)
    for m in sizes:
        table.add_column(f"p {m} (r)", justify="right", no_wrap=True)
    for row in rows:
        table.add_row(*row)
    return table


#: The title of the confidence-interval table (terminal and summary.md).
CI_TITLE = (
    f"Bootstrap 95% confidence intervals (BCa, {BOOTSTRAP_RESAMPLES:,} resamples over the "
    "runs): mean questions, and mean questions / bound over the complete runs"
)


def _ci(iv: Interval | None, digits: int) -> tuple[str, str]:
    if iv is None:
        return "-", "-"
    return f"{iv.value:.{digits}f}", f"[{iv.low:.{digits}f}, {iv.high:.{digits}f}]"


def _ci_rows(rows: Sequence[GroupIntervals], name: Callable[[str], str]) -> list[list[str]]:
    out = []
    for g in rows:
        mean, mean_ci = _ci(g.questions, 2)
        ratio, ratio_ci = _ci(g.ratio, 3)
        n = "0" if g.questions is None else str(g.questions.n)
        out.append([name(g.strategy), str(g.objects), n, mean, mean_ci, ratio, ratio_ci])
    return out


_CI_HEAD = ("strategy", "N", "runs", "mean", "95% CI", "xLB", "95% CI ")


def intervals_table(rows: Sequence[GroupIntervals]) -> Table:
    table = Table(title=CI_TITLE, title_justify="left")
    for name in _CI_HEAD:
        table.add_column(name.strip(), justify="left" if name == "strategy" else "right",
                         no_wrap=True)  # fmt: skip
    last: int | None = None
    for g, cells in zip(rows, _ci_rows(rows, cell_name), strict=True):
        if last is not None and g.objects != last:
            table.add_section()
        last = g.objects
        table.add_row(*cells)
    return table


# --------------------------------------------------------------------------- markdown


def markdown_results(rows: Sequence[GroupStats]) -> str:
    """The results table as GitHub markdown (summary.md, docs/results.md)."""
    columns = _columns(rows)
    align = ["---", *(["--:"] * (len(columns) - 1))]
    return _markdown(columns, align, [_cells(r, markdown_name, columns) for r in rows])


def _markdown(head: Sequence[str], align: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def markdown_paired(tests: Sequence[PairedTest]) -> str:
    """The paired tests (pooled over sizes, then p (r) per size) as GitHub markdown."""
    sizes, rows = _paired_rows(tests, markdown_name)
    head = [*_PAIRED_HEAD, *(f"p {m} (r)" for m in sizes)]
    align = ["---", "---", *(["--:"] * (len(head) - 2))]
    return _markdown(head, align, rows)


def markdown_intervals(rows: Sequence[GroupIntervals]) -> str:
    """The bootstrap intervals as GitHub markdown."""
    head = [h.strip() for h in _CI_HEAD]
    return _markdown(head, ["---", *(["--:"] * (len(head) - 1))], _ci_rows(rows, markdown_name))
