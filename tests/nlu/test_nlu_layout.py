"""nlu/ stays a generic, cheap-to-import package (docs/architecture.md)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import curiobot.nlu

PACKAGE = Path(curiobot.nlu.__file__).parent
FORBIDDEN = ("curiobot.scenes", "curiobot.core", "curiobot.chat")


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_nlu_imports_no_other_curiobot_folder() -> None:
    sources = sorted(PACKAGE.glob("*.py"))
    assert len(sources) >= 5
    for source in sources:
        bad = {m for m in imported_modules(source) if m.startswith(FORBIDDEN)}
        assert not bad, f"{source.name} imports {sorted(bad)}"


def test_importing_nlu_does_not_load_spacy() -> None:
    code = "import sys, curiobot.nlu; print('spacy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_data_files_ship_with_the_package() -> None:
    assert (PACKAGE / "data" / "lexicon.toml").is_file()
    assert (PACKAGE / "data" / "cues.toml").is_file()
