"""The simulated human as a speaker of the conversation: one class for batch and the demo.

It listens to the robot's lines like any human would and answers the last
question it heard with the oracle's reply (chat.sim.oracle), which reads the
question's words against the ground truth, never the engine's target. Its
settings are the differences between its uses:

- `structured`: hand over the reply's text together with the parse the oracle
  intended, so that the robot skips the NLU (batch --structured). Both modes
  draw the same random numbers from the oracle, so any difference between
  their runs is a reply the parser read differently from what was meant;
- `tries`: answer the same question at most this many times, then "/skip"
  with a notice (the chat's --oracle demo, where nothing else would end a
  question the robot keeps not understanding); None answers every time, and
  the conversation's own limit on unusable replies ends the question (batch);
- `delay`: seconds before each reply, a pace a viewer can follow (the demo);
- `marked`: the robot's object ids to the truth objects they are (batch
  --point): when the robot marks an object in the picture ("the object I
  marked"), the human answers about the object under the mark.

A check the robot asks before it learns ("You don't sound sure: is it a
brown moon?", "Do you mean a parallelogram or a square?") gets the answer to
the question again, which the robot reads as a yes, a no or a choice.

It keeps every reply it gave (`replies`) and counts the replies about no
object at all (`no_match`, a disagreement between core and the oracle).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from curiobot.chat.messages import Pointing, Reply, RobotLine
from curiobot.chat.sim.oracle import Oracle, OracleError, OracleReply
from curiobot.nlu import Parse

Notice = Callable[[str], None]


def parse_of(reply: OracleReply) -> Parse:
    """The parse the oracle intended, for structured mode."""
    labels = reply.labels
    if reply.outcome == "answered" and labels is not None:
        return Parse(intent="answer", features=labels.features, object=labels.object)
    return Parse(intent=reply.intent)  # type: ignore[arg-type]


@dataclass
class SimulatedHuman:
    """Answers each question the robot poses with the oracle's reply."""

    oracle: Oracle
    structured: bool = False
    tries: int | None = None
    delay: float = 0.0
    notice: Notice | None = None
    sleep: Callable[[float], None] = time.sleep
    marked: Mapping[int, int] | None = None
    question: str | None = field(default=None, init=False)
    #: The truth object marked for the question heard (None when it was not pointed).
    target: int | None = field(default=None, init=False)
    replies: list[OracleReply] = field(default_factory=list, init=False)
    #: Replies about no object at all (the oracle found no match): a core/oracle disagreement.
    no_match: int = field(default=0, init=False)
    _tried: int = field(default=0, init=False)
    _mark: int | None = field(default=None, init=False)

    def observe(self, line: RobotLine) -> None:
        if line.kind == "point" and isinstance(line.view, Pointing) and self.marked is not None:
            # The mark is for the question that follows; /point ("asked") marks the
            # object of the question already asked.
            truth = self.marked.get(line.view.target)
            if line.view.why == "asked":
                self.target = truth
            else:
                self._mark = truth
        elif line.kind == "question":
            self.question = line.text
            self.target, self._mark = self._mark, None
            self._tried = 0
        elif line.kind == "check":
            # "You don't sound sure: is it a brown moon?", "Do you mean a parallelogram or
            # a square?": the oracle answers the question again, and the robot reads
            # that as a yes, a no or a choice (chat.repair.verdict).
            self._tried = 0

    def act(self) -> Reply | None:
        if self.question is None:
            return None  # nothing was asked: the human has nothing to say
        self._tried += 1
        if self.delay > 0:
            self.sleep(self.delay)
        if self.tries is not None:
            if self._tried > self.tries:
                return self._give_up()
            try:
                reply = self._answer()
            except OracleError:  # a question outside the grammar it reads
                return self._give_up()
        else:
            reply = self._answer()
        self.replies.append(reply)
        if reply.outcome == "no_match":
            self.no_match += 1
        if self.structured:
            return Reply(reply.text, parse=parse_of(reply))
        return Reply(reply.text)

    def _answer(self) -> OracleReply:
        assert self.question is not None
        if self.target is not None:
            return self.oracle.answer_marked(self.question, self.target)
        return self.oracle.answer(self.question)

    def _give_up(self) -> Reply:
        from curiobot.chat.ui import text as ui_text

        if self.notice is not None:
            self.notice(ui_text.line("oracle_gives_up"))
        return Reply("/skip")
