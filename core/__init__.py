"""Core: what the robot knows, which questions it can ask, and which it asks next.

It implements Sections 3 to 3.2 of the paper: the knowledge base
K = <S, LS, US, LF, UF> over a perceived scene, candidate queries with self,
local and global context at levels 1 to 3, the measures beta, gamma, alpha and
delta, the query-selection strategies, and the knowledge update. It never reads
ground-truth labels: its input is a `curiobot.scenes.PerceivedScene`.
"""

from curiobot.core.answer import Answer
from curiobot.core.bound import lower_bound
from curiobot.core.engine import Engine, Update
from curiobot.core.errors import KnowledgeError
from curiobot.core.features import COLOR, DEFAULT_FEATURES, FEATURES, SHAPE, SIZE, FeatureType
from curiobot.core.knowledge import Conflict, KnowledgeBase
from curiobot.core.memory import Memory
from curiobot.core.queries import Context, LocalItem, Query
from curiobot.core.strategies import (
    Scored,
    Selection,
    get_strategy,
    register_strategy,
    strategy_names,
)

__all__ = [
    "COLOR",
    "DEFAULT_FEATURES",
    "FEATURES",
    "SHAPE",
    "SIZE",
    "Answer",
    "Conflict",
    "Context",
    "Engine",
    "FeatureType",
    "KnowledgeBase",
    "KnowledgeError",
    "LocalItem",
    "Memory",
    "Query",
    "Scored",
    "Selection",
    "Update",
    "get_strategy",
    "lower_bound",
    "register_strategy",
    "strategy_names",
]
