"""Shared fixtures for the NLU tests: one parser for the whole session (it takes ~0.8 s)."""

from __future__ import annotations

import pytest

from curiobot.nlu import Parser, load_parser


@pytest.fixture(scope="session")
def parser() -> Parser:
    return load_parser()
