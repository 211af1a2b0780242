"""Shared settings for the linegeo tests.

Hypothesis runs a modest number of examples with no deadline (the first
call of a test also pays for imports), so the whole suite stays fast.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "linegeo",
    max_examples=int(os.environ.get("LINEGEO_HYPOTHESIS_EXAMPLES", "25")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("linegeo")
