"""The layer contract: which of our packages may import which, checked on every import.

chat may import core, nlu and scenes; core may import scenes; nlu and scenes
import nothing of ours. Inside chat, the simulated human (chat/sim) never
imports core, so that it stays a second implementation of the semantics.
Core and nlu never import the terminal's libraries.

Every import statement counts, wherever it stands: at the top, inside a
function (the lazy imports that keep start-up fast) or under TYPE_CHECKING.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("scenes", "core", "nlu", "chat")
#: What each folder may import of ours (itself always).
ALLOWED: dict[str, frozenset[str]] = {
    "scenes": frozenset(),
    "core": frozenset({"scenes"}),
    "nlu": frozenset(),
    "chat": frozenset({"core", "nlu", "scenes"}),
    "chat/sim": frozenset({"nlu", "scenes", "chat"}),
}
#: Libraries a folder may not import at all.
FORBIDDEN: dict[str, frozenset[str]] = {
    "core": frozenset({"rich", "prompt_toolkit", "spacy"}),
    "nlu": frozenset({"rich", "prompt_toolkit", "cv2"}),
    "scenes": frozenset({"rich", "prompt_toolkit", "spacy"}),
}


def imports(path: Path) -> list[tuple[int, str]]:
    """(line, module) of every import in a file; relative imports resolved against its package."""
    tree = ast.parse(path.read_text("utf-8"), filename=str(path))
    out: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                pytest.fail(f"{path}:{node.lineno}: relative import; the layers use absolute ones")
            out.append((node.lineno, node.module or ""))
    return out


def room(rel: Path) -> str:
    """The rule a file falls under: its top folder, or chat/sim."""
    if rel.parts[:2] == ("chat", "sim"):
        return "chat/sim"
    return rel.parts[0]


def violations(root: Path) -> list[str]:
    """Every import under `root` that breaks the contract, as "file:line imports module"."""
    bad = []
    for path in [p for pkg in PACKAGES for p in sorted((root / pkg).rglob("*.py"))]:
        rel = path.relative_to(root)
        rule = room(rel)
        own = rule.split("/")[0]
        for line, module in imports(path):
            parts = module.split(".")
            where = f"{rel}:{line} imports {module}"
            if parts[0] == "curiobot" and len(parts) > 1:
                target = parts[1]
                if target not in PACKAGES:
                    bad.append(f"{where} (no such package)")
                elif target != own and target not in ALLOWED[rule]:
                    bad.append(where)
            elif parts[0] in PACKAGES:
                bad.append(f"{where} (import curiobot.{module} instead)")
            elif parts[0] in FORBIDDEN.get(own, ()):
                bad.append(where)
    return bad


def test_every_import_keeps_to_its_layer() -> None:
    scanned = sum(1 for pkg in PACKAGES for _ in (ROOT / pkg).rglob("*.py"))
    assert scanned > 80, "the scan must see the whole tree"
    assert violations(ROOT) == []


def test_the_contract_sees_lazy_and_type_checking_imports(tmp_path: Path) -> None:
    probe = tmp_path / "probe.py"
    probe.write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from curiobot.chat.messages import Reply\n"
        "def f():\n    import curiobot.nlu.parser\n",
        encoding="utf-8",
    )
    assert [m for _, m in imports(probe)] == [
        "typing",
        "curiobot.chat.messages",
        "curiobot.nlu.parser",
    ]


def test_a_breach_would_be_reported(tmp_path: Path) -> None:
    """Plant breaches in a copy of the layout: the contract must name each, and only them."""
    planted = {
        "core/bad.py": "def f():\n    from curiobot.chat.conversation import Conversation\n",
        "chat/sim/o.py": "from curiobot.core.engine import Engine\n",
        "nlu/term.py": "import rich\nfrom curiobot.nlu.parse import Parse\n",
        "scenes/fine.py": "import numpy\nfrom curiobot.scenes.model import Scene\n",
        "chat/ok.py": "from curiobot.core.engine import Engine\n",
    }
    for name, text in planted.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text, encoding="utf-8")
    assert sorted(violations(tmp_path)) == [
        "chat/sim/o.py:1 imports curiobot.core.engine",
        "core/bad.py:2 imports curiobot.chat.conversation",
        "nlu/term.py:1 imports rich",
    ]
