"""The researcher's entry point: one simulated conversation in one call.

`simulate` renders a truth scene, perceives it from its pixels, gives the
robot its initial knowledge, and runs the one conversation loop with a
strategy (a name or your own function) and a human (the simulated oracle, or
your own class). For many scenes at once, use `chat.batch.runner.run_batch`
(what `curiobot batch` runs). docs/api.md shows both.
"""

from __future__ import annotations

from collections.abc import Callable

from curiobot.chat.batch.config import BatchConfig, SceneTask
from curiobot.chat.batch.runner import Played, PreparedScene, play, prepare
from curiobot.chat.conversation import Human
from curiobot.core.strategies import Strategy
from curiobot.scenes.model import Scene

#: What one simulated conversation gave: the batch figures (`questions`,
#: `lower_bound`, `wrong_labels`, `complete`, the whole `result`) and everything
#: behind them (`summary`, `kb`, `records`, `human`).
Simulation = Played


def prepare_scene(truth: Scene, seed: int = 0) -> PreparedScene:
    """Render a truth scene and perceive it, as batch mode does."""
    return prepare(SceneTask("custom", len(truth.objects), seed), truth)


def simulate(
    truth: Scene,
    *,
    strategy: str | Strategy = "proposed",
    human: Callable[[Scene], Human] | None = None,
    knows: str | None = None,
    initial: int = 4,
    seed: int | None = None,
    structured: bool = False,
    noise: float = 0.0,
    dont_know: float = 0.0,
    guess_ambiguous: bool = False,
    reask: bool = False,
    verify: bool | None = None,
    max_level: int = 3,
    features: tuple[str, ...] = ("color", "shape"),
) -> Simulation:
    """One conversation about `truth` until the robot knows every label (or gives up).

    `human` builds the human from the truth scene (a class taking the scene
    will do); without it, the simulated oracle answers with the given `noise`,
    `dont_know` and `guess_ambiguous`. Initial knowledge: `knows` ("pink
    star, ...") or else `initial` objects of the scene drawn from `seed`
    (the scene's own seed when it has one). `verify` (default: on when noise
    or guessing is on) confirms every learned label by a second answer.
    `features` are what the robot learns: ("color", "shape", "size") adds size.
    """
    if seed is None:
        seed = truth.seed if truth.seed is not None else 0
    if verify is None:
        verify = noise > 0 or guess_ambiguous
    config = BatchConfig(
        initial=initial,
        knows=knows,
        structured=structured,
        noise=noise,
        dont_know=dont_know,
        guess_ambiguous=guess_ambiguous,
        reask=reask,
        max_level=max_level,
        verify=verify,
        features=features,
    )
    return play(prepare_scene(truth, seed), strategy, config, human=human)
