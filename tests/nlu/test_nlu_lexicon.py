"""The lexicon data: canonical labels, variants, plurals, shades, and its checks."""

from __future__ import annotations

import pytest
from nlu_table import PAPER_COLORS, PAPER_SHAPES

from curiobot.nlu import LexiconError, load_lexicon
from curiobot.nlu.lexicon import build_lexicon, plural


@pytest.fixture(scope="module")
def lexicon():
    return load_lexicon()


def test_paper_labels_and_extra_colors(lexicon) -> None:
    assert lexicon.colors >= set(PAPER_COLORS)
    assert lexicon.shapes == set(PAPER_SHAPES)
    assert {"purple", "violet", "cyan", "teal", "magenta", "beige"} <= lexicon.colors
    assert {"light blue", "dark green"} <= lexicon.colors
    assert all(label == label.lower() for label in lexicon.colors | lexicon.shapes)


@pytest.mark.parametrize(
    ("form", "label"),
    [
        ("gray", "grey"),
        ("Gray", "grey"),
        ("plus", "cross"),
        ("plus sign", "cross"),
        ("parallel", "parallelogram"),
        ("crescent", "moon"),
        ("ellipse", "oval"),
        ("crosses", "cross"),
        ("ellipses", "oval"),
        ("trapezia", "trapezoid"),
        ("pale gray", "light grey"),
        ("dark-green", "dark green"),
        ("navy blue", "navy"),
        ("hexagonal", "hexagon"),
    ],
)
def test_variants_are_canonical(lexicon, form: str, label: str) -> None:
    assert lexicon.canonical(form) == label


def test_kinds_and_bases(lexicon) -> None:
    assert lexicon.is_color("gray") and not lexicon.is_shape("gray")
    assert lexicon.is_shape("pluses") and not lexicon.is_color("pluses")
    assert lexicon.canonical("bright") is None  # an intensifier, not a label
    assert lexicon.canonical("mug") is None
    assert lexicon.base_color("dark green") == "green"
    assert lexicon.base_color("teal") == "teal"


@pytest.mark.parametrize(
    ("one", "many"),
    [("star", "stars"), ("cross", "crosses"), ("plus sign", "plus signs"), ("dummy", "dummies")],
)
def test_plural_rule(one: str, many: str) -> None:
    assert plural(one) == many


def test_conflicting_forms_are_refused() -> None:
    with pytest.raises(LexiconError, match="names both"):
        build_lexicon({"colors": {"red": ["ruby"]}, "shapes": {"star": ["ruby"]}})


def test_malformed_tables_are_refused() -> None:
    with pytest.raises(LexiconError, match="list of strings"):
        build_lexicon({"colors": {"red": "ruby"}})
    with pytest.raises(LexiconError, match="not a color"):
        build_lexicon({"colors": {"red": []}, "shades": {"bases": ["blue"]}})


def test_unreadable_file_is_one_line_error(tmp_path) -> None:
    bad = tmp_path / "lexicon.toml"
    bad.write_text("[colors\nred = [", encoding="utf-8")
    with pytest.raises(LexiconError) as info:
        load_lexicon(bad)
    assert "\n" not in str(info.value)
