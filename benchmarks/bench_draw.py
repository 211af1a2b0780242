"""Whole-process ``linegeo draw`` on ~1.3M-face meshes: wall time and peak
memory, against Blender 3.4's Freestyle and Line Art on the same OBJ and
camera, in one run.

    python benchmarks/bench_draw.py [--mesh noisy,rough,spheres3] [--tools linegeo,freestyle,lineart]
                                    [--repeat 3] [--timeout 600] [--mem-gb 16] [--linegeo-lines KINDS]

Every tool runs as a subprocess under ``/usr/bin/time -v`` (Maximum resident
set size, Elapsed wall clock) and ``prlimit --as`` (an address-space cap of
``--mem-gb``); a watchdog also kills the process group if its summed RSS
passes the cap or the timeout.  The meshes are written once as OBJ with
trimesh into ``benchmarks/.cache/`` and every tool reads that same file.

linegeo:   linegeo draw MESH.obj -o out.svg --eye --target --fov --size WxH --crease-angle 30 --json
Freestyle: blender -b --factory-startup --debug-freestyle --python freestyle_svg.py -- MESH ... --crease 150
Line Art:  blender -b --factory-startup --python lineart_dump.py -- MESH ... --crease 150 [--no-bake]
(Blender's crease angle is 180 minus ours.)  On ``spheres3`` (three crossing
noisy spheres, 983,040 faces, one 'o' each) linegeo draws its intersection
lines by default and Line Art gets ``--source scene --types
contour,crease,material,intersection``.  The Blender scripts are the
peer scripts in /work/shared/peers/blender/ (``--peers``), used unchanged.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

MESHES = {"noisy": "noisy_sphere", "rough": "rough_sphere", "spheres3": "three_spheres"}

#: Line Art's options on the scene of three objects: each 'o' an object, intersections on
SCENE_LINEART = ["--source", "scene", "--types", "contour,crease,material,intersection"]


def mesh_obj(name, subdivisions, cache):
    """The benchmark mesh as OBJ in ``cache`` (written once, with trimesh;
    the three spheres of ``meshes.three_spheres``, subdivision 7, with one
    ``o`` per sphere)."""
    if name == "spheres3":
        return scene_obj(cache)
    path = cache / f"{MESHES[name]}_s{subdivisions}.obj"
    if not path.exists():
        import trimesh

        import meshes

        V, F = getattr(meshes, MESHES[name])(subdivisions)
        cache.mkdir(parents=True, exist_ok=True)
        text = trimesh.exchange.obj.export_obj(trimesh.Trimesh(V, F, process=False), include_normals=False,
                                               include_texture=False, include_color=False, digits=10)
        tmp = path.with_suffix(".obj.tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return path


def scene_obj(cache):
    import numpy as np

    import meshes

    path = cache / "three_spheres_s7.obj"
    if not path.exists():
        V, F, objects = meshes.three_spheres(7)
        cache.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".obj.tmp")
        with open(tmp, "w") as f:
            np.savetxt(f, V, fmt="v %.10g %.10g %.10g")
            for i in range(int(objects.max()) + 1):  # one per sphere
                f.write(f"o sphere{i}\n")
                np.savetxt(f, F[objects == i] + 1, fmt="f %d %d %d")
        tmp.replace(path)
    return path


# --------------------------------------------------------------------------- running


def _pgroup_rss_kb(pgid):
    """Summed VmRSS (kB) of every process in process group ``pgid``."""
    total = 0
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                stat = f.read()
            if int(stat.rsplit(")", 1)[1].split()[2]) != pgid:
                continue
            with open(f"/proc/{d}/status") as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        total += int(line.split()[1])
                        break
        except (OSError, ValueError, IndexError):
            continue
    return total


def _parse_time_v(text):
    out = {}
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    if m:
        out["maxrss_kb"] = int(m.group(1))
    m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", text)
    if m:
        parts = [float(x) for x in m.group(1).split(":")]
        s = 0.0
        for p in parts:
            s = s * 60 + p
        out["elapsed_s"] = s
    m = re.search(r"Exit status: (\d+)", text)
    if m:
        out["exit_status"] = int(m.group(1))
    m = re.search(r"Command terminated by signal (\d+)", text)
    if m:
        out["signal"] = int(m.group(1))
    return out


def run_measured(cmd, log_path, timeout, mem_gb):
    """Run ``cmd`` under ``/usr/bin/time -v`` and ``prlimit --as``; returns a dict
    with wall_s, maxrss_mb, ok, why (if not ok) and the log text."""
    cap = int(mem_gb * 1024 ** 3)
    full = ["/usr/bin/time", "-v", "prlimit", f"--as={cap}", "--"] + [str(c) for c in cmd]
    log_path.parent.mkdir(parents=True, exist_ok=True)
    state = {"peak_kb": 0, "killed": None}
    t0 = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(full, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)

        def watch():
            while proc.poll() is None:
                rss = _pgroup_rss_kb(proc.pid)
                state["peak_kb"] = max(state["peak_kb"], rss)
                el = time.perf_counter() - t0
                why = None
                if rss > cap // 1024:
                    why = f"RSS {rss / 1024 ** 2:.1f} GB over the {mem_gb:g} GB cap"
                elif el > timeout:
                    why = f"timeout {timeout:g} s"
                if why:
                    state["killed"] = (why, el, rss)
                    try:
                        os.killpg(proc.pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
                    return
                time.sleep(0.25)

        th = threading.Thread(target=watch, daemon=True)
        th.start()
        proc.wait()
        th.join()
    wall_outer = time.perf_counter() - t0
    text = log_path.read_text(errors="replace")
    tv = _parse_time_v(text)
    res = {"cmd": full, "log": str(log_path), "text": text,
           "wall_s": tv.get("elapsed_s", wall_outer),
           "maxrss_mb": max(tv.get("maxrss_kb", 0), state["peak_kb"]) / 1024.0,
           "watch_peak_mb": state["peak_kb"] / 1024.0, "rc": proc.returncode}
    if state["killed"]:
        why, el, rss = state["killed"]
        peak = max(rss, state["peak_kb"]) / 1024 ** 2
        res.update(ok=False, wall_s=el, why=f"killed at {peak:.1f} GB after {el:.0f} s ({why})")
    elif proc.returncode != 0 or tv.get("exit_status", 0) != 0 or "signal" in tv:
        sig = tv.get("signal")
        hint = ""
        if re.search(r"MemoryError|bad_alloc|Cannot allocate memory|out of memory|Malloc returns null",
                     text, re.I):
            hint = ", out of memory under the address-space cap"
        res.update(ok=False, why=(f"died (signal {sig}{hint}) at {res['maxrss_mb'] / 1024:.1f} GB after "
                                  f"{res['wall_s']:.0f} s" if sig else
                                  f"failed (exit {tv.get('exit_status', proc.returncode)}{hint}) at "
                                  f"{res['maxrss_mb'] / 1024:.1f} GB after {res['wall_s']:.0f} s"))
    else:
        res.update(ok=True, why="")
    return res


# --------------------------------------------------------------------------- tools


def linegeo_cmd(obj, out, a):
    exe = Path(sys.executable).with_name("linegeo")
    base = [str(exe)] if exe.exists() else [sys.executable, "-m", "linegeo.cli"]
    lines = ["--lines", a.linegeo_lines] if a.linegeo_lines else []
    return base + ["draw", obj, "-o", f"{out}.svg", f"--eye={a.eye}", f"--target={a.target}",
                   "--fov", str(a.fov), "--size", f"{a.width}x{a.height}",
                   "--crease-angle", str(a.crease_angle), "--json", f"{out}.json", "--up", "0,0,1",  # as Blender's
                   *lines]


def blender_cmd(script, obj, out, a, extra=()):
    return [a.blender, "-b", "--factory-startup", "--python-exit-code", "1", *extra,
            "--python", str(Path(a.peers) / script), "--", obj,
            "--eye", a.eye, "--target", a.target, "--fov", str(a.fov), "--width", str(a.width),
            "--height", str(a.height), "--crease", str(180.0 - a.crease_angle), "--out", out]


def peer_summary(text):
    m = re.search(r"\[peer\] SUMMARY (.*)", text)
    return json.loads(m.group(1)) if m else {}


def fs_stages(log, peers):
    """Freestyle's own stage timings from its --debug-freestyle log (parse_fs_log.py)."""
    parser = Path(peers) / "parse_fs_log.py"
    if not parser.exists():
        return {}
    try:
        r = subprocess.run([sys.executable, str(parser), log], capture_output=True, text=True, timeout=60)
        return json.loads(r.stdout)
    except (subprocess.SubprocessError, ValueError):
        return {}


