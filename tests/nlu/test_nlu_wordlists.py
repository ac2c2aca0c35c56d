"""The generated word lists match their sources, and the parser never imports matplotlib."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

import curiobot.nlu
from curiobot.nlu import LexiconError
from curiobot.nlu.fuzzy import Corrector
from curiobot.nlu.lexicon import build_lexicon
from curiobot.nlu.wordlists import load_color_names, load_spelling

#: The installed package's data, which the parser reads.
DATA = Path(curiobot.nlu.__file__).parent / "data"
#: The generating scripts stay in the source tree; they are not installed.
TOOLS = Path(__file__).resolve().parents[2] / "nlu" / "tools"


def _script(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, TOOLS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_color_names_file_matches_matplotlib() -> None:
    pytest.importorskip("matplotlib")
    script = _script("make_color_names")
    assert (DATA / "color_names.txt").read_text(encoding="utf-8") == script.render(
        script.color_names()
    ), "color_names.txt is stale: run python nlu/tools/make_color_names.py"


def test_letter_trigrams_file_matches_the_english_tables() -> None:
    script = _script("make_letter_trigrams")
    assert (DATA / "letter_trigrams.txt").read_text(encoding="utf-8") == script.render(
        script.letter_trigrams()
    ), "letter_trigrams.txt is stale: run python nlu/tools/make_letter_trigrams.py"


def test_color_names_hold_the_survey_and_css() -> None:
    names = load_color_names()
    assert len(names.names) > 1000
    assert {"chartreuse", "puce", "dusty rose", "burnt orange", "robins egg blue"} <= names.names
    assert {"aliceblue", "papayawhip", "rebeccapurple"} <= names.names  # CSS
    assert "screen" not in names and "question" not in names
    assert names.spelling_of("vermilion") == "vermillion"
    assert names.spelling_of("saloon") is None  # short English words are other words


@pytest.mark.parametrize("word", ["blorange", "zorblax", "flurbo", "grurple", "squiggle"])
def test_novel_words_are_plausible(word: str) -> None:
    assert load_spelling().plausible(word)


@pytest.mark.parametrize(
    "mash", ["asdfgh", "qwertyuiop", "jkjkjk", "zxcvbnm", "sdfsdf", "hjkl", "xyzzy", "qwe", "ab"]
)
def test_keyboard_mash_is_not_plausible(mash: str) -> None:
    assert not load_spelling().plausible(mash)


def test_the_parser_never_imports_matplotlib() -> None:
    code = (
        "import sys; from curiobot.nlu import load_parser; load_parser().parse('puce', 'color');"
        "print('matplotlib' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_choices_must_name_shape_labels() -> None:
    lexicon = build_lexicon(
        {"shapes": {"square": [], "rectangle": []}, "choices": {"box": ["square", "rectangle"]}}
    )
    assert lexicon.choices["box"] == ("rectangle", "square")
    assert lexicon.terms["boxes"].kind == "choice"
    with pytest.raises(LexiconError, match="not a shape label"):
        build_lexicon({"shapes": {"square": []}, "choices": {"box": ["square", "cube"]}})
    with pytest.raises(LexiconError, match="at least one"):
        build_lexicon({"shapes": {"square": []}, "choices": {"box": []}})
    # One candidate is a word near a shape in meaning: "x" gets "Do you mean a cross?"
    near = build_lexicon({"shapes": {"cross": []}, "choices": {"x": ["cross"]}})
    assert near.choices["x"] == ("cross",)


def test_three_letter_labels_are_reached_by_one_edit() -> None:
    corrector = Corrector.build({"red": "red", "tan": "tan", "blue": "blue"})
    assert corrector.correct("rde") == "red"  # a swap
    assert corrector.correct("rted") == "red"  # a letter too many
    assert corrector.correct("rad") is None  # a 3-letter word never changes a letter
    assert corrector.correct("blu") == "blue"
