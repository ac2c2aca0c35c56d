"""Renderers: how the views look, rich in a terminal, plain lines in a pipe.

A `Renderer` is everything the display (chat.ui.display) needs from a
screen: robot lines, notices, the knowledge bar, the opening, the scene
drawing and the /known, /why and /help views. `RichDisplay` draws with rich
(truecolor scene, styled lines, progress bar, tables); `PlainDisplay` writes
SPEC's piped form: each robot utterance on one unwrapped line, no escape
codes, no drawing and no bars (a "Knowledge: 45%" line stands in), flushed
line by line, and never through rich, so no style can leak into a pipe.

Labels and file names can come from files, so every line is made
terminal-safe (chat.sanitize) on its way out. When the reader of the output
goes away (`| head -3`) a renderer stops writing (`closed`) and says nothing
more, while the session goes on: replies still coming in are still learned.
"""

from __future__ import annotations

import contextlib
import os
from typing import IO, TYPE_CHECKING, Protocol

from curiobot.chat.sanitize import terminal_safe
from curiobot.chat.ui import text as ui_text

if TYPE_CHECKING:
    import numpy as np
    from rich.console import Console

    from curiobot.chat.messages import RobotLine
    from curiobot.chat.ui.views import HelpView, KnownView, ListingView, SceneView, WhyView


class Renderer(Protocol):
    """What a display writes to; see the module docstring."""

    #: Whether this renderer draws pictures itself (else the display points at PNGs).
    draws: bool
    #: Set once the output's reader has gone; nothing more is written.
    closed: bool

    def robot(self, line: RobotLine) -> None: ...
    def reply(self, text: str) -> None: ...
    def notice(self, text: str) -> None: ...
    def progress(
        self, percent: float, *, opening: bool = False, labeled: int = 0, objects: int = 0
    ) -> None: ...
    def opening(self, scene: SceneView, listing: ListingView) -> None: ...
    def drawing(
        self,
        image: np.ndarray,
        listing: ListingView | None = None,
        marker: tuple[float, float, float] | None = None,
        *,
        grid: bool = False,
    ) -> None: ...
    def question_again(self, text: str) -> None: ...
    def known(self, view: KnownView) -> None: ...
    def why(self, view: WhyView) -> None: ...
    def help(self, view: HelpView) -> None: ...
    def end(self) -> None: ...


def _silence(stream: object) -> None:
    """Point a stream's file descriptor at /dev/null: its reader has gone."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stream.fileno())  # type: ignore[attr-defined]
        os.close(devnull)


class PlainDisplay:
    """SPEC's piped output: one plain, terminal-safe line per thing said."""

    draws = False

    def __init__(self, stream: IO[str]) -> None:
        self.stream = stream
        self.closed = False

    def _write(self, text: str) -> None:
        if self.closed:
            return
        try:
            self.stream.write(terminal_safe(text) + "\n")
            self.stream.flush()
        except BrokenPipeError:
            self.closed = True
            _silence(self.stream)

    def robot(self, line: RobotLine) -> None:
        self._write(line.text)

    def reply(self, text: str) -> None:
        self._write(f"> {text}")

    def notice(self, text: str) -> None:
        self._write(text)

    def progress(
        self, percent: float, *, opening: bool = False, labeled: int = 0, objects: int = 0
    ) -> None:
        if not opening:  # the first line already says the knowledge %
            said = f"{percent:.0f}%"
            self._write(ui_text.line("knowledge", percent=said, labeled=labeled, objects=objects))

    def opening(self, scene: SceneView, listing: ListingView) -> None:
        # No drawing in a pipe, but always the picture's path: the reader can open it.
        if scene.picture_line is not None:
            self._write(scene.picture_line)

    def drawing(
        self,
        image: np.ndarray,
        listing: ListingView | None = None,
        marker: tuple[float, float, float] | None = None,
        *,
        grid: bool = False,
    ) -> None:
        raise NotImplementedError("a pipe draws no pictures")

    def question_again(self, text: str) -> None:
        # Not a line that begins "What is the": in a pipe, those are questions posed.
        self._write(ui_text.line("question_again", question=text))

    def known(self, view: KnownView) -> None:
        self._write(view.header)
        for row in view.rows:
            self._write(
                ui_text.line(
                    "known_row",
                    label=row.label,
                    kind=row.kind,
                    count=row.count,
                    plural="" if row.count == 1 else "s",
                )
            )

    def why(self, view: WhyView) -> None:
        self._write(view.header)
        for r in view.rows:
            self._write(
                ui_text.line(
                    "why_row", rank=r.rank, question=r.question, beta=r.beta, gamma=r.gamma,
                    alpha=r.alpha, delta=r.delta, x=r.x,
                )
            )  # fmt: skip
        self._write(view.legend)

    def help(self, view: HelpView) -> None:
        self._write(view.header)
        for usage, text in view.entries:
            self._write(f"{usage}  {text}")
        self._write(view.footer)

    def end(self) -> None:
        pass