def run_once(tool, mesh, obj, a, i):
    """Run ``tool`` on ``mesh`` once (run ``i``), measured."""
    outdir = Path(a.cache) / "out"
    logs = Path(a.cache) / "logs"
    tag = f"{tool}_{mesh}"
    prefix = str(outdir / (tag + "_"))
    if tool == "linegeo":
        cmd = linegeo_cmd(obj, outdir / tag, a)
    elif tool == "freestyle":
        cmd = blender_cmd("freestyle_svg.py", obj, prefix, a, ["--debug-freestyle"])
    else:
        cmd = blender_cmd("lineart_dump.py", obj, prefix, a) + (["--no-bake"] if not a.lineart_bake else [])
        if mesh == "spheres3":
            cmd += SCENE_LINEART
    outdir.mkdir(parents=True, exist_ok=True)
    r = run_measured(cmd, logs / f"{tag}_{i}.log", a.timeout, a.mem_gb)
    if tool == "linegeo" and r["ok"]:
        try:
            r["json"] = json.loads((outdir / f"{tag}.json").read_text())
        except (OSError, ValueError):
            r["json"] = {}
    elif tool != "linegeo":
        r["summary"] = peer_summary(r["text"])
        if tool == "freestyle":
            r["stages"] = fs_stages(r["log"], a.peers)
    return r


