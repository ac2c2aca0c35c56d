"""nlu/ stays a generic, cheap-to-import package (docs/architecture.md)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import curiobot.nlu

PACKAGE = Path(curiobot.nlu.__file__).parent
# That nlu imports nothing of ours is the layer contract's (tests/test_layers.py).


def test_importing_nlu_does_not_load_spacy() -> None:
    code = "import sys, curiobot.nlu; print('spacy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_data_files_ship_with_the_package() -> None:
    assert (PACKAGE / "data" / "lexicon.toml").is_file()
    assert (PACKAGE / "data" / "cues.toml").is_file()
