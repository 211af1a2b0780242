"""Shared by the command-line tests: running the ``linegeo`` command, how a
clean failure looks, and what files a run left."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(sys.executable).with_name("linegeo")


def run_linegeo(*args, cwd=None, timeout=120):
    """The installed ``linegeo`` console script (else ``python -m
    linegeo.cli``) run with ``args`` as a real subprocess."""
    cmd = [str(SCRIPT)] if SCRIPT.exists() else [sys.executable, "-m", "linegeo.cli"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def assert_clean_failure(proc, status=None):
    """Exactly one stderr line 'linegeo: error: ...' with a message, no
    traceback anywhere, and a non-zero exit (``status`` when given)."""
    if status is None:
        assert proc.returncode != 0, proc.stdout
    else:
        assert proc.returncode == status, (proc.returncode, proc.stderr)
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("linegeo: error: ") and len(lines[0]) > len("linegeo: error: ") + 3
    assert "Traceback" not in proc.stderr + proc.stdout


def files_under(folder):
    """Every file below ``folder``, as sorted relative paths ([] if absent)."""
    folder = Path(folder)
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file()) if folder.exists() else []
