"""Our strategy (`cover`) and the confirmation policy for noisy humans (chat.batch.verify)."""

from __future__ import annotations

import numpy as np

from curiobot.chat.batch.config import BatchConfig, SceneTask
from curiobot.chat.batch.runner import initial_objects, prepare
from curiobot.chat.batch.verify import VerifyingEngine
from curiobot.chat.conversation import Conversation, Policy, Robot
from curiobot.chat.messages import Reply
from curiobot.chat.sim.human import SimulatedHuman, parse_of
from curiobot.chat.sim.oracle import Oracle
from curiobot.core import ours
from curiobot.core.answer import Answer
from curiobot.core.bound import lower_bound
from curiobot.core.engine import Engine
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.strategies import get_strategy
from curiobot.nlu import Parse


def test_cover_is_registered_and_in_all() -> None:
    from curiobot.chat.cli.batch import strategies_from

    assert get_strategy("cover") is ours.cover
    assert strategies_from("all") == ("proposed", "infogain", "unambiguity", "random", "cover")


def test_every_answer_to_cover_lowers_the_bound_by_one() -> None:
    """Where cover ends at the bound, each of its questions was unambiguous and cut it by one."""
    at_bound = 0
    for seed in range(6):
        prepared = prepare(SceneTask("random", 20, seed))
        kb = KnowledgeBase.from_scene(
            prepared.perceived, known_objects=initial_objects(prepared, 4)
        )
        engine = Engine(kb, "cover", seed=seed)
        start = lower_bound(kb)
        steps = []
        while (selection := engine.ask()) is not None:
            before = lower_bound(kb)
            t = prepared.truth.object(prepared.to_truth[selection.query.target])
            wants = selection.query.type
            engine.tell(
                Answer.of(
                    color=t.color if wants in ("object", "color") else None,
                    shape=t.shape if wants in ("object", "shape") else None,
                )
            )
            steps.append((selection.x, before - lower_bound(kb)))
        assert kb.complete
        if len(steps) == start:
            at_bound += 1
            assert steps == [(1, 1)] * start
    assert at_bound >= 5


class OneLie:
    """The oracle, except that its first answer names the wrong color."""

    def __init__(self, oracle: Oracle) -> None:
        self.inner = SimulatedHuman(oracle, structured=True)
        self.lied: tuple[int, str] | None = None

    def observe(self, line) -> None:  # type: ignore[no-untyped-def]
        self.inner.observe(line)

    def act(self) -> Reply | None:
        reply = self.inner.act()
        last = self.inner.replies[-1]
        if self.lied is None and last.outcome == "answered" and last.labels and last.labels.color:
            wrong = "green" if last.labels.color != "green" else "red"
            self.lied = (int(last.target or 0), wrong)
            meant = dict(parse_of(last).features) | {"color": wrong}
            return Reply(wrong, Parse("answer", features=tuple(meant.items())))
        return reply


def test_a_wrong_answer_is_caught_and_relabeled() -> None:
    prepared = prepare(SceneTask("random", 12, 4))
    kb = KnowledgeBase.from_scene(prepared.perceived, known_objects=initial_objects(prepared, 4))
    engine = VerifyingEngine(Engine(kb, "cover", seed=4))
    human = OneLie(Oracle(prepared.truth, np.random.default_rng(1)))
    summary = Conversation(Robot(engine), policy=Policy(reask=False)).run(human)
    assert human.lied is not None
    assert summary.complete
    for pid, tid in prepared.to_truth.items():
        truth = prepared.truth.object(tid)
        assert kb.label_of(pid) == f"{truth.color} {truth.shape}"
    assert engine.relabeled == 1
    # The lie cost confirmation questions: at least one per learned instance, plus the recount.
    assert engine.posed >= lower_bound(
        KnowledgeBase.from_scene(prepared.perceived, known_objects=initial_objects(prepared, 4))
    )
    assert summary.questions == engine.engine.questions + engine.posed


def test_verification_without_noise_keeps_every_label() -> None:
    prepared = prepare(SceneTask("random", 20, 9))
    from curiobot.chat.batch.runner import play

    plain = play(prepared, "proposed", BatchConfig(structured=True))
    checked = play(prepared, "proposed", BatchConfig(structured=True, verify=True))
    assert checked.result.wrong_labels == plain.result.wrong_labels == 0
    assert checked.result.relabeled == 0 and checked.result.unverified == 0
    assert checked.result.questions == plain.result.questions + checked.result.verifications
    assert checked.result.complete
