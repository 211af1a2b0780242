"""Checks shared by the command-line tests: how a clean failure looks and
what files a run left."""

from pathlib import Path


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
