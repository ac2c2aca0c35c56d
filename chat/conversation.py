"""One steppable conversation for every use of curiobot.

In the shape of ParlAI's worlds: `start()` gives the robot's first lines (what
it knows, its first question), `receive(reply)` takes one human turn and gives
the lines it causes (what was learned, the next question), and `done` says
when the conversation is over. Nothing in it waits for a person, so a web
page or an asyncio server can step it, one request per reply, with no thread.

`run(human)` is the small driver that the chat, replay and batch share: it
hands each batch of lines to a `Human` and asks it for the next reply. Who
the human is decides the use:

- chat: a keyboard human (prompt_toolkit) or a piped human (plain lines);
- replay: a scripted human reading a transcript;
- batch and the chat's --oracle demo: the simulated human (chat.sim).

Everything that happens also goes to the observers (terminal display, JSONL
log, transcript recorder, knowledge-file saver) as it happens, so the loop
itself prints nothing. Slash commands come from one registry
(chat.commands): the conversation's own (/skip, /quit, /undo, /forget) and
those its observers bring. Policies such as re-asking after "which one?" are
settings (`Policy`), not forks.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np

from curiobot.chat import phrases
from curiobot.chat.commands import Command, Commands
from curiobot.chat.messages import (
    Pointing,
    QuestionRecord,
    Reply,
    RobotLine,
    Summary,
    answer_of,
    claims_of,
    target_referent,
)

if TYPE_CHECKING:
    from curiobot.chat.repair import Aside, Check, Repair
    from curiobot.core.answer import Answer
    from curiobot.core.claims import Claim, Scope
    from curiobot.core.knowledge import KnowledgeBase, Update
    from curiobot.core.queries import Query
    from curiobot.core.strategies import Selection
    from curiobot.nlu import Parse, Parser


# --------------------------------------------------------------------------- what it needs


class ConversationEngine(Protocol):
    """What the conversation needs of an engine (core.engine.Engine, or a wrapper of it
    such as chat.batch.verify.VerifyingEngine)."""

    @property
    def kb(self) -> KnowledgeBase: ...
    @property
    def questions(self) -> int: ...
    @property
    def stop_reason(self) -> str | None: ...
    @property
    def reading(self) -> str: ...
    @property
    def can_undo(self) -> bool: ...

    def ask(self, *, target: int | None = None, avoid: Sequence[int] = ()) -> Selection | None: ...
    def point(self, query: Query) -> Selection | None: ...
    def tell(self, answer: Answer) -> Update: ...
    def repeat(self, *, if_still_asked: bool = False) -> Selection | None: ...
    def withdraw(self) -> None: ...
    def fail(self, outcome: str) -> None: ...
    def undo(self) -> bool: ...
    def forget(self, label: str) -> int: ...
    def indescribable(self) -> tuple[int, ...]: ...


class Human(Protocol):
    """Anyone who answers the robot: keyboard, pipe, script or simulated human."""

    def observe(self, line: RobotLine) -> None:
        """Hear one robot utterance."""

    def act(self) -> Reply | None:
        """Reply to the robot; None means the human has gone (end of input)."""


class Observer(Protocol):
    """Watches a conversation: display, log, recorder, knowledge saver."""

    def commands(self) -> Sequence[Command]: ...
    def on_line(self, line: RobotLine) -> None: ...
    def on_reply(self, reply: Reply) -> None: ...
    def on_record(self, record: QuestionRecord) -> None: ...
    def on_persist(self, conversation: Conversation) -> None: ...
    def on_knowledge(self, conversation: Conversation) -> None: ...
    def on_end(self, conversation: Conversation, summary: Summary) -> None: ...


class QuietObserver:
    """An observer that ignores everything; subclass and override what you need."""

    def commands(self) -> Sequence[Command]:
        """Slash commands this observer adds to the conversation's registry."""
        return ()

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

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        pass


class Robot:
    """The learner: asks with the engine, listens with the NLU."""

    def __init__(self, engine: ConversationEngine, parser: Parser | None = None) -> None:
        self.engine = engine
        self._parser = parser

    @property
    def parser(self) -> Parser:
        if self._parser is None:
            from curiobot.nlu import load_parser  # deferred: spaCy loads once, on first use

            self._parser = load_parser()
        return self._parser

    def understand(self, reply: Reply, expect: str, question: str | None = None) -> Parse:
        """The parse of a reply to a question of type `expect` ("object" or a feature).

        The question's own text goes to the parser too: labels the reply
        repeats from it ("the one below the cross is red") describe landmarks,
        not the target, and only the question tells them apart.
        """
        if reply.parse is not None:
            return reply.parse
        return self.parser.parse(reply.text, expect=expect, question=question)


# --------------------------------------------------------------------------- policy and loop


