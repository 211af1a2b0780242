"""Objects of OBJ files, as linegeo's C reader (``_kernels.read_obj``) gives
them: a per-triangle id from the ``o`` lines, or from the ``g`` lines where
the file has no ``o`` line, -1 before the first (and everywhere when there
is neither); names in order of first appearance, a repeated name one id."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from linegeo import _kernels

import meshes

TAG = re.compile(r"^([og])(?:[ \t\r]|$)(.*)$", re.S)


def objects_by_lines(text):
    """The definition, one line at a time: ``(objects per triangle, names)``."""
    tags = {"o": [], "g": []}  # per kind: the name in force at each triangle
    cur = {"o": None, "g": None}
    order = {"o": [], "g": []}
    for line in text.split("\n"):
        line = line.lstrip(" \t")
        m = TAG.match(line)
        if m:
            kind, name = m.group(1), m.group(2).strip(" \t\r")
            cur[kind] = name
            if name not in order[kind]:
                order[kind].append(name)
        elif line.startswith(("f ", "f\t")):
            for _ in range(len(line.split()) - 3):
                for kind in tags:
                    tags[kind].append(cur[kind])
    kind = "o" if order["o"] else "g"
    names = order[kind]
    return np.array([-1 if n is None else names.index(n) for n in tags[kind]], np.int64), names


def read(text):
    V, F, lab, poly, names, objects, object_names, err, _ = _kernels.read_obj(text.encode())
    assert err is None, err
    return F, lab, poly, names, objects, object_names


def per_triangle(ids, n):
    return np.full(n, ids, np.int64) if isinstance(ids, int) else np.asarray(ids)


TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n"


def check_against_lines(text):
    F, _, _, _, objects, names = read(text)
    want, want_names = objects_by_lines(text)
    np.testing.assert_array_equal(per_triangle(objects, len(F)), want)
    assert names == want_names
    return objects, names


def test_objects_by_o():
    text = TRI + "o first\nf 1 2 3\nf 2 4 3\no second\nf 1 2 3\n"
    objects, names = check_against_lines(text)
    np.testing.assert_array_equal(objects, [0, 0, 1])
    assert names == ["first", "second"]


def test_objects_by_g_where_there_is_no_o():
    text = TRI + "g left\nf 1 2 3\ng right\nf 2 4 3\nf 1 2 3\n"
    objects, names = check_against_lines(text)
    np.testing.assert_array_equal(objects, [0, 1, 1])
    assert names == ["left", "right"]


def test_one_o_line_anywhere_makes_objects_by_o():
    """The g lines are then groups, not objects: faces before the only o
    line are in no object."""
    text = TRI + "g a\nf 1 2 3\ng b\nf 2 4 3\no thing\ng c\nf 1 2 3\ng d\nf 2 4 3\n"
    objects, names = check_against_lines(text)
    np.testing.assert_array_equal(objects, [-1, -1, 0, 0])
    assert names == ["thing"]


def test_repeated_names_are_one_object_in_order_of_first_appearance():
    text = TRI + "o b\nf 1 2 3\no a\nf 1 2 3\no b\nf 1 2 3\no c\no a\nf 1 2 3\n"
    objects, names = check_against_lines(text)
    np.testing.assert_array_equal(objects, [0, 1, 0, 1])
    assert names == ["b", "a", "c"]  # (c names no face: still listed, as materials are)


def test_faces_before_the_first_o_are_in_no_object():
    text = TRI + "f 1 2 3\nusemtl red\nf 2 4 3\no x\nf 1 2 3\n"
    F, lab, _, mats, objects, names = read(text)
    np.testing.assert_array_equal(objects, [-1, -1, 0])
    np.testing.assert_array_equal(lab, [-1, 0, 0])  # materials as before
    assert names == ["x"] and mats == ["red"]


def test_one_object_for_all_is_one_int_and_none_is_minus_one():
    F, *_, objects, names = read(TRI + "o only\nf 1 2 3\nf 2 4 3\n")
    assert objects == 0 and names == ["only"]
    F, *_, objects, names = read(TRI + "f 1 2 3\nf 2 4 3\n")
    assert objects == -1 and names == []
    F, *_, objects, names = read(TRI + "f 1 2 3\no late\n")  # an o line after every face
    assert objects == -1 and names == ["late"]


@pytest.mark.parametrize("line, name", [
    ("o", ""), ("o ", ""), ("o \t \r", ""), ("o\r", ""), ("g", ""), ("g\t", ""),
    ("o a b", "a b"), ("o\t a\tb \t", "a\tb"), ("o  spaced  name  \r", "spaced  name"), ("  o indented", "indented"),
    ("g a b", "a b"), ("o \u00e9\u4e2d", "\u00e9\u4e2d"),
])
def test_names_are_the_rest_of_the_line_trimmed(line, name):
    text = TRI + "f 1 2 3\n" + line + "\nf 2 4 3\n"
    objects, names = check_against_lines(text)
    np.testing.assert_array_equal(objects, [-1, 0])
    assert names == [name]


@pytest.mark.parametrize("line", ["octave 1", "object x", "os", "group x", "gx", "g_1", "ox y", "# o x", "vo 1"])
def test_words_that_start_with_o_or_g_are_not_objects(line):
    F, *_, objects, names = read(TRI + line + "\nf 1 2 3\n")
    assert objects == -1 and names == []


def test_polygon_fans_keep_their_object():
    text = TRI + "o quad\nf 1 2 4 3\no pentagon\nf 1 2 5 4 3\no tri\nf 1 2 3\no quad\nf 1/1/1 2/2/2 4/3/3 3/4/4\n"
    F, _, poly, _, objects, names = read(text)
    np.testing.assert_array_equal(objects, [0, 0, 1, 1, 1, 2, 0, 0])
    np.testing.assert_array_equal(poly, [0, 0, 1, 1, 1, 2, 3, 3])
    assert names == ["quad", "pentagon", "tri"]
    check_against_lines(text)


def test_crlf_files():
    text = (TRI + "o a\nf 1 2 3\no\nf 2 4 3\ng x\no a \nf 1 2 3\n").replace("\n", "\r\n")
    objects, names = check_against_lines(text)
    np.testing.assert_array_equal(objects, [0, 1, 0])
    assert names == ["a", ""]


def test_the_reader_agrees_with_a_line_by_line_reading_on_random_files():
    rng = np.random.default_rng(3)
    for _ in range(200):
        lines = TRI.splitlines()
        for _ in range(int(rng.integers(1, 40))):
            r = rng.random()
            if r < 0.5:
                lines.append("f " + " ".join(str(i) for i in rng.integers(1, 6, int(rng.integers(3, 7)))))
            elif r < 0.9:
                kind = "og"[int(rng.integers(2))] if rng.random() < 0.5 else "g"
                lines.append(f"{kind}{rng.choice(['', ' ', chr(9)])}{rng.choice(['', 'a', 'b', 'a b', ' c '])}")
            else:
                lines.append(str(rng.choice(["usemtl m", "octave", "group g", "s 1", "# o"])))
        text = "".join(line + str(rng.choice(["\n", "\r\n"])) for line in lines)
        check_against_lines(text)


# -- several blocks ------------------------------------------------------------

W = 24  # every line is W bytes: where the reader cuts the text is known


def _line(s):
    assert len(s) < W, s
    return s.ljust(W - 1) + "\n"


def big_obj_with_objects(kind, seed=11):
    """A 14 MB OBJ whose lines are all W bytes, cut by the reader into 4
    blocks whatever the number of threads, with object changes in many
    places, among them: an object line as the first line of a block, a
    face as the first line of a block with its object far back, a block
    whose only object line is its last, and repeated names across blocks.
    With ``kind`` "o", g lines are mixed in (to be ignored).  Returns the
    text and the objects per triangle and names it was written with."""
    rng = np.random.default_rng(seed)
    nv, n = 1000, 600_000
    size = n * W
    assert 3 << 22 <= size < 4 << 22  # 4 blocks of 4 MB or more, for any number of threads
    # the first line of each block (the reader cuts after the first line end at or past len * k / 4)
    starts = [(size * k // 4) // W + 1 for k in (1, 2, 3)]
    pool = [f"part{i}" for i in range(40)] + ["", "a b"]
    objects, order, cur = [], [], None
    V = rng.uniform(-9, 9, size=(nv, 3))
    lines = [_line("v %.3f %.3f %.3f" % tuple(v)) for v in V]
    quiet = range(starts[1] - 200_000 // 2, starts[2] - 1)  # no object line: block 2 takes the object in force
    i = len(lines)
    while i < n:
        if i == starts[0] or i == starts[2] - 1 or (i not in quiet and i > 3000 and rng.random() < 0.002):
            cur = pool[int(rng.integers(len(pool)))]
            if cur not in order:
                order.append(cur)
            lines.append(_line(f"{kind} {cur}"))
        elif kind == "o" and rng.random() < 0.001:
            lines.append(_line(f"g group{int(rng.integers(5))}"))
        else:
            k = 3 if rng.random() < 0.9 else 4
            lines.append(_line("f " + " ".join(str(j) for j in rng.integers(1, nv + 1, k))))
            objects += [-1 if cur is None else order.index(cur)] * (k - 2)
        i += 1
    assert not lines[starts[1]].startswith(kind) and not lines[starts[2]].startswith(kind)
    assert lines[starts[0]].startswith(kind) and lines[starts[2] - 1].startswith(kind)
    text = "".join(lines)
    assert len(text) == size
    return text, np.array(objects, np.int64), order


_BLOCKS_CHECK = """
import sys, numpy as np
from linegeo import _kernels
V, F, L, P, names, O, onames, err, _ = _kernels.read_obj(open(sys.argv[1], "rb").read())
assert err is None, err
np.save(sys.argv[2], np.full(len(F), O, np.int64) if isinstance(O, int) else O)
print("\\n".join(onames))
"""


@pytest.mark.parametrize("kind", ["o", "g"])
def test_objects_are_right_across_block_boundaries(tmp_path, kind):
    """The reader parses blocks of 4 MB or more on OpenMP threads and
    joins them: each block takes the object in force where it starts.  On a
    14 MB file (4 blocks) with object changes at and around the block
    boundaries, the objects equal those the file was written with, for 1, 2
    and 3 threads."""
    text, want, names = big_obj_with_objects(kind)
    path = tmp_path / "big.obj"
    path.write_text(text)
    for threads in (1, 2, 3):
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        out = subprocess.run([sys.executable, "-c", _BLOCKS_CHECK, str(path), str(tmp_path / "o.npy")], env=env,
                             check=True, capture_output=True, text=True).stdout
        np.testing.assert_array_equal(np.load(tmp_path / "o.npy"), want)
        assert out.split("\n")[:-1] == names
    np.testing.assert_array_equal(objects_by_lines(text)[0], want)  # (the line-by-line oracle agrees)


# -- trimesh ---------------------------------------------------------------------

def _split_obj(kind):
    """An icosphere written as objects (or groups) of several names, some
    repeated, with quads and materials across them."""
    V, F = meshes.icosphere(2)
    out = ["# objects", "mtllib none.mtl"] + ["v %.6f %.6f %.6f" % tuple(v) for v in V]
    rng = np.random.default_rng(0)
    names = ["ball", "cap", "ring", "ball", "tip", "cap", "side panel"]
    bounds = np.sort(rng.choice(np.arange(1, len(F)), len(names) - 1, replace=False))
    for j, (a, b) in enumerate(zip(np.r_[0, bounds], np.r_[bounds, len(F)])):
        out.append(f"{kind} {names[j]}")
        if j % 2:
            out.append(f"usemtl m{j}")
        for f in F[a:b] + 1:
            out.append("f %d %d %d" % tuple(f))
        if j == 2:
            out.append("f 1 2 3 4")  # a quad: two triangles
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("kind", ["o", "g"])
def test_objects_agree_with_trimesh(tmp_path, kind):
    """trimesh splits an OBJ by object (``split_objects``, or by group,
    ``split_groups``, for a file of g lines and no o line) into one geometry
    per name: the same triangles per name as the reader's objects."""
    text = _split_obj(kind)
    path = tmp_path / "split.obj"
    path.write_text(text)
    scene = trimesh.load(path, force="scene", process=False, group_material=False,
                         split_objects=kind == "o", split_groups=kind == "g")
    theirs = {name: len(g.faces) for name, g in scene.geometry.items()}
    F, _, _, _, objects, names = read(text)
    ours = dict(zip(names, np.bincount(objects, minlength=len(names)).tolist()))
    assert ours == theirs
    assert len(ours) == 5 and sum(ours.values()) == len(F)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_split_objects_gives_each_object_its_own_vertices(data):
    """Whatever the order of faces and objects and however they share
    vertices: after the split no vertex is used by two objects, every
    corner keeps its position, and each vertex's object is its faces'."""
    from linegeo.model import _split_objects

    n = data.draw(st.integers(3, 12))
    m = data.draw(st.integers(1, 10))
    V = np.arange(3 * n, dtype=np.float64).reshape(n, 3)
    runs = data.draw(st.booleans())  # objects one after another, over disjoint vertex ranges
    if runs:
        sizes = data.draw(st.lists(st.integers(1, 3), min_size=1, max_size=3))
        F, objs, base = [], [], 0
        for k, s in enumerate(sizes):
            corners = data.draw(st.lists(st.integers(0, 3), min_size=3 * s, max_size=3 * s))
            F.append(base + np.array(corners).reshape(s, 3))
            objs += [k] * s
            base += 4
        V = np.arange(3 * base, dtype=np.float64).reshape(base, 3)
        F, objs = np.concatenate(F), np.array(objs, np.int64)
    else:
        F = np.array(data.draw(st.lists(st.integers(0, n - 1), min_size=3 * m, max_size=3 * m))).reshape(m, 3)
        objs = np.array(data.draw(st.lists(st.integers(0, 2), min_size=m, max_size=m)), np.int64)
    V2, F2, _, vmap, vobj = _split_objects(V, F.astype(np.int64), None, objs)
    np.testing.assert_array_equal(V2[F2], V[F])
    np.testing.assert_array_equal(vobj[F2], np.broadcast_to(objs[:, None], F2.shape))
    np.testing.assert_array_equal(V2[vmap], V)
