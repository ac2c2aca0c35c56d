"""The robot's own lines (not its questions), from chat/data/phrases.toml.

Kept apart from the loop so that the wording is data and the loop is logic.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from curiobot.chat.messages import Summary
    from curiobot.core.knowledge import KnowledgeBase, Update


@cache
def _lines() -> dict[str, str]:
    data = tomllib.loads(files("curiobot.chat").joinpath("data/phrases.toml").read_text("utf-8"))
    return dict(data["lines"])


def line(key: str, **fields: Any) -> str:
    """One phrase from the data file, with its fields filled in."""
    return _lines()[key].format(**fields)


def percent(value: float) -> str:
    return f"{value:.0f}%"


def join_words(words: list[str], conjunction: str = "and") -> str:
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + f" {conjunction} " + words[-1]


def with_article(label: str, noun: bool) -> str:
    """A noun label with "a" or "an" ("a circle", "an octagon"); other labels as they are."""
    if not noun or not label:
        return label
    return ("an " if label[:1] in "aeiou" else "a ") + label


def known_summary(kb: KnowledgeBase) -> str:
    """What the robot knows at the start: first what it sees in this scene, then the rest.

    White and black (the background and outlines, known from the start) are
    not mentioned: they name nothing a person would teach.
    """
    known = kb.initial_summary()
    # What it was told, then what it recognises here from earlier sessions.
    labeled = (kb.label_of(i) for i in kb.labeled_objects)
    objects = list(dict.fromkeys([*known["objects"], *(o for o in labeled if o)]))
    in_objects = {w for o in objects for w in o.split()}
    loose = [
        label
        for f in kb.features
        for label in known.get(f"{f.name}s", ())
        if label not in in_objects
    ]
    words = objects + loose
    if not words:
        preknown = [
            label
            for i, f in enumerate(kb.features)
            for label in f.preknown
            if any(kb.feature_label_at(i, j) == label for j in range(kb.m))
        ]
        if preknown:
            what = join_words(preknown)
            return line("known_only_preknown", what=what, percent=percent(kb.percent))
        return line("known_nothing")
    here_labels = {kb.label_of(i) for i in kb.ids}
    here_labels |= {kb.feature_label(i, f.name) for i in kb.ids for f in kb.features}
    here = [w for w in words if w in here_labels]
    elsewhere = [w for w in words if w not in here_labels]
    if here:
        text = line("known_here", what=join_words(here), percent=percent(kb.percent))
    else:
        text = line("known_none_here", percent=percent(kb.percent))
    if elsewhere:
        text += " " + line("known_elsewhere", what=join_words(elsewhere))
    return text


@dataclass(frozen=True, slots=True)
class Learned:
    """What one answer taught, as the "Learned: ..." line says it (a view of an Update)."""

    #: The labels to name: a compositional object label stands for its features.
    labels: tuple[str, ...]
    #: Other objects that the same instances labeled.
    propagated: int
    #: Per feature learned (or "object" for a name of its own), how many other
    #: objects now have that label too: the instance is theirs as well.
    spread: tuple[tuple[str, int], ...] = ()

    @classmethod
    def of(cls, update: Update, kb: KnowledgeBase | None = None) -> Learned:
        labels = [label for feature, label in update.learned if feature != "object"]
        obj = update.object_label
        if obj:
            # A compositional label already says its features ("orange trapezoid").
            within = all(f" {label} " in f" {obj} " for label in labels)
            labels = [obj] if within else [*labels, obj]
        spread: list[tuple[str, int]] = []
        if kb is not None and update.propagated:
            j = kb.index_of(update.target)
            for feature, _ in update.learned:
                if feature == "object":
                    others = len(kb.combo_members(kb.combo_of(j))) - 1
                else:
                    i = kb.feature_index(feature)
                    others = int(kb.instance_sizes[i][int(kb.instances[i, j])]) - 1
                if others > 0:
                    spread.append((feature, others))
        return cls(tuple(labels), update.propagated, tuple(spread))

    @property
    def text(self) -> str:
        """ "Learned: orange trapezoid. I also know the color of 2 other objects now." """
        labels = list(self.labels)
        if not labels:
            return line("learned_nothing_new")
        said = " ".join(labels) if len(labels) <= 2 else join_words(labels)
        text = line("learned", labels=said)
        if self.spread:
            parts = [
                line("spread_one" if n == 1 else "spread_many", feature=_feature_word(f), n=n)
                for f, n in self.spread
            ]
            text += " " + line("spread", parts=join_words(parts))
        elif self.propagated:
            n = self.propagated
            text += " " + (line("implies_object") if n == 1 else line("implies_objects", n=n))
        return text


def _feature_word(feature: str) -> str:
    """How the learned line names a feature ("object": a name of its own)."""
    key = f"feature_{feature}"
    return line(key) if key in _lines() else feature


def conflict_lines(update: Update) -> list[str]:
    return [line("conflict", old=c.known, new=c.given, feature=c.feature) for c in update.conflicts]


def hint_for(text: str, expect: str) -> str:
    """A short, helpful answer to a reply the robot cannot use (to a question of `expect`)."""
    if not text.strip():
        return line("hint_empty")
    key = f"hint_{expect}"
    return line(key) if key in _lines() else line("hint_other")


def summary_line(summary: Summary) -> str:
    seconds = f"{summary.seconds:.0f} s" if summary.seconds >= 10 else f"{summary.seconds:.1f} s"
    text = line(
        "summary",
        questions=f"{summary.questions} question" + ("" if summary.questions == 1 else "s"),
        failed=summary.failed,
        ambiguous=summary.ambiguous,
        dont_know=summary.dont_know,
        skipped=summary.skipped,
        percent=percent(summary.knowledge),
        seconds=seconds,
    )
    # Questions withdrawn by /undo or /forget were the person's doing, not left open.
    if summary.unanswered - summary.withdrawn > 0:
        text += " " + line("summary_open")
    if summary.pointed == 1:
        text += " " + line("summary_pointed_one")
    elif summary.pointed > 1:
        text += " " + line("summary_pointed", n=summary.pointed)
    if summary.complete:
        text = line("summary_complete") + " " + text
    return text


def learned_list(labels: list[str]) -> str:
    """The end of a session: what it taught, in the order it was taught."""
    if not labels:
        return line("learned_list_none")
    return line("learned_list", labels=join_words(labels))


def indescribable(n: int) -> str:
    """Why the robot stops with objects left: no clear question names them."""
    return line("indescribable_one") if n == 1 else line("indescribable_many", n=n)


def undone(kb: KnowledgeBase) -> str:
    return line("undone", percent=percent(kb.percent))


def forgot(label: str, n: int) -> str:
    what = "1 instance" if n == 1 else f"{n} instances"
    return line("forgot", label=label, what=what)


def not_known(label: str) -> str:
    return line("not_known", label=label)


def cannot_forget(label: str, refusal: str, parts: tuple[str, ...] = ()) -> str:
    """Why /forget LABEL changed nothing (see KnowledgeBase.forget_refusal)."""
    if refusal == "preknown":
        return line("forget_preknown", label=label)
    if refusal == "composed" and parts:
        return line("forget_composed", label=label, parts=join_words([f'"{p}"' for p in parts]))
    return not_known(label)


def unknown_command(name: str) -> str:
    return line("unknown_command", name=name)


REASK = line("reask")
AMBIGUOUS_ACK = line("ambiguous_ack")
DONT_KNOW_ACK = line("dont_know_ack")
SKIPPED = line("skipped")
GIVE_UP = line("give_up")
ANSWER_HELP = line("answer_help")
NOTHING_TO_UNDO = line("nothing_to_undo")
FORGET_USAGE = line("forget_usage")
VERIFY_DENIED = line("verify_denied")
RETRACTED = line("retracted")
SMALL_TALK = line("small_talk")
SMALL_TALK_PERSON = line("small_talk_person")
VERIFY_CONFIRMED = line("verify_confirmed")
