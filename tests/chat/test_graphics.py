"""The scene as a real picture where the terminal can show one, half blocks elsewhere.

The chat runs in a pseudo-terminal whose other end is this test, playing the
terminal: textual-image asks it for its device attributes (ESC [ c) and the
test answers as a sixel terminal would (attribute 4), or as one without
sixel. With sixel the scene must come as a sixel image (DCS ... q ... ST)
and no half blocks; without, as half blocks and no sixel data.
"""

from __future__ import annotations

import io
from pathlib import Path

import pexpect
import pytest
from chat_driver import chat_env, curiobot

from curiobot.chat.ui.graphics import fit_picture

pytestmark = pytest.mark.slow

_DA1 = "\x1b[c"  # the primary device attributes query
_SIXEL_DCS = "\x1bP"  # a sixel image starts with a device control string


def _terminal(tmp_path: Path, answer: str | None, **env: str) -> str:
    """Everything the chat wrote until its first prompt, the terminal answering `answer`."""
    exe, *rest = curiobot()
    environment = chat_env(tmp_path / "state", PROMPT_TOOLKIT_NO_CPR="1", TERM="xterm-256color")
    environment |= env
    child = pexpect.spawn(
        exe,
        [*rest, "chat"],
        cwd=str(tmp_path),
        env=environment,
        dimensions=(40, 120),
        timeout=60,
        encoding="utf-8",
        codec_errors="replace",
    )
    child.delaybeforesend = 0  # the library waits 0.1 s for the answer
    child.logfile_read = io.StringIO()
    try:
        if answer is not None:
            child.expect_exact(_DA1)
            child.send(answer)
        child.expect("you ›")
        shown = child.logfile_read.getvalue()
        child.sendline("/quit")
        child.expect(pexpect.EOF)
    finally:
        child.close(force=True)
    return shown


def test_a_sixel_terminal_gets_the_picture(tmp_path: Path) -> None:
    shown = _terminal(tmp_path, "\x1b[?62;4;22c")  # a VT240-like terminal with sixel (4)
    assert _DA1 in shown  # the library asked
    start = shown.index(_SIXEL_DCS)
    body = shown[start : shown.index("\x1b\\", start)]
    assert "q" in body and "#" in body  # sixel data: the introducer and color registers
    assert "▀" not in shown  # no half blocks besides it
    assert "Scene image: " in shown


def test_a_terminal_without_graphics_gets_half_blocks(tmp_path: Path) -> None:
    shown = _terminal(tmp_path, "\x1b[?62;22c")  # no sixel; nothing answers kitty's query
    assert _DA1 in shown
    assert "▀" in shown and _SIXEL_DCS not in shown


def test_graphics_can_be_turned_off(tmp_path: Path) -> None:
    shown = _terminal(tmp_path, None, CURIOBOT_GRAPHICS="off")
    assert _DA1 not in shown  # not even asked
    assert "▀" in shown and _SIXEL_DCS not in shown


def test_the_picture_takes_the_full_width_or_half_the_height() -> None:
    # 640 x 480 in 10 x 20 px cells: 120 columns would need 45 rows; 20 allowed.
    assert fit_picture(640, 480, 120, 20, (10, 20)) == (53, 20)
    # A wide terminal row budget: the full width, rows to keep the proportions.
    assert fit_picture(640, 480, 60, 40, (10, 20)) == (60, 23)
