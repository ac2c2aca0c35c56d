"""Where the subcommands print their tables: rich in a terminal, plain text through a pipe.

The same rich Tables serve both. Piped (stdout not a terminal), every table
becomes plain lines that `grep`, `cut -f` and `column -t -s $'\\t'` take as
they are: its title, then its column names (unless the table hides them),
then one line per row, the cells separated by tabs, and no box drawing, no
escape codes and no wrapping. A table after other output is set off by an
empty line; other text is printed as it is, unstyled and unwrapped.
"""

from __future__ import annotations

import sys
from typing import IO, Any

from rich.console import Console
from rich.errors import MarkupError
from rich.table import Table
from rich.text import Text


def stdout_console() -> Console:
    """A rich console on stdout when it is a terminal, else a PlainConsole."""
    if sys.stdout.isatty():
        return Console(highlight=False)
    return PlainConsole(sys.stdout)


class PlainConsole(Console):
    """A console that writes tables as tab-separated lines and never a control code."""

    def __init__(self, file: IO[str]) -> None:
        # force_terminal=False and no color system whatever FORCE_COLOR or TERM say.
        super().__init__(
            file=file,
            force_terminal=False,
            color_system=None,
            no_color=True,
            highlight=False,
            emoji=False,
            width=10_000,
        )
        self._printed = False

    def print(self, *objects: Any, **kwargs: Any) -> None:  # type: ignore[override]
        for obj in objects:
            if isinstance(obj, Table):
                if self._printed:
                    self.file.write("\n")
                self.file.write(self.plain_table(obj))
            else:
                kwargs.update(soft_wrap=True, highlight=False)
                super().print(obj, **kwargs)
            self._printed = True

    def plain_table(self, table: Table) -> str:
        """The table as plain lines: title, column names, rows, caption."""
        lines = []
        if table.title:
            lines.append(self._plain(table.title))
        if table.show_header:
            lines.append("\t".join(self._plain(c.header) for c in table.columns))
        cells = [list(c.cells) for c in table.columns]
        for row in zip(*cells, strict=True):
            lines.append("\t".join(self._plain(cell) for cell in row))
        if table.caption:
            lines.append(self._plain(table.caption))
        return "".join(f"{line}\n" for line in lines)

    def _plain(self, value: object) -> str:
        """A cell's text as rich would show it (a str is rich markup), on one line."""
        if isinstance(value, Text):
            text = value.plain
        elif isinstance(value, str):
            try:
                text = self.render_str(value, highlight=False).plain
            except MarkupError:
                text = value
        else:
            text = str(value)
        return " ".join(text.replace("\t", " ").splitlines())
