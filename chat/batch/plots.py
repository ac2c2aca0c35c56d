"""The paper's figures, from batch runs (matplotlib, Agg backend, no display needed).

- `knowledge.png` (Fig. 4): knowledge % against questions posed, the mean over
  scenes with a 25th-75th percentile band, one panel per scene size, up to
  HORIZON x the mean lower bound;
- `ambiguous.png` (Fig. 5): mean ambiguous and unambiguous questions per
  strategy, one panel per size;
- `sizes.png` (Fig. 6): mean questions per scene size and strategy, with the
  quartiles and the mean lower bound.

Both bar charts switch to a log axis when one strategy's bars dwarf the
others' (infogain, which loops on ambiguous questions up to the 10 x m cap).

Figures are built with `matplotlib.figure.Figure` rather than pyplot, so no
global state or GUI backend is involved and they can be drawn in any process.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from curiobot.chat.batch.results import RunResult
from curiobot.chat.batch.stats import by_group, mean_curve

#: One color per strategy, stable across figures; unknown names cycle the rest.
STRATEGY_COLORS: dict[str, str] = {
    "proposed": "#1f77b4",
    "infogain": "#d62728",
    "unambiguity": "#2ca02c",
    "random": "#7f7f7f",
    "cover": "#9467bd",
}
_SPARE_COLORS = ("#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22")

#: The knowledge plot's x axis ends at this many times the mean lower bound.
HORIZON = 4.0
#: Bars spanning more than this ratio get a log axis (see `_log_if_wide`).
LOG_SPAN = 20.0
#: Strategies drawn dashed in the knowledge plot, so that a curve on top of
#: proposed's (ours follows it closely) leaves it visible.
OWN_STYLE = frozenset({"cover", "progress"})

#: Written into every PNG instead of matplotlib's version string, so the files
#: do not change with the library's patch release.
_METADATA = {"Software": "curiobot"}


def color_of(strategy: str, strategies: Sequence[str]) -> str:
    if strategy in STRATEGY_COLORS:
        return STRATEGY_COLORS[strategy]
    extra = [s for s in strategies if s not in STRATEGY_COLORS]
    return _SPARE_COLORS[extra.index(strategy) % len(_SPARE_COLORS)] if strategy in extra else "k"


def _figure(width: float, height: float):  # -> matplotlib.figure.Figure
    from matplotlib.figure import Figure  # deferred: matplotlib is slow to import

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def plot_knowledge(runs: Sequence[RunResult], strategies: Sequence[str], path: Path) -> None:
    """Fig. 4: mean knowledge curve with a band, per size."""
    sizes = sorted({r.objects for r in runs})
    fig = _figure(4.2 * len(sizes), 3.6)
    axes = fig.subplots(1, len(sizes), squeeze=False)[0]
    groups = by_group(runs, strategies)
    for ax, m in zip(axes, sizes, strict=True):
        in_size = [g for (s, size), g in groups.items() if size == m]
        # Show up to HORIZON x the mean lower bound: the interesting part. A strategy
        # that loops on ambiguous questions (infogain) would otherwise stretch the
        # axis to the 10 x m cap and flatten every other curve against it.
        bounds = [r.lower_bound for g in in_size for r in g]
        xmax = max(2, int(np.ceil(HORIZON * float(np.mean(bounds))))) + 1 if bounds else 2
        for (strategy, size), group in groups.items():
            if size != m:
                continue
            mean, lo, hi = mean_curve(group, xmax)
            x = np.arange(len(mean))
            color = color_of(strategy, strategies)
            style = "--" if strategy in OWN_STYLE else "-"
            ax.plot(x, mean, style, color=color, label=strategy, linewidth=1.6)
            ax.fill_between(x, lo, hi, color=color, alpha=0.12, linewidth=0)
        n = len(next(iter(in_size))) if in_size else 0
        ax.set_title(f"{m} objects ({n} scene{'s' if n != 1 else ''})")
        ax.set_xlabel("questions posed")
        ax.set_xlim(0, xmax - 1)
        ax.set_ylim(0, 101)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("knowledge %")
    axes[-1].legend(loc="lower right", fontsize="small")
    fig.savefig(path, metadata=_METADATA)


def _log_if_wide(ax, values: Sequence[float]) -> bool:  # ax: matplotlib Axes
    """A log y axis when the bars span more than LOG_SPAN (infogain's 10 x m runs)."""
    positive = [v for v in values if v > 0]
    if positive and max(positive) > LOG_SPAN * min(positive):
        ax.set_yscale("log")
        return True
    return False


def _label_bars(ax, bars, values: Sequence[float], tops: Sequence[float] | None = None) -> None:
    """Each bar's value above it (or above its whisker, `tops`)."""
    for k, (bar, v) in enumerate(zip(bars, values, strict=True)):
        y = (bar.get_height() if tops is None else tops[k]) if v > 0 else 0
        ax.annotate(
            f"{v:.1f}" if v < 100 else f"{v:.0f}", (bar.get_x() + bar.get_width() / 2, y),
            xytext=(0, 2), textcoords="offset points", ha="center", va="bottom",
            fontsize="x-small",
        )  # fmt: skip


def plot_ambiguous(runs: Sequence[RunResult], strategies: Sequence[str], path: Path) -> None:
    """Fig. 5: mean unambiguous and ambiguous questions per strategy, one panel per size."""
    sizes = sorted({r.objects for r in runs})
    present = [s for s in strategies if any(r.strategy == s for r in runs)]
    groups = by_group(runs, strategies)
    fig = _figure(max(5.0, (1.0 + 0.9 * len(present)) * len(sizes)), 3.6)
    axes = fig.subplots(1, len(sizes), squeeze=False, sharey=True)[0]
    every: list[float] = []
    for ax, m in zip(axes, sizes, strict=True):
        ok = [
            float(np.mean([r.unambiguous for r in groups.get((s, m), [])] or [0])) for s in present
        ]
        amb = [
            float(np.mean([r.ambiguous for r in groups.get((s, m), [])] or [0])) for s in present
        ]
        every += ok + amb
        x = np.arange(len(present))
        colors = [color_of(s, strategies) for s in present]
        b1 = ax.bar(x - 0.2, ok, 0.38, color=colors, edgecolor="black", linewidth=0.4)
        b2 = ax.bar(x + 0.2, amb, 0.38, color="white", edgecolor=colors, hatch="///")
        _label_bars(ax, b1, ok)
        _label_bars(ax, b2, amb)
        ax.set_xticks(x, present, rotation=30, ha="right")
        ax.set_title(f"{m} objects")
        ax.grid(axis="y", alpha=0.3)
    log = _log_if_wide(axes[0], every)
    axes[0].set_ylabel("questions per run (mean)" + (", log scale" if log else ""))
    fig.suptitle("Unambiguous (solid) and ambiguous (hatched) questions")
    fig.savefig(path, metadata=_METADATA)


def plot_sizes(runs: Sequence[RunResult], strategies: Sequence[str], path: Path) -> None:
    """Fig. 6: mean questions per scene size and strategy, with the quartiles and the bound."""
    sizes = sorted({r.objects for r in runs})
    present = [s for s in strategies if any(r.strategy == s for r in runs)]
    groups = by_group(runs, strategies)
    fig = _figure(max(5.0, 1.2 * len(sizes) * max(1, len(present)) / 2 + 2), 3.8)
    ax = fig.subplots()
    width = 0.8 / max(1, len(present))
    x = np.arange(len(sizes))
    every: list[float] = []
    for k, s in enumerate(present):
        qs = [[r.questions for r in groups.get((s, m), [])] for m in sizes]
        means = [float(np.mean(q)) if q else 0.0 for q in qs]
        lo = [
            m_ - float(np.percentile(q, 25)) if q else 0.0 for m_, q in zip(means, qs, strict=True)
        ]
        hi = [
            float(np.percentile(q, 75)) - m_ if q else 0.0 for m_, q in zip(means, qs, strict=True)
        ]
        every += means
        bars = ax.bar(
            x - 0.4 + width * (k + 0.5), means, width * 0.92,
            yerr=[np.maximum(lo, 0), np.maximum(hi, 0)], capsize=2,
            color=color_of(s, strategies), label=s,
        )  # fmt: skip
        _label_bars(ax, bars, means, [m_ + max(h, 0.0) for m_, h in zip(means, hi, strict=True)])
    bounds = [float(np.mean([r.lower_bound for r in runs if r.objects == m])) for m in sizes]
    ax.hlines(bounds, x - 0.42, x + 0.42, color="black", linewidth=1.2, label="lower bound")
    log = _log_if_wide(ax, every)
    ax.set_xticks(x, [f"{m} objects" for m in sizes])
    ax.set_ylabel("questions to full knowledge" + (" (log scale)" if log else ""))
    ax.set_title("Mean questions per scene size (whiskers: 25th-75th percentile)")
    ax.legend(fontsize="small", ncols=3, loc="upper left")
    ax.grid(axis="y", alpha=0.3)
    fig.savefig(path, metadata=_METADATA)


#: File names written by `write_plots`, in order.
PLOT_FILES: tuple[str, ...] = ("knowledge.png", "ambiguous.png", "sizes.png")


def write_plots(runs: Sequence[RunResult], strategies: Sequence[str], out: Path) -> list[Path]:
    """Write the three figures into `out`; returns their paths."""
    if not runs:
        return []
    paths = [out / name for name in PLOT_FILES]
    plot_knowledge(runs, strategies, paths[0])
    plot_ambiguous(runs, strategies, paths[1])
    plot_sizes(runs, strategies, paths[2])
    return paths
