"""`curiobot`, `python -m curiobot` and `curiobot.__version__` are one program and one version."""

from __future__ import annotations

import importlib.metadata
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import curiobot

ROOT = Path(__file__).resolve().parents[1]


def _script() -> str:
    """The installed console script of the interpreter running the tests."""
    beside = Path(sys.executable).with_name("curiobot")
    found = str(beside) if beside.exists() else shutil.which("curiobot")
    assert found, "the curiobot console script is not installed beside this Python"
    return found


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=120)


def test_version_is_the_installed_distributions() -> None:
    assert curiobot.__version__ == importlib.metadata.version("curiobot")
    assert "__version__" in dir(curiobot)
    with pytest.raises(AttributeError):
        _ = curiobot.no_such_attribute  # type: ignore[attr-defined]


def test_a_source_tree_reads_its_pyproject(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def not_installed(name: str) -> str:
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", not_installed)
    curiobot._version.cache_clear()
    try:
        # The pyproject.toml beside the package's folders: the repository's in an
        # editable install or a source tree; none in a non-editable install.
        beside = Path(curiobot.__file__).resolve().parents[2] / "pyproject.toml"
        expected = _pyproject_version() if beside == ROOT / "pyproject.toml" else None
        if expected is None and not beside.exists():
            expected = curiobot.UNKNOWN_VERSION
        assert curiobot.__version__ == expected
    finally:
        curiobot._version.cache_clear()
    assert curiobot._source_version(ROOT / "pyproject.toml") == _pyproject_version()
    other = tmp_path / "pyproject.toml"
    other.write_text('[project]\nname = "something-else"\nversion = "9.9"\n')
    assert curiobot._source_version(other) == curiobot.UNKNOWN_VERSION
    other.write_text("not toml [")
    assert curiobot._source_version(other) == curiobot.UNKNOWN_VERSION
    assert curiobot._source_version(tmp_path / "missing.toml") == curiobot.UNKNOWN_VERSION


def _pyproject_version() -> str:
    import tomllib

    return str(tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))["project"]["version"])


def test_version_option_and_python_m_agree(tmp_path: Path) -> None:
    expected = f"curiobot {curiobot.__version__}\n"
    script = _run([_script(), "--version"], tmp_path)
    module = _run([sys.executable, "-m", "curiobot", "--version"], tmp_path)
    assert (script.returncode, script.stdout, script.stderr) == (0, expected, "")
    assert (module.returncode, module.stdout, module.stderr) == (0, expected, "")


def test_python_m_curiobot_is_the_same_command(tmp_path: Path) -> None:
    for argv in (["--help"], ["scene"], ["kb", "show", str(tmp_path / "missing.json")]):
        script = _run([_script(), *argv], tmp_path)
        module = _run([sys.executable, "-m", "curiobot", *argv], tmp_path)
        assert (module.returncode, module.stdout, module.stderr) == (
            script.returncode,
            script.stdout,
            script.stderr,
        ), argv
    assert script.returncode == 2 and script.stderr.count("\n") == 1  # a one-line error
