"""The simulated human's wording: articles, labels named, seeds, noise, don't-know, guesses."""

from __future__ import annotations

import re

import numpy as np
import pytest

from curiobot.chat.sim.oracle import (
    Labels,
    Oracle,
    article,
    is_hedged,
    phrasings,
    render,
    vocabulary,
)
from curiobot.scenes.model import Scene, SceneObject

COLORS, SHAPES = vocabulary()
# Vocabulary words said with a vowel sound first, by an English speaker's ear.
AN_WORDS = {"orange", "indigo", "olive", "arrow", "octagon", "oval"}
ARTICLE = re.compile(r"\b(a|an)\s+([A-Za-z]+)", re.IGNORECASE)


def obj(i: int, x: float, y: float, color: str, shape: str) -> SceneObject:
    return SceneObject(i, x, y, color, shape, 1.0, 0.0)


# Four objects far apart, one per corner; two of them share color and shape
# words with none of the others, so every answer is easy to check.
SCENE = Scene(
    600,
    600,
    (
        obj(0, 100, 100, "orange", "trapezoid"),
        obj(1, 500, 100, "yellow", "octagon"),
        obj(2, 100, 500, "red", "arrow"),
        obj(3, 500, 500, "red", "heart"),
    ),
)
CORNERS = (
    "in the top left corner of the scene",
    "in the top right corner of the scene",
    "in the bottom left corner of the scene",
    "in the bottom right corner of the scene",
)
QUESTIONS = tuple(
    f"What is the {kind} of the object {corner}?"
    for corner in CORNERS
    for kind in ("label", "color", "shape")
)
AMBIGUOUS = "What is the label of the red object?"


def vocab_words(text: str) -> set[str]:
    """The color and shape words a reply says (multiword colors count as one)."""
    low = text.lower()
    found = {c for c in COLORS if re.search(rf"\b{re.escape(c)}\b", low)}
    # "light blue" says "blue" too; keep only the longest color names said.
    found = {c for c in found if not any(c != d and c in d.split() for d in found)}
    found |= {s for s in SHAPES if re.search(rf"\b{s}\b", low)}
    return found


def check_articles(text: str) -> None:
    for art, word in ARTICLE.findall(text):
        wanted = "an" if word.lower() in AN_WORDS else "a"
        assert art.lower() == wanted, f"{art!r} before {word!r} in {text!r}"


# --------------------------------------------------------------------------- templates


@pytest.mark.parametrize("natural", [True, False])
def test_every_template_renders_with_right_articles_and_only_the_meant_labels(
    natural: bool,
) -> None:
    table = phrasings(natural)
    colors = sorted(c for c in COLORS if c != "white")
    for kind in ("object", "color", "shape"):
        for template in table[kind]:
            for color in colors:
                for shape in SHAPES:
                    labels = Labels.of(
                        color=color if kind in ("object", "color") else None,
                        shape=shape if kind in ("object", "shape") else None,
                    )
                    text = render(template, labels)
                    assert text.strip() and "\n" not in text
                    assert "{" not in text and "}" not in text
                    check_articles(text)
                    meant = {label for label in (labels.color, labels.shape) if label}
                    assert vocab_words(text) == meant, (template, text)


def test_every_non_answer_template_renders_without_labels() -> None:
    for natural in (True, False):
        table = phrasings(natural)
        for kind in ("ambiguous", "dont_know", "no_match"):
            assert table[kind]
            for template in table[kind]:
                for count in (2, 3, 7, 15):
                    text = render(template, None, count)
                    assert text.strip() and "{" not in text
                    assert vocab_words(text) == set()
                    if kind == "ambiguous":
                        assert "which" in text.lower()
                    if kind == "dont_know":
                        assert "don't know" in text.lower() or "no idea" in text.lower()


def test_counts_are_said_in_words_when_small() -> None:
    assert render("There are {count} of those.", None, 2) == "There are two of those."
    assert render("{Count} of them.", None, 3) == "Three of them."
    assert render("There are {count}.", None, 15) == "There are 15."


@pytest.mark.parametrize(
    ("phrase", "expected"),
    [
        ("orange trapezoid", "an"),
        ("red octagon", "a"),
        ("arrow", "an"),
        ("oval", "an"),
        ("heart", "a"),
        ("hexagon", "a"),
        ("yellow star", "a"),
        ("light blue circle", "a"),
        ("hour", "an"),
        ("unicorn", "a"),
        ("umbrella", "an"),
        ("euro", "a"),
    ],
)
def test_article(phrase: str, expected: str) -> None:
    assert article(phrase) == expected


def test_capitalised_fields() -> None:
    labels = Labels.of(color="orange", shape="trapezoid")
    assert render("{A_object}.", labels) == "An orange trapezoid."
    assert render("{Title}.", labels) == "Orange Trapezoid."
    assert render("{Object}.", labels) == "Orange trapezoid."
    assert render("It's {a_shape}.", Labels.of(shape="arrow")) == "It's an arrow."


# --------------------------------------------------------------------------- seeds


def replies(seed: int, **options: object) -> list[str]:
    o = Oracle(SCENE, np.random.default_rng(seed), **options)  # type: ignore[arg-type]
    return [o.answer(q).text for q in (*QUESTIONS, AMBIGUOUS) * 3]


def test_replies_are_reproducible_for_a_seed_and_vary_across_seeds() -> None:
    assert replies(7) == replies(7)
    assert replies(7, noise=0.3, dont_know=0.2) == replies(7, noise=0.3, dont_know=0.2)
    runs = {tuple(replies(seed)) for seed in range(6)}
    assert len(runs) == 6
    texts = {t for run in runs for t in run}
    assert len(texts) > len(QUESTIONS) + 1  # more than one phrasing per question


