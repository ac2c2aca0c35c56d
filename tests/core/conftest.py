"""Core's test setup: its own hypothesis profile (no global state changed here).

Property tests apply it with `settings(parent=settings.get_profile(CORE_PROFILE))`,
so that they are derandomized in CI whatever profile another area loads.
"""

from __future__ import annotations

import sys
from pathlib import Path

from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).parent))

from _core_support import CORE_PROFILE

_common = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
settings.register_profile("curiobot-core-ci", derandomize=True, **_common)
settings.register_profile("curiobot-core-dev", **_common)
assert settings.get_profile(CORE_PROFILE) is not None
