"""The study report's figure: each measure per condition, every session shown.

One panel per measure (chat.study.compare.MEASURES). In each, a condition's
sessions are dots (spread sideways so that equal values stay visible), its
mean a bar-free black mark with the BCa bootstrap 95% interval as whiskers,
the same as the report's table. Conditions take the Okabe-Ito colors
(chat.batch.plots) in the order they first appear; markers differ too, so
the figure reads in grey. The caption says what the marks are.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from curiobot.chat.batch.plots import DEFAULT_DPI, OKABE_ITO, plot_name
from curiobot.chat.study.compare import MEASURES, ConditionSummary, by_condition
from curiobot.chat.study.sessions import Study

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_MARKERS = ("o", "s", "^", "D", "v", "P", "X")


def condition_colors(conditions: Sequence[str]) -> dict[str, str]:
    palette = list(OKABE_ITO.values())
    return {c: palette[i % len(palette)] for i, c in enumerate(conditions)}


def conditions_figure(
    study: Study, summaries: Sequence[ConditionSummary], *, dpi: float = DEFAULT_DPI
) -> Figure:
    """The figure of `curiobot study report` (see the module docstring)."""
    from matplotlib.figure import Figure  # deferred: matplotlib is slow to import

    conditions = [s.condition for s in summaries]
    colors = condition_colors(conditions)
    groups = by_condition(study)
    fig = Figure(figsize=(2.4 * len(MEASURES) + 0.6, 3.6), dpi=dpi, layout="constrained")
    axes = fig.subplots(1, len(MEASURES))
    rng = np.random.default_rng(0)  # the sideways spread: fixed, so the same logs draw the same
    for ax, measure in zip(np.atleast_1d(axes), MEASURES, strict=True):
        for i, summary in enumerate(summaries):
            values = [v for v in map(measure.of, groups[summary.condition]) if v is not None]
            spread = rng.uniform(-0.12, 0.12, len(values))
            ax.scatter(
                i + spread, values, s=22, alpha=0.75, color=colors[summary.condition],
                marker=_MARKERS[i % len(_MARKERS)], edgecolors="none", zorder=2,
            )  # fmt: skip
            interval = summary.interval(measure.name)
            if interval is not None:
                ax.errorbar(
                    [i + 0.3], [interval.value],
                    yerr=[[interval.value - interval.low], [interval.high - interval.value]],
                    fmt="_", color="black", markersize=12, capsize=4, zorder=3,
                )  # fmt: skip
        ax.set_xticks(
            range(len(summaries)),
            [plot_name(c) for c in conditions],
            rotation=20 if len(summaries) > 3 else 0,
        )
        ax.set_xlim(-0.6, len(summaries) - 0.4)
        ax.set_title(measure.label, fontsize="medium")
        ax.grid(axis="y", alpha=0.3)
        ax.margins(y=0.15)
    n = len(study.sessions)
    fig.suptitle(f"{n} session{'' if n == 1 else 's'} by condition", fontsize="medium")
    fig.supxlabel(
        "dots: one session each; black mark and whiskers: the mean and its BCa bootstrap "
        "95% interval",
        fontsize="small",
        color="#333333",
    )
    return fig
