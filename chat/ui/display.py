"""What the person sees: the chat's display observer, and the scene drawn in the terminal.

One `Display` serves both front ends of the chat. In a terminal it uses rich:
the scene in truecolor half-block characters, styled lines, a knowledge
progress bar after every change, tables for /known and /why. When stdin or
stdout is not a terminal it writes plain text, flushed line by line, as SPEC
section 3 asks of piped use: each robot utterance on one unwrapped line, no
escape codes, no drawing and no bars (a "Knowledge: 45%" line stands in).
Plain mode does not go through rich at all, so no style can leak into a pipe.

The display prints; the loop does not (chat.conversation). Command answers
that are robot speech go back through `conversation.say`, so a piped user and
a transcript see them like any other line.

Labels and file names can come from files, so every line is made
terminal-safe (chat.sanitize) on its way out. When stdout's reader goes away
(`| head -3`) the display stops writing and the session goes on: the replies
still coming in are still learned and saved.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING

import numpy as np

from curiobot.chat.conversation import QuietObserver, Reply, RobotLine
from curiobot.chat.sanitize import terminal_safe
from curiobot.chat.ui import text as ui_text

if TYPE_CHECKING:
    from rich.console import Console, ConsoleOptions, RenderResult

    from curiobot.chat.conversation import Conversation, Summary
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.scenes.model import PerceivedScene

#: The upper half block: its foreground paints the upper pixel, its background the lower.
HALF_BLOCK = "▀"
#: Terminal rows kept free below a drawing, so that the first question shows with it.
ROWS_FOR_TEXT = 8
#: Top candidates /why shows.
WHY_TOP = 5


# --------------------------------------------------------------------------- scene drawing


def fit_cells(width: int, height: int, max_cols: int, max_rows: int) -> tuple[int, int]:
    """The (columns, pixel rows) of a drawing of a width x height image.

    Each character cell shows one pixel across and two down, and a cell is
    about twice as tall as it is wide, so pixels come out square. The image
    fills the width unless that would need more than max_rows cell rows.
    """
    cols = max(1, max_cols)
    px_rows = max(2, round(cols * height / width))
    if math.ceil(px_rows / 2) > max_rows:
        px_rows = 2 * max(1, max_rows)
        cols = max(1, min(cols, round(px_rows * width / height)))
    px_rows += px_rows % 2  # whole cells
    return cols, px_rows


def half_block_rows(image_bgr: np.ndarray, cols: int, px_rows: int) -> np.ndarray:
    """The image scaled to cols x px_rows as RGB, ready to be paired into half blocks.

    INTER_AREA averages the pixels a cell covers, which anti-aliases shape
    edges at any scale.
    """
    import cv2

    small = cv2.resize(image_bgr, (cols, px_rows), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(small[:, :, ::-1])


class SceneDrawing:
    """A rich renderable: the scene as half-block characters, sized at render time."""

    def __init__(self, image_bgr: np.ndarray, *, max_rows: int | None = None) -> None:
        self.image = image_bgr
        self.max_rows = max_rows

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        from rich.color import Color
        from rich.segment import Segment
        from rich.style import Style

        h, w = self.image.shape[:2]
        rows = self.max_rows or max(8, console.height - ROWS_FOR_TEXT)
        cols, px_rows = fit_cells(w, h, options.max_width, rows)
        rgb = half_block_rows(self.image, cols, px_rows)
        styles: dict[bytes, Style] = {}  # most cells are white on white: build each style once
        for r in range(0, px_rows, 2):
            top, bottom = rgb[r], rgb[r + 1]
            for c in range(cols):
                key = top[c].tobytes() + bottom[c].tobytes()
                style = styles.get(key)
                if style is None:
                    style = Style(
                        color=Color.from_rgb(*(int(v) for v in top[c])),
                        bgcolor=Color.from_rgb(*(int(v) for v in bottom[c])),
                    )
                    styles[key] = style
                yield Segment(HALF_BLOCK, style)
            yield Segment.line()


# --------------------------------------------------------------------------- what to show


@dataclass(frozen=True, slots=True)
class SceneView:
    """The scene as the display shows it: pixels, what perception found, where PNGs go."""

    image: np.ndarray
    perceived: PerceivedScene
    source: str
    #: The scene PNG, written at start in a terminal (or when --png is given).
    png: Path | None
    #: Where /known writes its labeled picture.
    known_png: Path
    #: --point: outline the object asked about in the scene PNG.
    point: bool = False

    def centroid(self, object_id: int) -> tuple[float, float, float]:
        """x, y and a ring radius that clears the object, for --point."""
        for o in self.perceived.objects:
            if o.id == object_id:
                radius = math.sqrt(max(o.area, 1.0) / math.pi) * 1.6 + 4
                return o.x, o.y, radius
        raise KeyError(object_id)


@dataclass(frozen=True, slots=True)
class KnownLabel:
    """A row of /known: a label, what it names, how many objects of this scene carry it."""

    label: str
    kind: str
    count: int


def known_rows(kb: KnowledgeBase, perceived: PerceivedScene) -> list[KnownLabel]:
    """Every label the robot knows, with the objects of this scene it labels.

    Feature labels are counted per feature; object labels (composed or given)
    per object. A label learned in another scene that fits nothing here shows
    with a count of 0, so that the person sees it is remembered.
    """
    ids = [o.id for o in perceived.objects]
    rows: list[KnownLabel] = []
    seen: set[str] = set()
    for feature in feature_names(kb):
        counts: dict[str, int] = {}
        for i in ids:
            label = kb.feature_label(i, feature)
            if label is not None:
                counts[label] = counts.get(label, 0) + 1
        for label in sorted(counts):
            rows.append(KnownLabel(label, feature, counts[label]))
            seen.add(label)
    objects: dict[str, int] = {}
    for i in ids:
        label = kb.label_of(i)
        if label is not None:
            objects[label] = objects.get(label, 0) + 1
    for label in sorted(objects):
        rows.append(KnownLabel(label, "object", objects[label]))
        seen.add(label)
    remembered = kb.memory()
    kinds = {m.label: m.feature for m in remembered.models}
    kinds |= {o.label: "object" for o in remembered.objects}
    for label in sorted(set(kb.known_labels()) - seen - {"white", "black"}):
        rows.append(KnownLabel(label, kinds.get(label, "label"), 0))
    return rows


def feature_names(kb: KnowledgeBase) -> tuple[str, ...]:
    return tuple(f.name for f in kb.features)


def object_caption(kb: KnowledgeBase, object_id: int) -> str | None:
    """What the robot would write on an object: its label, or the features it knows."""
    label = kb.label_of(object_id)
    if label is not None:
        return label
    parts = [kb.feature_label(object_id, f) for f in feature_names(kb)]
    if not any(parts):
        return None
    return " ".join(p if p is not None else "?" for p in parts)


def fmt_score(value: float) -> str:
    """Scores in /why: enough digits to tell close candidates apart."""
    if value == 0:
        return "0"
    return f"{value:.4g}"


# --------------------------------------------------------------------------- the display


class Display(QuietObserver):
    """Shows a conversation to the person: rich in a terminal, plain lines in a pipe."""

    def __init__(
        self,
        view: SceneView,
        *,
        console: Console | None = None,
        plain: IO[str] | None = None,
        study: bool = False,
        echo_replies: bool = False,
    ) -> None:
        if (console is None) == (plain is None):
            raise ValueError("a Display needs exactly one of a rich console or a plain stream")
        self.view = view
        self.console = console
        self.plain = plain
        self.study = study
        #: Show replies the person did not type (the --oracle demo).
        self.echo_replies = echo_replies
        #: Set once stdout's reader has gone; nothing more is written.
        self.output_closed = False
        self._conversation: Conversation | None = None

    @property
    def rich(self) -> bool:
        return self.console is not None

    def bind(self, conversation: Conversation) -> None:
        """Attach the conversation (for --point, which needs the pending target)."""
        self._conversation = conversation

    # ---- output primitives

    def _plain(self, text: str) -> None:
        assert self.plain is not None
        if self.output_closed:
            return
        try:
            self.plain.write(terminal_safe(text) + "\n")
            self.plain.flush()
        except BrokenPipeError:
            self._close_output()

    def _print(self, *renderables: object, style: str | None = None) -> None:
        assert self.console is not None
        if self.output_closed:
            return
        try:
            self.console.print(*renderables, style=style, highlight=False)
        except BrokenPipeError:
            self._close_output()

    def _close_output(self) -> None:
        """The reader of our output has gone: write no more, and let nothing complain."""
        import contextlib
        import os

        self.output_closed = True
        stream = self.plain if self.plain is not None else getattr(self.console, "file", None)
        with contextlib.suppress(OSError, ValueError, AttributeError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, stream.fileno())  # type: ignore[union-attr]
            os.close(devnull)

    def notice(self, text: str) -> None:
        """A line from the interface itself (not robot speech), e.g. a refused reply."""
        if self.rich:
            from rich.text import Text

            self._print(Text(terminal_safe(text), style="yellow"))
        else:
            self._plain(text)

    # ---- start

    def start(self) -> None:
        """Before the first question: the scene, its PNG, how to get help."""
        if self.rich:
            from rich.rule import Rule
            from rich.text import Text

            title = ui_text.line(
                "scene_title",
                source=terminal_safe(self.view.source),
                objects=len(self.view.perceived.objects),
            )
            self._print(Rule(Text(title, style="bold")))
            self._print(SceneDrawing(self.view.image))
            if self.view.png is not None:
                key = "scene_image_point" if self.view.point else "scene_image"
                text = terminal_safe(ui_text.line(key, path=self.view.png))
                self._print(Text(text, style="dim"))
            self._print(Text(ui_text.line("welcome"), style="dim"))
        elif self.view.png is not None:
            key = "scene_image_point" if self.view.point else "scene_image"
            self._plain(ui_text.line(key, path=self.view.png))

    # ---- observer events

    def on_line(self, line: RobotLine) -> None:
        if line.kind == "question" and self.view.point:
            self._point_at_target()
        if not self.rich:
            self._plain(line.text)
            return
        from rich.text import Text

        style = _LINE_STYLES.get(line.kind, "")
        if line.kind in ("question", "reask"):
            self._print()
        text = Text("robot › ", style="bold cyan")
        text.append(terminal_safe(line.text), style=style)
        self._print(text)
        if line.kind == "known":
            self._progress()

    def on_reply(self, reply: Reply) -> None:
        if not self.echo_replies:
            return  # the person's own typing is on screen already
        if self.rich:
            from rich.text import Text

            text = Text("human › ", style="bold green")  # the simulated one (--oracle)
            text.append(terminal_safe(reply.text))
            self._print(text)
        else:
            self._plain(f"> {reply.text}")

    def on_knowledge(self, conversation: Conversation) -> None:
        self._progress(conversation.engine.kb.percent)

    def on_command(self, conversation: Conversation, name: str, argument: str) -> bool:
        handler = self._commands().get(name)
        if handler is None:
            return False
        handler(conversation)
        return True

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        if self.rich:
            self._print()

    # ---- commands

    def _commands(self) -> dict[str, Callable[[Conversation], None]]:
        return {
            "help": self._help,
            "scene": self._scene,
            "known": self._known,
            "why": self._why,
        }

    def _help(self, conversation: Conversation) -> None:
        commands = ui_text.commands(study=self.study)
        if not self.rich:
            self._plain(ui_text.line("help_header"))
            for c in commands:
                self._plain(f"{c.usage}  {c.text}")
            self._plain(ui_text.line("help_footer"))
            return
        from rich.table import Table
        from rich.text import Text

        table = Table(show_header=False, box=None, padding=(0, 2, 0, 1))
        for c in commands:
            table.add_row(Text(c.usage, style="bold"), c.text)
        self._print(Text(ui_text.line("help_header"), style="bold"))
        self._print(table)
        self._print(Text(ui_text.line("help_footer"), style="dim"))

    def _scene(self, conversation: Conversation) -> None:
        if self.rich:
            self._print(SceneDrawing(self.view.image))
            if self.view.png is not None:
                self.notice(ui_text.line("scene_image", path=self.view.png))
            return
        path = self.view.png
        if path is None:
            path = self._write_png(self.view.known_png.with_name("scene.png"), self.view.image)
        if path is None:
            self._plain(ui_text.line("scene_no_image"))
        else:
            self._plain(ui_text.line("scene_not_drawn", path=path))

    def _known(self, conversation: Conversation) -> None:
        kb = conversation.engine.kb
        rows = known_rows(kb, self.view.perceived)
        labeled = sum(1 for o in self.view.perceived.objects if kb.label_of(o.id) is not None)
        header = ui_text.line(
            "known_header",
            percent=f"{kb.percent:.0f}%",
            labeled=labeled,
            objects=len(self.view.perceived.objects),
        )
        if self.rich:
            from rich.table import Table
            from rich.text import Text

            table = Table(title=header, title_justify="left", title_style="bold")
            table.add_column("label", style="bold")
            table.add_column("names a")
            table.add_column("objects here", justify="right")
            for row in rows:
                # Text, not str: a label is not rich markup.
                table.add_row(Text(terminal_safe(row.label)), row.kind, str(row.count))
            self._print(table)
        else:
            self._plain(header)
            for row in rows:
                self._plain(
                    ui_text.line(
                        "known_row",
                        label=row.label,
                        kind=row.kind,
                        count=row.count,
                        plural="" if row.count == 1 else "s",
                    )
                )
        if not rows:
            self.notice(ui_text.line("known_none"))
        items = []
        for o in self.view.perceived.objects:
            caption = object_caption(kb, o.id)
            if caption is not None:
                items.append((o.x, o.y, caption))
        from curiobot.scenes.render import annotate

        path = self._write_png(self.view.known_png, annotate(self.view.image, items))
        if path is not None:
            self.notice(ui_text.line("known_image", path=path))

    def _why(self, conversation: Conversation) -> None:
        if self.study:
            conversation.say("info", ui_text.line("why_study"))
            return
        selection = conversation.last_selection
        if selection is None:
            conversation.say("info", ui_text.line("why_none"))
            return
        ranking = list(selection.ranking)[:WHY_TOP]
        header = ui_text.line("why_header", n=len(ranking))
        if self.rich:
            from rich.table import Table
            from rich.text import Text

            table = Table(
                title=header,
                title_justify="left",
                title_style="bold",
                caption=ui_text.line("why_legend"),
                caption_justify="left",
            )
            table.add_column("#", justify="right")
            table.add_column("question")
            for column in ("beta", "gamma", "alpha", "delta", "x"):
                table.add_column(column, justify="right")
            for rank, s in enumerate(ranking, 1):
                chosen = s.query == selection.query
                table.add_row(
                    str(rank),
                    Text(terminal_safe(s.query.text)),
                    fmt_score(s.beta),
                    fmt_score(s.gamma),
                    str(s.alpha),
                    fmt_score(s.delta),
                    str(s.x),
                    style="bold" if chosen else None,
                )
            self._print(table)
            return
        self._plain(header)
        for rank, s in enumerate(ranking, 1):
            self._plain(
                ui_text.line(
                    "why_row",
                    rank=rank,
                    question=s.query.text,
                    beta=fmt_score(s.beta),
                    gamma=fmt_score(s.gamma),
                    alpha=s.alpha,
                    delta=fmt_score(s.delta),
                    x=s.x,
                )
            )
        self._plain(ui_text.line("why_legend"))

    # ---- helpers

    def _progress(self, percent: float | None = None) -> None:
        if percent is None:
            if self._conversation is None:
                return
            percent = self._conversation.engine.kb.percent
        if not self.rich:
            self._plain(ui_text.line("knowledge", percent=f"{percent:.0f}%"))
            return
        from rich.progress_bar import ProgressBar
        from rich.table import Table
        from rich.text import Text

        grid = Table.grid(padding=(0, 1))
        grid.add_row(
            Text("Knowledge", style="dim"),
            ProgressBar(total=100.0, completed=percent, width=40, complete_style="green"),
            Text(f"{percent:.0f}%", style="bold"),
        )
        self._print(grid)

    def _write_png(self, path: Path, image: np.ndarray) -> Path | None:
        from curiobot.scenes.model import SceneError
        from curiobot.scenes.render import write_png

        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_png(image, path)
        except (OSError, SceneError) as exc:
            self.notice(ui_text.line("known_image_failed", path=path, reason=exc))
            return None
        return path

    def _point_at_target(self) -> None:
        conversation = self._conversation
        if conversation is None or conversation.last_selection is None or self.view.png is None:
            return
        from curiobot.scenes.render import mark

        x, y, r = self.view.centroid(conversation.last_selection.query.target)
        self._write_png(self.view.png, mark(self.view.image, x, y, r))


_LINE_STYLES: dict[str, str] = {
    "question": "bold",
    "reask": "italic",
    "learned": "green",
    "conflict": "yellow",
    "hint": "yellow",
    "help": "yellow",
    "info": "",
    "ack": "",
    "known": "",
    "summary": "bold",
}
