"""The installed distribution carries every package and data file of the tree."""

from __future__ import annotations

import tomllib
from importlib.resources import files
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOP = ("scenes", "core", "nlu", "chat")
#: The folder of the top package `curiobot` (its version and `python -m curiobot`).
TOP_PACKAGE = "src/curiobot"


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))


def test_every_package_folder_is_listed() -> None:
    tool = _pyproject()["tool"]["setuptools"]
    listed = set(tool["packages"])
    mapping = tool["package-dir"]
    assert mapping.get("curiobot") == TOP_PACKAGE
    found = {"curiobot"} | {
        f"curiobot.{init.parent.relative_to(ROOT / TOP_PACKAGE).as_posix().replace('/', '.')}"
        for init in (ROOT / TOP_PACKAGE).rglob("*/__init__.py")
    }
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


def test_the_top_package_has_its_version_and_main() -> None:
    top = ROOT / TOP_PACKAGE
    assert (top / "__init__.py").is_file() and (top / "__main__.py").is_file()
    # A folder of that name at the root would shadow the installed package for
    # `python -m pytest` run there (the root is then on sys.path).
    assert not (ROOT / "curiobot").exists()
