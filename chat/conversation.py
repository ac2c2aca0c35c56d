"""One conversation loop for every use of curiobot.

In the style of ParlAI's agents and worlds: the robot and a human take turns
(`observe` what the other said, `act`). Who the human is decides the use:

- chat: a keyboard human (prompt_toolkit) or a piped human (plain lines);
- replay: a scripted human reading a transcript;
- batch and the chat's --oracle demo: the simulated human.

Everything the robot says goes out as a `RobotLine`, and everything that
happens as an event to the observers (terminal display, JSONL log, transcript
recorder, knowledge-file saver), so the loop itself prints nothing. Policies
such as re-asking after "which one?" are settings (`Policy`), not forks.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

from curiobot.chat import phrases

if TYPE_CHECKING:
    from curiobot.core.answer import Answer
    from curiobot.core.engine import Engine, Selection
    from curiobot.nlu import Parse, Parser


# --------------------------------------------------------------------------- messages


@dataclass(frozen=True, slots=True)
class Meaning:
    """What a reply means to the robot, however it was obtained.

    The robot fills it from the NLU's parse of the reply text; the simulated
    human in --structured mode hands it over directly, bypassing the NLU.
    """

    intent: str
    color: str | None = None
    shape: str | None = None
    object: str | None = None
    hedged: bool = False

    def has_label(self) -> bool:
        return any((self.color, self.shape, self.object))

    def to_json(self) -> dict[str, Any]:
        return {
            "intent": self.intent,
            "color": self.color,
            "shape": self.shape,
            "object": self.object,
            "hedged": self.hedged,
        }


@dataclass(frozen=True, slots=True)
class Reply:
    """A human turn: the text, and optionally its meaning already worked out."""

    text: str
    meaning: Meaning | None = None


@dataclass(frozen=True, slots=True)
class RobotLine:
    """One robot utterance: always a single line of plain text.

    `kind` lets a display style it (a question, what was learned, a hint) and
    lets transcripts and tests pick lines out; the text is what a piped user sees.
    """

    kind: str
    text: str


@dataclass(frozen=True, slots=True)
class QuestionRecord:
    """One posed question and what came of it: a row of the --log event log."""

    number: int
    selection: Selection
    reask: bool
    reply: str | None
    meaning: Meaning | None
    outcome: str
    knowledge: float
    asked_at: float
    latency: float | None
    #: The reading of context the question was chosen under ("paper" or "human").
    semantics: str = "paper"

    def to_json(self, *, scores: bool = True) -> dict[str, Any]:
        q = self.selection.query
        doc: dict[str, Any] = {
            "n": self.number,
            "question": q.text,
            "type": q.type,
            "target": q.target,
            "context": q.context.to_json(),
            "level": q.level,
            "matches": q.matches,
            "semantics": self.semantics,
        }
        if scores:
            doc |= {
                "beta": self.selection.beta,
                "gamma": self.selection.gamma,
                "alpha": self.selection.alpha,
                "delta": self.selection.delta,
            }
        doc |= {
            "reask": self.reask,
            "reply": self.reply,
            "parse": None if self.meaning is None else self.meaning.to_json(),
            "outcome": self.outcome,
            "knowledge": round(self.knowledge, 4),
            "time": self.asked_at,
            "latency": None if self.latency is None else round(self.latency, 4),
        }
        return doc


@dataclass(frozen=True, slots=True)
class Summary:
    """How a conversation went, for the end-of-session line and batch results."""

    questions: int
    answered: int
    ambiguous: int
    dont_know: int
    skipped: int
    complete: bool
    stop_reason: str
    knowledge: float
    curve: tuple[float, ...]
    seconds: float

    unusable: int = 0
    #: Questions left open because the human left or a command withdrew them.
    unanswered: int = 0

    @property
    def failed(self) -> int:
        """Questions the human was asked and could not or would not answer."""
        return self.ambiguous + self.dont_know + self.skipped + self.unusable


# --------------------------------------------------------------------------- speakers


class Human(Protocol):
    """Anyone who answers the robot: keyboard, pipe, script or simulated human."""

    def observe(self, line: RobotLine) -> None:
        """Hear one robot utterance."""

    def act(self) -> Reply | None:
        """Reply to the robot; None means the human has gone (end of input)."""


class Observer(Protocol):
    """Watches a conversation: display, log, recorder, knowledge saver."""

    def on_line(self, line: RobotLine) -> None: ...
    def on_reply(self, reply: Reply) -> None: ...
    def on_record(self, record: QuestionRecord) -> None: ...
    def on_persist(self, conversation: Conversation) -> None: ...
    def on_knowledge(self, conversation: Conversation) -> None: ...
    def on_command(self, conversation: Conversation, name: str, argument: str) -> bool: ...
    def on_end(self, conversation: Conversation, summary: Summary) -> None: ...


class QuietObserver:
    """An observer that ignores everything; subclass and override what you need."""

    def on_line(self, line: RobotLine) -> None:
        pass

    def on_reply(self, reply: Reply) -> None:
        pass

    def on_record(self, record: QuestionRecord) -> None:
        pass

    def on_persist(self, conversation: Conversation) -> None:
        """The knowledge changed and is about to be acknowledged: keep it now (--kb)."""

    def on_knowledge(self, conversation: Conversation) -> None:
        pass

    def on_command(self, conversation: Conversation, name: str, argument: str) -> bool:
        return False

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        pass


class Robot:
    """The learner: asks with the engine, listens with the NLU, updates knowledge."""

    def __init__(self, engine: Engine, parser: Parser | None = None) -> None:
        self.engine = engine
        self._parser = parser

    @property
    def parser(self) -> Parser:
        if self._parser is None:
            from curiobot.nlu import load_parser  # deferred: spaCy loads once, on first use

            self._parser = load_parser()
        return self._parser

    def understand(self, reply: Reply, expect: str) -> Meaning:
        """The meaning of a reply to a question of type `expect`."""
        if reply.meaning is not None:
            return reply.meaning
        nlu_expect = expect if expect in ("object", "color", "shape") else None
        return meaning_of(self.parser.parse(reply.text, expect=nlu_expect))


def meaning_of(parse: Parse) -> Meaning:
    """Convert the NLU's parse into the robot's Meaning."""
    return Meaning(
        intent=parse.intent,
        color=parse.color,
        shape=parse.shape,
        object=parse.object,
        hedged=bool(getattr(parse, "hedged", False)),
    )


def answer_of(meaning: Meaning) -> Answer:
    """The structured answer a meaning gives the engine about the query's target."""
    from curiobot.core.answer import Answer

    obj = meaning.object
    composed = f"{meaning.color} {meaning.shape}" if meaning.color and meaning.shape else None
    if obj is not None and obj == composed:
        obj = None  # a compositional label adds nothing beyond its features
    return Answer.of(color=meaning.color, shape=meaning.shape, object=obj)


