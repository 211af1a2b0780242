"""Run the suite in an environment of the newest releases and say what
broke: which installed packages moved past the lock, and which tests fail.

Run by ``make test-latest`` inside its throwaway copy of the tree (by hand,
as an early warning; CI runs the locked set-up).  Exits 1 when a test fails.
"""

import argparse
import re
import subprocess
import sys
from importlib.metadata import distributions
from pathlib import Path

from packaging.markers import Marker
from packaging.utils import canonicalize_name


def locked_versions(lock: Path) -> dict:
    """``{name: version}`` of the lock's pins that apply to this Python."""
    pins = {}
    for line in lock.read_text().splitlines():
        spec, _, marker = line.partition(";")
        m = re.fullmatch(r"\s*([A-Za-z0-9._-]+)(?:\[[^]]*\])?==(\S+)\s*", spec)
        if m and (not marker.strip() or Marker(marker.strip()).evaluate()):
            pins[canonicalize_name(m.group(1))] = m.group(2)
    return pins


def moved(pins: dict) -> list:
    """``(name, locked, installed)`` of every installed package whose
    version is not the locked one (locked None: not in the lock)."""
    out = []
    for dist in distributions():
        name = canonicalize_name(dist.metadata["Name"])
        if name != "linegeo" and pins.get(name) != dist.version:
            out.append((name, pins.get(name), dist.version))
    return sorted(set(out))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lock", type=Path, required=True)
    ap.add_argument("pytest_args", nargs="*", default=["-n", "2", "-q", "-p", "no:cacheprovider"])
    args = ap.parse_args(argv)

    changes = moved(locked_versions(args.lock))
    proc = subprocess.run([sys.executable, "-m", "pytest", "-rf", *args.pytest_args], text=True,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    sys.stdout.write(proc.stdout)
    failed = [line.split()[1] for line in proc.stdout.splitlines() if line.startswith(("FAILED ", "ERROR "))]

    print("\n== make test-latest ==")
    print(f"{len(changes)} packages differ from {args.lock}:")
    for name, locked, now in changes:
        print(f"  {name:28s} {locked or '(not locked)':>14s} -> {now}")
    if proc.returncode == 0:
        print("every test passes with the newest releases: `make lock` may take them")
    else:
        print(f"{len(failed)} tests broke with the newest releases (pytest exit {proc.returncode}):")
        for test in failed:
            print(f"  {test}")
    return 0 if proc.returncode == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
