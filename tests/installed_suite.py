"""Run the suite against an installed linegeo (a wheel), not the source tree.

    python tests/installed_suite.py PROJECT [pytest arguments...]

copies PROJECT's tests/, data/ and pyproject.toml (what the tests read
beside them), never linegeo/ or viewer/, to a temporary folder and runs
pytest there, so ``import linegeo`` can only find the installed package.
cibuildwheel's test-command calls it (pyproject.toml); it runs on Linux,
macOS and Windows alike (no shell).  The exit status is pytest's.
"""

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def main(argv) -> int:
    if not argv:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    project, args = Path(argv[0]).resolve(), argv[1:]
    with tempfile.TemporaryDirectory(prefix="linegeo-installed-") as tmp:
        here = Path(tmp)
        shutil.copytree(project / "tests", here / "tests", ignore=shutil.ignore_patterns("__pycache__"))
        shutil.copytree(project / "data", here / "data")
        shutil.copy2(project / "pyproject.toml", here / "pyproject.toml")
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        code = ("import linegeo, sys; from pathlib import Path; "
                "sys.exit(Path(linegeo.__file__).resolve().is_relative_to(Path(sys.argv[1]).resolve()))")
        if subprocess.run([sys.executable, "-c", code, str(project)], cwd=here, env=env).returncode:
            print("installed_suite: linegeo is not installed, or comes from the source tree",
                  file=sys.stderr)
            return 2
        return subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", *args], cwd=here,
                              env=env).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