# --------------------------------------------------------------------------- policy and loop


@dataclass(frozen=True, slots=True)
class Policy:
    """Conversation settings that differ between chat, replay and batch."""

    #: After "which one?", ask about the same target again (chat: on; batch: off).
    reask: bool = True
    #: Replies the robot cannot use before it gives up on the question (0 = never);
    #: without a limit, a human who keeps saying "hello" would hold the robot forever.
    max_unusable: int = 3


@dataclass
class Conversation:
    """The world: a robot, a human and observers, taking turns until done."""

    robot: Robot
    human: Human
    observers: Sequence[Observer] = ()
    policy: Policy = field(default_factory=Policy)
    clock: Callable[[], float] = time.time

    records: list[QuestionRecord] = field(default_factory=list, init=False)
    curve: list[float] = field(default_factory=list, init=False)
    quit_requested: bool = field(default=False, init=False)
    last_selection: Selection | None = field(default=None, init=False)

    @property
    def engine(self) -> Engine:
        return self.robot.engine

    # ---- output

    def say(self, kind: str, text: str) -> None:
        line = RobotLine(kind, text)
        self.human.observe(line)
        for obs in self.observers:
            obs.on_line(line)

    def _persist(self) -> None:
        # Before the robot says what it learned: an answer it acknowledged is on disk.
        for obs in self.observers:
            obs.on_persist(self)

    def _knowledge_changed(self) -> None:
        for obs in self.observers:
            obs.on_knowledge(self)

    # ---- the loop

    def run(self) -> Summary:
        """Talk until the robot knows everything, runs out of questions, or the human leaves.

        An interrupt (Ctrl-C, SIGTERM) is not the human leaving: the session is
        wound up (summary, observers' on_end, so that knowledge is saved and a
        recording written) and the KeyboardInterrupt is raised again, for the
        command to stop with 130 or 143. A human who leaves by a key press at
        the prompt returns None from `act` instead.
        """
        started = self.clock()
        interrupt: KeyboardInterrupt | None = None
        kb = self.engine.kb
        self.curve.append(kb.percent)
        self.say("known", phrases.known_summary(kb))
        reask_target: int | None = None
        try:
            while not self.quit_requested:
                selection = self.engine.ask(target=reask_target)
                if selection is None and reask_target is not None:
                    # No other question about that object (the human reading bars
                    # every wording of a failed question): move on to another.
                    selection = self.engine.ask()
                reask = selection is not None and selection.query.target == reask_target
                reask_target = None
                if selection is None:
                    break
                self.last_selection = selection
                outcome = self._turn(selection, reask)
                self.curve.append(self.engine.kb.percent)
                if outcome == "ambiguous" and self.policy.reask:
                    reask_target = selection.query.target
        except KeyboardInterrupt as exc:
            self.quit_requested = True
            interrupt = exc
        if not self.quit_requested and self.engine.stop_reason == "no_candidates":
            stuck = self.engine.indescribable()
            if stuck:
                self.say("indescribable", phrases.indescribable(len(stuck)))
        summary = self._summary(started)
        self.say("summary", phrases.summary_line(summary))
        for obs in self.observers:
            obs.on_end(self, summary)
        if interrupt is not None:
            raise interrupt
        return summary

    def _turn(self, selection: Selection, reask: bool) -> str:
        """Pose one question and deal with replies until it is resolved."""
        query = selection.query
        if reask:
            self.say("reask", phrases.REASK)
        self.say("question", query.text)
        asked_at = self.clock()
        unusable = 0
        while True:
            reply = self.human.act()
            if reply is None:  # the human has gone: end as after /quit
                self.quit_requested = True
                self._fail(selection, reask, None, None, "quit", asked_at)
                return "quit"
            for obs in self.observers:
                obs.on_reply(reply)
            text = reply.text.strip()
            if text.startswith("/") and reply.meaning is None:
                outcome = self._command(selection, reask, text, asked_at)
                if outcome is not None:
                    return outcome
                continue
            meaning = self.robot.understand(reply, query.type)
            outcome = self._respond(selection, reask, reply, meaning, asked_at)
            if outcome is not None:
                return outcome
            unusable += 1
            if self.policy.max_unusable and unusable >= self.policy.max_unusable:
                self._fail(selection, reask, reply.text, meaning, "unusable", asked_at)
                self.say("ack", phrases.GIVE_UP)
                return "unusable"

    def _respond(
        self,
        selection: Selection,
        reask: bool,
        reply: Reply,
        meaning: Meaning,
        asked_at: float,
    ) -> str | None:
        """Act on a reply's meaning; None means the question still stands."""
        intent = meaning.intent
        if intent == "answer" and meaning.has_label():
            before = self.engine.kb.percent
            update = self.engine.tell(answer_of(meaning))
            self._persist()
            self._record(selection, reask, reply.text, meaning, "answered", asked_at)
            self.say("learned", phrases.learned_line(update, before, self.engine.kb))
            for conflict in phrases.conflict_lines(update):
                self.say("conflict", conflict)
            self._knowledge_changed()
            return "answered"
        if intent == "clarify":
            self._fail(selection, reask, reply.text, meaning, "ambiguous", asked_at)
            self.say("ack", phrases.AMBIGUOUS_ACK)
            return "ambiguous"
        if intent == "dont_know":
            self._fail(selection, reask, reply.text, meaning, "dont_know", asked_at)
            self.say("ack", phrases.DONT_KNOW_ACK)
            return "dont_know"
        if intent == "quit":
            self.quit_requested = True
            self._fail(selection, reask, reply.text, meaning, "quit", asked_at)
            return "quit"
        if intent == "help":
            self.say("help", phrases.ANSWER_HELP)
            return None
        self.say("hint", phrases.hint_for(reply.text, meaning, selection.query.type))
        return None

    def _command(self, selection: Selection, reask: bool, text: str, asked_at: float) -> str | None:
        name, _, argument = text[1:].partition(" ")
        name, argument = name.lower(), argument.strip()
        if name == "skip":
            self._fail(selection, reask, text, None, "skipped", asked_at)
            self.say("ack", phrases.SKIPPED)
            return "skipped"
        if name == "quit":
            self.quit_requested = True
            self._fail(selection, reask, text, None, "quit", asked_at)
            return "quit"
        if name == "undo":
            if not self.engine.can_undo:
                self.say("info", phrases.NOTHING_TO_UNDO)
                return None
            # The question may name what is undone, so it is withdrawn, then re-chosen.
            self._fail(selection, reask, text, None, "withdrawn", asked_at)
            self.engine.undo()
            self._persist()
            self.say("info", phrases.undone(self.engine.kb))
            self._knowledge_changed()
            return "withdrawn"
        if name == "forget":
            label = " ".join(argument.lower().split())
            if not label:
                self.say("info", phrases.FORGET_USAGE)
                return None
            refusal = self.engine.kb.forget_refusal(label)
            if refusal is not None or label not in self.engine.kb.known_labels():
                parts = self.engine.kb.composition_parts(label)
                self.say("info", phrases.cannot_forget(label, refusal or "unknown", parts))
                return None
            self._fail(selection, reask, text, None, "withdrawn", asked_at)
            n = self.engine.forget(label)
            self._persist()
            self.say("info", phrases.forgot(label, n))
            self._knowledge_changed()
            return "withdrawn"
        handled = False
        for obs in self.observers:
            handled = obs.on_command(self, name, argument) or handled
        if not handled:
            self.say("info", phrases.unknown_command(name))
        return None

    def _fail(
        self,
        selection: Selection,
        reask: bool,
        reply: str | None,
        meaning: Meaning | None,
        outcome: str,
        asked_at: float,
    ) -> None:
        self.engine.fail(outcome)
        self._record(selection, reask, reply, meaning, outcome, asked_at)

    def _record(
        self,
        selection: Selection,
        reask: bool,
        reply: str | None,
        meaning: Meaning | None,
        outcome: str,
        asked_at: float,
    ) -> None:
        now = self.clock()
        record = QuestionRecord(
            number=len(self.records) + 1,
            selection=selection,
            reask=reask,
            reply=reply,
            meaning=meaning,
            outcome=outcome,
            knowledge=self.engine.kb.percent,
            asked_at=asked_at,
            latency=None if reply is None else now - asked_at,
            semantics=self.engine.reading,
        )
        self.records.append(record)
        for obs in self.observers:
            obs.on_record(record)

    def _summary(self, started: float) -> Summary:
        outcomes = [r.outcome for r in self.records]
        kb = self.engine.kb
        if kb.complete:
            reason = "complete"
        elif self.quit_requested:
            reason = "quit"
        else:
            reason = self.engine.stop_reason or "no_candidates"
        return Summary(
            questions=self.engine.questions,
            answered=outcomes.count("answered"),
            ambiguous=outcomes.count("ambiguous"),
            dont_know=outcomes.count("dont_know"),
            skipped=outcomes.count("skipped"),
            complete=kb.complete,
            stop_reason=reason,
            knowledge=kb.percent,
            curve=tuple(self.curve),
            seconds=self.clock() - started,
            unusable=outcomes.count("unusable"),
            unanswered=outcomes.count("quit") + outcomes.count("withdrawn"),
        )
