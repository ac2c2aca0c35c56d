"""Query-selection strategies (Sec. 3.2 and 4.2) and the one tie-break chain.

A strategy is a small pure function `(candidates, kb) -> scores`: one score
per candidate, higher is better. Selection then applies the same chain to
every strategy, once: the highest score wins; ties go to the lower alpha (the
paper's human-confusion tie-break, Sec. 3.2.3); remaining ties go to a seeded
random choice. The seed comes from the scene seed, the strategy name and the
turn, through a stable hash (never Python's `hash`, which varies per process).

Strategies are found by name: the paper's four below and ours (`core.ours`),
then those registered in code with `register_strategy`, then the
`curiobot.strategies` entry-point group, so that a researcher's package can
add one without editing core/.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass, fields
from functools import cached_property
from importlib.metadata import entry_points

import numpy as np

from curiobot.core.errors import KnowledgeError
from curiobot.core.knowledge import KnowledgeBase
from curiobot.core.queries import Query

ENTRY_POINT_GROUP = "curiobot.strategies"


@dataclass(frozen=True, eq=False)
class Candidates:
    """One turn's candidate set as arrays, one entry per candidate.

    `type` is 0 for an object question and i + 1 for feature i; `target` is the
    object's index in the scene; `beta` holds exact numerators (divide by
    `denominator` = m^(n+1) for the paper's value); `gamma` is gamma(x);
    `seed` is this turn's seed for strategies that need randomness (so they
    stay pure functions). `gain` (labels the answer would add) and `kind` are
    computed on first use.
    """

    type: np.ndarray
    target: np.ndarray
    x: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    seed: int
    m: int
    n: int
    gain_source: Callable[[], np.ndarray] | None = None
    kind_source: Callable[[], np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.type)

    @property
    def denominator(self) -> int:
        return self.m ** (self.n + 1)

    @cached_property
    def kind(self) -> np.ndarray:
        """Kind codes (indices into core.queries.KINDS)."""
        if self.kind_source is None:
            raise KnowledgeError("these candidates carry no kinds")
        return self.kind_source()

    @cached_property
    def gain(self) -> np.ndarray:
        """Labels (|LS| + sum_i |LF_i|) each answer would add, with propagation."""
        if self.gain_source is None:
            raise KnowledgeError("these candidates carry no gain table")
        return self.gain_source()


Strategy = Callable[[Candidates, KnowledgeBase], np.ndarray]


def proposed(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
    """The paper's utility, Sec. 3.2.3: delta = beta * gamma, where

    beta = prod_i (|LF_i| / m) * (|LS| / m) after the answer (Sec. 3.2.1) and
    gamma = 0.5 * exp(-(x - 1) / 2) (Sec. 3.2.2). Scores use beta's integer
    numerators: the common factor m^-(n+1) changes no ranking.
    """
    return c.beta.astype(float) * c.gamma


def infogain(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
    """Information gain only (Sec. 4.2): beta = prod_i P(F_i) * P(S), as exact integers."""
    return c.beta


def unambiguity(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
    """Unambiguity only (Sec. 4.2): gamma = 0.5 * exp(-(x - 1) / 2)."""
    return c.gamma


def random_choice(c: Candidates, kb: KnowledgeBase) -> np.ndarray:
    """The baseline (Sec. 4.2): uniform over the candidates.

    Independent uniform scores make every candidate equally likely to be the
    highest; they come from the turn's seed, so the function stays pure.
    """
    return np.random.default_rng([c.seed, 0]).random(len(c))


BUILTINS: dict[str, Strategy] = {
    "proposed": proposed,
    "infogain": infogain,
    "unambiguity": unambiguity,
    "random": random_choice,
}
#: The four strategies of the paper's Sec. 4.2 (batch mode's default).
PAPER_STRATEGIES: tuple[str, ...] = ("proposed", "infogain", "unambiguity", "random")
_registered: dict[str, Strategy] = {}


def register_strategy(name: str, fn: Strategy, *, replace: bool = False) -> None:
    """Make a strategy available by name (for code; packages use the entry-point group)."""
    if not isinstance(name, str) or not name or any(ch.isspace() for ch in name):
        raise KnowledgeError(f"invalid strategy name {name!r}")
    if not callable(fn):
        raise KnowledgeError(f"strategy {name!r} is not callable")
    if not replace and (name in BUILTINS or name in _ours() or name in _registered):
        raise KnowledgeError(f"a strategy named {name!r} already exists")
    _registered[name] = fn


def _entry_points() -> dict[str, object]:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def strategy_names() -> tuple[str, ...]:
    """Every strategy name that `get_strategy` accepts."""
    names = dict.fromkeys([*BUILTINS, *_ours(), *_registered, *sorted(_entry_points())])
    return tuple(names)


def _ours() -> dict[str, Strategy]:
    from curiobot.core.ours import OURS  # deferred: ours builds on this module

    return OURS


def get_strategy(name: str) -> Strategy:
    """The strategy of a name; KnowledgeError lists the known names."""
    if name in _ours():
        return _ours()[name]
    if name in BUILTINS:
        return BUILTINS[name]
    if name in _registered:
        return _registered[name]
    ep = _entry_points().get(name)
    if ep is None:
        raise KnowledgeError(f"unknown strategy {name!r} (known: {', '.join(strategy_names())})")
    try:
        fn = ep.load()  # type: ignore[attr-defined]
    except Exception as exc:  # a third-party plug-in may fail in any way
        raise KnowledgeError(f"strategy {name!r} could not be loaded: {exc}") from None
    if not callable(fn):
        raise KnowledgeError(f"strategy {name!r} is not callable")
    return fn


# --- selection ----------------------------------------------------------------


def turn_seed(seed: int, strategy: str, turn: int) -> int:
    """A stable 63-bit seed from the scene seed, the strategy name and the turn."""
    digest = hashlib.blake2b(f"{seed}\x1f{strategy}\x1f{turn}".encode(), digest_size=8).digest()
    return int.from_bytes(digest, "big") >> 1


@dataclass(frozen=True, slots=True)
class Scored:
    """One ranked candidate: the paper's measures and the strategy's score.

    `beta` is the paper's value in [0, 1]; `beta_exact` its integer numerator
    over m^(n+1); `delta` = beta * gamma.
    """

    query: Query
    beta: float
    beta_exact: int
    gamma: float
    alpha: int
    delta: float
    x: int
    score: float


@dataclass(frozen=True, slots=True)
class Selection(Scored):
    """The chosen question (a ranked candidate: its measures), the strategy that chose it,
    how many candidates there were, and the top of the ranking ("why this question?")."""

    strategy: str
    candidates: int
    ranking: tuple[Scored, ...]

    @classmethod
    def of(
        cls, best: Scored, *, strategy: str, candidates: int, ranking: tuple[Scored, ...]
    ) -> Selection:
        measures = {f.name: getattr(best, f.name) for f in fields(Scored)}
        return cls(**measures, strategy=strategy, candidates=candidates, ranking=ranking)


def check_scores(scores: object, size: int, name: str) -> np.ndarray:
    """A strategy's output as a 1-D array of `size` comparable scores."""
    arr = np.asarray(scores)
    if arr.shape != (size,):
        raise KnowledgeError(f"strategy {name!r} returned {arr.shape} scores for {size} candidates")
    if arr.dtype.kind == "f" and np.isnan(arr).any():
        arr = np.where(np.isnan(arr), -np.inf, arr)
    return arr


