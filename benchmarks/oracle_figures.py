"""The visibility accuracy figures: the dense-oracle protocol of
tests/test_visibility.py (26 tilted cameras, perspective and orthographic,
every piece sampled each 0.5 px and each sample ray-cast), printed as a
table of the disagreeing share of the drawn length, for QI counted in full
and for visible-or-hidden (``max_qi=1``, which ``linegeo draw`` uses).

    python benchmarks/oracle_figures.py
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from test_visibility import PROTOCOL, run_protocol  # noqa: E402


def main():
    print("| mesh | contours | QI | total disagreement | worst view | hidden share |")
    print("|---|---|---|---:|---:|---:|")
    for name in PROTOCOL:
        # counted in full, and visible-or-hidden (max_qi=1, as `linegeo draw` asks)
        for smooth, max_qi in ((False, None), (False, 1), (True, None)):
            fraction, worst, _, hidden, _ = run_protocol(name, smooth, max_qi)
            print(f"| {name} | {'smooth' if smooth else 'mesh'} | {'full' if max_qi is None else '<= 1'} "
                  f"| {fraction:.4%} | {worst:.4%} | {hidden:.1%} |")


if __name__ == "__main__":
    main()
