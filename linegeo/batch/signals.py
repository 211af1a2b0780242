"""Signals: Ctrl-C and SIGTERM stop a run cleanly, a pool worker removes the
temporary files of the unit it is drawing, and workers die with their
parent."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

from .unit import draw_mesh

_UNIT = {"active": False, "interrupted": False}


def worker_init(parent: int):
    """The initializer of a pool worker; ``parent`` is the run's process id."""
    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)
    import trimesh.exchange.load  # noqa: F401  (imports paid once per worker, not in the first mesh's load time)

    from .. import draw, load, svg  # noqa: F401
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
        if os.getppid() != parent:  # the parent died before prctl
            os._exit(1)


def _on_signal(signum, frame):
    # Raise once inside a unit, so its ``finally`` blocks remove temporary
    # files; idle workers ignore Ctrl-C (the parent shuts them down) and exit
    # on SIGTERM.
    if not _UNIT["active"]:
        if signum == signal.SIGTERM:
            os._exit(128 + signum)
        return
    if not _UNIT["interrupted"]:
        _UNIT["interrupted"] = True
        raise KeyboardInterrupt if signum == signal.SIGINT else SystemExit(128 + signum)


def pool_unit(unit):
    """What a pool worker runs: ``draw_mesh``, interruptible."""
    _UNIT.update(active=True, interrupted=False)
    try:
        return draw_mesh(unit)
    except SystemExit:  # SIGTERM (or the parent died): temporaries are gone, leave
        os._exit(143)
    finally:
        _UNIT["active"] = False


@contextlib.contextmanager
def children_ignore_sigint():
    """Ignore SIGINT while child processes start: they inherit that and keep
    it (pool workers until ``worker_init``, Dask workers for good), so Ctrl-C
    reaches the run alone, which stops the workers, and no worker prints a
    traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


@contextlib.contextmanager
def sigterm_interrupts():
    """A job scheduler's SIGTERM stops the run as Ctrl-C does (in the main
    thread; elsewhere signals cannot be handled)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_term(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        if old is not None:  # None: a handler not set from Python, which cannot be put back
            signal.signal(signal.SIGTERM, old)
