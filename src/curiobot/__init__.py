"""curiobot: a robot learns the names of the things in a scene by asking you.

The distribution's top package. Its four parts keep folders of their own at the
top of the repository (scenes, core, nlu, chat; see pyproject.toml's
package-dir); this folder holds only what belongs to the whole: the version and
`python -m curiobot`.

`__version__` is looked up when first asked for, not at import: every
`import curiobot.<part>` runs this file, and importlib.metadata costs a
noticeable part of the command's start-up.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

__all__ = ["__version__"]

#: What a source tree that is neither installed nor beside its pyproject.toml reports.
UNKNOWN_VERSION = "0+unknown"


@cache
def _version() -> str:
    """The installed distribution's version; else the source tree's pyproject.toml's."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("curiobot")
    except PackageNotFoundError:
        return _source_version(Path(__file__).resolve().parents[2] / "pyproject.toml")


def _source_version(pyproject: Path) -> str:
    import tomllib

    try:
        project = tomllib.loads(pyproject.read_text("utf-8")).get("project", {})
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return UNKNOWN_VERSION
    if project.get("name") != "curiobot" or not isinstance(project.get("version"), str):
        return UNKNOWN_VERSION
    return str(project["version"])


def __getattr__(name: str) -> str:
    if name == "__version__":
        return _version()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), "__version__"])
