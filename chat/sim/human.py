"""The simulated human as a conversation speaker (`Human` of chat.conversation).

It listens to the robot's lines like any human would, and answers the last
question it heard with the oracle's reply. Two modes, identical in effect:

- NLU mode (default): it hands over the reply's text only, which the robot
  parses with the spaCy parser, exactly as a typed reply;
- structured mode (--structured): it hands over the text together with the
  meaning the oracle intended, and the robot skips the parser.

Both modes draw the same random numbers from the oracle, so any difference
between their runs is a reply the parser read differently from what the
oracle meant. When the robot says it did not understand (a hint line), the
human answers the same question again and the miss is counted (`unusable`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from curiobot.chat.conversation import Meaning, Reply, RobotLine
from curiobot.chat.sim.oracle import Oracle, OracleReply

#: Robot line kinds that mean "your reply gave me nothing usable, try again".
RETRY_KINDS = frozenset({"hint", "help"})


def meaning_of_reply(reply: OracleReply) -> Meaning:
    """The meaning the oracle intended, for structured mode."""
    labels = reply.labels
    if reply.outcome == "answered" and labels is not None:
        return Meaning(
            intent="answer", color=labels.color, shape=labels.shape, object=labels.object
        )
    return Meaning(intent=reply.intent)


@dataclass
class OracleHuman:
    """Answers each question the robot poses with the oracle's reply."""

    oracle: Oracle
    structured: bool = False
    question: str | None = field(default=None, init=False)
    replies: list[OracleReply] = field(default_factory=list, init=False)
    #: Replies the robot could not use (it answered with a hint).
    unusable: int = field(default=0, init=False)
    #: Replies about no object at all (the oracle found no match): a core/oracle disagreement.
    no_match: int = field(default=0, init=False)
    _answered: bool = field(default=False, init=False)

    def observe(self, line: RobotLine) -> None:
        if line.kind == "question":
            self.question = line.text
            self._answered = False
        elif line.kind in RETRY_KINDS and self._answered:
            self.unusable += 1

    def act(self) -> Reply | None:
        if self.question is None:
            return None  # nothing was asked: the human has nothing to say
        reply = self.oracle.answer(self.question)
        self.replies.append(reply)
        self._answered = True
        if reply.outcome == "no_match":
            self.no_match += 1
        if self.structured:
            return Reply(reply.text, meaning=meaning_of_reply(reply))
        return Reply(reply.text)