#: How a listed object the robot points at begins (ui_text "listing_marker").
MARKER = ui_text.line("listing_marker")


def listing_lines(view: ListingView) -> list[str]:
    """The rows of a scene listing as lines; the marked object's begins with MARKER."""
    lines = []
    for row in view.rows:
        lines.append(
            ui_text.line(
                "listing_row",
                marker=MARKER if row.marked else " " * len(MARKER),
                number=row.number,
                region=row.region,
                color=row.color,
                shape=row.shape,
                label="" if row.label is None else ui_text.line("listing_label", label=row.label),
            ).rstrip()
        )
    return lines


#: How RichDisplay styles each kind of robot line.
LINE_STYLES: dict[str, str] = {
    "question": "bold",
    "check": "bold",  # a yes/no or which-one question before learning (chat.repair)
    "reask": "italic",
    "learned": "green",
    "conflict": "yellow",
    "hint": "yellow",
    "help": "yellow",
    "info": "",
    "ack": "",
    "known": "",
    "summary": "bold",
    "point": "bold magenta",
    "learned_list": "green",
}


class RichDisplay:
    """A terminal: the scene as a picture (a graphics protocol, else truecolor half
    blocks), styled lines, bars and tables. Without color (NO_COLOR, --no-color)
    the scene is a text listing instead: blocks without color show nothing."""

    draws = True

    def __init__(self, console: Console, *, color: bool = True, graphics: bool = False) -> None:
        self.console = console
        self.closed = False
        #: Whether the scene may be drawn in color (else it is listed as text).
        self.color = color
        #: Whether the terminal shows pictures (chat.ui.graphics found a protocol).
        self.graphics = graphics

    def _print(
        self, *renderables: object, style: str | None = None, soft_wrap: bool = False
    ) -> None:
        if self.closed:
            return
        try:
            self.console.print(*renderables, style=style, highlight=False, soft_wrap=soft_wrap)
        except BrokenPipeError:
            self.closed = True
            _silence(self.console.file)

    @staticmethod
    def _text(text: str, style: str = "") -> object:
        from rich.text import Text

        # Text, not str: a label is not rich markup.
        return Text(terminal_safe(text), style=style)

    def robot(self, line: RobotLine) -> None:
        from rich.text import Text

        if line.kind in ("question", "reask"):
            self._print()
        text = Text("robot › ", style="bold cyan")
        text.append(terminal_safe(line.text), style=LINE_STYLES.get(line.kind, ""))
        self._print(text)

    def reply(self, text: str) -> None:
        from rich.text import Text

        shown = Text("human › ", style="bold green")  # the simulated one (--oracle)
        shown.append(terminal_safe(text))
        self._print(shown)

    def notice(self, text: str) -> None:
        # Soft-wrapped: the terminal folds a long file name, which stays whole for copying.
        self._print(self._text(text, "yellow"), soft_wrap=True)

    def progress(
        self, percent: float, *, opening: bool = False, labeled: int = 0, objects: int = 0
    ) -> None:
        from rich.progress_bar import ProgressBar
        from rich.table import Table
        from rich.text import Text

        grid = Table.grid(padding=(0, 1))
        grid.add_row(
            Text("Knowledge", style="dim"),
            ProgressBar(total=100.0, completed=percent, width=40, complete_style="green"),
            Text(f"{percent:.0f}%", style="bold"),
            Text(ui_text.line("knowledge_objects", labeled=labeled, objects=objects), style="dim"),
        )
        self._print(grid)

    def opening(self, scene: SceneView, listing: ListingView) -> None:
        from rich.rule import Rule

        self._print(Rule(self._text(scene.title, "bold")))
        self.drawing(scene.image, listing, grid=scene.grid)
        if scene.picture_line is not None:
            self._print(self._text(scene.picture_line, "dim"), soft_wrap=True)
        if scene.temporary and scene.png is not None:
            folder = scene.png.parent
            self._print(self._text(ui_text.line("scene_temporary", folder=folder), "dim"))
        self._print(self._text(ui_text.line("scene_redraw"), "dim"))  # said once
        self._print(self._text(ui_text.line("welcome"), "dim"))

    def drawing(
        self,
        image: np.ndarray,
        listing: ListingView | None = None,
        marker: tuple[float, float, float] | None = None,
        *,
        grid: bool = False,
    ) -> None:
        """The scene (with `marker`, (x, y, radius), when the robot points, and the
        region grid with `grid`), each drawn at the resolution it is shown at."""
        if not self.color and listing is not None:
            self.listing(listing)
            return
        if self.graphics:
            from curiobot.chat.ui.graphics import ScenePicture
            from curiobot.scenes.render import grid as draw_grid
            from curiobot.scenes.render import mark

            image = draw_grid(image) if grid else image
            image = mark(image, *marker) if marker is not None else image
            self._print(ScenePicture(image))
            return
        from curiobot.chat.ui.drawing import SceneDrawing

        self._print(SceneDrawing(image, marker=marker, grid=grid))

    def listing(self, view: ListingView) -> None:
        self._print(self._text(view.header, "bold"))
        for line in listing_lines(view):
            self._print(self._text(line, "bold" if line.startswith(MARKER) else ""))

    def question_again(self, text: str) -> None:
        from curiobot.chat.messages import RobotLine

        self.robot(RobotLine("question", text))

    def known(self, view: KnownView) -> None:
        from rich.table import Table

        table = Table(title=view.header, title_justify="left", title_style="bold")
        table.add_column("label", style="bold")
        table.add_column("names a")
        table.add_column("objects here", justify="right")
        for row in view.rows:
            table.add_row(self._text(row.label), row.kind, str(row.count))
        self._print(table)

    def why(self, view: WhyView) -> None:
        from rich.table import Table

        table = Table(
            title=view.header,
            title_justify="left",
            title_style="bold",
            caption=view.legend,
            caption_justify="left",
        )
        table.add_column("#", justify="right")
        table.add_column("question")
        for column in ("beta", "gamma", "alpha", "delta", "x"):
            table.add_column(column, justify="right")
        for r in view.rows:
            table.add_row(
                str(r.rank), self._text(r.question), r.beta, r.gamma, r.alpha, r.delta, r.x,
                style="bold" if r.chosen else None,
            )  # fmt: skip
        self._print(table)

    def help(self, view: HelpView) -> None:
        from rich.table import Table

        table = Table(show_header=False, box=None, padding=(0, 2, 0, 1))
        for usage, text in view.entries:
            table.add_row(self._text(usage, "bold"), text)
        self._print(self._text(view.header, "bold"))
        self._print(table)
        self._print(self._text(view.footer, "dim"))

    def end(self) -> None:
        self._print()
