"""One run at a time per output folder."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import BatchError

#: held (flock) while a run writes to the output folder
LOCK = ".linegeo-batch.lock"


class OutputLock:
    """An exclusive ``flock`` on OUTDIR while a run writes there (released
    by the system if the run is killed); no-op where flock is missing."""

    def __init__(self, outdir: Path):
        self.path, self.fd = Path(outdir) / LOCK, None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:
            return self
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(self.fd)
            self.fd = None
            raise BatchError(f"another linegeo batch is writing to {self.path.parent} "
                             "(wait for it to finish, or use another output folder)") from None
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            os.close(self.fd)  # closing releases the lock
