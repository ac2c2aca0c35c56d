"""The installed distribution carries every package and data file of the tree."""

from __future__ import annotations

import tomllib
from importlib.resources import files
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOP = ("scenes", "core", "nlu", "chat")


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))


def test_every_package_folder_is_listed() -> None:
    tool = _pyproject()["tool"]["setuptools"]
    listed = set(tool["packages"])
    mapping = tool["package-dir"]
    found = set()
    for top in TOP:
        for init in (ROOT / top).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT).as_posix()
            found.add("curiobot." + rel.replace("/", "."))
            assert mapping.get("curiobot." + rel.replace("/", ".")) == rel
    assert found == listed


def test_data_files_are_installed() -> None:
    for top in TOP:
        data = ROOT / top / "data"
        if not data.is_dir():
            continue
        for path in data.iterdir():
            if path.is_file():
                installed = files(f"curiobot.{top}").joinpath("data", path.name)
                assert installed.is_file(), f"{top}/data/{path.name} is not installed"
