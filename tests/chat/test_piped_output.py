"""Piped output is plain text: `scene show`, `kb show` and batch tables through a pipe.

The commands run as subprocesses with stdout a pipe, and with FORCE_COLOR set
as a hostile environment might: no escape code and no box drawing may reach
the pipe, and every row is one tab-separated line.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

from rich.table import Table
from rich.text import Text

from curiobot.chat.cli.output import PlainConsole
from curiobot.core.memory import Memory, Model, ObjectModel

ESC = "\x1b"
BOX = re.compile("[\u2500-\u259f]")  # box drawing and block elements


def _piped(argv: list[str], cwd: Path) -> str:
    env = {**os.environ, "FORCE_COLOR": "1", "TERM": "xterm-256color", "COLUMNS": "40"}
    done = subprocess.run(
        [sys.executable, "-m", "curiobot", *argv],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert ESC not in out and not BOX.search(out), out[:500]
    return out


def test_scene_show_piped_is_one_tab_separated_line_per_object(tmp_path: Path) -> None:
    lines = _piped(["scene", "show", "scene12"], tmp_path).splitlines()
    assert lines[0] == "truth scene, 640x480, 12 objects"
    assert lines[1].split("\t") == [
        "id", "label", "x", "y", "region", "relations (this object is ...)",
    ]  # fmt: skip
    rows = [line.split("\t") for line in lines[2:]]
    assert len(rows) == 12 and all(len(r) == 6 for r in rows)
    # The bundled scene's orange trapezoid sits in the bottom right corner,
    # right of the red parallelogram (its relations are on its own line, unwrapped).
    trapezoid = next(r for r in rows if r[1] == "orange trapezoid")
    assert trapezoid[:5] == ["0", "orange trapezoid", "574.0", "401.0", "bottom right"]
    assert "right of 1 (red parallelogram)" in trapezoid[5]


def _knowledge_file(path: Path) -> None:
    from curiobot.chat.persistence import knowledge_bytes

    memory = Memory(
        models=(
            Model("color", "crimson", (40.0, 60.0, 30.0)),
            Model("color", "crimson", (42.0, 58.0, 31.0)),
            Model("shape", "blob", tuple(float(i) for i in range(10))),
        ),
        objects=(
            ObjectModel(
                "mug",
                (("color", (40.0, 60.0, 30.0)), ("shape", tuple(float(i) for i in range(10)))),
            ),
        ),
    )
    path.write_bytes(knowledge_bytes(memory))


def test_kb_show_piped_and_as_json(tmp_path: Path) -> None:
    kb = tmp_path / "me.json"
    _knowledge_file(kb)
    lines = _piped(["kb", "show", "me.json"], tmp_path).splitlines()
    assert lines[0] == "me.json: 3 labels"
    assert [line.split("\t") for line in lines[1:]] == [
        ["crimson", "color", "2", "Lab 40 +60 +30"],
        ["blob", "shape", "1", "descriptor of 10 numbers"],
        ["mug", "object", "1", "color: Lab 40 +60 +30, shape: descriptor of 10 numbers"],
    ]
    doc = json.loads(_piped(["kb", "show", "me.json", "--json"], tmp_path))
    assert set(doc) == {"file", "labels"} and doc["file"] == "me.json"
    assert [set(row) for row in doc["labels"]] == [
        {"label", "kind", "models", "value", "values"}
    ] * 3
    crimson, blob, mug = doc["labels"]
    assert (crimson["label"], crimson["kind"], crimson["models"]) == ("crimson", "color", 2)
    assert crimson["values"] == [[40.0, 60.0, 30.0], [42.0, 58.0, 31.0]]
    assert blob["values"] == [[float(i) for i in range(10)]]
    assert mug["kind"] == "object" and mug["values"] == {
        "color": [40.0, 60.0, 30.0],
        "shape": [float(i) for i in range(10)],
    }
    assert mug["value"] == lines[3].split("\t")[3]  # the table's readable form


def test_batch_tables_piped(tmp_path: Path) -> None:
    out = _piped(
        ["batch", "--scenes", "2", "--objects", "5", "--strategies", "proposed,random",
         "--out", "r", "--no-plots"],
        tmp_path,
    )  # fmt: skip
    _check_batch_tables(out, tmp_path / "r")
    # `report` re-renders the folder: the same plain tables through a pipe.
    again = _piped(["report", "r", "--out", "r2", "--no-plots"], tmp_path)
    _check_batch_tables(again, tmp_path / "r2")


def _check_batch_tables(out: str, folder: Path) -> None:
    blocks = {b.splitlines()[0].split(" (")[0]: b.splitlines() for b in out.split("\n\n") if b}
    results = blocks["Questions to full knowledge"]
    paired = blocks["Paired Wilcoxon signed-rank tests on questions"]
    intervals = blocks["Bootstrap 95% confidence intervals"]
    assert results[0] == "Questions to full knowledge"
    header = results[1].split("\t")
    assert header[:4] == ["strategy", "N", "runs", "mean"] and "wrong" in header
    rows = {r.split("\t")[0]: dict(zip(header, r.split("\t"), strict=True)) for r in results[2:4]}
    runs = json.loads((folder / "results.json").read_text())["runs"]
    for name in ("proposed", "random"):
        mine = [r["questions"] for r in runs if r["strategy"] == name]
        assert rows[name]["N"] == "5" and rows[name]["runs"] == "2"
        assert rows[name]["mean"] == f"{sum(mine) / len(mine):.1f}"
    assert results[4].startswith("N: objects per scene")  # the legend, one unwrapped line
    assert paired[2].split("\t")[:3] == ["proposed", "random", "2"]
    assert intervals[1].split("\t")[:4] == ["strategy", "N", "runs", "mean"]
    assert [r.split("\t")[0] for r in intervals[2:4]] == ["proposed", "random"]


def test_plain_console_writes_any_table_plainly(tmp_path: Path) -> None:
    path = tmp_path / "out.txt"
    with path.open("w") as f:
        console = PlainConsole(f)
        console.print("[bold]before[/bold]", style="red")
        table = Table(title="[b]T[/b]", caption="a caption")
        table.add_column(Text("a"))
        table.add_column("b")
        table.add_row("[red]x[/red]", Text("two\nlines\twith a tab"))
        table.add_section()
        table.add_row("[unclosed", "z" * 300)
        console.print(table)
        table.show_header = False
        console.print(table)
    body = "x\ttwo lines with a tab\n[unclosed\t" + "z" * 300 + "\na caption\n"
    assert path.read_text() == f"before\n\nT\na\tb\n{body}\nT\n{body}"
