"""The documented Python API examples run as written.

The README's Python example (pasted from docs/api.md) is run when the README
has one; docs/api.md's examples always are.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def python_blocks(path: Path) -> list[str]:
    return _BLOCK.findall(path.read_text(encoding="utf-8"))


def run_block(code: str, name: str) -> None:
    exec(compile(code, name, "exec"), {"__name__": "__example__"})


@pytest.mark.parametrize("k", range(len(python_blocks(ROOT / "docs" / "api.md"))))
def test_api_md_examples_run(k: int, capsys: pytest.CaptureFixture[str]) -> None:
    run_block(python_blocks(ROOT / "docs" / "api.md")[k], f"docs/api.md block {k + 1}")
    assert capsys.readouterr().out.strip()  # every example reports something


def test_readme_python_example_runs(capsys: pytest.CaptureFixture[str]) -> None:
    blocks = python_blocks(ROOT / "README.md")
    if not blocks:
        pytest.skip("README.md has no python example yet (it is pasted from docs/api.md)")
    run_block(blocks[0], "README.md python example")
    assert capsys.readouterr().out.strip()
