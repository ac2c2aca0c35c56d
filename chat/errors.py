"""The one error type the CLI turns into a one-line message and exit code 2."""

from __future__ import annotations


class UsageError(ValueError):
    """Bad usage or bad input found by the chat layer; the message is one line."""