def run_rounds(mesh, obj, tools, a):
    """Every tool's runs on ``mesh``, in rounds (one run of each tool per
    round, in turn), so that a slow or fast spell of this shared machine
    falls on all of them alike.  linegeo runs ``--repeat`` times, each
    Blender tool ``--peer-repeat`` times; a tool whose run died runs no
    more."""
    reps = {t: a.repeat if t == "linegeo" else a.peer_repeat for t in tools}
    runs = {t: [] for t in tools}
    for i in range(max(reps.values())):
        for tool in tools:
            if i >= reps[tool] or (runs[tool] and not runs[tool][-1]["ok"]):
                continue
            r = run_once(tool, mesh, obj, a, i)
            runs[tool].append(r)
            print(f"  {tool:9s} {mesh}: run {i + 1}/{reps[tool]}: {r['wall_s']:.2f} s, {r['maxrss_mb']:.0f} MB"
                  f"{'' if r['ok'] else ' -- ' + r['why']}", flush=True)
    return runs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--mesh", default="noisy,rough", help="comma-separated: noisy, rough, spheres3 (three objects "
                    "that cross: intersection lines in both linegeo and Line Art)")
    ap.add_argument("--tools", default="linegeo,lineart,freestyle", help="comma-separated: linegeo, lineart, freestyle")
    ap.add_argument("--repeat", type=int, default=3, help="runs of linegeo on each mesh (median)")
    ap.add_argument("--peer-repeat", type=int, default=1, help="runs of each Blender tool on each mesh (median)")
    ap.add_argument("--eye", default="2.4,-1.8,1.5")
    ap.add_argument("--target", default="0,0,0")
    ap.add_argument("--fov", type=float, default=40.0)
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=768)
    ap.add_argument("--crease-angle", type=float, default=30.0)
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per run")
    ap.add_argument("--mem-gb", type=float, default=16.0, help="address-space / RSS cap per run")
    ap.add_argument("--cache", default=str(HERE / ".cache"))
    ap.add_argument("--peers", default="/work/shared/peers/blender")
    ap.add_argument("--blender", default=shutil.which("blender") or "blender")
    ap.add_argument("--linegeo-lines", default=None, metavar="KINDS",
                    help="linegeo's --lines (e.g. silhouette,crease,suggestive: issue 17's goal, against Line Art's "
                         "contours and creases alone)")
    ap.add_argument("--lineart-bake", action="store_true",
                    help="let lineart_dump.py bake the strokes (re-runs Line Art); default reads evaluated strokes")
    a = ap.parse_args(argv)

    meshes = [s.strip() for s in a.mesh.split(",") if s.strip()]
    tools = [s.strip() for s in a.tools.split(",") if s.strip()]
    have_blender = shutil.which(a.blender) is not None
    if not have_blender and any(t != "linegeo" for t in tools):
        print(f"note: {a.blender!r} is not on PATH: Freestyle and Line Art are skipped")
        tools = [t for t in tools if t == "linegeo"]

    if "linegeo" in tools:
        # Byte-compiled, as an installed package is (an editable install is
        # not, and with PYTHONDONTWRITEBYTECODE set each run would compile
        # linegeo's modules again: 30 ms); Blender ships its own compiled.
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "linegeo")], check=True)
    cache = Path(a.cache)
    objs = {}
    for m in meshes:
        t = time.perf_counter()
        objs[m] = mesh_obj(m, a.subdivisions, cache)
        print(f"mesh {m}: {objs[m]} ({objs[m].stat().st_size / 1e6:.0f} MB, {time.perf_counter() - t:.1f} s)",
              flush=True)

    results = {}
    for m in meshes:
        for tool, runs in run_rounds(m, objs[m], tools, a).items():
            results[(tool, m)] = runs

    def med(runs, key):
        ok = [r[key] for r in runs if r["ok"]]
        return statistics.median(ok) if ok else None

    names = {"linegeo": "linegeo draw", "freestyle": "Blender 3.4 Freestyle (Cycles, 1 spp)",
             "lineart": "Blender 3.4 Line Art" + (" (+bake)" if a.lineart_bake else "")}
    print(f"\ncamera: eye {a.eye}, target {a.target}, fov {a.fov} (vertical), {a.width}x{a.height}; "
          f"crease {a.crease_angle} deg (Blender {180 - a.crease_angle:g}); cap {a.mem_gb:g} GB, "
          f"timeout {a.timeout:g} s; linegeo: median of {a.repeat}, Blender: of {a.peer_repeat} run(s), "
          "in rounds\n")
    print("| tool | mesh | wall s | peak RSS MB | wall / linegeo | note |")
    print("|:-----|:-----|-------:|------------:|---------------:|:-----|")
    for m in meshes:
        base = med(results.get(("linegeo", m), []), "wall_s")
        for tool in tools:
            runs = results[(tool, m)]
            w, rss = med(runs, "wall_s"), med(runs, "maxrss_mb")
            if w is None:
                r = runs[-1]
                print(f"| {names[tool]} | {m} | > {r['wall_s']:.1f} | {r['maxrss_mb']:.0f} | "
                      f"{'> ' + format(r['wall_s'] / base, '.1f') + 'x' if base else '-'} | {r['why']} |")
                continue
            ratio = f"{w / base:.2f}x" if base else "-"
            note = ""
            if tool != "linegeo":
                s = runs[len(runs) // 2].get("summary", {})
                note = ", ".join(f"{k} {v}" for k, v in s.items() if k.startswith("t_"))
            print(f"| {names[tool]} | {m} | {w:.2f} | {rss:.0f} | {ratio} | {note} |")

    print("\nlinegeo stage seconds (its --json 'seconds'; median over runs):")
    for m in meshes:
        runs = [r for r in results.get(("linegeo", m), []) if r["ok"] and r.get("json")]
        if not runs:
            continue
        keys = list(runs[0]["json"]["seconds"])
        stages = {k: statistics.median(r["json"]["seconds"][k] for r in runs) for k in keys}
        total = sum(v for k, v in stages.items() if k != "draw")  # "draw" is the sum of draw_*
        print(f"  {m}: " + ", ".join(f"{k} {v:.3f}" for k, v in stages.items()) +
              f"  (sum {total:.3f} s of {med(results[('linegeo', m)], 'wall_s'):.2f} s wall)")
        lines = runs[0]["json"].get("lines", {})
        print("     lines: " + "; ".join(f"{k} {v['pieces']} pieces {v['visible_px']:.0f} px visible"
                                        for k, v in lines.items()))
    for m in meshes:
        for r in results.get(("freestyle", m), []):
            st = r.get("stages") or {}
            keep = {k: v for k, v in st.items() if k in ("Mesh cleaning", "WEdge building", "Feature lines",
                                                          "ViewMap building", "Strokes generation",
                                                          "ViewMap edge count", "Stroke count",
                                                          "freestyle_s(render_total - clock_at_freestyle_start)")}
            if keep:
                print(f"  Freestyle {m} stages: {json.dumps(keep)}")

    print("\ngoals:")
    for m in MESHES:
        lg, la = med(results.get(("linegeo", m), []), "wall_s"), med(results.get(("lineart", m), []), "wall_s")
        if lg and la:
            goal = 3 if a.linegeo_lines else 5  # issue 17: with its suggestive contours, 3x; else issue 5's 5x
            mode = ("baking its strokes: the peer script's default, as issue 16's 6.1 s was measured" if a.lineart_bake
                    else "reading its evaluated strokes, not baked: the cheaper path; --lineart-bake for the "
                         "script's default")
            print(f"  {m}: linegeo {lg:.2f} s vs Line Art {la:.2f} s = {la / lg:.2f}x faster "
                  f"(goal >= {goal}x): {'met' if la / lg >= goal else 'NOT met'}"
                  + (f"  [linegeo --lines {a.linegeo_lines}]" if a.linegeo_lines else "") + f"  [Line Art {mode}]")
        elif lg and "lineart" in tools and ("lineart", m) in results:
            r = results[("lineart", m)][-1]
            print(f"  {m}: Line Art did not finish ({r['why']}); linegeo {lg:.2f} s")
    if ("linegeo", "rough") in results:
        r = results[("linegeo", "rough")][-1]
        if r["ok"]:
            print(f"  rough: linegeo peak RSS {r['maxrss_mb']:.0f} MB in {r['wall_s']:.1f} s "
                  f"(goal < 2048 MB): {'met' if r['maxrss_mb'] < 2048 else 'NOT met'}")
        else:
            print(f"  rough: linegeo did not finish: {r['why']} (goal < 2048 MB): NOT met")


if __name__ == "__main__":
    main()
