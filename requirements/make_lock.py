"""Write requirements/lock.txt: every package version, direct and
transitive, that the README's set-up installs.

uv resolves pyproject.toml (with the extras the Makefile installs) and
requirements/build.in once for every Python from 3.10 up and every
platform ("universal"), so one file serves Python 3.10-3.13; where the
newest release differs by Python (numpy, scipy) it holds one pin per range,
with an environment marker that pip reads.  The header says what made it.

    make lock        # (runs this with a pinned uv)
"""

import argparse
import datetime
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--uv", default="uv", help="the uv executable")
    ap.add_argument("--extras", default="test,viewer,vtk,plot,dask")
    ap.add_argument("-o", "--output", default=str(ROOT / "requirements" / "lock.txt"))
    ap.add_argument("--python", default="3.10", help="the oldest Python the lock must serve")
    args = ap.parse_args(argv)

    cmd = [args.uv, "pip", "compile", "pyproject.toml", "requirements/build.in", "--universal",
           "--python-version", args.python, "--upgrade", "--no-header", "--quiet"]
    for extra in filter(None, args.extras.split(",")):
        cmd += ["--extra", extra]
    body = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    uv_version = subprocess.run([args.uv, "--version"], check=True, capture_output=True, text=True).stdout.strip()
    header = [
        "# The locked set-up: every package the Makefile installs, direct and transitive,",
        "# used as pip constraints (-c).  Regenerate with `make lock`; do not edit by hand.",
        f"# Made on {datetime.date.today().isoformat()} by {uv_version} on Python {platform.python_version()},",
        f"# {platform.system()} {platform.machine()}, resolved for Python >= {args.python} on every platform",
        f"# (tested on Linux x86-64 with Python 3.10-3.13); extras: {args.extras}.",
        "",
    ]
    out = Path(args.output).resolve()
    out.write_text("\n".join(header) + body)
    print(f"wrote {out}: {sum(1 for line in body.splitlines() if '==' in line)} pins")


if __name__ == "__main__":
    sys.exit(main())
