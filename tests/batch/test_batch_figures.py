"""Figures for a paper: formats, resolution, a colour-blind-safe palette, nothing hidden or cut."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from test_batch_stats import run

from curiobot.chat.batch.plots import (
    OKABE_ITO,
    PLOT_NAMES,
    ambiguous_figure,
    color_of,
    knowledge_figure,
    plot_knowledge,
    save_figure,
    sizes_figure,
    write_plots,
)

STRATEGIES = ["proposed", "infogain", "random"]


def _runs() -> list:
    """infogain asks ~200 ambiguous questions, proposed none: the log-scale case."""
    out = []
    for m in (12, 20):
        for seed in range(4):
            out.append(run("proposed", seed, questions=6 + seed % 2, objects=m, ambiguous=0))
            out.append(run("infogain", seed, questions=220, objects=m, ambiguous=200,
                           complete=False))  # fmt: skip
            out.append(run("random", seed, questions=12, objects=m, ambiguous=3))
    return out


def _png_size(path: Path) -> tuple[int, int]:
    width, height = struct.unpack(">II", path.read_bytes()[16:24])
    return width, height


def test_every_format_and_the_dpi(tmp_path: Path) -> None:
    runs = _runs()
    paths = write_plots(runs, STRATEGIES, tmp_path, formats=("png", "pdf", "svg"), dpi=50)
    assert sorted(p.name for p in paths) == sorted(
        f"{n}.{f}" for n in PLOT_NAMES for f in ("png", "pdf", "svg")
    )
    assert (tmp_path / "sizes.pdf").read_bytes()[:5] == b"%PDF-"
    assert b"<svg" in (tmp_path / "sizes.svg").read_bytes()[:400]
    low = _png_size(tmp_path / "knowledge.png")
    plot_knowledge(runs, STRATEGIES, tmp_path / "hi.png", dpi=200)
    high = _png_size(tmp_path / "hi.png")
    assert high == (pytest.approx(4 * low[0], abs=4), pytest.approx(4 * low[1], abs=4))


def test_the_same_runs_give_the_same_bytes(tmp_path: Path) -> None:
    for d in ("a", "b"):  # two figures drawn apart, as two batches would
        fig = ambiguous_figure(_runs(), STRATEGIES)
        for fmt in ("png", "pdf", "svg"):
            save_figure(fig, tmp_path / f"{d}.{fmt}")
    for fmt in ("png", "pdf", "svg"):
        assert (tmp_path / f"a.{fmt}").read_bytes() == (tmp_path / f"b.{fmt}").read_bytes(), fmt
    svg = (tmp_path / "a.svg").read_text()
    assert "<dc:date>" not in svg and "Matplotlib v" not in svg


def test_one_color_per_strategy_from_the_okabe_ito_palette_everywhere() -> None:
    palette = set(OKABE_ITO.values())
    paper = ["proposed", "infogain", "unambiguity", "random", "cover"]
    colors = [color_of(s, paper) for s in paper]
    assert set(colors) <= palette and len(set(colors)) == len(colors)
    # A strategy's color never depends on which others ran, or their order.
    assert color_of("random", ["random"]) == color_of("random", paper[::-1])
    mine = color_of("mine", ["proposed", "mine"])
    assert mine == color_of("mine", ["mine", "random", "cover"])
    assert color_of("mine", ["mine", "yours"]) != color_of("yours", ["mine", "yours"])


def _drawn(fig):  # -> the renderer, once the figure is laid out and drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _texts(fig) -> list[str]:  # every text of a figure, captions included
    return [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]


def test_log_scale_shows_zero_bars_and_keeps_labels_inside() -> None:
    fig = ambiguous_figure(_runs(), STRATEGIES)
    renderer = _drawn(fig)
    for ax in fig.axes:
        assert ax.get_yscale() == "log"
        foot = ax.get_ylim()[0]
        flat = [c.get_segments() for c in ax.collections if c.get_segments()]
        zero_marks = [s for s in flat if all(abs(seg[0][1] - foot) < 1e-9 for seg in s)]
        assert zero_marks, "no mark for the zero bars"  # proposed's 0 ambiguous questions
        labels = list(ax.texts)
        assert "0" in [t.get_text() for t in labels]
        box = ax.get_window_extent(renderer)
        for t in labels:
            extent = t.get_window_extent(renderer)
            assert extent.y1 <= box.y1 + 0.5, f"label {t.get_text()} cut at the top"


def test_sizes_labels_inside_and_zero_mean_drawn(tmp_path: Path) -> None:
    runs = _runs() + [run("none", s, questions=0, bound=0, objects=m, curve=(100.0,))
                      for m in (12, 20) for s in range(4)]  # fmt: skip
    fig = sizes_figure(runs, [*STRATEGIES, "none"])
    renderer = _drawn(fig)
    (ax,) = fig.axes
    box = ax.get_window_extent(renderer)
    texts = list(ax.texts)
    assert [t.get_text() for t in texts].count("0") == 2  # one per size
    assert all(t.get_window_extent(renderer).y1 <= box.y1 + 0.5 for t in texts)


@pytest.mark.parametrize("draw", [knowledge_figure, ambiguous_figure, sizes_figure])
def test_every_figure_says_what_its_marks_mean(draw) -> None:
    text = " ".join(_texts(draw(_runs(), STRATEGIES)))
    assert any(word in text for word in ("band:", "whiskers:", "no band"))


def test_plot_functions_return_figures_for_notebooks(tmp_path: Path) -> None:
    from matplotlib.figure import Figure

    fig = plot_knowledge(_runs(), STRATEGIES)
    assert isinstance(fig, Figure) and not list(tmp_path.iterdir())
    assert "band: 25th to 75th percentile" in " ".join(_texts(fig))
    plot_knowledge(_runs(), STRATEGIES, tmp_path / "k.pdf")
    assert (tmp_path / "k.pdf").read_bytes()[:5] == b"%PDF-"
