"""Run many fuzz cases in watched worker processes and report.

    python tests/fuzz/run.py --cases 10000 [--seed 1] [--jobs 2] [--cli-every 25] [--out build/fuzz]

Each worker runs its share of the case numbers in-process and says which
case it starts before it starts it, so when a worker dies (a crash, an
abort by AddressSanitizer or UBSan) or stops answering (a hang), the case
that did it is known: its file, description and the worker's last stderr
(the sanitizer report) are saved under ``--out``, and a new worker goes on
from the next case.  Every ``--cli-every``-th case also goes through the
``linegeo draw`` command, which must exit 0 or print exactly one
``linegeo: error:`` line and exit 2, writing nothing.

Exits 1 if any case ended in anything but a result or a ``LinegeoError``.
``make sanitize`` runs it with the sanitized extensions.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time
import traceback
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

#: what in a worker's stderr is a sanitizer's report
SANITIZER_MARKS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:", "UndefinedBehaviorSanitizer")


def _cli_case(case, folder: Path) -> str | None:
    """Run the case through ``linegeo draw``; None if it behaved, else what
    was wrong."""
    path = folder / f"cli{case.suffix}"
    path.write_bytes(case.data)
    out = folder / "cli-out"
    out.mkdir(exist_ok=True)
    cmd = [sys.executable, "-m", "linegeo.cli", "draw", str(path), "-o", str(out / "d.svg"), "--size", "160x120",
           "--hidden", case.hidden, "--crease-angle", str(case.crease_angle)] + (["--smooth"] if case.smooth else [])
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, errors="replace")
    except subprocess.TimeoutExpired:
        return "the command took over 120 s"
    left = sorted(p.name for p in out.iterdir())
    for p in out.iterdir():
        p.unlink()
    if proc.returncode == 0:
        return None if left == ["d.svg"] else f"exit 0 but wrote {left}"
    lines = proc.stderr.splitlines()
    if proc.returncode != 2 or len(lines) != 1 or not lines[0].startswith("linegeo: error: ") or left:
        return f"exit {proc.returncode}, wrote {left}, stderr: {proc.stderr[-2000:]!r}"
    return None


def worker(seed: int, numbers, cli_every: int, out: Path) -> int:
    """Run cases, announcing each on stdout: ``start N`` then ``done N
    outcome``.  A bug (an exception that is not a LinegeoError, a warning
    from numpy, a badly behaved command) is saved and reported as its
    outcome; the worker goes on."""
    from fuzz import harness, mutations

    warnings.simplefilter("error", RuntimeWarning)  # overflow and NaN arithmetic are bugs too
    folder = Path(tempfile.mkdtemp(prefix="linegeo-fuzz-"))
    for n in numbers:
        print(f"start {n}", flush=True)
        case = mutations.case(seed, n)
        try:
            outcome = harness.run_case(case, folder)
            if cli_every and n % cli_every == 0:
                wrong = _cli_case(case, folder)
                if wrong:
                    raise AssertionError(f"linegeo draw: {wrong}")
                outcome += "+cli"
        except Exception as exc:  # noqa: BLE001  (every other exception is what we look for)
            outcome = f"bug:{type(exc).__name__}"
            save(out, case, "bug", traceback.format_exc())
        print(f"done {n} {outcome}", flush=True)
    return 0


def save(out: Path, case, what: str, text: str):
    """Keep a failing case: its file and what happened, named by its number."""
    out.mkdir(parents=True, exist_ok=True)
    stem = out / f"{what}-{case.number}"
    stem.with_suffix(case.suffix).write_bytes(case.data)
    stem.with_suffix(".txt").write_text(f"{case.describe()}\n\n{text}")


def _pump(stream, q, tag):
    for line in stream:
        q.put((tag, line))
    q.put((tag, None))


def supervise(args) -> dict:
    """Run ``args.cases`` cases over ``args.jobs`` workers; restart a worker
    after the case that killed or hung it."""
    from fuzz import mutations

    out = Path(args.out)
    pending = {j: list(range(j, args.cases, args.jobs)) for j in range(args.jobs)}
    outcomes = collections.Counter()
    problems = []
    q: queue.Queue = queue.Queue()
    procs = {}

    serial = iter(range(1 << 62))

    def start(lane):
        """A worker for the lane's cases still to run; keyed by a number of
        its own, so lines from a killed worker are never taken for its
        successor's."""
        if not pending[lane]:
            return
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--seed", str(args.seed), "--cases",
               str(args.cases), "--jobs", str(args.jobs), "--lane", str(lane), "--first", str(pending[lane][0]),
               "--cli-every", str(args.cli_every), "--out", str(out)]
        err = tempfile.TemporaryFile(mode="w+", errors="replace")
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, text=True)
        key = next(serial)
        procs[key] = {"proc": proc, "err": err, "lane": lane, "current": None, "since": time.monotonic()}
        threading.Thread(target=_pump, args=(proc.stdout, q, key), daemon=True).start()

    def fail(key, what):
        info = procs.pop(key)
        info["proc"].kill()
        info["proc"].wait()
        info["err"].seek(0)
        err = info["err"].read()
        n = info["current"]
        case = mutations.case(args.seed, n)
        report = any(m in err for m in SANITIZER_MARKS)
        save(out, case, what, f"exit status {info['proc'].returncode}\n\n{err[-20000:]}")
        problems.append({"case": n, "what": what, "sanitizer_report": report, "describe": case.describe()})
        outcomes[what] += 1
        lane = info["lane"]
        pending[lane] = [m for m in pending[lane] if m > n]
        start(lane)

    for lane in range(args.jobs):
        start(lane)
    while procs:
        try:
            j, line = q.get(timeout=1.0)
        except queue.Empty:
            j, line = None, None
        now = time.monotonic()
        for k in list(procs):
            if procs[k]["current"] is not None and now - procs[k]["since"] > args.timeout:
                fail(k, "hang")
        if j is None or j not in procs:
            continue
        info = procs[j]
        if line is None:  # the worker's stdout closed: it ended
            info["proc"].wait()
            if info["current"] is not None or info["proc"].returncode != 0:
                if info["current"] is None:  # died between cases: blame the next
                    info["current"] = pending[info["lane"]][0] if pending[info["lane"]] else -1
                fail(j, "crash")
            else:
                info["err"].seek(0)
                err = info["err"].read()
                if any(m in err for m in SANITIZER_MARKS):
                    problems.append({"case": None, "what": "sanitizer report", "sanitizer_report": True,
                                     "describe": err[-4000:]})
                procs.pop(j)
            continue
        word, n, *rest = line.split()
        n = int(n)
        if word == "start":
            info["current"], info["since"] = n, now
        else:
            info["current"] = None
            lane = info["lane"]
            pending[lane] = [m for m in pending[lane] if m > n]
            outcome = rest[0]
            outcomes[outcome] += 1
            if outcome.startswith("bug"):
                problems.append({"case": n, "what": outcome, "sanitizer_report": False,
                                 "describe": mutations.case(args.seed, n).describe()})
    return {"outcomes": outcomes, "problems": problems}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--cli-every", type=int, default=25, help="every N-th case also through `linegeo draw` (0: none)")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds a case may take before it is a hang")
    ap.add_argument("--out", default="build/fuzz")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--lane", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--first", type=int, default=0, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        numbers = [n for n in range(args.lane, args.cases, args.jobs) if n >= args.first]
        return worker(args.seed, numbers, args.cli_every, Path(args.out))

    t0 = time.monotonic()
    result = supervise(args)
    seconds = time.monotonic() - t0
    outcomes, problems = result["outcomes"], result["problems"]
    ran = sum(outcomes.values())
    cli = sum(v for k, v in outcomes.items() if k.endswith("+cli"))
    print(f"fuzz: {ran} cases (seed {args.seed}), {cli} of them also through `linegeo draw`, in {seconds:.0f} s "
          f"on {args.jobs} workers")
    sanitized = "asan" in os.environ.get("LD_PRELOAD", "")
    print(f"extensions: {'sanitized (ASan + UBSan preloaded)' if sanitized else 'normal build'}")
    merged = collections.Counter()
    for k, v in outcomes.items():
        merged[k.removesuffix("+cli")] += v
    for k, v in sorted(merged.items(), key=lambda kv: -kv[1]):
        print(f"  {k:24s} {v:7d}")
    reports = sum(p["sanitizer_report"] for p in problems)
    print(f"problems: {len(problems)} (sanitizer reports: {reports})")
    for p in problems[:50]:
        print(f"  {p['what']}: {p['describe']}")
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "summary.json").write_text(json.dumps(
        {"cases": ran, "cli_cases": cli, "seed": args.seed, "seconds": round(seconds, 1), "sanitized": sanitized,
         "outcomes": dict(merged), "problems": problems}, indent=1))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
