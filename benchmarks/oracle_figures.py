"""The visibility accuracy figures: the dense-oracle protocol of
tests/test_visibility.py (26 tilted cameras, perspective and orthographic,
every piece sampled each 0.5 px and each sample ray-cast), printed as a
table of the disagreeing share of the drawn length.

    python benchmarks/oracle_figures.py
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from test_visibility import PROTOCOL, run_protocol  # noqa: E402


def main():
    print("| mesh | contours | total disagreement | worst view | hidden share |")
    print("|---|---|---:|---:|---:|")
    for name in PROTOCOL:
        for smooth in (False, True):
            fraction, worst, _, hidden, _ = run_protocol(name, smooth)
            print(f"| {name} | {'smooth' if smooth else 'mesh'} | {fraction:.4%} | {worst:.4%} | {hidden:.1%} |")


if __name__ == "__main__":
    main()
