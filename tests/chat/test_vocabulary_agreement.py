"""The words the scenes use are the words the parser gives back.

Batch mode compares learned labels with ground truth by name, so every palette
color and shape name must come out of the NLU as itself, and the oracle's
phrasings must mean what the oracle intends.
"""

from __future__ import annotations

import numpy as np
import pytest

from curiobot.chat.sim.oracle import INTENTS, Labels, Oracle, phrasings, render
from curiobot.nlu import load_parser
from curiobot.scenes.generator import scene_for_seed
from curiobot.scenes.palette import EXTENDED_COLORS
from curiobot.scenes.shapes import SHAPES
from curiobot.scenes.sizes import SIZE_NAMES


@pytest.mark.parametrize("color", sorted(EXTENDED_COLORS))
def test_palette_colors_parse_to_themselves(color: str) -> None:
    parse = load_parser().parse(f"it's {color}", expect="color")
    assert parse.color == color


@pytest.mark.parametrize("shape", SHAPES)
def test_shape_names_parse_to_themselves(shape: str) -> None:
    parse = load_parser().parse(f"a {shape}", expect="shape")
    assert parse.shape == shape


def test_size_names_are_the_lexicons_size_labels() -> None:
    parser = load_parser()
    assert parser.lexicon.extra["size"] == frozenset(SIZE_NAMES)
    for size in SIZE_NAMES:
        assert parser.parse(f"it's {size}", expect="size").label("size") == size


def test_every_size_reply_of_the_oracle_parses_to_its_size() -> None:
    parser = load_parser()
    for template in phrasings()["size"]:
        for size in SIZE_NAMES:
            text = render(template, Labels.of(size=size))
            assert parser.parse(text, expect="size").label("size") == size, text


def test_oracle_replies_parse_to_what_the_oracle_meant() -> None:
    parser = load_parser()
    scene = scene_for_seed(20, 5, palette="extended")
    oracle = Oracle(scene, np.random.default_rng(0), dont_know=0.2, guess_ambiguous=False)
    questions = [f"What is the label of the {o.color} {o.shape}?" for o in scene.objects]
    questions += [f"What is the color of the {o.shape}?" for o in scene.objects]
    questions += [f"What is the shape of the {o.color} object?" for o in scene.objects]
    for question in questions * 3:
        reply = oracle.answer(question)
        expect = question.split()[3]
        parse = parser.parse(reply.text, expect="object" if expect == "label" else expect)
        assert parse.intent == INTENTS[reply.outcome], reply.text
        if reply.labels is not None:
            assert parse.color == reply.labels.color, reply.text
            assert parse.shape == reply.labels.shape, reply.text
