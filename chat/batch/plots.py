"""The paper's figures, from batch runs (matplotlib, no display needed).

- `knowledge` (Fig. 4): knowledge % against questions posed, the mean over
  scenes with a 25th-75th percentile band, one panel per scene size, up to
  HORIZON x the mean lower bound;
- `ambiguous` (Fig. 5): mean ambiguous and unambiguous questions per
  strategy, one panel per size;
- `sizes` (Fig. 6): mean questions per scene size and strategy, with the
  quartiles and the mean lower bound.

Both bar charts switch to a log axis when one strategy's bars dwarf the
others' (infogain, which loops on ambiguous questions up to the 10 x m cap);
a bar of 0, which a log axis cannot draw, is then a flat mark at the axis's
foot with its "0" label, and the axis leaves room above the tallest label.
Every figure says in its caption what its line, bars, band or whiskers are.

Colors: the Okabe-Ito palette, which readers with any common form of colour
blindness tell apart, and one fixed color per strategy in every figure of
every batch; line styles and markers tell the curves apart without color too.

Each `*_figure` function returns a `matplotlib.figure.Figure` (for a notebook,
or your own styling); `write_plots` saves them as PNG, PDF and/or SVG. Figures
are built with `matplotlib.figure.Figure` rather than pyplot, so no global
state or GUI backend is involved and they can be drawn in any process. Saved
files carry no date or library version, so the same runs give the same bytes.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING
from zlib import crc32

import numpy as np

from curiobot.chat.batch.results import RunResult
from curiobot.chat.batch.stats import by_group, mean_curve

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.container import BarContainer
    from matplotlib.figure import Figure

#: The Okabe-Ito palette (Okabe and Ito, "Color Universal Design", 2002), black left out
#: (it draws the lower bound).
OKABE_ITO: dict[str, str] = {
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "bluish green": "#009E73",
    "orange": "#E69F00",
    "reddish purple": "#CC79A7",
    "sky blue": "#56B4E9",
    "yellow": "#F0E442",
}

#: One color per known strategy, the same in every figure.
STRATEGY_COLORS: dict[str, str] = {
    "proposed": OKABE_ITO["blue"],
    "infogain": OKABE_ITO["vermillion"],
    "unambiguity": OKABE_ITO["bluish green"],
    "random": OKABE_ITO["orange"],
    "cover": OKABE_ITO["reddish purple"],
}
#: Colors for other strategies (a researcher's own), then a grey.
_SPARE_COLORS = (OKABE_ITO["sky blue"], OKABE_ITO["yellow"], "#999999")
#: Markers on the knowledge curves, so that they differ in more than color.
STRATEGY_MARKERS: dict[str, str] = {
    "proposed": "o",
    "infogain": "s",
    "unambiguity": "^",
    "random": "D",
    "cover": "v",
}
_SPARE_MARKERS = ("P", "X", "*")

#: The knowledge plot's x axis ends at this many times the mean lower bound.
HORIZON = 4.0
#: Bars spanning more than this ratio get a log axis (see `_log_if_wide`).
LOG_SPAN = 20.0
#: Strategies drawn dashed in the knowledge plot, so that a curve on top of
#: proposed's (ours follows it closely) leaves it visible.
OWN_STYLE = frozenset({"cover", "progress"})

#: The figures, their file formats, and the default raster resolution.
PLOT_NAMES: tuple[str, ...] = ("knowledge", "ambiguous", "sizes")
PLOT_FORMATS: tuple[str, ...] = ("png", "pdf", "svg")
DEFAULT_DPI = 100
#: File names written by `write_plots` with the default format, in order.
PLOT_FILES: tuple[str, ...] = tuple(f"{name}.png" for name in PLOT_NAMES)
#: Every file name `write_plots` can write (what a new batch clears from its folder).
ALL_PLOT_FILES: tuple[str, ...] = tuple(
    f"{name}.{fmt}" for name in PLOT_NAMES for fmt in PLOT_FORMATS
)

#: Written into every file instead of matplotlib's version and the date, so the
#: files do not change with the library's patch release or the clock.
_METADATA: dict[str, dict[str, str | None]] = {
    "png": {"Software": "curiobot"},
    "pdf": {"Creator": "curiobot", "Producer": "curiobot", "CreationDate": None},
    "svg": {"Creator": "curiobot", "Date": None},
}


def _spare(strategy: str, strategies: Sequence[str], palette: Sequence[str]) -> str:
    """A spare entry for a strategy without its own: its name's hash picks the slot.

    The slot depends on the name, never on the order of the list, so the
    strategy keeps its color across batches; two such strategies that would
    share a slot take the next free ones, in the order of their names.
    """
    taken: dict[int, str] = {}
    own = (s for s in dict.fromkeys([*strategies, strategy]) if s not in STRATEGY_COLORS)
    for name in sorted(own):
        slot = crc32(name.encode("utf-8")) % len(palette)
        for step in range(len(palette)):
            if (slot + step) % len(palette) not in taken:
                slot = (slot + step) % len(palette)
                break
        taken[slot] = name
        if name == strategy:
            return palette[slot]
    return palette[-1]


def plot_name(strategy: str) -> str:
    """A strategy name from a results file as a figure shows it: control characters
    visible (matplotlib warns about them raw, on stderr), and a "$" not mathtext."""
    from curiobot.chat.sanitize import terminal_safe

    return terminal_safe(strategy).replace("$", r"\$")


def color_of(strategy: str, strategies: Sequence[str] = ()) -> str:
    """The strategy's color: its own, or a spare one (see `_spare`)."""
    if strategy in STRATEGY_COLORS:
        return STRATEGY_COLORS[strategy]
    return _spare(strategy, strategies, _SPARE_COLORS)