@dataclass(frozen=True, slots=True)
class Policy:
    """Conversation settings that differ between chat, replay and batch."""

    #: After "which one?", ask about the same target again (chat: on; batch: off).
    reask: bool = True
    #: Replies the robot cannot use before it gives up on the question (0 = never);
    #: without a limit, a human who keeps saying "hello" would hold the robot forever.
    max_unusable: int = 3
    #: Ask before learning a doubtful answer (chat.repair): a label that conflicts
    #: with one held, a word in no vocabulary, a name that fits several labels
    #: (chat and replay: on; batch: off, where the noise policy does the checking).
    confirm: bool = True
    #: When words fail, mark the object in the picture and ask about "the object I
    #: marked": after a second "which one?" about it, and for an object no clear
    #: question can name (chat: on; batch: off, it has no picture to show).
    point: bool = False


@dataclass
class _Turn:
    """The question pending: what was asked, when, and how many replies it has had."""

    selection: Selection
    reask: bool
    asked_at: float
    unusable: int = 0
    #: When the last reply came, before it was parsed (a first parse may wait for spaCy).
    replied_at: float | None = None
    #: An answer waiting on checks (chat.repair), while the robot asks them.
    repair: Repair | None = None
    #: Why the robot marked the target in the picture (see QuestionRecord.pointed).
    pointed: str | None = None
    #: Rows of the checks settled so far, written after the question's own row, so
    #: that the log follows the turns: the question and its reply, then each check.
    check_rows: list[QuestionRecord] = field(default_factory=list)
    #: When the check now pending was asked (its row's time).
    check_asked_at: float | None = None


#: `_respond`'s outcome while the robot asks checks about an answer (chat.repair).
_CHECKING = "checking"


class ConversationOver(RuntimeError):
    """A reply was handed to a conversation that has ended."""


