"""The ``linegeo edges`` command, run as a real subprocess: clean one-line
errors with no output files, and a good run whose npz and JSON agree with
each other and with the library."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

import linegeo
from linegeo import Kind, Polylines
from linegeo.cli import BUNDLED

import meshes
from clitools import assert_clean_failure

SCRIPT = Path(sys.executable).with_name("linegeo")


def run_cli(*args, console=True, cwd=None):
    """Run the console script (or ``python -m linegeo.cli``) with ``args``."""
    cmd = [str(SCRIPT)] if console and SCRIPT.exists() else [sys.executable, "-m", "linegeo.cli"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, cwd=cwd, timeout=120)


def outputs(tmp_path):
    return tmp_path / "out" / "lines.npz", tmp_path / "out" / "summary.json"


def assert_no_outputs(tmp_path):
    out = tmp_path / "out"
    assert not out.exists() or not any(out.iterdir()), list(out.iterdir())


# ------------------------------------------------------------- failures


@pytest.mark.parametrize("console", [True, False], ids=["console-script", "python-m"])
def test_missing_file_fails_cleanly_and_writes_nothing(tmp_path, console):
    npz, js = outputs(tmp_path)
    proc = run_cli("edges", tmp_path / "nope.obj", "--npz", npz, "--json", js, console=console)
    assert_clean_failure(proc)
    assert "nope.obj" in proc.stderr
    assert_no_outputs(tmp_path)


@pytest.mark.parametrize("what", ["folder", "garbage ply", "garbage stl", "empty obj", "nan vertex"])
def test_bad_mesh_files_fail_cleanly_and_write_nothing(tmp_path, what):
    """Folders, garbage, empty files and NaN coordinates: one error line."""
    if what == "folder":
        path = tmp_path / "meshes"
        path.mkdir()
    elif what == "garbage ply":
        path = tmp_path / "bad.ply"
        path.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2 3 4 5\n")
    elif what == "garbage stl":
        path = tmp_path / "bad.stl"
        path.write_bytes(bytes(range(256)) * 4)
    elif what == "empty obj":
        path = tmp_path / "empty.obj"
        path.write_text("")
    else:
        path = tmp_path / "nan.obj"
        path.write_text("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n")
    npz, js = outputs(tmp_path)
    proc = run_cli("edges", path, "--npz", npz, "--json", js)
    assert_clean_failure(proc)
    assert_no_outputs(tmp_path)


@pytest.mark.parametrize("value", ["abc", "200", "-5", "nan"])
def test_bad_crease_angle_fails_cleanly(tmp_path, value):
    npz, js = outputs(tmp_path)
    proc = run_cli("edges", "--crease-angle", value, "--npz", npz, "--json", js)
    assert_clean_failure(proc)
    assert "crease" in proc.stderr.lower() or "degree" in proc.stderr.lower()
    assert_no_outputs(tmp_path)


# --------------------------------------------------------------- success


@pytest.fixture(scope="module")
def bundled_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    npz, js = tmp / "out" / "lines.npz", tmp / "out" / "summary.json"
    proc = run_cli("edges", "--npz", npz, "--json", js)
    return proc, npz, js


def test_bundled_run_succeeds(bundled_run):
    proc, npz, js = bundled_run
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert npz.is_file() and js.is_file()


def test_bundled_npz_reloads_into_consistent_polylines(bundled_run):
    """The npz arrays rebuild Polylines whose segments are exactly the saved
    edges (each once, endpoints matching), whose points are the saved
    vertices, and whose lengths add up to the edge lengths."""
    _, npz, _ = bundled_run
    with np.load(npz) as z:
        data = {k: z[k] for k in z.files}
    lines = Polylines(**{k[len("lines_"):]: v for k, v in data.items() if k.startswith("lines_")})
    V, pairs, kinds = data["vertices"], data["edge_pairs"], data["edge_kinds"]
    assert len(pairs) > 0
    assert lines.offsets[0] == 0 and lines.offsets[-1] == len(lines.points)
    assert np.all(np.diff(lines.offsets) >= 2)
    np.testing.assert_array_equal(lines.points, V[lines.point_ids])
    assert sorted(lines.edge_index.tolist()) == list(range(len(pairs)))
    seg, line = lines.segments()
    ends = np.sort(lines.point_ids[seg], axis=1)
    np.testing.assert_array_equal(ends, np.sort(pairs[lines.edge_index], axis=1))
    np.testing.assert_array_equal(kinds[lines.edge_index], lines.kinds[line])
    edge_len = np.linalg.norm(V[pairs[:, 0]] - V[pairs[:, 1]], axis=1)
    assert lines.lengths().sum() == pytest.approx(edge_len.sum())
    # closed lines return to their start: their last segment (checked above
    # against its edge) joins the last point to the first
    last = np.cumsum(np.diff(lines.offsets) - 1 + lines.closed) - 1
    for i in np.flatnonzero(lines.closed):
        assert tuple(seg[last[i]]) == (lines.offsets[i + 1] - 1, lines.offsets[i])
    assert lines.closed.any()
    flags = data["edge_flags"]
    assert np.all(flags != 0)
    for f, k in zip(flags, kinds):
        assert k == next(kk for kk in linegeo.PRIORITY if f & kk.flag)


def test_bundled_json_counts_match_the_npz_and_the_library(bundled_run):
    """The JSON summary's per-kind counts and lengths equal those computed
    from the npz arrays, and from the library on the same model."""
    _, npz, js = bundled_run
    summary = json.loads(js.read_text())
    with np.load(npz) as z:
        flags, V, pairs = z["edge_flags"], z["vertices"], z["edge_pairs"]
        lkinds, lclosed = z["lines_kinds"], z["lines_closed"]
    rows = {r["kind"]: r for r in summary["kinds"]}
    assert set(rows) == {"boundary", "crease", "material", "nonmanifold"}
    length = np.linalg.norm(V[pairs[:, 0]] - V[pairs[:, 1]], axis=1)
    for name, row in rows.items():
        k = Kind[name.upper()]
        sel = (flags & k.flag) != 0
        assert row["edges"] == int(sel.sum())
        assert row["length"] == pytest.approx(float(length[sel].sum()))
        assert row["polylines"] == int((lkinds == k).sum())
        assert row["closed"] == int(((lkinds == k) & lclosed).sum())
    model = linegeo.load(BUNDLED)
    edges = linegeo.feature_edges(model, summary["crease_angle"])
    assert summary["crease_angle"] == 30.0
    for name, row in rows.items():
        assert row["edges"] == int(edges.has(name).sum())
    assert summary["model"]["faces"] == len(model.faces)
    assert summary["model"]["vertices"] == len(model.vertices)
    assert rows["crease"]["edges"] > 0 and rows["material"]["edges"] > 0
    assert len(summary["model"]["labels"]) == len(model.label_names) > 1


def test_crease_angle_option_changes_the_creases(tmp_path):
    """--crease-angle is passed through: a cube at 40 degrees has 12 crease
    edges of total length 12 (JSON), at 100 none."""
    V, F = meshes.unit_cube()
    mesh = tmp_path / "cube.stl"
    trimesh.Trimesh(V, F, process=False).export(mesh)
    for angle, count in [("40", 12), ("100", 0)]:
        js = tmp_path / f"s{angle}.json"
        proc = run_cli("edges", mesh, "--crease-angle", angle, "--json", js)
        assert proc.returncode == 0, proc.stderr
        rows = {r["kind"]: r for r in json.loads(js.read_text())["kinds"]}
        assert rows["crease"]["edges"] == count
        assert rows["crease"]["length"] == pytest.approx(float(count))
        assert rows["boundary"]["edges"] == 0


def test_npz_name_without_npz_extension_is_written_there(tmp_path):
    """--npz FILE writes FILE itself, whatever its extension: the file
    reloads with numpy, and nothing else is left in the folder."""
    target = tmp_path / "lines.dat"
    proc = run_cli("edges", "--npz", target)
    assert proc.returncode == 0, proc.stderr
    with np.load(target) as z:
        assert "lines_points" in z.files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lines.dat"]


def test_output_files_get_ordinary_permissions(tmp_path):
    """Written files are readable like any file the user creates (the
    permissions the umask gives), not private temporary-file modes."""
    npz, js = outputs(tmp_path)
    proc = run_cli("edges", "--npz", npz, "--json", js)
    assert proc.returncode == 0, proc.stderr
    umask = os.umask(0)
    os.umask(umask)
    for path in (npz, js):
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask


@pytest.mark.parametrize("user", [None, "5"])
@pytest.mark.parametrize("argv0", ["linegeo", "script.py"])
def test_importing_linegeo_leaves_the_environment_as_it_was(user, argv0):
    """linegeo sets libgomp's spin count only while its extensions load
    (``linegeo/_threads.py``): afterwards the environment is as it was, and
    a count the user set is kept.  Only the ``linegeo`` command gives
    OpenBLAS one thread, unless the user chose a number, and holds the
    garbage collector off until its imports are done."""
    env = {k: v for k, v in os.environ.items() if k not in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY",
                                                             "OPENBLAS_NUM_THREADS")}
    if user is not None:
        env["GOMP_SPINCOUNT"] = env["OPENBLAS_NUM_THREADS"] = user
    code = (f"import os, sys, gc; sys.argv[0] = {argv0!r}; import linegeo.cli; a = gc.isenabled(); "
            "linegeo.cli.command_started(); "
            "print(os.environ.get('GOMP_SPINCOUNT'), os.environ.get('OPENBLAS_NUM_THREADS'), a, gc.isenabled())")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    blas = user if user is not None else ("1" if argv0 == "linegeo" else None)
    # the command holds the garbage collector off while it imports, then lets it run
    assert out.stdout.split() == [str(user), str(blas), str(argv0 != "linegeo"), "True"]


_SPAWNED = """
import gc, multiprocessing, os, sys
from concurrent.futures import ProcessPoolExecutor


def probe():
    import linegeo  # noqa: F401
    return gc.isenabled(), os.environ.get("OPENBLAS_NUM_THREADS")


if __name__ == "__main__":
    sys.argv[0] = "linegeo"
    import linegeo.cli
    linegeo.cli.command_started()
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        print(*pool.submit(probe).result())
"""


def test_workers_of_the_command_collect_garbage(tmp_path):
    """A worker the command spawns (``linegeo batch``) has the command's argv
    but not its ``main``: its garbage collector stays on, and it keeps the
    command's one OpenBLAS thread."""
    script = tmp_path / "spawned.py"
    script.write_text(_SPAWNED)
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "1"]
