"""`curiobot kb show FILE`: what a knowledge file (`chat --kb FILE`) holds.

One row per learned label: the feature it names, how many models (learned
values) back it, and a readable form of the first one (a color as CIELAB, a
shape by its descriptor's length). A rich table in a terminal, plain
tab-separated lines when piped. A missing, unreadable or corrupt file is a
one-line error and exit code 2. Labels with control characters are refused
when the file is read, and everything shown is made terminal-safe as well.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from curiobot.chat.errors import UsageError

if TYPE_CHECKING:
    from rich.text import Text

    from curiobot.core.memory import Memory


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser("kb", help="look into a knowledge file", description=__doc__)
    sub = p.add_subparsers(dest="kb_command", metavar="ACTION", required=True)
    show = sub.add_parser("show", help="show what a knowledge file holds")
    show.add_argument("file", metavar="FILE", help="a knowledge file written by chat --kb")
    show.set_defaults(run=run)


@dataclass(frozen=True, slots=True)
class Row:
    """One learned label in a knowledge file."""

    label: str
    kind: str
    models: int
    value: str


def rows_of(memory: Memory) -> list[Row]:
    """The file's labels, features first in the order they were learned, then object labels."""
    rows: list[Row] = []
    grouped: dict[tuple[str, str], list[tuple[float, ...]]] = {}
    for m in memory.models:
        grouped.setdefault((m.feature, m.label), []).append(m.value)
    for (feature, label), values in grouped.items():
        rows.append(Row(label, feature, len(values), _describe(feature, values[0])))
    for o in memory.objects:
        parts = ", ".join(f"{name}: {_describe(name, v)}" for name, v in o.values)
        rows.append(Row(o.label, "object", 1, parts))
    return rows


def _describe(feature: str, value: tuple[float, ...]) -> str:
    if feature == "color" and len(value) == 3:
        return "Lab {:.0f} {:+.0f} {:+.0f}".format(*value)
    return f"descriptor of {len(value)} numbers"


def _swatches(memory: Memory, rows: list[Row]) -> list[Text]:
    """A block in each learned color (CIELAB to sRGB), so the table shows what it means."""
    import cv2
    import numpy as np
    from rich.text import Text

    first = {}
    for m in memory.models:
        first.setdefault((m.feature, m.label), m.value)
    out = []
    for r in rows:
        value = first.get((r.kind, r.label))
        if r.kind != "color" or value is None or len(value) != 3:
            out.append(Text(""))
            continue
        lab = np.array([[value]], dtype=np.float32)
        rgb = np.clip(cv2.cvtColor(lab, cv2.COLOR_Lab2RGB)[0, 0] * 255, 0, 255).round()
        color = "rgb({},{},{})".format(*(int(v) for v in rgb))
        out.append(Text.assemble(("██", color), " "))
    return out


def run(args: argparse.Namespace) -> int:
    from curiobot.chat.persistence import read_knowledge_file
    from curiobot.chat.sanitize import terminal_safe as safe

    path = Path(args.file)
    memory = read_knowledge_file(path)
    if memory is None:
        raise UsageError(f"knowledge file not found: {path}")
    rows = rows_of(memory)
    out = sys.stdout
    shown = safe(str(path))
    if not out.isatty():
        out.write(f"{shown}: {len(rows)} labels\n")
        for r in rows:
            out.write(f"{safe(r.label)}\t{safe(r.kind)}\t{r.models}\t{safe(r.value)}\n")
        return 0
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    # Text, not str: a str cell would be read as rich markup ("[blink]...").
    table = Table(title=Text(f"{shown}: {len(rows)} labels"), title_justify="left")
    table.add_column("label", style="bold")
    table.add_column("names a")
    table.add_column("models", justify="right")
    table.add_column("learned value")
    for r, swatch in zip(rows, _swatches(memory, rows), strict=True):
        value = Text.assemble(swatch, safe(r.value))
        table.add_row(Text(safe(r.label)), Text(safe(r.kind)), str(r.models), value)
    Console(highlight=False).print(table)
    if not rows:
        Console(highlight=False).print("It holds no labels yet.")
    return 0
