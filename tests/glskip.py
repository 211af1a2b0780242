"""An OpenGL context for the tests that render, or a skip of one line.

``linegeo.screen.create_context`` tries EGL on Linux and the platform's own
backend elsewhere (CGL on macOS, WGL on Windows); a machine with none of
them (a Windows or macOS CI runner without a GPU session, a Linux box
without libEGL) skips the rendering tests with the reason it gave, and runs
everything else.  The first failure is remembered, so the other modules do
not try again.
"""

import pytest

from linegeo.errors import LinegeoError
from linegeo.screen import create_context

_FAILED = []


def context_or_skip():
    """A new context (the caller releases it), or ``pytest.skip``."""
    if _FAILED:
        pytest.skip(_FAILED[0])
    try:
        return create_context()
    except LinegeoError as exc:
        _FAILED.append(f"no OpenGL context: {' '.join(str(exc).split())}")
        pytest.skip(_FAILED[0])


def require_context():
    """Skip unless a context can be made (for tests that render in a
    subprocess, e.g. ``linegeo compare``)."""
    context_or_skip().release()
