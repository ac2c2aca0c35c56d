"""JUnit XML for replayed transcripts, so that CI systems show each one as a test.

One `<testsuite>` holds one `<testcase>` per transcript: a mismatch is a
`<failure>` (its message the first line of the report, its text the whole
report of expected and actual lines), a malformed or unrunnable transcript an
`<error>`. The layout is the one Jenkins, GitLab and GitHub's test reporters
read (the subset pytest's --junit-xml writes).
"""

from __future__ import annotations

import socket
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from curiobot.chat.sanitize import terminal_safe


@dataclass(frozen=True, slots=True)
class Case:
    """One transcript's outcome: passed (both None), failed, or in error."""

    name: str
    file: str
    seconds: float
    failure: str | None = None
    error: str | None = None


def _clean(text: str) -> str:
    """Text XML 1.0 can hold: control characters made visible, as everywhere we print."""
    return terminal_safe(text)


def junit_document(cases: Sequence[Case], suite: str = "curiobot replay") -> bytes:
    failures = sum(c.failure is not None for c in cases)
    errors = sum(c.error is not None for c in cases)
    root = ET.Element("testsuites")
    ts = ET.SubElement(
        root, "testsuite", name=suite, tests=str(len(cases)), failures=str(failures),
        errors=str(errors), skipped="0", time=f"{sum(c.seconds for c in cases):.3f}",
        hostname=socket.gethostname(),
    )  # fmt: skip
    for c in cases:
        case = ET.SubElement(
            ts, "testcase", classname="curiobot.replay", name=_clean(c.name),
            file=_clean(c.file), time=f"{c.seconds:.3f}",
        )  # fmt: skip
        for tag, text in (("failure", c.failure), ("error", c.error)):
            if text is not None:
                first = text.strip().splitlines()[0] if text.strip() else tag
                node = ET.SubElement(case, tag, message=_clean(first))
                node.text = _clean(text)
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


def write_junit(path: Path, cases: Sequence[Case], suite: str = "curiobot replay") -> None:
    from curiobot.chat.safeio import atomic_write_bytes

    atomic_write_bytes(Path(path), junit_document(cases, suite))