class Conversation:
    """The world: a robot and its observers, stepped one human turn at a time."""

    def __init__(
        self,
        robot: Robot,
        observers: Sequence[Observer] = (),
        policy: Policy | None = None,
        *,
        clock: Callable[[], float] = time.time,
    ) -> None:
        self.robot = robot
        self.observers = tuple(observers)
        self.policy = policy if policy is not None else Policy()
        self.clock = clock
        self.records: list[QuestionRecord] = []
        self._question_rows = 0
        self.curve: list[float] = []
        self.quit_requested = False
        self.last_selection: Selection | None = None
        self.summary: Summary | None = None
        self.commands = Commands(self._own_commands())
        for obs in self.observers:
            for command in obs.commands():
                self.commands.add(command)
        self._turn: _Turn | None = None
        self._started: float | None = None
        self._out: list[RobotLine] = []
        self._unusable_replies = 0
        self._command_text = ""
        #: "which one?" replies by target, and targets a pointed question failed on.
        self._which_one: dict[int, int] = {}
        self._point_declined: set[int] = set()
        #: Labels the answers taught, in order (the end of a session lists them).
        self._taught: list[str] = []
        #: Each object's label when the conversation started, for "What I learned".
        self._labels_at_start: dict[int, str | None] = {}
        #: Objects skipped since the knowledge last changed: /skip asks about others.
        self._skipped: list[int] = []

    @property
    def engine(self) -> ConversationEngine:
        return self.robot.engine

    @property
    def done(self) -> bool:
        """Whether the conversation is over (complete, out of questions, or the human left)."""
        return self.summary is not None

    @property
    def pending(self) -> Selection | None:
        """The question waiting for a reply, if any."""
        return None if self._turn is None else self._turn.selection

    # ---- output

    def say(self, kind: str, text: str, view: object = None) -> None:
        """Say one line: the observers see it now, the human with this step's lines."""
        line = RobotLine(kind, text, view)
        self._out.append(line)
        for obs in self.observers:
            obs.on_line(line)

    def _lines(self) -> list[RobotLine]:
        out, self._out = self._out, []
        return out

    def persist(self) -> None:
        """The knowledge changed: observers keep it now, before the robot acknowledges it
        (an answer the robot said it learned is on disk)."""
        for obs in self.observers:
            obs.on_persist(self)

    def knowledge_changed(self) -> None:
        """The knowledge changed and was acknowledged (the display redraws its bar)."""
        for obs in self.observers:
            obs.on_knowledge(self)

    # ---- steps

    def start(self) -> list[RobotLine]:
        """Begin: what the robot knows, and its first question (or the end)."""
        if self._started is not None:
            raise ConversationOver("the conversation has already started")
        self._started = self.clock()
        kb = self.engine.kb
        self._labels_at_start = {oid: kb.label_of(oid) for oid in kb.ids}
        self.curve.append(kb.percent)
        self.say("known", phrases.known_summary(self.engine.kb))
        self._next(None)
        return self._lines()

    def receive(self, reply: Reply) -> list[RobotLine]:
        """One human turn: an answer, a command, or anything else; the lines it causes."""
        turn = self._turn
        if turn is None or self.done:
            raise ConversationOver("no question is waiting for a reply")
        turn.replied_at = self.clock()
        for obs in self.observers:
            obs.on_reply(reply)
        text = reply.text.strip()
        if text.startswith("/") and reply.parse is None:
            self._command_text = text
            outcome = self._command(text)
        elif turn.repair is not None:
            outcome = self._check_reply(turn, reply)
        else:
            query = turn.selection.query
            parse = self.robot.understand(reply, query.type, query.text)
            outcome = self._respond(turn, reply.text, parse)
            if outcome == _CHECKING:
                return self._lines()
            if outcome is None:
                turn.unusable += 1
                self._unusable_replies += 1
                limit = self.policy.max_unusable
                if limit and turn.unusable >= limit:
                    self._fail(turn, reply.text, parse, "unusable")
                    self.say("ack", phrases.GIVE_UP)
                    outcome = "unusable"
        if outcome == _CHECKING:
            return self._lines()  # a check asked: the question waits on its reply
        if outcome is not None:
            self._resolved(turn, outcome)
        return self._lines()

    def leave(self) -> list[RobotLine]:
        """The human has gone (end of input): end as after /quit."""
        turn = self._turn
        if turn is None or self.done:
            raise ConversationOver("no question is waiting for a reply")
        self.quit_requested = True
        self._fail(turn, None, None, "quit")
        self._resolved(turn, "quit")
        return self._lines()

    def interrupt(self) -> list[RobotLine]:
        """Wind up after an interrupt (Ctrl-C, SIGTERM): the summary and the observers'
        on_end, so that knowledge is saved and a recording written. The pending
        question is left unrecorded: nobody answered or declined it."""
        if self.done:
            return self._lines()
        self.quit_requested = True
        if self._turn is not None:
            self._flush_checks(self._turn)  # the checks that were answered happened
        self._turn = None
        if self._started is None:
            self._started = self.clock()
        self._finish()
        return self._lines()

    # ---- the driver

    def run(self, human: Human) -> Summary:
        """Step the conversation with a human until it is done.

        An interrupt (Ctrl-C, SIGTERM) is not the human leaving: the session is
        wound up (`interrupt`) and the KeyboardInterrupt raised again, for the
        command to stop with 130 or 143. A human who leaves by a key press at
        the prompt returns None from `act` instead.
        """
        try:
            lines = self.start()
            while True:
                for line in lines:
                    human.observe(line)
                if self.done:
                    break
                reply = human.act()
                lines = self.leave() if reply is None else self.receive(reply)
        except KeyboardInterrupt:
            for line in self.interrupt():
                human.observe(line)
            raise
        assert self.summary is not None
        return self.summary

    # ---- inside a step

    def _next(
        self, reask_target: int | None, *, avoid: tuple[int, ...] = (), announce: bool = True
    ) -> None:
        """Pose the next question (about another object than those in `avoid` if there
        is one), or end the conversation."""
        if self.quit_requested:
            self._finish()
            return
        selection = self.engine.ask(target=reask_target, avoid=avoid)
        if selection is None and reask_target is not None:
            # No other question about that object (the human reading bars every
            # wording of a failed question): show it, where pointing is on; else
            # move on to another.
            # (after "which one?": no clearer words for it; after a reply about other
            # objects: no clear words for it left)
            said = "point_no_clearer" if announce else "point_indescribable"
            why = "which_one" if announce else "indescribable"
            if self._point_at(reask_target, why, said):
                return
            selection = self.engine.ask()
        if selection is None:
            if not self._point_at_indescribable():
                self._finish()
            return
        reask = selection.query.target == reask_target
        self.last_selection = selection
        if reask and announce:
            self.say("reask", phrases.REASK)
        self.say("question", selection.query.text)
        self._turn = _Turn(selection, reask, self.clock())

    def _resolved(self, turn: _Turn, outcome: str) -> None:
        self._turn = None
        self.curve.append(self.engine.kb.percent)
        target = turn.selection.query.target
        if outcome == "retracted":
            self._repeat(turn)  # the reply was taken back: the same question again
            return
        if outcome == "redirected" and self._repeat(turn, if_still_asked=True):
            return  # the reply was about other objects: the same question, if it stands
        if outcome == "redirected":
            self.engine.withdraw()  # its words no longer fit: other words for the object
        if turn.pointed is not None and outcome not in ("answered", "redirected"):
            self._point_declined.add(target)  # pointing did not help: never again
        elif outcome == "ambiguous" and self._point_after_which_one(turn):
            return
        redirected = outcome == "redirected"  # the reply was about other objects: ask again
        again = (
            outcome == "ambiguous" and self.policy.reask and turn.pointed is None
        ) or redirected
        # /skip: "another one, please", not the same object in other words.
        if outcome == "skipped":
            self._skipped.append(target)
        elif outcome == "answered":
            self._skipped.clear()
        avoid = tuple(self._skipped) if outcome == "skipped" else ()
        self._next(target if again else None, avoid=avoid, announce=not redirected)

    def _repeat(self, turn: _Turn, *, if_still_asked: bool = False) -> bool:
        """Pose the pending question once more, as it was (its reply was taken back, or
        was about other objects); with `if_still_asked`, only if its words still fit.
        False when it was not posed."""
        if self.quit_requested:
            self._finish()
            return True
        selection = self.engine.repeat(if_still_asked=if_still_asked)
        if selection is None:
            if not if_still_asked:
                self._finish()  # out of questions
            return not if_still_asked
        self.last_selection = selection
        self.say("question", selection.query.text)
        self._turn = _Turn(selection, True, self.clock(), pointed=turn.pointed)
        return True

    # ---- pointing (Policy.point): the observers draw the mark, the loop asks

    def point(self, target: int, type_: str, why: str, said: str | None = None) -> bool:
        """Mark `target` in the picture and ask about "the object I marked".

        The "point" line carries a `Pointing` view for the display (which draws
        the mark) and the log; the question is posed and counted like any
        other. `said` is the phrase that says why (phrases.toml, "point_<why>"
        by default). False when the run is over (the engine poses no more
        questions).
        """
        selection = self.engine.point(_pointed_query(target, type_))
        if selection is None:
            return False
        self.last_selection = selection
        self.say("point", phrases.line(said or f"point_{why}"), Pointing(target, why))
        self.say("question", selection.query.text)
        # After "which one?" it is a re-ask about the same object; else a first question.
        self._turn = _Turn(selection, why == "which_one", self.clock(), pointed=why)
        return True

    def point_at_pending(self) -> bool:
        """/point: mark the pending question's object; the question itself stands."""
        turn = self._turn
        if turn is None:
            return False
        target = turn.selection.query.target
        turn.pointed = turn.pointed or "asked"
        self.say("point", phrases.line("point_asked"), Pointing(target, "asked"))
        return True

    def _point_after_which_one(self, turn: _Turn) -> bool:
        """A second "which one?" about one object: show it instead of saying it again."""
        target = turn.selection.query.target
        self._which_one[target] = self._which_one.get(target, 0) + 1
        if not self.policy.point or self._which_one[target] < 2 or self.quit_requested:
            return False
        return self.point(target, turn.selection.query.type, "which_one")

    def _point_at(self, target: int, why: str, said: str) -> bool:
        """Point at an object words failed for, unless pointing is off or failed on it."""
        if not self.policy.point or self.quit_requested or target in self._point_declined:
            return False
        return self.point(target, "object", why, said)

    def _point_at_indescribable(self) -> bool:
        """No clear question is left: point at an object no words can name, if any."""
        if not self.policy.point or self.quit_requested:
            return False
        if self.engine.stop_reason != "no_candidates":
            return False
        stuck = [t for t in self.engine.indescribable() if t not in self._point_declined]
        return bool(stuck) and self.point(stuck[0], "object", "indescribable")

    def _finish(self) -> None:
        if not self.quit_requested and self.engine.stop_reason == "no_candidates":
            stuck = self.engine.indescribable()
            if stuck:
                self.say("indescribable", phrases.indescribable(len(stuck)))
        summary = self._summary()
        self.summary = summary
        self.say("learned_list", phrases.learned_list(self._learned_here()))
        self.say("summary", phrases.summary_line(summary))
        for obs in self.observers:
            obs.on_end(self, summary)

    def _learned_here(self) -> list[str]:
        """The labels objects of this scene hold now and did not at the start.

        In the order they were taught, then those that came with them (a color
        that spread, an instance relabeled after a confirmation); a label that
        /undo, /forget or a relabel took back is not among them.
        """
        kb = self.engine.kb
        now = [kb.label_of(oid) for oid in kb.ids]
        new = [
            w
            for oid, w in zip(kb.ids, now, strict=True)
            if w is not None and w != self._labels_at_start.get(oid)
        ]
        ordered = [w for w in self._taught if w in new] + new
        return list(dict.fromkeys(ordered))

    def _respond(self, turn: _Turn, text: str, parse: Parse) -> str | None:
        """Act on what a reply says; None means the question still stands."""
        query = turn.selection.query
        intent = parse.intent
        if query.is_verification:
            verdict = self._verification_reply(turn, text, parse)
            if verdict is not None:
                return verdict
        if intent == "answer":
            features = self.engine.kb.features
            answer = answer_of(parse, features)
            claims = claims_of(parse, features)
            if not answer.is_empty or claims or parse.needs_question:
                return self._answered(turn, text, parse, answer, claims)
        if intent == "clarify":
            self._fail(turn, text, parse, "ambiguous")
            self.say("ack", phrases.AMBIGUOUS_ACK)
            return "ambiguous"
        if intent == "dont_know":
            self._fail(turn, text, parse, "dont_know")
            self.say("ack", phrases.DONT_KNOW_ACK)
            return "dont_know"
        if intent == "quit":
            self.quit_requested = True
            self._fail(turn, text, parse, "quit")
            return "quit"
        if intent == "help":
            self.say("help", phrases.ANSWER_HELP)
            return None
        if parse.small_talk:
            # "my favourite colour is blue", "I love hearts": about the person, not the scene
            self.say("ack", phrases.SMALL_TALK_PERSON if parse.about_person else phrases.SMALL_TALK)
            self.say("question", query.text)
            return None
        self.say("hint", phrases.hint_for(text, query.type))
        return None

    def _scope(self, turn: _Turn) -> Scope:
        """The objects a reply to this turn's question may refer to (core.claims.Scope)."""
        from curiobot.core.claims import Scope, landmarks_of

        query = turn.selection.query
        target = query.target
        previous = next(
            (
                r.selection.query.target
                for r in reversed(self.records)
                if r.outcome == "answered" and r.check is None
                and r.selection.query.target != target
            ),
            None,
        )  # fmt: skip
        return Scope(target, previous, landmarks_of(self.engine.kb, query))

    def _answered(
        self, turn: _Turn, text: str, parse: Parse, answer: Answer, claims: Sequence[Claim] = ()
    ) -> str | None:
        """Teach the engine a reply to the pending question, and say what it taught;
        first ask about anything doubtful in it (chat.repair), if the policy says so."""
        if not self.policy.confirm or turn.selection.query.is_verification:
            if answer.is_empty:
                self.say("hint", phrases.hint_for(text, turn.selection.query.type))
                return None
            return self._teach(turn, text, parse, answer)
        from curiobot.chat import repair

        turn.repair = repair.plan(
            self.engine.kb, self._scope(turn), answer, parse, text, claims, target_referent(parse)
        )
        return self._ask_or_settle(turn)

    def _ask_or_settle(self, turn: _Turn) -> str | None:
        pending = turn.repair
        assert pending is not None
        if pending.checks:
            turn.check_asked_at = self.clock()
            self.say("check", pending.current.text)
            return _CHECKING
        return self._settled(turn, pending)

    def _teach(self, turn: _Turn, text: str, parse: Parse, answer: Answer) -> str:
        update = self.engine.tell(answer)
        self.persist()
        self._record(turn, text, parse, "answered")
        learned = phrases.Learned.of(update, self.engine.kb)
        self._taught.extend(w for w in learned.labels if w not in self._taught)
        if turn.selection.query.is_verification and not learned.labels:
            self.say("ack", phrases.VERIFY_CONFIRMED)
        else:
            self.say("learned", learned.text, learned)
        for conflict in phrases.conflict_lines(update):
            self.say("conflict", conflict)
        self.knowledge_changed()
        return "answered"

    def _check_reply(self, turn: _Turn, reply: Reply) -> str | None:
        """A reply to a check (chat.repair): settle it, ask the next, or teach the reply.

        Each settled check is a row of the event log (outcome "confirmed" or
        "denied", and the `check` it settled), written after the question's own
        row. A denied conflict or hedge withdraws the whole reply; "no, it's
        green" is then a reply of its own to the question, planned afresh.
        """
        from curiobot.chat import repair

        pending = turn.repair
        assert pending is not None
        check = pending.current
        expect = "object" if check.feature == "object" else check.feature
        parse = self.robot.understand(reply, expect, check.text)
        said, label = repair.verdict(check, parse, reply.text)
        if said == "unclear":
            pending.unclear += 1
            self._unusable_replies += 1
            limit = self.policy.max_unusable
            if not limit or pending.unclear < limit:
                if check.kind == repair.CHOICE:
                    options = phrases.join_words(list(check.choices), "or")
                    self.say("hint", phrases.line("check_choice_unclear", options=options))
                else:
                    self.say("hint", phrases.line("check_unclear"))
                return None
            said = "no"  # no clear yes after several tries: learn nothing doubtful
        outcome = "confirmed" if said == "yes" else "denied"
        self._check_row(turn, reply.text, parse, outcome, check, pending.text)
        pending.checks.pop(0)
        pending.unclear = 0
        if said == "yes":
            if check.kind in (repair.CONFLICT, repair.CORRECTION):
                assert check.instance is not None
                old = check.known or ""
                pending.relabels.append(
                    (check.feature, check.instance, check.given or "", old, check.about)
                )
            elif check.kind == repair.HEDGE:
                pass  # the labels stand as said
            elif check.feature == "object":
                pending.object = label
            elif label is not None:
                pending.features[check.feature] = label
            return self._ask_or_settle(turn)
        if check.kind in repair.WITHDRAWING:
            pending.withdrawn = True
            pending.checks.clear()
            fresh = self._fresh_reply(turn, reply.text, parse)
            if fresh is not None:
                # "no, it's green": that is the reply now, checked like any other (its
                # question's row holds it; the check's row, the reply it withdrew)
                turn.repair = fresh
                return self._ask_or_settle(turn)
            return self._settled(turn, pending)
        if (
            check.kind in (repair.CHOICE, repair.NEW_WORD)
            and label
            and label not in parse.new_words
        ):
            # "neither, it's a rectangle", "no, just pink": none of those, and what it is
            key = "object" if check.feature == "object" else check.feature
            if key == "object":
                pending.object = label
            else:
                pending.features[key] = label
            return self._ask_or_settle(turn)
        self._refused(check)
        return self._ask_or_settle(turn)

    def _fresh_reply(self, turn: _Turn, text: str, parse: Parse) -> Repair | None:
        """A denial that says what it is instead ("no, it's pink"), as a reply of its own."""
        from curiobot.chat import repair
        from curiobot.core.answer import Answer

        kb = self.engine.kb
        found = answer_of(parse, kb.features)
        # Only labels it knows: a new word beside a "no" is no answer ("no, looking closer
        # it's not"), and asking about it would be a check about a check.
        answer = Answer(
            tuple(p for p in found.features if p[1] not in parse.new_words),
            None if found.object in parse.new_words else found.object,
        )
        if answer.is_empty:
            return None
        target = turn.selection.query.target
        if all(kb.feature_label(target, f) == label for f, label in answer.features) and (
            answer.object is None or answer.object == kb.label_of(target)
        ):
            return None  # "no, it's pink", as the robot holds: nothing new, ask again
        return repair.plan(kb, self._scope(turn), answer, parse, text)

    def _refused(self, check: Check) -> None:
        from curiobot.chat import repair

        if check.kind == repair.NEW_WORD:
            self.say("ack", phrases.line("check_word_refused", word=check.given))
        elif check.kind == repair.CORRECTION:
            self.say("ack", phrases.line("check_correction_refused"))
        else:
            self.say("ack", phrases.line("check_choice_refused"))

    def _retract(self, turn: _Turn, pending: Repair) -> None:
        """The person took a reply back: its question row says so, then its checks'."""
        self._record(turn, pending.text, pending.parse, "retracted")
        self.say("ack", phrases.RETRACTED)

    def _settled(self, turn: _Turn, pending: Repair) -> str | None:
        """Every check is settled: relabel what was confirmed, teach the rest, in one step."""
        turn.repair = None
        kb = self.engine.kb
        if pending.withdrawn:
            self._retract(turn, pending)
            return "retracted"
        answer = pending.answer()
        if not pending.teaches:
            self._ignored_lines(pending)
            # Nothing to learn (a word or a choice refused, a correction declined): the
            # question still stands, and its checks' rows wait for its own.
            self.say("question", turn.selection.query.text)
            return None
        from curiobot.chat.repair import object_name
        from curiobot.core.answer import Answer

        names = {obj: object_name(kb, obj) for *_, obj in pending.relabels if obj is not None}
        with kb.step():
            for feature, instance, label, old, about in pending.relabels:
                if not old and about is not None:
                    kb.apply(about, Answer.of(**{feature: label}))  # "the last one was green"
                else:
                    kb.relabel(feature, instance, label)
            update = None if answer.is_empty else self.engine.tell(answer)
            asides = [(aside, self._learn_aside(aside)) for aside in pending.asides]
        self.persist()
        outcome = "answered" if update is not None else "redirected"
        self._record(turn, pending.text, pending.parse, outcome)
        for feature, instance, label, old, about in pending.relabels:
            if about is None:
                n = int(kb.instance_sizes[kb.feature_index(feature)][instance])
                key = "relabeled_one" if n == 1 else "relabeled_many"
                self.say("learned", phrases.line(key, feature=feature, label=label, old=old, n=n))
        for about, before in names.items():
            # One line per object corrected: "the blue rectangle is a grey square now"
            changed = [(f, k) for f, k, _, _, o in pending.relabels if o == about]
            touched = np.zeros(kb.m, dtype=bool)
            for feature, instance in changed:
                touched |= kb.instances[kb.feature_index(feature)] == instance
            n = int(touched.sum())
            now = object_name(kb, about)
            self._taught.extend(w for w in (kb.label_of(about),) if w and w not in self._taught)
            after = phrases.with_article(now, True)
            key = "corrected_one" if n == 1 else "corrected_many"
            self.say("learned", phrases.line(key, name=before, now=after, n=n))
        if update is not None and (update.learned or not pending.relabels):
            learned = phrases.Learned.of(update, kb)
            self._taught.extend(w for w in learned.labels if w not in self._taught)
            self.say("learned", learned.text, learned)
            for conflict in phrases.conflict_lines(update):
                self.say("conflict", conflict)
        for aside, (learned_labels, kept) in asides:
            if learned_labels:
                noun = any(f in ("shape", "object") for f, _ in aside.labels)
                said = phrases.with_article(" ".join(learned_labels), noun)
                self.say("learned", phrases.line("also_learned", words=aside.words, labels=said))
            for given, known in kept:
                self.say(
                    "conflict",
                    phrases.line("also_kept", words=aside.words, given=given, known=known),
                )
        self._ignored_lines(pending)
        self.knowledge_changed()
        return "answered" if update is not None else "redirected"

    def _learn_aside(self, aside: Aside) -> tuple[list[str], list[tuple[str, str]]]:
        """Learn what a reply said of another object: the labels learned, and the
        (given, known) pairs kept because the object holds another label by now."""
        from curiobot.core.answer import Answer

        kb = self.engine.kb
        j = kb.index_of(aside.object)
        fresh: dict[str, str] = {}
        kept: list[tuple[str, str]] = []
        learned: list[str] = []
        for feature, label in aside.labels:
            if feature == "object":
                fresh["object"] = label
                continue
            known = kb.feature_label_at(kb.feature_index(feature), j)
            if known is None:
                fresh[feature] = label
            elif known != label:
                kept.append((label, known))
        if fresh:
            obj = fresh.pop("object", None)
            update = kb.apply(aside.object, Answer.of(object=obj, **fresh))
            learned = [label for feature, label in update.learned]
            self._taught.extend(w for w in learned if w not in self._taught)
        return learned, kept

    def _ignored_lines(self, pending: Repair) -> None:
        for words in dict.fromkeys(pending.ignored):
            self.say("ack", phrases.line("also_ignored", words=words))

    def _verification_reply(self, turn: _Turn, text: str, parse: Parse) -> str | None:
        """A reply to a yes/no verification question ("Is the color of ... red?").

        "yes" answers with the labels asked about; a bare "no" denies them
        (the engine hears the outcome "denied" and asks again); "no, it's
        blue" is an answer like any other, so None leaves it to the usual path.
        """
        from curiobot.core.answer import Answer

        if not answer_of(parse, self.engine.kb.features).is_empty:
            return None
        if parse.polarity == "yes":
            asserted = Answer.of(**dict(turn.selection.query.asserted))
            return self._answered(turn, text, parse, asserted)
        if parse.polarity == "no":
            self._fail(turn, text, parse, "denied")
            self.say("ack", phrases.VERIFY_DENIED)
            return "denied"
        return None

    def _command(self, text: str) -> str | None:
        name, _, argument = text[1:].partition(" ")
        command = self.commands.get(name.lower())
        if command is None:
            self.say("info", phrases.unknown_command(name.lower()))
            return None
        return command.run(self, argument.strip())

    def withdraw(self, outcome: str, change: Callable[[], object] | None = None) -> str:
        """End the pending question without an answer: a command's doing ("skipped",
        "withdrawn", "quit"). The record keeps the command as it was typed.

        `change` is the command's own change of the knowledge (/undo, /forget):
        it runs once the engine has let go of the question and before the
        record is made, so that the record's knowledge is the knowledge after it.
        """
        assert self._turn is not None, "a command runs while a question is pending"
        if outcome == "quit":
            self.quit_requested = True
        self.engine.fail(outcome)
        if change is not None:
            change()
        self._record(self._turn, self._command_text, None, outcome)
        return outcome

    def _fail(self, turn: _Turn, reply: str | None, parse: Parse | None, outcome: str) -> None:
        self.engine.fail(outcome)
        self._record(turn, reply, parse, outcome)

    def _record(
        self,
        turn: _Turn,
        reply: str | None,
        parse: Parse | None,
        outcome: str,
    ) -> None:
        """The question's own row, then the rows of the checks its reply led to."""
        now = self.clock() if turn.replied_at is None else turn.replied_at
        self._emit(self._row(turn, reply, parse, outcome, turn.asked_at, now))
        self._flush_checks(turn)

    def _check_row(
        self,
        turn: _Turn,
        reply: str,
        parse: Parse | None,
        outcome: str,
        check: Check,
        answer: str,
    ) -> None:
        """Keep a settled check's row until its question's row is written. Its `check`
        holds the check and the reply it was about (`answer`)."""
        asked = turn.check_asked_at if turn.check_asked_at is not None else turn.asked_at
        now = self.clock() if turn.replied_at is None else turn.replied_at
        row = self._row(turn, reply, parse, outcome, asked, now, check)
        turn.check_rows.append(replace(row, check={**(row.check or {}), "answer": answer}))

    def _flush_checks(self, turn: _Turn) -> None:
        for row in turn.check_rows:
            self._emit(row)
        turn.check_rows.clear()

    def _row(
        self,
        turn: _Turn,
        reply: str | None,
        parse: Parse | None,
        outcome: str,
        asked_at: float,
        now: float,
        check: Check | None = None,
    ) -> QuestionRecord:
        return QuestionRecord(
            number=0,
            selection=turn.selection,
            reask=turn.reask,
            reply=reply,
            parse=parse,
            outcome=outcome,
            knowledge=self.engine.kb.percent,
            asked_at=asked_at,
            latency=None if reply is None else now - asked_at,
            semantics=self.engine.reading,
            check=None if check is None else check.to_json(),
            pointed=turn.pointed,
        )

    def _emit(self, record: QuestionRecord) -> None:
        """Number a row and hand it on: a question's row gets the next number, a check's
        row the number of the question whose reply it checked (written just before)."""
        if record.check is None:
            self._question_rows += 1
        record = replace(record, number=self._question_rows)
        self.records.append(record)
        for obs in self.observers:
            obs.on_record(record)

    def _summary(self) -> Summary:
        outcomes = [r.outcome for r in self.records]
        kb = self.engine.kb
        if kb.complete:
            reason = "complete"
        elif self.quit_requested:
            reason = "quit"
        else:
            reason = self.engine.stop_reason or "no_candidates"
        assert self._started is not None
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
            seconds=self.clock() - self._started,
            unusable=outcomes.count("unusable"),
            unanswered=outcomes.count("quit") + outcomes.count("withdrawn"),
            unusable_replies=self._unusable_replies,
            pointed=sum(1 for r in self.records if r.pointed is not None),
            withdrawn=outcomes.count("withdrawn"),
        )

    # ---- the conversation's own commands

    def _own_commands(self) -> tuple[Command, ...]:
        return (
            Command("skip", _skip),
            Command("point", _point),
            Command("undo", _undo),
            Command("forget", _forget, complete=_forgettable),
            Command("quit", _quit),
        )


