"""The one error type core raises for problems the user causes.

The CLI turns it into "curiobot: error: ..." and exit code 2, so every message
is one line that names the problem (a corrupt knowledge file, an unknown
strategy, a label to forget that the robot does not know).
"""

from __future__ import annotations


class KnowledgeError(ValueError):
    """Bad knowledge input or a request core cannot honour; the message is one line."""

    def __init__(self, message: str) -> None:
        # One line, always: a newline in a message would break the CLI's contract.
        super().__init__(" ".join(str(message).split()))
