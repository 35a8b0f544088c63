"""Shared fixtures and hypothesis profiles.

The default profile (CI) is modest and derandomized, so a run is reproducible and a
landing never depends on luck; ``HYPOTHESIS_PROFILE=thorough`` explores with fresh random
examples (1000 per test where a test does not set its own count, 10,000 per fuzzer in
``tests/test_fuzz.py``: see ``tests/fuzzing.py``)::

    HYPOTHESIS_PROFILE=thorough python -m pytest tests/test_fuzz.py
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).parent))

settings.register_profile(
    "default", max_examples=60, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", max_examples=1000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
