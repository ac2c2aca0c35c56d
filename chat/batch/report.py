"""Everything a finished batch writes and prints, in one place.

`curiobot batch`, `curiobot report`, the benchmark and the docs all go through
these functions, so the files and the table always agree.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from rich.console import Console

from curiobot.chat.batch.results import (
    RunResult,
    write_results_csv,
    write_results_json,
    write_timings_json,
)
from curiobot.chat.batch.runner import BatchRun
from curiobot.chat.batch.stats import confidence_intervals, paired_tests, summarize
from curiobot.chat.batch.table import (
    CI_TITLE,
    PAIRED_LEGEND,
    intervals_table,
    legend,
    markdown_intervals,
    markdown_paired,
    markdown_results,
    paired_table,
    results_table,
)

#: Where the statistics start in summary.md, under the provenance lines: what
#: two summaries of the same runs have in common, whenever and however they ran.
STATISTICS_MARK = "<!-- statistics -->\n"


def write_outputs(
    out: Path,
    result: BatchRun,
    strategies: Sequence[str],
    settings: Mapping[str, Any],
    *,
    plots: bool = True,
    formats: Sequence[str] = ("png",),
    dpi: float = 100,
    provenance: Mapping[str, Any] | None = None,
) -> list[Path]:
    """results.json, results.csv, timings.json, summary.md, provenance.json and the plots."""
    paths = [out / "timings.json"]
    write_timings_json(paths[0], result.timings)
    return [
        *write_report_files(
            out, result.runs, strategies, settings, plots=plots, formats=formats, dpi=dpi,
            provenance=provenance,
        ),
        *paths,
    ]  # fmt: skip


def write_report_files(
    out: Path,
    runs: Sequence[RunResult],
    strategies: Sequence[str],
    settings: Mapping[str, Any],
    *,
    plots: bool = True,
    formats: Sequence[str] = ("png",),
    dpi: float = 100,
    provenance: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Every file that depends on the runs alone (and provenance.json when given)."""
    paths = [out / "results.json", out / "results.csv", out / "summary.md"]
    write_results_json(paths[0], runs, settings)
    write_results_csv(paths[1], runs)
    paths[2].write_text(summary_markdown(runs, strategies, provenance), encoding="utf-8")
    if provenance is not None:
        from curiobot.chat.batch.provenance import write_provenance

        paths.append(write_provenance(out / "provenance.json", provenance))
    if plots:
        from curiobot.chat.batch.plots import write_plots

        paths.extend(write_plots(runs, strategies, out, formats=formats, dpi=dpi))
    return paths


def summary_markdown(
    runs: Sequence[RunResult],
    strategies: Sequence[str],
    provenance: Mapping[str, Any] | None = None,
) -> str:
    """summary.md: provenance, the results table and its legend, the intervals, the tests."""
    head = ""
    if provenance is not None:
        from curiobot.chat.batch.provenance import markdown

        head = markdown(provenance) + "\n"
    rows = summarize(runs, strategies)
    text = markdown_results(rows) + "\n" + legend(rows) + "\n"
    text += "\n" + CI_TITLE + ":\n\n" + markdown_intervals(confidence_intervals(runs, strategies))
    if len({r.strategy for r in runs}) > 1:
        text += "\n" + markdown_paired(paired_tests(runs, strategies)) + "\n" + PAIRED_LEGEND + "\n"
    return head + STATISTICS_MARK + text


def statistics_part(summary: str) -> str:
    """The part of a summary.md that depends on the runs alone (no times, no versions)."""
    _, mark, rest = summary.partition(STATISTICS_MARK)
    return rest if mark else summary


def report_console() -> Console:
    """stdout; when it is not a terminal, wide enough that no column is cut."""
    console = Console()
    if not console.is_terminal:
        console = Console(width=200)
    return console


def print_report(console: Console, runs: Sequence[RunResult], strategies: Sequence[str]) -> None:
    """The results table, the intervals, then the paired tests when two or more strategies ran."""
    rows = summarize(runs, strategies)
    console.print(results_table(rows))
    console.print(legend(rows), style="dim", highlight=False)
    console.print(intervals_table(confidence_intervals(runs, strategies)))
    present = {r.strategy for r in runs}
    if len(present) > 1:
        console.print(paired_table(paired_tests(runs, strategies)))
        console.print(PAIRED_LEGEND, style="dim", highlight=False)