def choose(scores: np.ndarray, alpha: np.ndarray, seed: int) -> int:
    """The tie-break chain: highest score, then lowest alpha, then a seeded random pick."""
    tie = np.flatnonzero(scores == scores.max())
    if len(tie) > 1:
        a = alpha[tie]
        tie = tie[a == a.min()]
    if len(tie) == 1:
        return int(tie[0])
    return int(tie[np.random.default_rng([seed, 1]).integers(len(tie))])


def top_indices(scores: np.ndarray, alpha: np.ndarray, chosen: int, k: int) -> list[int]:
    """The chosen candidate, then the best others by (score desc, alpha asc, index)."""
    size = len(scores)
    if k <= 1 or size <= 1:
        return [chosen]
    if scores.dtype == object or size <= 4 * k:
        pool = np.arange(size)
    else:
        # Everything at or above the k-th best score; a large tie there is cut
        # to the k lowest alphas (then indices) of the tie.
        kth = np.partition(scores, size - k)[size - k]
        above = np.flatnonzero(scores > kth)
        tie = np.flatnonzero(scores == kth)
        if len(tie) > k:
            tie = tie[np.lexsort((tie, alpha[tie]))[:k]]
        pool = np.concatenate([above, tie])
    order = sorted(
        (int(i) for i in pool if i != chosen),
        key=lambda i: (_neg(scores[i]), int(alpha[i]), i),
    )
    return [chosen, *order[: k - 1]]


def _neg(v: object) -> float | int:
    if isinstance(v, int | np.integer):
        return -int(v)
    f = float(v)  # type: ignore[arg-type]
    return -f if not math.isnan(f) else math.inf
