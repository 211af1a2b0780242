"""``linegeo.chain``: joining edges into maximal polylines, the Polylines
record and its converters."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import linegeo
from linegeo import LinegeoError, Polylines

import meshes


def check_partition(lines: Polylines, pairs, kinds):
    """The invariants every chaining must satisfy, against the input pairs:

    * every input segment is used exactly once (edge_index is a permutation);
    * the k-th segment of a line joins its k-th and next point (wrapping on
      closed lines) and those are the endpoints of its input segment;
    * a line has one kind, that of all its segments;
    * inside a line every point has degree 2 with both segments of the same
      kind; open lines end where that fails (maximal chains); closed lines
      pass through every point, none repeated.
    """
    pairs = np.asarray(pairs)
    kinds = np.asarray(kinds)
    K = len(pairs)
    assert sorted(lines.edge_index.tolist()) == list(range(K))
    seg, line = lines.segments()
    assert len(seg) == K
    ids = lines.point_ids
    for (i, j), e, ln in zip(seg, lines.edge_index, line):
        assert {int(ids[i]), int(ids[j])} == set(map(int, pairs[e]))
        assert kinds[e] == lines.kinds[ln]
    deg = Counter(pairs.ravel().tolist())
    kinds_at = {}
    for (a, b), k in zip(pairs, kinds):
        kinds_at.setdefault(int(a), set()).add(int(k))
        kinds_at.setdefault(int(b), set()).add(int(k))

    def passes(v):
        return deg[v] == 2 and len(kinds_at[v]) == 1

    for i in range(len(lines)):
        pid = ids[lines.offsets[i]: lines.offsets[i + 1]].tolist()
        if lines.closed[i]:
            assert len(pid) >= 2
            assert len(set(pid)) == len(pid)
            assert all(passes(v) for v in pid)
        else:
            assert len(pid) >= 2
            assert all(passes(v) for v in pid[1:-1])
            assert not passes(pid[0]) and not passes(pid[-1])
    assert lines.points.shape == (len(ids), 3)


# ------------------------------------------------------------ examples


def test_square_is_one_closed_loop_first_point_not_repeated():
    """Four segments around a unit square: one closed line of 4 distinct
    points and length 4."""
    P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    lines = linegeo.chain(np.array([[0, 1], [2, 1], [2, 3], [3, 0]]), points=P)
    assert len(lines) == 1 and lines.closed[0]
    assert lines.counts()[0] == 4 and len(set(lines.point_ids)) == 4
    assert lines.lengths()[0] == pytest.approx(4.0)
    check_partition(lines, [[0, 1], [2, 1], [2, 3], [3, 0]], [0, 0, 0, 0])


def test_kind_change_breaks_a_chain():
    """A path 0-1-2-3 whose middle segment has another kind: three lines."""
    P = np.arange(12, dtype=float).reshape(4, 3)
    pairs = [[0, 1], [1, 2], [2, 3]]
    lines = linegeo.chain(pairs, points=P, kinds=[3, 4, 3])
    assert len(lines) == 3 and not lines.closed.any()
    assert sorted(lines.kinds.tolist()) == [3, 3, 4]
    same = linegeo.chain(pairs, points=P, kinds=[3, 3, 3])
    assert len(same) == 1 and same.counts()[0] == 4


def test_junction_breaks_chains():
    """A star of three arms of two segments each: the centre has degree 3,
    so three open lines of 3 points, each ending at the centre."""
    P = np.zeros((7, 3))
    P[1:, 0] = np.arange(1, 7)
    pairs = [[0, 1], [1, 2], [0, 3], [3, 4], [0, 5], [5, 6]]
    lines = linegeo.chain(pairs, points=P)
    assert len(lines) == 3 and np.all(lines.counts() == 3)
    ends = [set(lines.point_ids[[lines.offsets[i], lines.offsets[i + 1] - 1]]) for i in range(3)]
    assert all(0 in e for e in ends)
    check_partition(lines, pairs, np.zeros(6))


def test_empty_input_gives_no_lines():
    model = linegeo.load(meshes.unit_cube())
    lines = linegeo.chain(linegeo.feature_edges(model, 120.0))
    assert len(lines) == 0
    assert lines.offsets.tolist() == [0]
    assert lines.lengths().size == 0 and lines.points.shape == (0, 3)
    assert lines.to_pyvista().n_lines == 0


def test_chain_of_model_edges_uses_vertex_ids():
    """Chaining an Edges record: point_ids are model vertex ids and points
    are those vertices."""
    model = linegeo.load(meshes.open_cylinder(n=9))
    lines = linegeo.chain(linegeo.feature_edges(model, 170.0))
    np.testing.assert_array_equal(lines.points, model.vertices[lines.point_ids])


# ------------------------------------------------------------ properties


@st.composite
def graphs(draw):
    """Random simple graphs: up to 12 points, distinct undirected segments,
    1 to 3 kind codes."""
    n = draw(st.integers(2, 12))
    all_pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    chosen = draw(st.lists(st.sampled_from(all_pairs), unique=True, max_size=min(len(all_pairs), 30)))
    flip = draw(st.lists(st.booleans(), min_size=len(chosen), max_size=len(chosen)))
    pairs = [(b, a) if f else (a, b) for (a, b), f in zip(chosen, flip)]
    kinds = draw(st.lists(st.integers(1, 3), min_size=len(pairs), max_size=len(pairs)))
    return n, np.array(pairs, np.int64).reshape(-1, 2), np.array(kinds, np.int64)


@given(graphs())
def test_chaining_random_graphs_partitions_the_segments(graph):
    """Any simple graph: the chains partition its segments into maximal
    runs of one kind (see check_partition), and their total length is the
    total segment length."""
    n, pairs, kinds = graph
    points = np.random.default_rng(n + len(pairs)).normal(size=(n, 3))
    lines = linegeo.chain(pairs, points=points, kinds=kinds)
    check_partition(lines, pairs, kinds)
    seg_len = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1).sum() if len(pairs) else 0.0
    assert lines.lengths().sum() == pytest.approx(seg_len)


@given(graphs(), st.integers(1, 3))
def test_chains_of_one_kind_first_are_the_same_chains(graph, first):
    """``chain(..., first=k)``: the chains of kind ``k`` come first, and the
    chains are the same ones (points, segments, closed) in another order."""
    n, pairs, kinds = graph
    points = np.random.default_rng(n).normal(size=(n, 3))
    plain = linegeo.chain(pairs, points=points, kinds=kinds)
    ordered = linegeo.chain(pairs, points=points, kinds=kinds, first=first)
    k = ordered.kinds == first
    assert not (k[1:] & ~k[:-1]).any()  # no chain of kind `first` after another kind

    def chains(lines):
        so = lines.segment_offsets()
        return sorted((tuple(lines.point_ids[lines.offsets[i]:lines.offsets[i + 1]]), bool(lines.closed[i]),
                       tuple(lines.edge_index[so[i]:so[i + 1]]), int(lines.kinds[i])) for i in range(len(lines)))

    assert chains(ordered) == chains(plain)


@given(seed=st.integers(0, 100_000), keep=st.floats(0.3, 1.0), angle=st.floats(1.0, 60.0),
       n_labels=st.integers(1, 3))
def test_chaining_feature_edges_partitions_them(seed, keep, angle, n_labels):
    """Feature edges of random labelled patches: chaining partitions them,
    and the polyline lengths add up to the edge lengths."""
    V, F = meshes.random_patch(seed, 2, keep, sigma=0.1)
    labels = np.random.default_rng(seed).integers(0, n_labels, len(F))
    edges = linegeo.feature_edges(linegeo.load((V, F), labels=labels), angle)
    lines = linegeo.chain(edges)
    check_partition(lines, edges.pairs, edges.kinds)
    assert lines.lengths().sum() == pytest.approx(edges.lengths().sum())
    np.testing.assert_array_equal(lines.points, edges.vertices[lines.point_ids])


# -------------------------------------------------------------- errors


def test_pairs_without_points_raise():
    with pytest.raises(LinegeoError, match="(?i)points"):
        linegeo.chain(np.array([[0, 1]]))


def test_pairs_of_wrong_shape_raise():
    with pytest.raises(LinegeoError, match="(?i)shape"):
        linegeo.chain(np.array([[0, 1, 2]]), points=np.zeros((3, 3)))


def test_kinds_of_wrong_length_raise():
    with pytest.raises(LinegeoError, match="(?i)kinds"):
        linegeo.chain(np.array([[0, 1]]), points=np.zeros((2, 3)), kinds=[1, 2])


def test_point_id_out_of_range_raises_a_linegeo_error():
    """A pair that indexes a missing point is bad input: LinegeoError (the
    package promises that every bad input raises one)."""
    with pytest.raises(LinegeoError, match="(?i)range|point"):
        linegeo.chain(np.array([[0, 5]]), points=np.zeros((2, 3)))


def test_segment_from_a_point_to_itself_raises_a_linegeo_error():
    with pytest.raises(LinegeoError, match="(?i)itself|same"):
        linegeo.chain(np.array([[1, 1]]), points=np.zeros((2, 3)))


# ---------------------------------------------------------- converters


# A 10-sided cylinder: side edges 36 degrees, cap rims 90.  At 40 degrees
# the creases are the two rims (2 closed loops of 10); at 20 the 10 side
# edges join them, every rim vertex is a junction (30 open one-edge lines).
CYLINDER_CASES = {40.0: (2, 2), 20.0: (30, 0)}


def _cylinder_lines(angle=40.0):
    model = linegeo.load(meshes.cylinder(sections=10))
    return linegeo.chain(linegeo.feature_edges(model, angle))


@pytest.mark.parametrize("angle", list(CYLINDER_CASES))
def test_polylines_to_pyvista_has_one_cell_per_line(angle):
    """Polylines.to_pyvista: one polyline cell per line, closed lines repeat
    their first point, each cell's length equals its line's length."""
    lines = _cylinder_lines(angle)
    assert (len(lines), lines.closed.sum()) == CYLINDER_CASES[angle]
    poly = lines.to_pyvista()
    assert poly.n_lines == len(lines)
    assert poly.n_points == len(lines.points)
    cells = poly.lines
    pos, i = 0, 0
    while pos < len(cells):
        k = cells[pos]
        ids = cells[pos + 1: pos + 1 + k]
        expected = np.arange(lines.offsets[i], lines.offsets[i + 1])
        if lines.closed[i]:
            expected = np.append(expected, expected[0])
        np.testing.assert_array_equal(ids, expected)
        pos += k + 1
        i += 1
    assert i == len(lines)
    np.testing.assert_array_equal(poly.cell_data["kind"], lines.kinds)
    sizes = poly.compute_cell_sizes(length=True, area=False, volume=False)
    np.testing.assert_allclose(sizes.cell_data["Length"], lines.lengths())


@pytest.mark.parametrize("angle", list(CYLINDER_CASES))
def test_polylines_to_path3d_has_the_same_length(angle):
    """to_path3d: one Line entity per polyline; the path's total length (and
    each entity's) equals the polyline lengths, closing segments included."""
    lines = _cylinder_lines(angle)
    path = lines.to_path3d()
    assert len(path.entities) == len(lines)
    assert path.length == pytest.approx(lines.lengths().sum())
    np.testing.assert_allclose([e.length(path.vertices) for e in path.entities], lines.lengths())


def test_polylines_arrays_round_trip():
    """arrays() holds everything needed to rebuild the same Polylines."""
    lines = _cylinder_lines()
    again = Polylines(**lines.arrays())
    np.testing.assert_array_equal(again.points, lines.points)
    np.testing.assert_allclose(again.lengths(), lines.lengths())
    np.testing.assert_array_equal(again.segments()[0], lines.segments()[0])