def test_natural_answers_name_the_truth_and_plain_ones_are_exact() -> None:
    plain = Oracle(SCENE, np.random.default_rng(0), natural=False)
    natural = Oracle(SCENE, np.random.default_rng(0))
    for q in QUESTIONS:
        p, n = plain.answer(q), natural.answer(q)
        truth = SCENE.object(p.target)  # type: ignore[arg-type]
        kind = p.reading.type
        expected = {
            "object": f"{truth.color} {truth.shape}",
            "color": truth.color,
            "shape": truth.shape,
        }[kind]
        assert p.text == expected
        assert n.labels == p.labels
        assert vocab_words(n.text) == set(expected.split())
        check_articles(n.text)


# --------------------------------------------------------------------------- noise


def test_noise_one_always_gives_wrong_labels_and_zero_never() -> None:
    for seed in range(20):
        wrong = Oracle(SCENE, np.random.default_rng(seed), noise=1.0)
        right = Oracle(SCENE, np.random.default_rng(seed), noise=0.0)
        for q in QUESTIONS:
            w, r = wrong.answer(q), right.answer(q)
            truth = SCENE.object(w.target)  # type: ignore[arg-type]
            assert w.outcome == r.outcome == "answered"
            assert w.labels is not None and r.labels is not None
            if w.reading.type in ("object", "color"):
                assert w.labels.color != truth.color
                assert w.labels.color in wrong.palette
                assert r.labels.color == truth.color
            if w.reading.type in ("object", "shape"):
                assert w.labels.shape != truth.shape
                assert w.labels.shape in SHAPES
                assert r.labels.shape == truth.shape
            said = {label for label in (w.labels.color, w.labels.shape) if label}
            assert vocab_words(w.text) == said  # the text says the wrong labels
            assert set(w.corrupted) == {
                f for f in ("color", "shape") if getattr(w.labels, f) is not None
            }
            assert r.corrupted == ()


def test_wrong_colors_come_from_the_palette() -> None:
    o = Oracle(SCENE, np.random.default_rng(3), noise=1.0, palette=["orange", "purple"])
    for _ in range(20):
        reply = o.answer("What is the color of the object in the top left corner of the scene?")
        assert reply.labels == Labels.of(color="purple")


def test_noise_rate_is_roughly_as_asked() -> None:
    o = Oracle(SCENE, np.random.default_rng(11), noise=0.25, natural=False)
    q = "What is the label of the object in the top left corner of the scene?"
    draws = [o.answer(q).labels for _ in range(2000)]
    wrong_color = np.mean([d.color != "orange" for d in draws])  # type: ignore[union-attr]
    wrong_shape = np.mean([d.shape != "trapezoid" for d in draws])  # type: ignore[union-attr]
    # binomial sd is about 0.01 here; 0.05 is five of them
    assert abs(wrong_color - 0.25) < 0.05
    assert abs(wrong_shape - 0.25) < 0.05


# --------------------------------------------------------------------------- don't know


@pytest.mark.parametrize("p", [0.1, 0.4])
def test_dont_know_rate_is_roughly_as_asked(p: float) -> None:
    o = Oracle(SCENE, np.random.default_rng(5), dont_know=p)
    outcomes = [o.answer(q).outcome for q in QUESTIONS * 200]
    rate = outcomes.count("dont_know") / len(outcomes)
    assert abs(rate - p) < 0.04  # sd below 0.01 over 2400 draws
    assert set(outcomes) == {"answered", "dont_know"}


def test_dont_know_zero_never_and_one_always() -> None:
    never = Oracle(SCENE, np.random.default_rng(0), dont_know=0.0)
    always = Oracle(SCENE, np.random.default_rng(0), dont_know=1.0)
    for q in QUESTIONS * 5:
        assert never.answer(q).outcome == "answered"
        reply = always.answer(q)
        assert reply.outcome == "dont_know"
        assert reply.labels is None


# --------------------------------------------------------------------------- guesses


def test_guess_ambiguous_answers_for_one_of_the_matches_at_random() -> None:
    o = Oracle(SCENE, np.random.default_rng(2), guess_ambiguous=True, natural=False)
    targets = []
    for _ in range(200):
        reply = o.answer(AMBIGUOUS)
        assert reply.outcome == "answered" and reply.guessed
        assert reply.reading.matches == (2, 3)
        assert reply.target in (2, 3)
        truth = SCENE.object(reply.target)  # type: ignore[arg-type]
        assert reply.text == f"{truth.color} {truth.shape}"
        targets.append(reply.target)
    share = targets.count(2) / len(targets)
    assert 0.35 < share < 0.65


def test_without_guessing_an_ambiguous_question_gets_no_answer() -> None:
    o = Oracle(SCENE, np.random.default_rng(2))
    for _ in range(20):
        reply = o.answer(AMBIGUOUS)
        assert reply.outcome == "ambiguous" and not reply.guessed
        assert reply.target is None and reply.labels is None


# --------------------------------------------------------------------------- hedges


def test_hedged_answers_are_flagged_and_plain_ones_are_not() -> None:
    assert is_hedged("I think it's a red octagon.")
    assert is_hedged("Probably an arrow.")
    assert not is_hedged("It's a red octagon.")
    assert not is_hedged("Orange trapezoid.")
    flags = set()
    for seed in range(40):
        reply = Oracle(SCENE, np.random.default_rng(seed)).answer(QUESTIONS[0])
        assert reply.hedged == is_hedged(reply.text)
        flags.add(reply.hedged)
    assert flags == {True, False}
    plain = Oracle(SCENE, np.random.default_rng(0), natural=False)
    assert not any(plain.answer(q).hedged for q in QUESTIONS)
