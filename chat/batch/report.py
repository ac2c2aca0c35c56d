"""Everything a finished batch writes and prints, in one place.

The command, the benchmark and the docs script all go through these two
functions, so the files and the table always agree.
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
from curiobot.chat.batch.stats import paired_tests, summarize
from curiobot.chat.batch.table import (
    LEGEND,
    markdown_paired,
    markdown_results,
    paired_table,
    results_table,
)


def write_outputs(
    out: Path,
    result: BatchRun,
    strategies: Sequence[str],
    settings: Mapping[str, Any],
    *,
    plots: bool = True,
) -> list[Path]:
    """results.json, results.csv, timings.json, summary.md and (unless told not to) the plots."""
    paths = [out / "results.json", out / "results.csv", out / "timings.json", out / "summary.md"]
    write_results_json(paths[0], result.runs, settings)
    write_results_csv(paths[1], result.runs)
    write_timings_json(paths[2], result.timings)
    paths[3].write_text(summary_markdown(result.runs, strategies), encoding="utf-8")
    if plots:
        from curiobot.chat.batch.plots import write_plots

        paths.extend(write_plots(result.runs, strategies, out))
    return paths


def summary_markdown(runs: Sequence[RunResult], strategies: Sequence[str]) -> str:
    """summary.md: the results table, its legend and the paired tests, in markdown."""
    text = markdown_results(summarize(runs, strategies)) + "\n" + LEGEND + "\n"
    if len({r.strategy for r in runs}) > 1:
        text += "\n" + markdown_paired(paired_tests(runs, strategies))
    return text


def report_console() -> Console:
    """stdout; when it is not a terminal, wide enough that no column is cut."""
    console = Console()
    if not console.is_terminal:
        console = Console(width=200)
    return console


def print_report(console: Console, runs: Sequence[RunResult], strategies: Sequence[str]) -> None:
    """The results table, then the paired tests when two or more strategies ran."""
    console.print(results_table(summarize(runs, strategies)))
    console.print(LEGEND, style="dim", highlight=False)
    present = {r.strategy for r in runs}
    if len(present) > 1:
        console.print(paired_table(paired_tests(runs, strategies)))