def _skip(conversation: Conversation, argument: str) -> str:
    outcome = conversation.withdraw("skipped")
    conversation.say("ack", phrases.SKIPPED)
    return outcome


def _point(conversation: Conversation, argument: str) -> None:
    conversation.point_at_pending()


def _pointed_query(target: int, type_: str) -> Query:
    """The question about a marked object: no context, a wording of its own (phrases.toml)."""
    from curiobot.core.queries import Context, Query, templates

    word = templates().types.get(type_, type_)
    text = phrases.line("pointed_question", type=word)
    return Query(type_, target, Context((), (), None), 0, 1, text, "pointed")


def _quit(conversation: Conversation, argument: str) -> str:
    return conversation.withdraw("quit")


def _undo(conversation: Conversation, argument: str) -> str | None:
    engine = conversation.engine
    if not engine.can_undo:
        conversation.say("info", phrases.NOTHING_TO_UNDO)
        return None
    # The question may name what is undone, so it is withdrawn, then re-chosen.
    outcome = conversation.withdraw("withdrawn", engine.undo)
    conversation.persist()
    conversation.say("info", phrases.undone(engine.kb))
    conversation.knowledge_changed()
    return outcome


def _forget(conversation: Conversation, argument: str) -> str | None:
    label = " ".join(argument.lower().split())
    kb = conversation.engine.kb
    if not label:
        conversation.say("info", phrases.FORGET_USAGE)
        return None
    refusal = kb.forget_refusal(label)
    if refusal is not None or label not in kb.known_labels():
        parts = kb.composition_parts(label)
        conversation.say("info", phrases.cannot_forget(label, refusal or "unknown", parts))
        return None
    forgotten: list[int] = []
    outcome = conversation.withdraw(
        "withdrawn", lambda: forgotten.append(conversation.engine.forget(label))
    )
    conversation.persist()
    conversation.say("info", phrases.forgot(label, forgotten[0]))
    conversation.knowledge_changed()
    return outcome


def _forgettable(conversation: Conversation) -> list[str]:
    """What /forget can take: known labels, not white and black, not "red circle"."""
    kb = conversation.engine.kb
    return [label for label in kb.known_labels() if kb.forget_refusal(label) is None]