def marker_of(strategy: str, strategies: Sequence[str] = ()) -> str:
    if strategy in STRATEGY_MARKERS:
        return STRATEGY_MARKERS[strategy]
    return _spare(strategy, strategies, _SPARE_MARKERS)


def _figure(width: float, height: float, dpi: float = DEFAULT_DPI) -> Figure:
    from matplotlib.figure import Figure  # deferred: matplotlib is slow to import

    return Figure(figsize=(width, height), dpi=dpi, layout="constrained")


def _caption(fig: Figure, text: str) -> None:
    """What the marks mean, under the figure."""
    fig.supxlabel(text, fontsize="small", color="#333333")


def _scenes(groups: dict[tuple[str, int], list[RunResult]], m: int) -> str:
    """ "12 objects (100 scenes)": a panel's or a bar group's title."""
    n = max((len(g) for (_, size), g in groups.items() if size == m), default=0)
    return f"{m} objects ({n} scene{'' if n == 1 else 's'})"


def _one_scene_each(groups: dict[tuple[str, int], list[RunResult]]) -> bool:
    """Every group holds one run: no spread to draw, which the caption then says."""
    return all(len(g) <= 1 for g in groups.values())


def knowledge_figure(
    runs: Sequence[RunResult], strategies: Sequence[str], *, dpi: float = DEFAULT_DPI
) -> Figure:
    """Fig. 4: mean knowledge curve with a 25th-75th percentile band, per size."""
    sizes = sorted({r.objects for r in runs})
    fig = _figure(4.2 * len(sizes), 3.9, dpi)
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
            ax.plot(
                x, mean, "--" if strategy in OWN_STYLE else "-", color=color,
                label=plot_name(strategy),
                linewidth=1.6, marker=marker_of(strategy, strategies), markersize=4,
                markevery=max(1, xmax // 8),
            )  # fmt: skip
            ax.fill_between(x, lo, hi, color=color, alpha=0.15, linewidth=0)
        ax.set_title(_scenes(groups, m))
        ax.set_xlabel("questions posed")
        ax.set_xlim(0, xmax - 1)
        ax.set_ylim(0, 101)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("knowledge %")
    axes[-1].legend(loc="lower right", fontsize="small")
    if _one_scene_each(groups):
        _caption(fig, "line: the scene's knowledge curve (one scene per panel: no band)")
    else:
        _caption(fig, "line: mean over the scenes; band: 25th to 75th percentile of the scenes")
    return fig


def _log_if_wide(ax: Axes, values: Sequence[float]) -> bool:
    """A log y axis when the bars span more than LOG_SPAN (infogain's 10 x m runs)."""
    positive = [v for v in values if v > 0]
    if positive and max(positive) > LOG_SPAN * min(positive):
        ax.set_yscale("log")
        return True
    return False


def _fit_y(axes: Sequence[Axes], tops: Sequence[float], log: bool) -> float:
    """Y limits with room above the tallest label; returns the axis's foot.

    A log axis starts half a step below the smallest positive value, so a
    bar of that height still shows, and a 0 bar can sit at the foot.
    """
    positive = [v for v in tops if v > 0]
    if not positive:
        for ax in axes:
            ax.set_ylim(0, 1)
        return 0.0
    if log:
        foot = min(positive) / 2.0
        for ax in axes:
            ax.set_ylim(foot, max(positive) * 3.0)
        return foot
    for ax in axes:
        ax.set_ylim(0, max(positive) * 1.15)
    return 0.0


def _label_bars(
    ax: Axes,
    bars: BarContainer,
    values: Sequence[float],
    foot: float,
    colors: Sequence[str],
    tops: Sequence[float] | None = None,
) -> None:
    """Each bar's value above it (or above its whisker, `tops`); a 0 bar as a flat mark."""
    for k, (bar, v) in enumerate(zip(bars, values, strict=True)):
        x, w = bar.get_x(), bar.get_width()
        if v > 0:
            y = bar.get_height() if tops is None else tops[k]
            text = f"{v:.1f}" if v < 100 else f"{v:.0f}"
        else:
            # A log axis cannot draw a 0 bar, and a linear one draws it with no height:
            # a thick flat mark at the axis's foot shows it is there, and is 0.
            ax.hlines(foot, x, x + w, colors=colors[k], linewidth=3.0, clip_on=False)
            y, text = foot, "0"
        ax.annotate(
            text, (x + w / 2, y), xytext=(0, 2), textcoords="offset points", ha="center",
            va="bottom", fontsize="x-small",
        )  # fmt: skip


def ambiguous_figure(
    runs: Sequence[RunResult], strategies: Sequence[str], *, dpi: float = DEFAULT_DPI
) -> Figure:
    """Fig. 5: mean unambiguous and ambiguous questions per strategy, one panel per size."""
    sizes = sorted({r.objects for r in runs})
    present = [s for s in strategies if any(r.strategy == s for r in runs)]
    groups = by_group(runs, strategies)
    fig = _figure(max(5.0, (1.0 + 0.9 * len(present)) * len(sizes)), 3.9, dpi)
    axes = fig.subplots(1, len(sizes), squeeze=False, sharey=True)[0]
    colors = [color_of(s, strategies) for s in present]
    drawn = []
    for ax, m in zip(axes, sizes, strict=True):
        ok = [
            float(np.mean([r.unambiguous for r in groups.get((s, m), [])] or [0])) for s in present
        ]
        amb = [
            float(np.mean([r.ambiguous for r in groups.get((s, m), [])] or [0])) for s in present
        ]
        x = np.arange(len(present))
        b1 = ax.bar(x - 0.2, ok, 0.38, color=colors, edgecolor="black", linewidth=0.4)
        b2 = ax.bar(x + 0.2, amb, 0.38, color="white", edgecolor=colors, hatch="///")
        drawn.append((ax, b1, ok, b2, amb))
        ax.set_xticks(x, [plot_name(s) for s in present], rotation=30, ha="right")
        ax.set_title(_scenes(groups, m))
        ax.grid(axis="y", alpha=0.3)
    every = [v for *_, ok, _, amb in drawn for v in (*ok, *amb)]
    log = _log_if_wide(axes[0], every)
    foot = _fit_y(axes, every, log)
    for ax, b1, ok, b2, amb in drawn:
        _label_bars(ax, b1, ok, foot, colors)
        _label_bars(ax, b2, amb, foot, colors)
    axes[0].set_ylabel("questions per run (mean)" + (", log scale" if log else ""))
    fig.suptitle("Unambiguous (solid) and ambiguous (hatched) questions")
    _caption(fig, "bars: mean per run over the scenes (no band); a 0 bar is a flat mark")
    return fig


def sizes_figure(
    runs: Sequence[RunResult], strategies: Sequence[str], *, dpi: float = DEFAULT_DPI
) -> Figure:
    """Fig. 6: mean questions per scene size and strategy, with the quartiles and the bound."""
    sizes = sorted({r.objects for r in runs})
    present = [s for s in strategies if any(r.strategy == s for r in runs)]
    groups = by_group(runs, strategies)
    fig = _figure(max(5.5, 1.2 * len(sizes) * max(1, len(present)) / 2 + 3), 4.0, dpi)
    ax = fig.subplots()
    width = 0.8 / max(1, len(present))
    x = np.arange(len(sizes))
    single = _one_scene_each(groups)
    drawn = []
    for k, s in enumerate(present):
        qs = [[r.questions for r in groups.get((s, m), [])] for m in sizes]
        means = [float(np.mean(q)) if q else 0.0 for q in qs]
        lo = [max(0.0, m_ - float(np.percentile(q, 25))) if q else 0.0
              for m_, q in zip(means, qs, strict=True)]  # fmt: skip
        hi = [max(0.0, float(np.percentile(q, 75)) - m_) if q else 0.0
              for m_, q in zip(means, qs, strict=True)]  # fmt: skip
        color = color_of(s, strategies)
        spread = None if single else [lo, hi]
        bars = ax.bar(
            x - 0.4 + width * (k + 0.5), means, width * 0.92, yerr=spread, capsize=2,
            color=color, label=plot_name(s),
        )  # fmt: skip
        tops = [m_ + h for m_, h in zip(means, hi, strict=True)]
        drawn.append((bars, means, tops, [color] * len(sizes)))
    bounds = [float(np.mean([r.lower_bound for r in runs if r.objects == m])) for m in sizes]
    ax.hlines(bounds, x - 0.42, x + 0.42, color="black", linewidth=1.2, label="lower bound")
    every = [v for _, means, tops, _ in drawn for v in (*means, *tops)] + bounds
    log = _log_if_wide(ax, [v for _, means, _, _ in drawn for v in means])
    foot = _fit_y([ax], every, log)
    for bars, means, tops, colors in drawn:
        _label_bars(ax, bars, means, foot, colors, tops)
    ax.set_xticks(x, [_scenes(groups, m) for m in sizes])
    ax.set_ylabel("questions to full knowledge" + (" (log scale)" if log else ""))
    ax.set_title("Mean questions per scene size")
    fig.legend(loc="outside right upper", fontsize="small")
    ax.grid(axis="y", alpha=0.3)
    if single:
        _caption(fig, "bars: questions on the one scene of each size (no whiskers); "
                      "black line: its lower bound")  # fmt: skip
    else:
        _caption(fig, "bars: mean over the scenes; whiskers: 25th to 75th percentile; "
                      "black line: mean lower bound")  # fmt: skip
    return fig


#: Figure name -> the function that draws it.
FIGURES = {"knowledge": knowledge_figure, "ambiguous": ambiguous_figure, "sizes": sizes_figure}


@contextlib.contextmanager
def _reproducible() -> Iterator[None]:
    """SVG element ids from a fixed salt rather than a random one: same runs, same bytes."""
    import matplotlib

    with matplotlib.rc_context({"svg.hashsalt": "curiobot", "pdf.compression": 6}):
        yield


def save_figure(fig: Figure, path: Path, *, dpi: float = DEFAULT_DPI) -> Path:
    """Save in the format of the file's suffix (png, pdf or svg), without date or version."""
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in PLOT_FORMATS:
        raise ValueError(f"cannot save a figure as {fmt!r}; formats: {', '.join(PLOT_FORMATS)}")
    with _reproducible():
        fig.savefig(path, format=fmt, dpi=dpi, metadata=_METADATA[fmt])
    return path


def plot_knowledge(
    runs: Sequence[RunResult], strategies: Sequence[str], path: Path | None = None,
    *, dpi: float = DEFAULT_DPI,
) -> Figure:  # fmt: skip
    """Fig. 4, saved to `path` when given; returns the Figure."""
    fig = knowledge_figure(runs, strategies, dpi=dpi)
    if path is not None:
        save_figure(fig, path, dpi=dpi)
    return fig


def plot_ambiguous(
    runs: Sequence[RunResult], strategies: Sequence[str], path: Path | None = None,
    *, dpi: float = DEFAULT_DPI,
) -> Figure:  # fmt: skip
    """Fig. 5, saved to `path` when given; returns the Figure."""
    fig = ambiguous_figure(runs, strategies, dpi=dpi)
    if path is not None:
        save_figure(fig, path, dpi=dpi)
    return fig


def plot_sizes(
    runs: Sequence[RunResult], strategies: Sequence[str], path: Path | None = None,
    *, dpi: float = DEFAULT_DPI,
) -> Figure:  # fmt: skip
    """Fig. 6, saved to `path` when given; returns the Figure."""
    fig = sizes_figure(runs, strategies, dpi=dpi)
    if path is not None:
        save_figure(fig, path, dpi=dpi)
    return fig


def parse_formats(text: str) -> tuple[str, ...]:
    """ "png,pdf" -> ("png", "pdf"); an unknown format is a ValueError naming it."""
    formats = tuple(dict.fromkeys(f.strip().lower().lstrip(".") for f in text.split(",")))
    formats = tuple(f for f in formats if f)
    if not formats:
        raise ValueError("give at least one format: png, pdf or svg")
    for f in formats:
        if f not in PLOT_FORMATS:
            raise ValueError(f"unknown figure format {f!r}; choose from {', '.join(PLOT_FORMATS)}")
    return formats


def write_plots(
    runs: Sequence[RunResult],
    strategies: Sequence[str],
    out: Path,
    *,
    formats: Sequence[str] = ("png",),
    dpi: float = DEFAULT_DPI,
) -> list[Path]:
    """Write the three figures into `out` in every format asked; returns their paths."""
    if not runs:
        return []
    paths = []
    for name, draw in FIGURES.items():
        fig = draw(runs, strategies, dpi=dpi)
        paths.extend(save_figure(fig, out / f"{name}.{fmt}", dpi=dpi) for fmt in formats)
    return paths
