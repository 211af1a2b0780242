"""The C kernels (``linegeo._core``, ``linegeo._rays``) and their wrappers in
``linegeo._kernels`` called with whatever a caller could pass.

The rule: every call returns, or raises ValueError, TypeError, MemoryError or
OverflowError; it never crashes, and under AddressSanitizer and
UndefinedBehaviorSanitizer it never makes a report.  ``test_any_input``
builds a valid call of an entry point, then spoils up to three of its
arguments (None, another dtype, another length, a non-contiguous, read-only,
unaligned or byte-swapped array, an output that overlaps another argument,
out-of-range ids, NaN and infinite values, huge or negative sizes); a call
left valid must also give the right answer.  The ``test_*_answer`` tests
check answers on inputs made to have a known one, and the ``test_regression_*``
tests replay the inputs that crashed or made a sanitizer report before the
kernels were hardened.

Examples per test follow ``LINEGEO_HYPOTHESIS_EXAMPLES`` (conftest: 25 by
default); the fuzz tests run twice that.  Under the sanitizers
(float-cast-overflow is not part of -fsanitize=undefined in GCC; libstdc++
is preloaded so that a C++ exception in Embree is not an ASan CHECK failure;
allocator_may_return_null makes an allocation ASan cannot make a NULL, as
glibc does, and so a MemoryError)::

    CFLAGS="-O1 -g -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer \
            -fno-sanitize-recover=all" LDFLAGS="-fsanitize=address,undefined,float-cast-overflow" \
        python setup.py -q build_ext --inplace --force
    LD_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libstdc++.so)" \
    ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:allocator_may_return_null=1:max_allocation_size_mb=4096 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 LINEGEO_HYPOTHESIS_EXAMPLES=500 \
        python -m pytest -s tests/test_kernel_inputs.py

(-s: UBSan's report goes to stderr, which pytest's capture would swallow.)
``LINEGEO_FUZZ_LOG=path`` appends each fuzzed call to ``path`` before it is
made, so the call that crashed is the file's last entry.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from linegeo import _core, _kernels

BASE = int(os.environ.get("LINEGEO_HYPOTHESIS_EXAMPLES", "25"))
FUZZ = settings(max_examples=2 * BASE, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                                HealthCheck.filter_too_much])
ANSWER = settings(max_examples=BASE, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

ALLOWED = (ValueError, TypeError, MemoryError, OverflowError)
NAN, INF = float("nan"), float("inf")

try:
    from linegeo import _rays, rays

    _rays.load(rays._library())
    HAVE_EMBREE = True
except Exception:  # (no Embree: the ray tests are skipped)
    HAVE_EMBREE = False

_LOG = os.environ.get("LINEGEO_FUZZ_LOG")


def _describe(a):
    if isinstance(a, np.ndarray):
        f = a.flags
        return (f"array({a.tolist()!r}, dtype={a.dtype.str}, shape={a.shape}, strides={a.strides}, "
                f"c_contiguous={f.c_contiguous}, aligned={f.aligned}, writeable={f.writeable}, "
                f"base_is_array={isinstance(a.base, np.ndarray)})")
    return repr(a)


#: entry points whose scratch tables are indexed by the largest id, and where
#: (ids, count) are in their arguments: a valid call with an id above 2**26
#: needs gigabytes (8 bytes per id up to it), so it is not made here (a
#: machine with the memory gives the answer, one without a MemoryError)
ID_TABLES = {"edge_topology": (0, 1), "chain": (0, 2), "w:edge_topology": (0, 1), "w:chain_segments": (0, 2)}


def needs_gigabytes(name, args):
    if name not in ID_TABLES:
        return False
    ids, n = (args[i] for i in ID_TABLES[name])
    try:
        ids = np.asarray(ids)
        n = int(n)
    except Exception:
        return False
    if ids.dtype.kind not in "iubf" or ids.size == 0:
        return False
    with np.errstate(all="ignore"):
        top = int(ids.astype(np.int64).max())
    return 2**26 <= top < n


def attempt(name, fn, args):
    """``(True, result)`` or ``(False, exception)`` for an allowed exception;
    any other exception fails the test."""
    if _LOG:
        fd = os.open(_LOG, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        os.write(fd, (f"{name}(" + ", ".join(map(_describe, args)) + ")\n").encode())
        os.close(fd)
    if needs_gigabytes(name, args):
        return False, None
    try:
        return True, fn(*args)
    except ALLOWED as exc:
        return False, exc


# ---------------------------------------------------------------------------
# spoiling arguments

DTYPES = {"d": np.float64, "q": np.int64, "i": np.int32, "b": np.uint8}
OTHER_DTYPES = [np.float64, np.int64, np.int32, np.uint8, np.bool_, np.int8, np.float32, np.int16, np.uint64,
                np.complex128]
SPECIAL_INTS = [-1, 0, 1, 2, 3, 7, 100, 2**31 - 1, -2**31, 2**31, 2**32 + 1, 2**53 + 1, 2**62, -2**62,
                2**63 - 1, -2**63]
SPECIAL_FLOATS = [NAN, INF, -INF, 1e308, -1e308, 5e-324, -0.0, 0.0, 1e19, -1e19, 2.0**63, 1e-300, 0.5]


def int_values(dtype):
    if dtype == np.bool_:
        return st.booleans()
    info = np.iinfo(dtype)
    special = [v for v in SPECIAL_INTS if info.min <= v <= info.max]
    return st.one_of(st.sampled_from(special), st.integers(int(info.min), int(info.max)))


float_values = st.one_of(st.sampled_from(SPECIAL_FLOATS), st.floats(allow_nan=True, allow_infinity=True))


def values_of(dtype):
    return float_values if np.dtype(dtype).kind == "f" else int_values(dtype)


#: a size or count a caller could pass: small, negative, huge, or no int at all
any_int = st.one_of(st.integers(-3, 300), st.sampled_from(SPECIAL_INTS + [2**63, 2**64, -2**63 - 1, 10**30]),
                    st.sampled_from([None, 1.5, "3", NAN]))
any_float = st.one_of(st.sampled_from(SPECIAL_FLOATS), st.floats(), st.sampled_from([None, "x", 10**400]))
any_flag = st.sampled_from([None, 0, 1, 2, "", [], True])
any_str = st.one_of(st.text(max_size=8), st.sampled_from([None, b"x", 5]))
any_bytes = st.one_of(st.binary(max_size=64), st.sampled_from([None, "v 1 2 3\n", 5]),
                      st.just(np.frombuffer(b"v 1 2 3\nf 1 1 1\n", np.uint8)[::2]))


def unaligned(a):
    raw = np.zeros(a.nbytes + 8, np.uint8)
    out = raw[1:1 + a.nbytes].view(a.dtype)
    out[...] = a.reshape(-1)
    return out


def spoil_buffer(data, args, i, kind):
    """A replacement for buffer argument i (``kind``: its type letter, upper
    case for an output)."""
    a = args[i]
    dt = np.dtype(DTYPES[kind.lower()])
    base = a if isinstance(a, np.ndarray) else np.zeros(3, dt)
    base = np.ascontiguousarray(base).reshape(-1)
    how = data.draw(st.sampled_from(["none", "dtype", "short", "empty", "long", "noncontig", "readonly",
                                     "unaligned", "swapped", "values", "fill", "alias", "list", "scalar", "2d"]))
    if how == "none":
        return None
    if how == "dtype":
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (complex to real)
            return base.astype(data.draw(st.sampled_from([d for d in OTHER_DTYPES if np.dtype(d) != base.dtype])))
    if how == "short":
        return base[: data.draw(st.integers(0, max(base.size - 1, 0)))].copy()
    if how == "empty":
        return base[:0].copy()
    if how == "long":
        extra = data.draw(st.integers(1, 7))
        return np.concatenate([base, np.zeros(extra, base.dtype)])
    if how == "noncontig":
        return np.repeat(base, 2)[::2]
    if how == "readonly":
        out = base.copy()
        out.flags.writeable = False
        return out
    if how == "unaligned":
        return unaligned(base) if base.itemsize > 1 else base[1:] if base.size else base
    if how == "swapped":
        return base.astype(base.dtype.newbyteorder(">")) if base.itemsize > 1 else base
    if how in ("values", "fill"):
        out = base.copy()
        if out.size:
            if how == "fill":
                out[:] = data.draw(values_of(out.dtype))
            else:
                for _ in range(data.draw(st.integers(1, 3))):
                    out[data.draw(st.integers(0, out.size - 1))] = data.draw(values_of(out.dtype))
        return out
    if how == "alias":  # the memory of another array argument, seen as this one's dtype
        others = [j for j, b in enumerate(args) if j != i and isinstance(b, np.ndarray) and b.flags.c_contiguous]
        if not others:
            return base
        b = args[data.draw(st.sampled_from(others))]
        if b.dtype == dt:
            return b
        raw = b.reshape(-1).view(np.uint8)
        return raw[: raw.size // dt.itemsize * dt.itemsize].view(dt)
    if how == "list":
        return base.tolist()
    if how == "scalar":
        return data.draw(st.sampled_from([0, 1.5, "abc", b"abcdefgh", object()]))
    return base.reshape(-1, 1) if base.size else base.reshape(0, 3)


def spoil(data, args, i, kind):
    if kind in "dqibDQIB":
        return spoil_buffer(data, args, i, kind)
    if kind == "n":
        return data.draw(any_int)
    if kind == "f":
        return data.draw(any_float)
    if kind == "p":
        return data.draw(any_flag)
    if kind == "S":
        return data.draw(any_str)
    if kind == "y":
        return data.draw(any_bytes)
    if kind in "gst":  # a capsule: none, another kind, or no capsule at all
        return data.draw(st.sampled_from([None, 0, "grid", object()] + list(CAPSULES.values())))
    raise AssertionError(kind)


CAPSULES = {}


def capsules():
    """One capsule of each kind, for passing where the other is expected."""
    if not CAPSULES:
        CAPSULES["grid"] = _core.crossing_grid(np.zeros(4), np.zeros(2), 0.0, 0.0, 1.0, 1, 1)
        CAPSULES["tree"] = _core.face_tree(np.array([0.0, 0, 0, 1, 0, 0, 0, 1, 0]), np.array([0, 1, 2], np.int64), None)
        if HAVE_EMBREE:
            CAPSULES["scene"] = _rays.scene(np.zeros(9), np.array([0, 1, 2], np.int64), None, 0.0, 0.0, 0.0, 1.0,
                                            0, 0)
    return CAPSULES


# ---------------------------------------------------------------------------
# valid calls of each entry point, with the checks of their answers

ENTRIES = {}


def entry(name):
    def deco(build):
        ENTRIES[name] = build
        return build
    return deco


class Case:
    """A valid call: fn(*args); kinds: a type letter per argument (d q i b:
    float64, int64, int32, one-byte buffers, upper case when written; n int,
    f float, p flag, S str, y bytes, g grid, s scene, t face tree); check(result) checks
    the answer of the call as made."""

    def __init__(self, fn, args, kinds, check=None):
        assert len(args) == len(kinds)
        self.fn, self.args, self.kinds, self.check = fn, list(args), kinds, check


coord = st.integers(-6, 6).map(lambda v: v / 2.0)


def points(data, n, elements=coord):
    return np.array(data.draw(st.lists(st.tuples(elements, elements, elements), min_size=n, max_size=n)),
                    np.float64).reshape(n, 3)


def ints(data, n, lo, hi):
    return np.array(data.draw(st.lists(st.integers(lo, hi), min_size=n, max_size=n)), np.int64)


def small_mesh(data, max_v=7, max_f=8):
    nv = data.draw(st.integers(3, max_v))
    m = data.draw(st.integers(0, max_f))
    return points(data, nv), ints(data, 3 * m, 0, nv - 1).reshape(m, 3)


def mesh_tables(V, F):
    """The topology tables of (V, F), as linegeo.topology makes them."""
    edges, _, off, perm, ef, fl, cnt, _ = _kernels.edge_topology(F, len(V), face_edges=False)
    N, A, DG, _ = _kernels.face_geometry(V, F, 1e-12, np.zeros(len(F), np.int64), 1)
    return SimpleNamespace(vertices=V, faces=F, edges=edges, edge_faces=ef, edge_face_count=cnt,
                           face_normals=N, degenerate=DG)


def topology_oracle(F):
    """edge_topology by numpy: (edges, perm, offsets, edge_faces, flipped, counts, half-edge edges)."""
    F = F.reshape(-1, 3)
    H = 3 * len(F)
    a, b = F.reshape(-1), F[:, [1, 2, 0]].reshape(-1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((np.arange(H), hi, lo))
    if H == 0:
        z = np.zeros(0, np.int64)
        return np.zeros((0, 2), np.int64), z, np.zeros(1, np.int64), np.zeros((0, 2), np.int64), z.astype(bool), z, z
    key = np.stack([lo[order], hi[order]], 1)
    new = np.r_[True, (key[1:] != key[:-1]).any(1)]
    start = np.flatnonzero(new)
    edges = key[start]
    counts = np.diff(np.r_[start, H])
    f0 = order[start] // 3
    f1 = np.where(counts >= 2, order[np.minimum(start + 1, H - 1)] // 3, -1)
    h1 = order[np.minimum(start + 1, H - 1)]
    flipped = (counts == 2) & ((a[order[start]] == edges[:, 0]) == (a[h1] == edges[:, 0]))
    he = np.empty(H, np.int64)
    he[order] = np.cumsum(new) - 1
    return edges, order, np.r_[start, H], np.stack([f0, f1], 1), flipped, counts, he


@entry("edge_topology")
def build_edge_topology(data):
    V, F = small_mesh(data)
    H = F.size
    he = np.empty(H, np.int64) if data.draw(st.booleans()) else None
    out = [np.empty(H, np.int64), np.empty(H + 1, np.int64), np.empty(2 * H, np.int64), np.empty(2 * H, np.int64),
           np.empty(H, np.bool_), np.empty(H, np.int64)]
    args = [F.reshape(-1), len(V), he] + out

    def check(res):
        edges, order, off, ef, fl, counts, hev = topology_oracle(F)
        E = len(edges)
        assert res == (E, int((counts == 1).sum()), int((counts >= 3).sum()), int(fl.sum()))
        perm, offs, ed, efo, flo, cnt = out
        np.testing.assert_array_equal(perm, order)
        np.testing.assert_array_equal(offs[: E + 1], off)
        np.testing.assert_array_equal(ed[: 2 * E].reshape(-1, 2), edges)
        np.testing.assert_array_equal(efo[: 2 * E].reshape(-1, 2), ef)
        np.testing.assert_array_equal(flo[:E], fl)
        np.testing.assert_array_equal(cnt[:E], counts)
        if he is not None:
            np.testing.assert_array_equal(he, hev)

    return Case(_core.edge_topology, args, "qnQQQQQBQ", check)


def weld_oracle(V, lo, tol):
    """(inverse, first) of weld by its definition, for finite coordinates."""
    keys = {}
    inverse, first = [], []
    for i, p in enumerate(V):
        if tol == 0:
            k = tuple(float(x) + 0.0 for x in p)
        else:
            k = tuple(float(x) for x in np.floor((p - lo) * (1.0 / tol) + 0.5))
        if k not in keys:
            keys[k] = len(first)
            first.append(i)
        inverse.append(keys[k])
    return np.array(inverse, np.int64), np.array(first, np.int64)


@entry("weld")
def build_weld(data):
    n = data.draw(st.integers(0, 12))
    pool = points(data, data.draw(st.integers(1, 4)))
    V = pool[ints(data, n, 0, len(pool) - 1)] if n else np.zeros((0, 3))
    V = V + np.array(data.draw(st.lists(st.sampled_from([0.0, -0.0, 0.1, 1e-9]), min_size=3 * n,
                                        max_size=3 * n))).reshape(n, 3) if n else V
    lo = points(data, 1).reshape(3)
    tol = data.draw(st.sampled_from([0.0, 0.25, 0.5, 1.0, 3.0]))
    inv, first = np.empty(n, np.int64), np.empty(n, np.int64)

    def check(U):
        i0, f0 = weld_oracle(V, lo, tol)
        assert U == len(f0)
        np.testing.assert_array_equal(inv, i0)
        np.testing.assert_array_equal(first[:U], f0)

    return Case(_core.weld, [V.reshape(-1), lo, tol, inv, first], "ddfQQ", check)


def check_chains(P, kinds, L, NP, pts, segs, po, so, closed, first=-1):
    """The invariants of chain's output: every segment once; the j-th segment
    of a chain joins its j-th and next point (wrapping when closed); points
    inside a chain pass through (two segments of one kind meet there), open
    chains end where none does; a chain has one kind; with ``first``, its
    chains come first."""
    P = P.reshape(-1, 2)
    K = len(P)
    assert sorted(segs.tolist()) == list(range(K))
    assert po[0] == 0 and so[0] == 0 and po[L] == NP and so[L] == K
    deg = np.bincount(P.reshape(-1), minlength=1) if K else np.zeros(1, np.int64)
    kinds_at = {}
    for (a, b), k in zip(P.tolist(), kinds.tolist()):
        kinds_at.setdefault(a, set()).add(k)
        kinds_at.setdefault(b, set()).add(k)

    def passes(v):
        return deg[v] == 2 and len(kinds_at[v]) == 1

    seen_other = False
    for c in range(L):
        p = pts[po[c]: po[c + 1]].tolist()
        s = segs[so[c]: so[c + 1]].tolist()
        assert len(s) >= 1
        assert len(p) == len(s) + (0 if closed[c] else 1)
        for j, e in enumerate(s):
            assert {p[j], p[(j + 1) % len(p)]} == set(P[e].tolist())
        assert len({int(kinds[e]) for e in s}) == 1
        if closed[c]:
            assert all(passes(v) for v in p)
        else:
            assert all(passes(v) for v in p[1:-1]) and not passes(p[0]) and not passes(p[-1])
        if first >= 0:
            is_first = kinds[s[0]] == first
            assert not (is_first and seen_other)
            seen_other |= not is_first


@entry("chain")
def build_chain(data):
    n = data.draw(st.integers(2, 9))
    K = data.draw(st.integers(0, 10))
    pairs = []
    for _ in range(K):
        a = data.draw(st.integers(0, n - 1))
        b = data.draw(st.integers(0, n - 2))
        pairs.append((a, b + (b >= a)))
    P = np.array(pairs, np.int64).reshape(-1)
    kinds = ints(data, K, 0, 2)
    first = data.draw(st.sampled_from([-1, 0, 1]))
    out = [np.empty(2 * K, np.int64), np.empty(K, np.int64), np.empty(K + 1, np.int64), np.empty(K + 1, np.int64),
           np.empty(max(K, 1), np.int64)]

    def check(res):
        L, NP = res
        pts, segs, po, so, cl = out
        check_chains(P, kinds, L, NP, pts, segs, po, so, cl, first)

    return Case(_core.chain, [P, kinds, n] + out + [first], "qqnQQQQQn", check)


def components_oracle(P, mask, n):
    parent = list(range(n))

    def root(v):
        while parent[v] != v:
            v = parent[v]
        return v

    for k, (a, b) in enumerate(P.reshape(-1, 2).tolist()):
        if a < 0 or b < 0 or (mask is not None and not mask[k]):
            continue
        ra, rb = root(a), root(b)
        parent[max(ra, rb)] = min(ra, rb)
    ids, labels = {}, []
    for v in range(n):
        labels.append(ids.setdefault(root(v), len(ids)))
    return np.array(labels, np.int64), len(ids)


@entry("components")
def build_components(data):
    n = data.draw(st.integers(0, 10))
    K = data.draw(st.integers(0, 10))
    P = ints(data, 2 * K, -1, n - 1) if n else np.full(2 * K, -1, np.int64)
    mask = np.array(data.draw(st.lists(st.booleans(), min_size=K, max_size=K)), np.bool_) \
        if data.draw(st.booleans()) else None
    labels = np.empty(n, np.int64)

    def check(C):
        want, count = components_oracle(P, mask, n)
        assert C == count
        np.testing.assert_array_equal(labels, want)

    return Case(_core.components, [P, mask, n, labels], "qbnQ", check)


@entry("plane_offsets")
def build_plane_offsets(data):
    V, F = small_mesh(data)
    N = points(data, len(F))
    out = np.empty(len(F))

    def check(res):
        p = V[F[:, 0]] if len(F) else np.zeros((0, 3))
        np.testing.assert_array_equal(out, N[:, 0] * p[:, 0] + N[:, 1] * p[:, 1] + N[:, 2] * p[:, 2])

    return Case(_core.plane_offsets, [V.reshape(-1), F.reshape(-1), N.reshape(-1), out], "dqdD", check)


def pinhole(P, M, W, H, f, persp):
    R, e = M[:9].reshape(3, 3), M[9:]
    d = P - e
    x = R[0, 0] * d[:, 0] + R[0, 1] * d[:, 1] + R[0, 2] * d[:, 2]
    y = R[1, 0] * d[:, 0] + R[1, 1] * d[:, 1] + R[1, 2] * d[:, 2]
    w = R[2, 0] * d[:, 0] + R[2, 1] * d[:, 1] + R[2, 2] * d[:, 2]
    if persp:
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(w > 0, 1.0 / np.where(w > 0, w, 1.0), NAN)
        x, y = x * inv, y * inv
    return np.stack([W / 2.0 + x * f, H / 2.0 - y * f], 1), w


@entry("project")
def build_project(data):
    N = data.draw(st.integers(0, 6))
    P = points(data, N)
    M = np.array(data.draw(st.lists(coord, min_size=12, max_size=12)), np.float64)
    W, H, f = data.draw(st.sampled_from([(640.0, 480.0, 500.0), (10.0, 10.0, 1.0)]))
    persp = data.draw(st.booleans())
    px, z = np.empty(2 * N), np.empty(N)

    def check(res):
        want_px, want_z = pinhole(P, M, W, H, f, persp)
        np.testing.assert_array_equal(px.reshape(-1, 2), want_px)
        np.testing.assert_array_equal(z, want_z)

    return Case(_core.project, [P.reshape(-1), M, W, H, f, persp, px, z], "ddfffpDD", check)


@entry("face_geometry")
def build_face_geometry(data):
    V, F = small_mesh(data)
    m = len(F)
    C = data.draw(st.integers(1, 3))
    labels = ints(data, m, 0, C - 1)
    tol = data.draw(st.sampled_from([0.0, 1e-12, 1.0]))
    N, A, DG, VOL = np.empty(3 * m), np.empty(m), np.empty(m, np.bool_), np.empty(C)

    def check(res):
        a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
        cr = np.cross(b - a, c - a) if m else np.zeros((0, 3))
        ln = np.sqrt((cr**2).sum(1))
        np.testing.assert_allclose(A, 0.5 * ln)
        np.testing.assert_array_equal(DG, ln <= tol)
        with np.errstate(divide="ignore", invalid="ignore"):
            want = np.where((ln > tol)[:, None], cr / np.where(ln > 0, ln, 1)[:, None], 0.0)
        np.testing.assert_allclose(N.reshape(-1, 3), want, atol=1e-12)
        vol = np.zeros(C)
        np.add.at(vol, labels, (a * np.cross(b, c)).sum(1) if m else np.zeros(0))
        np.testing.assert_allclose(VOL, vol, atol=1e-9)

    return Case(_core.face_geometry, [V.reshape(-1), F.reshape(-1), tol, labels, N, A, DG, VOL], "dqfqDDBD", check)


def cos_oracle(t):
    ef, cnt, N, DG = t.edge_faces, t.edge_face_count, t.face_normals, t.degenerate
    out = np.full(len(ef), NAN)
    for k, (a, b) in enumerate(ef.tolist()):
        if cnt[k] == 2 and a >= 0 and b >= 0 and not DG[a] and not DG[b]:
            out[k] = N[a, 0] * N[b, 0] + N[a, 1] * N[b, 1] + N[a, 2] * N[b, 2]
    return out


@entry("edge_cos")
def build_edge_cos(data):
    t = mesh_tables(*small_mesh(data))
    out = np.empty(len(t.edges))

    def check(res):
        np.testing.assert_array_equal(out, cos_oracle(t))

    return Case(_core.edge_cos, [t.face_normals.reshape(-1), t.edge_faces.reshape(-1), t.edge_face_count,
                                 t.degenerate, out], "dqqbD", check)


@entry("bounds")
def build_bounds(data):
    n = data.draw(st.integers(0, 6))
    V = points(data, n, st.one_of(coord, st.sampled_from([NAN, INF, -INF])))
    out = np.empty(6)

    def check(bad):
        ok = np.isfinite(V).all(1)
        assert bad == int((~ok).sum())
        lo = V[ok].min(0) if ok.any() else np.full(3, INF)
        hi = V[ok].max(0) if ok.any() else np.full(3, -INF)
        np.testing.assert_array_equal(out, np.r_[lo, hi])

    return Case(_core.bounds, [V.reshape(-1), out], "dD", check)


def segments(data, n, elements=st.integers(0, 20).map(float)):
    return np.array(data.draw(st.lists(st.tuples(elements, elements, elements, elements), min_size=n, max_size=n)),
                    np.float64).reshape(n, 4)


def grid_args(data):
    M = data.draw(st.integers(0, 6))
    B = segments(data, M)
    zb = np.array(data.draw(st.lists(st.sampled_from([1.0, 2.0, 3.0]), min_size=2 * M, max_size=2 * M)))
    cell = data.draw(st.sampled_from([1.0, 2.5, 7.0, 50.0]))
    g = int(20 // cell) + 1
    return [B.reshape(-1), zb, 0.0, 0.0, cell, g, g]


def brute_crossings(A, za, B, zb, near, persp):
    """The (ia, t) of crossings by the definition in core.c, pair by pair."""
    hits = []
    for i, a in enumerate(A.reshape(-1, 4)):
        if not np.isfinite(a).all():
            continue
        for j, b in enumerate(B.reshape(-1, 4)):
            if not np.isfinite(b).all():
                continue
            rx, ry, sx, sy = a[2] - a[0], a[3] - a[1], b[2] - b[0], b[3] - b[1]
            den = rx * sy - ry * sx
            if not abs(den) > 1e-12 * math.sqrt((rx * rx + ry * ry) * (sx * sx + sy * sy)):
                continue
            qx, qy = b[0] - a[0], b[1] - a[1]
            t, u = (qx * sy - qy * sx) / den, (qx * ry - qy * rx) / den
            if t < 0 or t > 1 or u < 0 or u > 1:
                continue
            z0, z1 = za[2 * i], za[2 * i + 1]
            w0, w1 = zb[2 * j], zb[2 * j + 1]
            if persp:
                t = t * z0 / ((1 - t) * z1 + t * z0)
                u = u * w0 / ((1 - u) * w1 + u * w0)
            slack = 0.0 if near is None else near[i]
            if (1 - u) * w0 + u * w1 < (1 - t) * z0 + t * z1 + slack:
                hits.append((i, t))
    return sorted(hits)


@entry("crossing_grid")
def build_crossing_grid(data):
    args = grid_args(data)

    def check(grid):
        ia, _ = _kernels.crossings(grid, np.zeros((0, 4)), np.zeros((0, 2)), None, False)
        assert len(ia) == 0

    return Case(_core.crossing_grid, args, "ddfffnn", check)


@entry("crossings")
def build_crossings(data):
    gargs = grid_args(data)
    grid = _core.crossing_grid(*gargs)
    N = data.draw(st.integers(0, 6))
    A = segments(data, N)
    za = np.array(data.draw(st.lists(st.sampled_from([1.0, 2.0, 3.0]), min_size=2 * N, max_size=2 * N)))
    near = np.full(N, 0.5) if data.draw(st.booleans()) else None
    persp = data.draw(st.sampled_from([0, 1]))

    def check(raw):
        hits = np.frombuffer(raw, _kernels._HIT)
        assert (np.diff(hits["ia"]) >= 0).all()
        want = brute_crossings(A, za, gargs[0], gargs[1], near, persp)
        got = sorted(zip(hits["ia"].tolist(), hits["t"].tolist()))
        assert [i for i, _ in got] == [i for i, _ in want]
        np.testing.assert_allclose([t for _, t in got], [t for _, t in want], atol=1e-12)

    return Case(_core.crossings, [grid, A.reshape(-1), za, near, persp], "gdddn", check)


@entry("self_crossings")
def build_self_crossings(data):
    gargs = grid_args(data)
    grid = _core.crossing_grid(*gargs)
    persp = data.draw(st.sampled_from([0, 1]))

    def check(raw):
        hits = np.frombuffer(raw, _kernels._HIT)
        assert (np.diff(hits["ia"]) >= 0).all()
        M = len(gargs[1]) // 2
        assert ((hits["ia"] >= 0) & (hits["ia"] < max(M, 1))).all()

    return Case(_core.self_crossings, [grid, persp], "gn", check)


def greedy_order(E, closed, x0, y0):
    """order_paths by its definition: the nearest free end (ties: lower end id)."""
    n = len(closed)
    ends = E.reshape(2 * n, 2)
    done = [False] * n
    px, py, order, rev, travel = x0, y0, [], [], 0.0
    for _ in range(n):
        best, bd = -1, INF
        for e in range(2 * n):
            if done[e % n]:
                continue
            dx, dy = ends[e, 0] - px, ends[e, 1] - py
            d = dx * dx + dy * dy
            if d < bd or (d == bd and e < best):
                best, bd = e, d
        p = best % n
        done[p] = True
        order.append(p)
        rev.append(best >= n and not closed[p])
        travel += math.sqrt(bd)
        px, py = ends[p] if (closed[p] or best >= n) else ends[p + n]
    return order, rev, travel


@entry("order_paths")
def build_order_paths(data):
    n = data.draw(st.integers(0, 8))
    E = np.array(data.draw(st.lists(st.integers(-5, 5).map(float), min_size=4 * n, max_size=4 * n)))
    closed = ints(data, n, 0, 1)
    x0, y0 = data.draw(coord), data.draw(coord)
    order, rev = np.empty(n, np.int64), np.empty(n, np.int64)

    def check(travel):
        o, r, t = greedy_order(E, closed, x0, y0)
        assert order.tolist() == o
        assert rev.astype(bool).tolist() == r
        assert travel == pytest.approx(t)

    return Case(_core.order_paths, [E, closed, x0, y0, order, rev], "dqffQQ", check)


@entry("contour_edges")
def build_contour_edges(data):
    t = mesh_tables(*small_mesh(data))
    m = len(t.faces)
    D = np.array(data.draw(st.lists(coord, min_size=m, max_size=m)), np.float64)
    view = points(data, 1).reshape(3)
    persp = data.draw(st.booleans())
    tol = data.draw(st.sampled_from([0.0, 1e-12, 0.5]))
    wide = data.draw(st.booleans())
    two = np.flatnonzero(t.edge_face_count == 2)
    pairs = t.edge_faces[two].astype(np.int64 if wide else np.int32).reshape(-1)
    pair_ids = two if data.draw(st.booleans()) else None
    front = np.empty(m, np.bool_)
    toward = np.empty(m, np.bool_) if data.draw(st.booleans()) else None

    def check(raw):
        Nf = t.face_normals
        d = Nf[:, 0] * view[0] + Nf[:, 1] * view[1] + Nf[:, 2] * view[2]
        value = d - D if persp else -d
        np.testing.assert_array_equal(front, value > tol)
        if toward is not None:
            np.testing.assert_array_equal(toward, value > -tol)
        P = pairs.reshape(-1, 2)
        k = np.flatnonzero(front[P[:, 0]] != front[P[:, 1]])
        np.testing.assert_array_equal(np.frombuffer(raw, np.int64), k if pair_ids is None else pair_ids[k])

    kinds = "dddpf" + ("q" if wide else "i") + "pqBB"
    return Case(_core.contour_edges, [t.face_normals.reshape(-1), D, view, persp, tol, pairs, wide, pair_ids, front,
                                      toward], kinds, check)


@entry("count_flags")
def build_count_flags(data):
    t = mesh_tables(*small_mesh(data))
    cos = cos_oracle(t) if data.draw(st.booleans()) else None
    cmax = data.draw(st.sampled_from([0.5, -1.0, 1.0]))
    one, many, sharp = data.draw(st.sampled_from([(1, 2, 4), (0, 2, 0), (1, 0, 4)]))
    E = len(t.edges)
    flags = np.empty(E, np.uint8)

    def check(res):
        c = cos_oracle(t)
        cnt = t.edge_face_count
        want = np.where(cnt == 1, one, 0) | np.where(cnt >= 3, many, 0) | np.where(c <= cmax, sharp, 0)
        np.testing.assert_array_equal(flags, want.astype(np.uint8))

    return Case(_core.count_flags, [t.edge_face_count, cos, t.edge_faces.reshape(-1), t.degenerate,
                                    t.face_normals.reshape(-1), cmax, one, many, sharp, flags], "qdqbdfnnnB", check)


@entry("edge_rows")
def build_edge_rows(data):
    t = mesh_tables(*small_mesh(data))
    E = len(t.edges)
    K = data.draw(st.integers(0, 6)) if E else 0
    ids = ints(data, K, 0, E - 1) if K else np.zeros(0, np.int64)
    want = np.array(data.draw(st.lists(st.booleans(), min_size=K, max_size=K)), np.bool_)
    values = cos_oracle(t) if data.draw(st.booleans()) else None
    tol = data.draw(st.sampled_from([0.0, 0.5]))
    pairs, faces, vals, bend = np.empty(2 * K, np.int64), np.empty(2 * K, np.int64), np.empty(K), np.empty(K, np.int8)

    def check(res):
        np.testing.assert_array_equal(pairs.reshape(-1, 2), t.edges[ids])
        np.testing.assert_array_equal(faces.reshape(-1, 2), t.edge_faces[ids])
        np.testing.assert_array_equal(vals, cos_oracle(t)[ids])
        for k, e in enumerate(ids.tolist()):
            c = vals[k]
            if not want[k] or not np.isfinite(c):
                assert bend[k] == 0
                continue
            lo, hi = t.edges[e]
            f0, f1 = t.edge_faces[e]
            opp = int(t.faces[f1].sum()) - lo - hi
            q, p, nn = t.vertices[opp], t.vertices[lo], t.face_normals[f0]
            d = (q[0] - p[0]) * nn[0] + (q[1] - p[1]) * nn[1] + (q[2] - p[2]) * nn[2]
            assert bend[k] == (1 if d < 0 else -1 if d > tol else 0)

    args = [ids, want, t.edges.reshape(-1), t.edge_faces.reshape(-1), values, t.faces.reshape(-1),
            t.vertices.reshape(-1), t.face_normals.reshape(-1), pairs, faces, vals, bend, t.edge_face_count,
            t.degenerate, tol]
    return Case(_core.edge_rows, args, "qbqqdqddQQDBqbf", check)


@entry("repeated_corners")
def build_repeated_corners(data):
    _, F = small_mesh(data)
    out = np.empty(len(F), np.bool_)

    def check(count):
        want = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
        assert count == int(want.sum())
        np.testing.assert_array_equal(out, want)

    return Case(_core.repeated_corners, [F.reshape(-1), out], "qB", check)


@entry("place_instances")
def build_place_instances(data):
    G = data.draw(st.integers(1, 3))
    meshes = [small_mesh(data, max_v=5, max_f=3) for _ in range(G)]
    nv = np.array([len(V) for V, _ in meshes], np.int64)
    nf = np.array([len(F) for _, F in meshes], np.int64)
    gi = ints(data, data.draw(st.integers(0, 4)), 0, G - 1)
    T = np.array(data.draw(st.lists(coord, min_size=16 * len(gi), max_size=16 * len(gi))), np.float64)
    flip = np.array(data.draw(st.lists(st.booleans(), min_size=len(gi), max_size=len(gi))), np.bool_)
    V0 = np.concatenate([V for V, _ in meshes]).reshape(-1)
    F0 = np.concatenate([F for _, F in meshes]).reshape(-1)
    V = np.empty(3 * int(nv[gi].sum()))
    F = np.empty(3 * int(nf[gi].sum()), np.int64)

    def check(bad):
        assert bad == -1
        M = T.reshape(-1, 4, 4)
        want_v = [meshes[g][0] @ M[k, :3, :3].T + M[k, :3, 3] for k, g in enumerate(gi)]
        base = np.cumsum(nv[gi]) - nv[gi]
        want_f = [(meshes[g][1][:, ::-1] if flip[k] else meshes[g][1]) + base[k] for k, g in enumerate(gi)]
        np.testing.assert_allclose(V, np.concatenate(want_v + [np.zeros((0, 3))]).reshape(-1), atol=1e-12)
        np.testing.assert_array_equal(F, np.concatenate(want_f + [np.zeros((0, 3), np.int64)]).reshape(-1))

    return Case(_core.place_instances, [V0, F0, nv, nf, gi, T, flip, V, F], "dqqqqdbDQ", check)


def normals_oracle(V, F):
    """Max's weights, summed as the kernel sums them (per corner index, then
    added: faces that cancel exactly, a triangle and its reverse, cancel
    to the same zero)."""
    acc = np.zeros_like(V)
    for i in range(3):
        a, b = V[F[:, (i + 1) % 3]] - V[F[:, i]], V[F[:, (i + 2) % 3]] - V[F[:, i]]
        w = (a * a).sum(axis=1) * (b * b).sum(axis=1)
        c = np.cross(a, b) / np.where(w > 0, w, np.inf)[:, None]
        for j in range(3):
            acc[:, j] += np.bincount(F[:, i], weights=c[:, j], minlength=len(V))
    norm = np.linalg.norm(acc, axis=1, keepdims=True)
    return np.divide(acc, norm, out=np.zeros_like(acc), where=norm > 0)


@entry("vertex_normals")
def build_vertex_normals(data):
    V, F = small_mesh(data)
    N = np.empty(V.size)

    def check(_):
        np.testing.assert_allclose(N.reshape(-1, 3), normals_oracle(V, F), atol=1e-12)

    return Case(_core.vertex_normals, [V.reshape(-1), F.reshape(-1), N], "dqD", check)


@entry("curvature")
def build_curvature(data):
    V, F = small_mesh(data)
    N = normals_oracle(V, F)
    ok = np.array(data.draw(st.lists(st.booleans(), min_size=len(F), max_size=len(F))), np.bool_)
    n = len(V)
    outs = [np.empty(n), np.empty(n), np.empty(3 * n), np.empty(3 * n), np.empty(4 * n), np.empty(n)]

    def check(_):
        k1, k2, d1, d2, dc, w = outs
        assert np.isfinite(np.concatenate(outs)).all()
        assert (np.abs(k1) >= np.abs(k2) - 1e-12).all() and (w >= -1e-12).all()
        has = np.linalg.norm(N, axis=1) > 0
        d1, d2 = d1.reshape(-1, 3)[has], d2.reshape(-1, 3)[has]
        np.testing.assert_allclose(np.cross(d1, d2), N[has], atol=1e-9)

    return Case(_core.curvature, [V.reshape(-1), F.reshape(-1), N.reshape(-1), ok, *outs], "dqdbDDDDDD", check)


@entry("smooth_normals")
def build_smooth_normals(data):
    V, F = small_mesh(data)
    N = normals_oracle(V, F)
    E = mesh_tables(V, F).edges
    passes = data.draw(st.integers(0, 3))
    out = np.empty(N.size)

    def check(_):
        want = N.copy()
        deg = np.bincount(E.reshape(-1), minlength=len(V)).astype(float)
        # where a vertex's sum cancels to about nothing (its neighbours' normals
        # the opposite of its own), the direction is rounding's: not compared
        settled = np.ones(len(V), bool)
        for _ in range(passes):
            acc = np.zeros_like(want)
            np.add.at(acc, E[:, 0], want[E[:, 1]])
            np.add.at(acc, E[:, 1], want[E[:, 0]])
            x = np.where(deg[:, None] > 0, want + acc / np.maximum(deg, 1)[:, None], want)
            norm = np.linalg.norm(x, axis=1, keepdims=True)
            settled &= (norm[:, 0] > 1e-9) | (deg == 0)
            settled &= np.bincount(E.reshape(-1), weights=np.repeat(~settled[E].all(axis=1), 2),
                                   minlength=len(V)) == 0  # (and the vertices next to one)
            want = np.where(deg[:, None] > 0, np.divide(x, norm, out=np.zeros_like(x), where=norm > 0), want)
        np.testing.assert_allclose(out.reshape(-1, 3)[settled], want[settled], atol=1e-9)

    start, nbr = _kernels.vertex_neighbours(E, len(V))
    return Case(_core.smooth_normals, [start, nbr, N.reshape(-1), passes, out], "qqdnD", check)


@entry("face_edges")
def build_face_edges(data):
    V, F = small_mesh(data)
    _, want, off, perm, *_ = _kernels.edge_topology(F, len(V))
    out = np.empty(3 * len(F), np.int64)

    def check(_):
        np.testing.assert_array_equal(out.reshape(-1, 3), want)

    return Case(_core.face_edges, [perm, off, out], "qqQ", check)


@entry("vertex_neighbours")
def build_vertex_neighbours(data):
    V, F = small_mesh(data)
    E = mesh_tables(V, F).edges
    n = len(V)
    start, nbr = np.empty(n + 1, np.int64), np.empty(2 * len(E), np.int64)

    def check(_):
        for v in range(n):
            want = sorted([int(b) for a, b in E if a == v] + [int(a) for a, b in E if b == v])
            assert sorted(nbr[start[v]:start[v + 1]].tolist()) == want

    return Case(_core.vertex_neighbours, [E.reshape(-1), n, start, nbr], "qnQQ", check)


@entry("radial_curvature")
def build_radial_curvature(data):
    V, F = small_mesh(data)
    n = len(V)
    N = normals_oracle(V, F)
    rows = [points(data, n) for _ in range(2)]
    k1, k2 = (np.array(data.draw(st.lists(coord, min_size=n, max_size=n))) for _ in range(2))
    C = np.array(data.draw(st.lists(coord, min_size=4 * n, max_size=4 * n)))
    view = points(data, 1).reshape(-1)
    persp = data.draw(st.booleans())
    outs = [np.empty(n) for _ in range(3)]

    def check(_):
        v = (view - V) if persp else np.broadcast_to(-view, V.shape)
        v = np.divide(v, np.linalg.norm(v, axis=1, keepdims=True), out=np.zeros_like(V),
                      where=np.linalg.norm(v, axis=1, keepdims=True) > 0)
        u, w = (v * rows[0]).sum(1), (v * rows[1]).sum(1)
        np.testing.assert_allclose(outs[0], k1 * u * u + k2 * w * w, atol=1e-9)
        np.testing.assert_allclose(outs[2], (v * N).sum(1), atol=1e-9)
        assert np.isfinite(outs[1]).all()

    return Case(_core.radial_curvature, [V.reshape(-1), N.reshape(-1), rows[0].reshape(-1), rows[1].reshape(-1), k1, k2,
                                         C, view, persp, *outs], "ddddddddpDDD", check)


@entry("view_curvature")
def build_view_curvature(data):
    V, F = small_mesh(data)
    n = len(V)
    N = normals_oracle(V, F)
    d1 = points(data, n)
    d2 = points(data, n)
    k1, k2 = (np.array(data.draw(st.lists(coord, min_size=n, max_size=n))) for _ in range(2))
    view = points(data, 1).reshape(-1)
    persp = data.draw(st.booleans())
    q1, t1, dq = np.empty(n), np.empty(3 * n), np.empty(n)

    def check(_):
        assert np.isfinite(q1).all() and (q1 >= -1e-12).all() and np.isfinite(dq).all()
        assert np.isfinite(t1).all()

    return Case(_core.view_curvature, [V.reshape(-1), F.reshape(-1), N.reshape(-1), d1.reshape(-1), d2.reshape(-1),
                                       k1, k2, view, persp, q1, t1, dq], "dqddddddpDDD", check)


@entry("isolines")
def build_isolines(data):
    V, F = small_mesh(data)
    t = mesh_tables(V, F)
    FE = _kernels.edge_topology(F, len(V))[1] if len(F) else np.zeros((0, 3), np.int64)
    g = np.array(data.draw(st.lists(coord, min_size=len(V), max_size=len(V))))
    levels = np.array(sorted(set(data.draw(st.lists(coord, min_size=1, max_size=3)))))
    mask = np.array(data.draw(st.lists(st.booleans(), min_size=len(F), max_size=len(F))), np.bool_)

    def check(result):
        raw_p, raw_s = result
        p, sg = np.frombuffer(raw_p, _kernels._POINT), np.frombuffer(raw_s, _kernels._SEGMENT)
        E = t.edges
        band = np.searchsorted(levels, g, side="right")
        want_p = sum(abs(int(band[a]) - int(band[b])) for a, b in E)
        want_s = sum(int(band[f].max() - band[f].min()) for f in F[mask])
        assert len(p) == want_p and len(sg) == want_s
        if len(sg):
            assert sg["p"].min() >= 0 and max(sg["p"].max(), sg["q"].max()) < len(p)
            assert mask[sg["f"]].all()

    return Case(_core.isolines, [t.edges.reshape(-1), F.reshape(-1), np.ascontiguousarray(FE).reshape(-1), g, levels,
                                 mask, None], "qqqddbb", check)


def test_place_instances_names_the_mesh_with_a_corner_outside_its_vertices():
    V0 = np.zeros(3 * 6)
    F0 = np.array([0, 1, 2, 0, 1, 3], np.int64)  # the second mesh's 3 is its fourth vertex: it has three
    V, F, bad = _kernels.place_instances(V0, F0, [3, 3], [1, 1], [0, 1, 1], np.tile(np.eye(4), (3, 1)),
                                         [False] * 3)
    assert bad == 1


def path_oracle(pixels, ids, offsets, closed, qi, head):
    lines = []
    P = pixels.reshape(-1, 2)
    for i in range(len(offsets) - 1):
        pts = [P[v] for v in ids[offsets[i]: offsets[i + 1]]]
        d = " L".join(f"{x:.3f} {y:.3f}" for x, y in pts)
        lines.append(f'{head}{qi[i]}" d="' + ("M" + d if pts else "") + (" Z" if closed[i] else "") + '"/>')
    return "\n".join(lines)


@entry("path_elements")
def build_path_elements(data):
    Pn = data.draw(st.integers(1, 6))
    pixels = np.array(data.draw(st.lists(st.one_of(st.floats(-1e7, 1e7), st.sampled_from([NAN, INF, -0.0001])),
                                         min_size=2 * Pn, max_size=2 * Pn)))
    n = data.draw(st.integers(0, 4))
    sizes = ints(data, n, 0, 4)
    offsets = np.r_[0, np.cumsum(sizes)].astype(np.int64)
    ids = ints(data, int(offsets[-1]), 0, Pn - 1)
    closed, qi = ints(data, n, 0, 1), ints(data, n, -3, 3)
    head = data.draw(st.sampled_from(['<path class="q', "", "x"]))

    def check(s):
        assert s == path_oracle(pixels, ids, offsets, closed, qi, head)

    return Case(_core.path_elements, [pixels, ids, offsets, closed, qi, head], "dqqqqS", check)


def obj_text(data):
    """OBJ text of a random mesh, and its (V, F) as read_obj should give them."""
    nv = data.draw(st.integers(1, 6))
    V = points(data, nv)
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in V.tolist()]
    F = []
    for _ in range(data.draw(st.integers(0, 4))):
        k = data.draw(st.integers(3, 5))
        poly = ints(data, k, 0, nv - 1)
        neg = data.draw(st.booleans())
        lines.append("f " + " ".join(str(v - nv if neg else v + 1) + data.draw(st.sampled_from(["", "/1", "//2"]))
                                      for v in poly.tolist()))
        F += [[poly[0], poly[j], poly[j + 1]] for j in range(1, k - 1)]
    return ("\n".join(lines) + "\n").encode(), V, np.array(F, np.int64).reshape(-1, 3)


@entry("read_obj")
def build_read_obj(data):
    text, V, F = obj_text(data)

    def check(res):
        Vb, Fb, labels, polygon, names, error, box, bad, objects, object_names = res
        assert error is None and objects == -1 and object_names == []
        np.testing.assert_array_equal(np.frombuffer(Vb, np.float64).reshape(-1, 3), V)
        np.testing.assert_array_equal(np.frombuffer(Fb, np.int64).reshape(-1, 3), F)

    return Case(_core.read_obj, [text], "y", check)


def pieces_args(data):
    L = data.draw(st.integers(0, 4))
    npts = ints(data, L, 0, 4)
    offsets = np.r_[0, np.cumsum(npts)].astype(np.int64)
    NP = int(offsets[-1])
    closed = np.array(data.draw(st.lists(st.booleans(), min_size=L, max_size=L)), np.bool_)
    P = points(data, NP)
    depth = np.array(data.draw(st.lists(st.sampled_from([-1.0, 0.5, 1.0, 2.0]), min_size=NP, max_size=NP)))
    cut = np.array(data.draw(st.lists(st.booleans(), min_size=NP, max_size=NP)), np.bool_)
    nseg = int(sum(max(int(k) - 1 + int(c), 0) for k, c in zip(npts, closed)))
    K = data.draw(st.integers(0, 4)) if nseg else 0
    ia = np.sort(ints(data, K, 0, nseg - 1)) if K else np.zeros(0, np.int64)
    t = np.array(data.draw(st.lists(st.floats(0, 1), min_size=K, max_size=K)))
    M = np.r_[np.eye(3).reshape(-1), 0.0, 0.0, -5.0]
    return [offsets, closed, P.reshape(-1), depth, 0.75, cut, ia, t, M, 100.0, 100.0, 50.0,
            data.draw(st.booleans())]


@entry("pieces")
def build_pieces(data):
    args = pieces_args(data)

    def check(res):
        pc, npts, mseg, X, P3, pix, depth, si = (np.frombuffer(b, np.float64 if k in (3, 4, 5, 6) else np.int64)
                                                 for k, b in enumerate(res))
        L = len(args[0]) - 1
        assert (np.diff(pc) >= 0).all() and ((pc >= 0) & (pc < max(L, 1))).all()
        assert (npts >= 2).all() and npts.sum() == len(si) == len(P3) // 3 == len(depth)
        assert len(X) == 3 * len(pc) and len(pix) == 2 * len(si)

    return Case(_core.pieces, args, "qbddfbqddfffp", check)


def merge_args(data):
    L = data.draw(st.integers(1, 4))
    closed = np.array(data.draw(st.lists(st.booleans(), min_size=L, max_size=L)), np.bool_)
    n = data.draw(st.integers(0, 6))
    pc = np.sort(ints(data, n, 0, L - 1))
    qi = ints(data, n, 0, 2)
    npts = ints(data, n, 2, 4)
    total = int(npts.sum())
    pixels = np.array(data.draw(st.lists(st.sampled_from([0.0, 1.0, 2.5, NAN]), min_size=2 * total,
                                         max_size=2 * total)))
    out = [np.empty(total, np.int64), np.empty(n + 1, np.int64), np.empty(n, np.int64), np.empty(n, np.int64),
           np.empty(n, np.bool_), np.empty(n), np.empty(n, np.int64)]
    return [closed, pc, qi, npts, pixels] + out + [data.draw(st.booleans())]


@entry("merge_pieces")
def build_merge_pieces(data):
    args = merge_args(data)

    def check(res):
        runs, pts = res
        pc, qi, npts = args[1], args[2], args[3]
        ro, rq, rseg = args[6], args[7], args[11]
        assert ro[0] == 0 and ro[runs] == pts and (np.diff(ro[: runs + 1]) >= 0).all()
        assert rseg[:runs].sum() == (npts - 1).sum()
        rc = args[8]
        assert runs <= len(pc) and (np.diff(rc[:runs]) >= 0).all()
        assert set(zip(rc[:runs].tolist(), rq[:runs].tolist())) == set(zip(pc.tolist(), qi.tolist()))

    return Case(_core.merge_pieces, args, "bqqqdQQQQBDQp", check)


def tri_scene():
    """Two triangles: z = 0 (face 0) and z = 1 (face 1), over x, y in [-1, 2]."""
    V = np.array([[-1, -1, 0], [2, -1, 0], [-1, 2, 0], [-1, -1, 1], [2, -1, 1], [-1, 2, 1]], np.float64)
    F = np.array([[0, 1, 2], [3, 4, 5]], np.int64)
    return V, F


@entry("scene")
def build_scene(data):
    if not HAVE_EMBREE:
        return None
    V, F = tri_scene()
    ids = np.array([5, 7], np.int64) if data.draw(st.booleans()) else None
    return Case(_rays.scene, [V.reshape(-1), F.reshape(-1), ids, 0.5, 0.5, 0.5, 0.5, data.draw(st.sampled_from([0, 1])),
                              data.draw(st.sampled_from([0, 1]))], "dqqffffnn")


@entry("occluders")
def build_occluders(data):
    if not HAVE_EMBREE:
        return None
    V, F = tri_scene()
    sc = _rays.scene(V.reshape(-1), F.reshape(-1), None, 0.5, 0.5, 0.5, 0.5, 0, 0)
    R = data.draw(st.integers(0, 4))
    z = np.array(data.draw(st.lists(st.sampled_from([-0.5, 0.5, 1.5]), min_size=R, max_size=R)))
    P = np.stack([np.full(R, 0.25), np.full(R, 0.25), z], 1)
    k = data.draw(st.integers(0, 2))
    exclude = np.full(k * R, -1, np.int64)
    near = np.zeros(R) if data.draw(st.booleans()) else None
    cam = np.array([0.25, 0.25, 5.0, 0.0, 0.0, -1.0, 0.0])  # eye above, looking down
    persp = data.draw(st.booleans())
    limit = data.draw(st.sampled_from([1, 2, 64]))
    qi = np.empty(R, np.int64)

    def check(res):
        want = np.where(z < 0, 2, np.where(z < 1, 1, 0))
        np.testing.assert_array_equal(qi, np.minimum(want, limit))

    args = [sc, P.reshape(-1), exclude, k, near, cam, persp, 0.5, 0.5, 0.5, 0.5, limit, 1e-6, 1e-7, 1e-6, qi]
    return Case(_rays.occluders, args, "sdqnddpffffnfffQ", check)


@entry("first_hits")
def build_first_hits(data):
    if not HAVE_EMBREE:
        return None
    V, F = tri_scene()
    sc = _rays.scene(V.reshape(-1), F.reshape(-1), None, 0.5, 0.5, 0.5, 0.5, 0, 0)
    R = data.draw(st.integers(0, 4))
    x = np.array(data.draw(st.lists(st.sampled_from([0.25, 2.0]), min_size=R, max_size=R)))
    origins = np.stack([x, np.full(R, 0.25), np.full(R, 5.0)], 1)
    directions = np.tile([0.0, 0.0, -1.0], (R, 1))
    face = np.empty(R, np.int64)
    t = np.empty(R, np.float64)

    def check(res):  # (the upper triangle, at z = 1, 4 below the origins; nothing at x = 2)
        np.testing.assert_array_equal(face, np.where(x < 1, 1, -1))
        np.testing.assert_allclose(t, np.where(x < 1, 4.0, np.inf), rtol=1e-6)

    return Case(_rays.first_hits, [sc, origins.reshape(-1), directions.reshape(-1), 0.5, 0.5, 0.5, 0.5, face, t],
                "sddffffQD", check)


def o3d(a, b, c, d):
    """orient3d in Python integers (exact): det[a - d; b - d; c - d]."""
    u, v, w = [[x[k] - d[k] for k in range(3)] for x in (a, b, c)]
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]))


def sub(p, q):
    return [p[k] - q[k] for k in range(3)]


def cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def sgn(x):
    return (x > 0) - (x < 0)


def grad(p, which):
    """The gradient of o3d(p[0], p[1], p[2], p[3]) in its point which."""
    o = {0: (1, 3, 2), 1: (2, 3, 0), 2: (0, 3, 1), 3: (2, 0, 1)}[which]
    return cross(sub(p[o[0]], p[o[1]]), sub(p[o[2]], p[o[1]]))


def exact_points(V):
    """The coordinates (halves) as exact integers, doubled."""
    return [tuple(int(x) for x in row) for row in np.rint(2 * V).astype(np.int64)]


def ref_pair(P, tv, uv):
    """The segment of faces tv, uv by the definition in intersect.c (exact integers): None, "odd", or
    (zero-length, per end its edge and whose plane it crosses: "U" or "T")."""
    def side(q, x):
        return -o3d(P[q[0]], P[q[1]], P[q[2]], P[x])
    tval = [side(uv, v) for v in tv]
    ts = [1 if v >= 0 else -1 for v in tval]
    if len(set(ts)) == 1:
        return None
    uval = [side(tv, v) for v in uv]
    us = [1 if v >= 0 else -1 for v in uval]
    if len(set(us)) == 1:
        return None
    lt = 2 if ts[0] == ts[1] else 1 if ts[0] == ts[2] else 0
    lu = 2 if us[0] == us[1] else 1 if us[0] == us[2] else 0
    a1, a2, b1, b2 = (lt + 1) % 3, (lt + 2) % 3, (lu + 1) % 3, (lu + 2) % 3

    def normal(q):
        return cross(sub(P[q[1]], P[q[0]]), sub(P[q[2]], P[q[0]]))

    def D(i, j, k, l):
        if tv[i] > tv[j]:
            i, j = j, i
        if uv[k] > uv[l]:
            k, l = l, k
        ids = [tv[i], tv[j], uv[k], uv[l]]
        pts = [P[x] for x in ids]
        s = sgn(o3d(*pts))
        if s:
            return s, False
        lift = [tval[i] == 0, tval[j] == 0, 2 * (uval[k] == 0), 2 * (uval[l] == 0)]
        total = 0
        for w, code in enumerate(lift):
            if code:
                n = normal(uv if code == 1 else tv)
                total += sum(a * b for a, b in zip(n, grad(pts, w)))
        if total:
            return sgn(total), True
        if len(set(ids)) < 4:
            return 1, True
        for w in sorted(range(4), key=lambda q: ids[q]):
            for c in grad(pts, w):
                if c:
                    return sgn(c), True
        return 1, True

    def om(x, y):
        return 1 if x < y else -1
    wE1, wE2, wET = om(tv[lt], tv[a1]), om(tv[a2], tv[lt]), om(tv[a1], tv[a2])
    wF1, wF2, wFU = om(uv[lu], uv[b1]), om(uv[b2], uv[lu]), om(uv[b1], uv[b2])
    (d11, z11), (d12, z12), (d21, z21), (d22, z22) = D(lt, a1, lu, b1), D(lt, a1, lu, b2), D(lt, a2, lu, b1), \
        D(lt, a2, lu, b2)
    m = [d11 * wF1 == d12 * wF2 == D(lt, a1, b1, b2)[0] * wFU, d21 * wF1 == d22 * wF2 == D(lt, a2, b1, b2)[0] * wFU,
         d11 * wE1 == d21 * wE2 == D(a1, a2, lu, b1)[0] * wET, d12 * wE1 == d22 * wE2 == D(a1, a2, lu, b2)[0] * wET]
    if sum(m) == 0:
        return None
    if sum(m) != 2:
        return "odd"
    e0, e1 = [i for i in range(4) if m[i]]
    zero = tval[lt] == 0 if (e0, e1) == (0, 1) else uval[lu] == 0 if (e0, e1) == (2, 3) else \
        [[z11, z12], [z21, z22]][e0][e1 - 2]
    ends = []
    for e in (e0, e1):
        x, y = (lt, a1 if e == 0 else a2) if e < 2 else (lu, b1 if e == 2 else b2)
        ids = tv if e < 2 else uv
        if ids[x] > ids[y]:
            x, y = y, x
        ends.append(((ids[x], ids[y]), "U" if e < 2 else "T"))
    return zero, ends


def ref_intersections(V, F, objects, selfx, deg):
    """triangle_intersections by its definition, pair by pair: {(f0, f1): {key0, key1}}, the zero-length
    count and the unresolved count (keys of zero-length segments merged, by their least)."""
    P = exact_points(V)
    m = len(F)
    obj = np.zeros(m, np.int64) if objects is None else objects
    ok = [len(set(F[f].tolist())) == 3 and not (deg is not None and deg[f]) for f in range(m)]
    segs, zeros, odd = [], [], 0
    for T in range(m):
        for U in range(T + 1, m):
            if not (ok[T] and ok[U]):
                continue
            if (obj[T] == obj[U] and not selfx) or set(F[T].tolist()) & set(F[U].tolist()):
                continue
            r = ref_pair(P, F[T].tolist(), F[U].tolist())
            if r is None:
                continue
            if r == "odd":
                odd += 1
                continue
            zero, ends = r
            (zeros if zero else segs).append(((T, U), [(a, b, U if f == "U" else T) for (a, b), f in ends]))
    parent = {}

    def find(k):
        while parent.get(k, k) != k:
            k = parent[k]
        return k
    for _, (k0, k1) in zeros:
        r0, r1 = find(k0), find(k1)
        if r0 != r1:
            parent[max(r0, r1)] = min(r0, r1)
            parent.setdefault(min(r0, r1), min(r0, r1))
    return {tf: frozenset(find(k) for k in ks) for tf, ks in segs}, len(zeros), odd


def check_intersections(V, F, objects, selfx, deg, res):
    P, Fo, K, (zero, odd) = res
    P = np.frombuffer(P, np.float64).reshape(-1, 2, 3)
    Fo = np.frombuffer(Fo, np.int64).reshape(-1, 2)
    K = np.frombuffer(K, np.int64).reshape(-1, 2, 3)
    want, wzero, wodd = ref_intersections(V, F, objects, selfx, deg)
    got = {(int(a), int(b)): frozenset(tuple(int(x) for x in k) for k in ks) for (a, b), ks in zip(Fo, K)}
    assert len(got) == len(Fo)
    assert got == want
    assert (zero, odd) == (wzero, wodd)
    assert (np.lexsort(Fo.T[::-1]) == np.arange(len(Fo))).all()
    # each end where its edge crosses its face's plane, bit-identical for equal keys
    for seg in range(len(Fo)):
        for e in range(2):
            a, b, f = K[seg, e]
            q = V[F[f]]
            n = np.cross(q[1] - q[0], q[2] - q[0])
            p = P[seg, e]
            assert abs((p - q[0]) @ n) <= 1e-9 * (1 + np.abs(n).sum())
            d = V[b] - V[a]
            assert np.linalg.norm(np.cross(p - V[a], d)) <= 1e-9 * (1 + d @ d)
    flat = {}
    for k, p in zip(K.reshape(-1, 3).tolist(), P.reshape(-1, 3)):
        flat.setdefault(tuple(k), p)
        np.testing.assert_array_equal(flat[tuple(k)], p)


@entry("face_tree")
def build_face_tree(data):
    V, F = small_mesh(data)
    deg = np.array(data.draw(st.lists(st.booleans(), min_size=len(F), max_size=len(F))), np.bool_) \
        if data.draw(st.booleans()) else None

    def check(tree):
        n, m, items, levels = _core.face_tree_info(tree)
        valid = sum(len(set(f)) == 3 and not (deg is not None and deg[i]) for i, f in enumerate(F.tolist()))
        assert (n, m, items) == (len(V), len(F), valid) and (levels > 0) == (valid > 0)

    return Case(_core.face_tree, [V.reshape(-1), F.reshape(-1), deg], "dqb", check)


@entry("face_tree_info")
def build_face_tree_info(data):
    V, F = small_mesh(data)
    tree = _core.face_tree(V.reshape(-1), F.reshape(-1), None)

    def check(info):
        assert info[:2] == (len(V), len(F))

    return Case(_core.face_tree_info, [tree], "t", check)


def two_meshes(data):
    """Two small meshes on the grid of halves, one after the other (faces of different meshes share no
    vertex, so most pairs are tested), and the mesh of each face."""
    (V1, F1), (V2, F2) = small_mesh(data, max_v=6, max_f=5), small_mesh(data, max_v=6, max_f=5)
    return np.vstack([V1, V2]), np.vstack([F1, F2 + len(V1)]).astype(np.int64), np.repeat([0, 1], [len(F1), len(F2)])


@entry("triangle_intersections")
def build_triangle_intersections(data):
    V, F, which = two_meshes(data)
    m = len(F)
    objects = data.draw(st.sampled_from(["mesh", "random", "none"]))
    objects = which if objects == "mesh" else ints(data, m, 0, 2) if objects == "random" else None
    selfx = data.draw(st.booleans())
    deg = np.array(data.draw(st.lists(st.booleans(), min_size=m, max_size=m)), np.bool_) \
        if data.draw(st.booleans()) else None
    tree = _core.face_tree(V.reshape(-1), F.reshape(-1), None) if data.draw(st.booleans()) else None

    def check(res):
        check_intersections(V, F, objects, selfx, deg, res)

    return Case(_core.triangle_intersections, [V.reshape(-1), F.reshape(-1), objects, selfx, deg, tree],
                "dqqpbt", check)


def ref_pierces(V, F, A, B, own, deg):
    """segment_pierces by its definition, segment by segment (exact integers): sorted (seg, face) and t."""
    P = exact_points(V)
    Ai, Bi = exact_points(A), exact_points(B)
    hits = []
    for s in range(len(A)):
        ex = [f for f in own[s].tolist() if f >= 0]
        near = {v for f in ex for v in F[f].tolist()}
        a, b = Ai[s], Bi[s]
        for f, q in enumerate(F.tolist()):
            if len(set(q)) < 3 or (deg is not None and deg[f]) or f in ex or near & set(q):
                continue
            sa, sb = -o3d(P[q[0]], P[q[1]], P[q[2]], a), -o3d(P[q[0]], P[q[1]], P[q[2]], b)
            if sa == 0 or sb == 0 or (sa > 0) == (sb > 0):
                continue
            signs = set()
            for k in range(3):
                c, d = P[q[k]], P[q[(k + 1) % 3]]
                x = sgn(o3d(a, b, c, d))
                if not x:
                    x = next((sgn(v) for v in cross(sub(b, a), sub(c, d)) if v), 1)
                signs.add(x)
            if len(signs) == 1:
                hits.append((s, sa / (sa - sb), f))
    return sorted(hits)


@entry("segment_pierces")
def build_segment_pierces(data):
    V, F = small_mesh(data)
    m = len(F)
    deg = np.array(data.draw(st.lists(st.booleans(), min_size=m, max_size=m)), np.bool_) \
        if data.draw(st.booleans()) else None
    tree = _core.face_tree(V.reshape(-1), F.reshape(-1), deg)
    k = data.draw(st.integers(0, 6))
    A, B = points(data, k), points(data, k)
    own = ints(data, 2 * k, -1, m - 1) if m else np.full(2 * k, -1, np.int64)

    def check(res):
        seg, t, face = (np.frombuffer(x, dt) for x, dt in zip(res, (np.int64, np.float64, np.int64)))
        want = sorted((s, f, x) for s, x, f in ref_pierces(V, F, A, B, own.reshape(-1, 2), deg))
        assert [(s, f) for s, f, _ in want] == sorted(zip(seg.tolist(), face.tolist()))
        assert (np.lexsort((face, t, seg)) == np.arange(len(seg))).all()
        order = np.lexsort((face, seg))
        np.testing.assert_allclose(t[order], [x for _, _, x in want], rtol=1e-12)
        assert ((t > 0) & (t < 1)).all()

    return Case(_core.segment_pierces, [tree, A.reshape(-1), B.reshape(-1), own], "tddq", check)


# ---------------------------------------------------------------------------
# every entry point, with spoilt arguments


def test_every_entry_point_is_fuzzed():
    names = {k for k, v in vars(_core).items() if callable(v) and not k.startswith("_")}
    assert names <= set(ENTRIES)
    if HAVE_EMBREE:  # (load: test_load_any_path)
        assert {k for k, v in vars(_rays).items() if callable(v) and not k.startswith("_")} - {"load"} <= set(ENTRIES)


@pytest.mark.parametrize("name", sorted(ENTRIES))
@FUZZ
@given(data=st.data())
def test_any_input(name, data):
    capsules()
    case = ENTRIES[name](data)
    if case is None:
        pytest.skip("no Embree")
    which = data.draw(st.lists(st.integers(0, len(case.args) - 1), max_size=3, unique=True))
    for i in which:
        case.args[i] = spoil(data, case.args, i, case.kinds[i])
    ok, res = attempt(name, case.fn, case.args)
    if not which and case.check is not None:
        assert ok, res
        case.check(res)


def spoil_values(data, a, kind):
    """a with some items replaced by special values (NaN, infinities, huge,
    negative or out-of-range ids), same dtype and length."""
    if not isinstance(a, np.ndarray) or a.size == 0 or kind not in "dqib":
        return a
    out = a.copy()
    flat = out.reshape(-1)
    small = st.integers(-3, 12) if flat.dtype.kind in "iu" and flat.dtype != np.uint8 else values_of(flat.dtype)
    for _ in range(data.draw(st.integers(1, 4))):
        flat[data.draw(st.integers(0, flat.size - 1))] = data.draw(st.one_of(values_of(flat.dtype), small))
    return out


@pytest.mark.parametrize("name", sorted(ENTRIES))
@FUZZ
@given(data=st.data())
def test_any_values(name, data):
    """Arguments of the right types and lengths, holding any values: ids out
    of range or negative, counts and offsets that lie, NaN and infinities."""
    capsules()
    case = ENTRIES[name](data)
    if case is None:
        pytest.skip("no Embree")
    for i, k in enumerate(case.kinds):
        if data.draw(st.booleans()):
            case.args[i] = spoil_values(data, case.args[i], k) if k in "dqib" else \
                data.draw(st.sampled_from(SPECIAL_FLOATS)) if k == "f" else case.args[i]
    attempt(name, case.fn, case.args)


# ---------------------------------------------------------------------------
# answers on inputs made to have a known one


def test_weld_answer_on_duplicated_points():
    base = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float64)
    V = np.concatenate([base, base[::-1], base + 1e-9, [[-0.0, 0.0, -0.0]]])
    inverse, first = _kernels.weld(V, V.min(0), 0.0)
    # -0.0 is 0.0; 1e-9 apart is not an exact duplicate
    np.testing.assert_array_equal(inverse, [0, 1, 2, 3, 3, 2, 1, 0, 4, 5, 6, 7, 0])
    np.testing.assert_array_equal(first, [0, 1, 2, 3, 8, 9, 10, 11])
    inverse, first = _kernels.weld(V, V.min(0), 1e-6)
    np.testing.assert_array_equal(inverse, [0, 1, 2, 3, 3, 2, 1, 0, 0, 1, 2, 3, 0])
    np.testing.assert_array_equal(first, [0, 1, 2, 3])


def test_weld_answer_on_non_finite_points():
    V = np.array([[NAN, 0, 0], [1, 2, 3], [NAN, 0, 0], [INF, 0, 0], [1e300, 0, 0], [INF, 0, 0], [1, 2, 3]])
    # cells beyond int64 (NaN, infinite, huge) are one cell per axis
    inverse, first = _kernels.weld(V, np.zeros(3), 0.5)
    np.testing.assert_array_equal(inverse, [0, 1, 0, 0, 0, 0, 1])
    np.testing.assert_array_equal(first, [0, 1])
    inverse, first = _kernels.weld(V, np.zeros(3), 0.0)  # (exact: the bits)
    np.testing.assert_array_equal(inverse, [0, 1, 0, 2, 3, 2, 1])


def test_components_answer_on_a_known_graph():
    pairs = np.array([[0, 1], [1, 2], [4, 5], [6, -1], [3, 7], [5, 7]])
    labels, count = _kernels.components(pairs, 9)
    assert count == 4
    np.testing.assert_array_equal(labels, [0, 0, 0, 1, 1, 1, 2, 1, 3])
    labels, count = _kernels.components(pairs, 9, mask=np.array([1, 1, 0, 1, 1, 1], bool))
    np.testing.assert_array_equal(labels, [0, 0, 0, 1, 2, 1, 3, 1, 4])


def test_chain_answer_on_a_known_path_and_loop():
    # a path 3-0-5-1 (segments given out of order and either way round) and a triangle loop 2-4-6
    pairs = np.array([[5, 1], [0, 3], [4, 6], [5, 0], [2, 4], [6, 2]])
    pts, po, segs, so, closed = _kernels.chain_segments(pairs, np.zeros(6, np.int64), 7)
    assert len(po) == 3 and closed.tolist() == [False, True]
    path = pts[po[0]: po[1]].tolist()
    assert path in ([3, 0, 5, 1], [1, 5, 0, 3])
    assert sorted(pts[po[1]: po[2]].tolist()) == [2, 4, 6]
    assert sorted(segs.tolist()) == list(range(6))
    # a change of kind ends chains: 0-5 (kind 1) between 3-0 and 5-1 (kind 0)
    pts, po, segs, so, closed = _kernels.chain_segments(pairs, np.array([0, 0, 1, 1, 1, 1]), 7)
    assert closed.tolist() == [False, False, False, True]
    assert sorted(sorted(pts[po[i]: po[i + 1]].tolist()) for i in range(3)) == [[0, 3], [0, 5], [1, 5]]


def test_edge_topology_answer_on_two_triangles():
    F = np.array([[0, 1, 2], [2, 1, 3]])
    edges, fe, off, he, ef, flipped, counts, tally = _kernels.edge_topology(F, 4)
    np.testing.assert_array_equal(edges, [[0, 1], [0, 2], [1, 2], [1, 3], [2, 3]])
    np.testing.assert_array_equal(counts, [1, 1, 2, 1, 1])
    np.testing.assert_array_equal(ef, [[0, -1], [0, -1], [0, 1], [1, -1], [1, -1]])
    assert tally == (4, 0, 0) and not flipped.any()


def test_order_paths_answer():
    heads = np.array([[10.0, 0], [1, 0], [5, 0]])
    tails = np.array([[11.0, 0], [2, 0], [4, 0]])
    order, rev, travel = _kernels.order_paths(heads, tails, np.zeros(3, np.int64), (0.0, 0.0))
    assert order.tolist() == [1, 2, 0] and rev.tolist() == [False, True, False]
    assert travel == pytest.approx(1 + 2 + 5)


def test_order_paths_non_finite_ends_come_last_in_path_order():
    heads = np.array([[NAN, 0], [1, 0], [INF, 0], [3, 0]])
    tails = heads.copy()
    order, rev, travel = _kernels.order_paths(heads, tails, np.zeros(4, np.int64), (0.0, 0.0))
    assert order.tolist() == [1, 3, 0, 2] and math.isnan(travel)


def test_crossings_answer_on_a_cross():
    # B (vertical, depth 1) lies in front of A (horizontal, depth 2) where they cross
    A = np.array([[[0.0, 5.0], [10.0, 5.0]]])
    B = np.array([[[4.0, 0.0], [4.0, 10.0]]])
    grid = _kernels.crossing_grid(B, [[1.0, 1.0]], (0.0, 0.0), 3.0, (4, 4))
    ia, t = _kernels.crossings(grid, A, [[2.0, 2.0]], None, False)
    assert ia.tolist() == [0] and t.tolist() == [pytest.approx(0.4)]
    grid = _kernels.crossing_grid(np.concatenate([A, B]), [[2.0, 2.0], [1.0, 1.0]], (0.0, 0.0), 3.0, (4, 4))
    j, t = _kernels.self_crossings(grid, False)
    assert j.tolist() == [0] and t.tolist() == [pytest.approx(0.4)]


def test_path_elements_answer():
    s = _kernels.path_elements(np.array([[0.0, 1.0], [2.5, -0.0001], [NAN, INF]]), np.array([0, 1, 2, 1]),
                               np.array([0, 3, 4]), [True, False], np.array([0, 2]), '<path q="')
    assert s == '<path q="0" d="M0.000 1.000 L2.500 -0.000 Lnan inf Z"/>\n<path q="2" d="M2.500 -0.000"/>'


@pytest.mark.skipif(not HAVE_EMBREE, reason="no Embree")
def test_occluders_answer_through_two_triangles():
    V, F = tri_scene()
    sc = _rays.scene(V.reshape(-1), F.reshape(-1), None, 0.5, 0.5, 0.5, 0.5, 0, 0)
    P = np.array([[0.25, 0.25, -0.5], [0.25, 0.25, 0.5], [0.25, 0.25, 1.5], [NAN, 0, 0], [1e300, 0.25, 0.5]])
    qi = np.empty(len(P), np.int64)
    cam = np.array([0.25, 0.25, 5.0, 0.0, 0.0, -1.0, 0.0])
    _rays.occluders(sc, P.reshape(-1), np.zeros(0, np.int64), 0, None, cam, True, 0.5, 0.5, 0.5, 0.5, 64, 1e-6,
                    1e-7, 1e-6, qi)
    assert qi.tolist() == [2, 1, 0, 64, 64]  # (NaN and float32-overflowing points are not seen)


@pytest.mark.skipif(not HAVE_EMBREE, reason="no Embree")
@ANSWER
@given(path=st.one_of(st.text(max_size=12), st.sampled_from([None, b"x", 3, "/nonexistent/libembree4.so"])))
def test_load_any_path(path):
    # once loaded, load() keeps its device (and a path is not opened again); an unloadable one is an OSError
    try:
        _rays.load(path)
    except (TypeError, ValueError, OSError):
        pass


def test_load_unloadable_path_is_an_os_error():
    # (in a fresh process: once loaded, load() returns at once)
    code = ("from linegeo import _rays\n"
            "for p in ('/nonexistent/libembree4.so', '/etc/hostname', ''):\n"
            "    try: _rays.load(p)\n"
            "    except OSError: pass\n"
            "    else: raise SystemExit('loaded ' + p)\n"
            "try: _rays.scene(b'', b'', None, 0.0, 0.0, 0.0, 1.0, 0, 0)\n"
            "except RuntimeError: pass\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.dirname(os.path.dirname(_core.__file__))] +
                                                      os.environ.get("PYTHONPATH", "").split(os.pathsep)))
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=60)


# ---------------------------------------------------------------------------
# the wrappers in linegeo._kernels, with whatever arrays


def any_array(data, max_size=12):
    """An array of any common dtype and a small shape, or None, a list or a scalar."""
    kind = data.draw(st.sampled_from(["array"] * 6 + ["none", "list", "scalar", "noncontig"]))
    if kind == "none":
        return None
    if kind == "scalar":
        return data.draw(st.sampled_from([0, 1.5, NAN, "x"]))
    dtype = np.dtype(data.draw(st.sampled_from([np.float64, np.int64, np.int32, np.bool_, np.uint8, np.float32])))
    cols = data.draw(st.sampled_from([None, 1, 2, 3, 4]))
    n = data.draw(st.integers(0, max_size))
    vals = data.draw(st.lists(values_of(dtype) if data.draw(st.booleans()) else
                              (st.integers(-2, 8) if dtype.kind in "iub" else coord), min_size=n * (cols or 1),
                              max_size=n * (cols or 1)))
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = np.array(vals).astype(dtype) if vals else np.zeros(0, dtype)
    a = a.reshape(n, cols) if cols else a
    if kind == "list":
        return a.tolist()
    return np.repeat(a, 2, axis=0)[::2] if kind == "noncontig" else a


def camera_like(data, focal=None):
    """What the wrappers read of a camera: its packed pinhole (``Camera.pinhole``)."""
    focal = data.draw(st.sampled_from([50.0, NAN, 0.0])) if focal is None else focal
    eye, perspective = np.array([0.0, 0.0, -5.0]), data.draw(st.booleans())
    return SimpleNamespace(rotation=np.eye(3), eye=eye, width=100.0, height=100.0, focal=focal,
                           perspective=perspective, forward=np.array([0.0, 0.0, 1.0]),
                           pinhole=(np.concatenate([np.eye(3).reshape(9), eye]), 100.0, 100.0, float(focal),
                                    perspective))


def topology_like(data):
    return SimpleNamespace(edge_face_count=any_array(data), edge_faces=any_array(data), degenerate=any_array(data),
                           face_normals=any_array(data), edges=any_array(data), faces=any_array(data),
                           vertices=any_array(data))


WRAPPERS = {
    "edge_topology": lambda d: (_kernels.edge_topology, [any_array(d), d.draw(any_int), d.draw(st.booleans())]),
    "edge_cos": lambda d: _kernels.edge_cos(any_array(d), any_array(d), any_array(d), any_array(d)),
    "weld": lambda d: _kernels.weld(any_array(d), any_array(d), d.draw(any_float)),
    "chain_segments": lambda d: (_kernels.chain_segments, [any_array(d), any_array(d), d.draw(any_int),
                                                           d.draw(any_int)]),
    "components": lambda d: _kernels.components(any_array(d), d.draw(st.integers(0, 20)), any_array(d)),
    "face_geometry": lambda d: _kernels.face_geometry(any_array(d), any_array(d), d.draw(any_float), any_array(d),
                                                      d.draw(st.integers(0, 4))),
    "pieces": lambda d: _kernels.pieces(any_array(d), any_array(d), any_array(d), any_array(d), d.draw(any_float),
                                        any_array(d), any_array(d), any_array(d), camera_like(d)),
    "merge_pieces": lambda d: _kernels.merge_pieces(any_array(d), any_array(d), any_array(d), any_array(d),
                                                    any_array(d), d.draw(st.booleans())),
    "plane_offsets": lambda d: _kernels.plane_offsets(any_array(d), any_array(d), any_array(d)),
    "project": lambda d: _kernels.project(any_array(d), camera_like(d, d.draw(any_float))),
    "bounds": lambda d: _kernels.bounds(any_array(d)),
    "crossings": lambda d: _kernels.crossings(
        _kernels.crossing_grid(any_array(d), any_array(d), (d.draw(any_float), 0.0), d.draw(any_float),
                               (d.draw(st.integers(-1, 30)), d.draw(st.integers(-1, 30)))),
        any_array(d), any_array(d), any_array(d), d.draw(st.booleans())),
    "self_crossings": lambda d: _kernels.self_crossings(
        _kernels.crossing_grid(any_array(d), any_array(d), (0.0, 0.0), d.draw(any_float), (4, 4)),
        d.draw(st.booleans())),
    "read_obj": lambda d: _kernels.read_obj(d.draw(any_bytes)),
    "path_elements": lambda d: _kernels.path_elements(any_array(d), any_array(d), any_array(d), any_array(d),
                                                      any_array(d), d.draw(st.text(max_size=4))),
    "order_paths": lambda d: _kernels.order_paths(any_array(d), any_array(d), any_array(d),
                                                  (d.draw(any_float), 0.0)),
    "contour_edges": lambda d: _kernels.contour_edges(any_array(d), any_array(d), any_array(d),
                                                      d.draw(st.booleans()), d.draw(any_float),
                                                      np.asarray(any_array(d) if d.draw(st.booleans()) else
                                                                 np.zeros(0, np.int32)), any_array(d),
                                                      d.draw(st.booleans())),
    "count_flags": lambda d: _kernels.count_flags(topology_like(d), any_array(d), d.draw(any_float), 1, 2, 4),
    "edge_rows": lambda d: _kernels.edge_rows(any_array(d), d.draw(st.booleans()), topology_like(d),
                                              any_array(d), d.draw(any_float)),
    "repeated_corners": lambda d: _kernels.repeated_corners(any_array(d)),
    "face_tree": lambda d: _kernels.face_tree(any_array(d), any_array(d), any_array(d)),
    "FaceTree": lambda d: _kernels.FaceTree(d.draw(st.sampled_from([None, 0, "x"] + list(capsules().values())))),
    "triangle_intersections": lambda d: _kernels.triangle_intersections(
        any_array(d), any_array(d), any_array(d), d.draw(st.booleans()), any_array(d),
        d.draw(st.sampled_from([None, "tree", 3])), d.draw(st.booleans())),
    "segment_pierces": lambda d: _kernels.segment_pierces(any_array(d), any_array(d), any_array(d), any_array(d),
                                                          any_array(d)),
    "place_instances": lambda d: _kernels.place_instances(any_array(d), any_array(d), any_array(d), any_array(d),
                                                          any_array(d), any_array(d), any_array(d)),
    "vertex_normals": lambda d: _kernels.vertex_normals(any_array(d), any_array(d)),
    "curvature": lambda d: _kernels.curvature(any_array(d), any_array(d), any_array(d), any_array(d)),
    "smooth_normals": lambda d: _kernels.smooth_normals((any_array(d), any_array(d)), any_array(d),
                                                        d.draw(st.integers(-1, 3))),
    "vertex_neighbours": lambda d: _kernels.vertex_neighbours(any_array(d), d.draw(st.integers(-1, 30))),
    "face_edges": lambda d: _kernels.face_edges(any_array(d), any_array(d), d.draw(st.integers(-1, 30))),
    "radial_curvature": lambda d: _kernels.radial_curvature(*(any_array(d) for _ in range(8)), d.draw(st.booleans())),
    "isolines": lambda d: _kernels.isolines(*(any_array(d) for _ in range(6)), any_array(d)),
    "view_curvature": lambda d: _kernels.view_curvature(*(any_array(d) for _ in range(8)), d.draw(st.booleans())),
}


def test_every_wrapper_is_fuzzed():
    public = {k for k, v in vars(_kernels).items() if callable(v) and getattr(v, "__module__", "") ==
              _kernels.__name__ and not k.startswith("_")}
    assert public - {"crossing_grid"} <= set(WRAPPERS)


@pytest.mark.parametrize("name", sorted(WRAPPERS))
@FUZZ
@given(data=st.data())
def test_wrapper_any_arrays(name, data):
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (numpy's casts of NaN to int)
        if name in ("edge_topology", "chain_segments"):  # (made here, so that needs_gigabytes sees them)
            fn, args = WRAPPERS[name](data)
            attempt("w:" + name, fn, args)
        else:
            attempt(name, WRAPPERS[name], [data])


# ---------------------------------------------------------------------------
# regressions: the exact inputs that crashed the kernels, or made ASan or
# UBSan report, before they were hardened


def i64(*v):
    return np.array(v, np.int64)


def f64(*v):
    return np.array(v, np.float64)


def test_regression_unaligned_buffer_is_refused():
    # UBSan: load of misaligned address in weld_key (every kernel read its buffers so)
    V = unaligned(f64(1.5, 2.1, -2.0, -1.0, -1.0, -0.4))
    with pytest.raises(TypeError, match="V must be an aligned"):
        _core.weld(V, f64(2.5, 1.5, -3.0), 1.0, i64(0, 3), i64(0, 0))


def test_regression_read_only_output_is_a_type_error():
    # was BufferError, which callers do not expect
    out = np.zeros(6)
    out.flags.writeable = False
    with pytest.raises(TypeError, match="out must be a writable"):
        _core.bounds(np.zeros(3), out)
    with pytest.raises(TypeError, match="inverse must be a writable"):
        _core.weld(np.zeros(3), np.zeros(3), 0.0, b"abcdefgh", np.zeros(1, np.int64))


def test_regression_strided_buffer_is_a_type_error():
    # was numpy's ValueError "ndarray is not C-contiguous", naming no argument
    with pytest.raises(TypeError, match="V must be a C-contiguous float64"):
        _core.bounds(np.zeros(18)[::2], np.zeros(6))


def test_regression_edge_topology_vertex_id_out_of_range():
    # ASan: SEGV in edge_topology's counting sort (ids >= n_vertices)
    F = np.full(12, 2147483647, np.int64)
    args = [np.empty(12, np.int64), np.empty(12, np.int64), np.empty(13, np.int64), np.empty(24, np.int64),
            np.empty(24, np.int64), np.empty(12, np.bool_), np.empty(12, np.int64)]
    with pytest.raises(ValueError, match="out of range"):
        _core.edge_topology(F, 4, *args)


def test_regression_edge_topology_negative_vertex_id():
    # ASan: heap-buffer-overflow in edge_topology (id -1)
    F = i64(3, 5, -1, 2, 5, 2, 0, 6, 5, 5, 0, 3)
    args = [np.empty(12, np.int64), np.empty(12, np.int64), np.empty(13, np.int64), np.empty(24, np.int64),
            np.empty(24, np.int64), np.empty(12, np.bool_), np.empty(12, np.int64)]
    with pytest.raises(ValueError, match="out of range"):
        _core.edge_topology(F, 7, *args)


def test_regression_edge_topology_and_chain_huge_counts_allocate_nothing_big():
    # n_vertices 2**40 with one face: calloc of 8 TB (MemoryError, or with less, gigabytes zeroed)
    edges = _kernels.edge_topology(i64(0, 1, 2), 2**40)[0]
    np.testing.assert_array_equal(edges, [[0, 1], [0, 2], [1, 2]])
    pts, po, segs, so, closed = _kernels.chain_segments(i64(0, 1), [0], 2**40)
    assert pts.tolist() == [0, 1]
    with pytest.raises(ValueError, match="negative"):
        _kernels.chain_segments(i64(0, 1), [0], -1)


def test_regression_weld_tiny_tolerance():
    # UBSan: -4e+299 is outside the range of representable values of type 'long int' (weld_key)
    inverse, first = _kernels.weld(f64(2.0, -1.5, -2.4).reshape(1, 3), f64(-1.5, -3.0, -2.5), 1e-300)
    assert inverse.tolist() == [0] and first.tolist() == [0]


def test_regression_weld_nan_coordinate():
    # UBSan: nan is outside the range of representable values of type 'long int' (weld_key)
    inverse, first = _kernels.weld(f64(NAN, 0, 0, NAN, 0, 0, 1, 0, 0).reshape(3, 3), np.zeros(3), 0.5)
    assert inverse.tolist() == [0, 0, 1] and first.tolist() == [0, 2]


def test_regression_crossing_grid_nan_origin():
    # UBSan: nan is outside the range of representable values of type 'long int' (cell_of)
    with pytest.raises(ValueError, match="finite"):
        _core.crossing_grid(f64(9.0, 10.0, 1.0, 5.0), f64(1.0, 1.0), 0.0, NAN, 50.0, 1, 1)


def test_regression_crossing_grid_huge_grid():
    # 2**30 empty cells zeroed and walked (8 GB) for one segment
    with pytest.raises(ValueError, match="cells"):
        _core.crossing_grid(f64(0, 0, 1, 1), f64(1, 1), 0.0, 0.0, 1.0, 2**15, 2**15)


def test_regression_order_paths_huge_start():
    # UBSan: 7.91427e+141 is outside the range of representable values of type 'long int' (the CX macro)
    order, rev = np.empty(3, np.int64), np.empty(3, np.int64)
    travel = _core.order_paths(f64(4.0, 2.0, -1.0, -1.0, 1.0, 4.0, 0.0, -4.0, 0.0, 1.0, 2.0, 1.0), i64(1, 1, 1),
                               2.0434545161187093e+142, 2.097728108873335e+242, order, rev)
    assert sorted(order.tolist()) == [0, 1, 2] and travel > 1e242


def test_regression_order_paths_huge_end():
    # UBSan: 1.36057e+129 is outside the range of representable values of type 'long int' (grid size)
    E = f64(-2.0, 0.0, -0.0, 4.0, -1.0, -5.0, 5.0, 5.0, 5.0, 1.0, -2.3139550341351826e+258, 4.0, 5.0, -1.0, -4.0,
            -1.164255969080398e-65)
    order, rev = np.empty(4, np.int64), np.empty(4, np.int64)
    _core.order_paths(E, i64(1, 0, 0, 0), 5e-324, -3.0, order, rev)
    assert sorted(order.tolist()) == [0, 1, 2, 3]


def test_regression_contour_edges_pair_id_out_of_range():
    # ASan: SEGV (id -2**31) and heap-buffer-overflow (id -1: an edge_faces row of a boundary edge) in the pair loop
    for pairs, m in ((np.array([0, -2147483648], np.int32), 1), (np.array([0, 0, 0, 1, 1, -1], np.int32), 2)):
        with pytest.raises(ValueError, match="out of range"):
            _core.contour_edges(np.zeros(3 * m), np.ones(m), f64(-3.0, -2.5, 3.0), False, 0.5, pairs, False, None,
                                np.empty(m, np.bool_), None)
    with pytest.raises(ValueError, match="out of range"):
        _core.contour_edges(np.zeros(6), np.ones(2), f64(0, 0, 1), True, 0.0, i64(0, 1, 1, 2), True, None,
                            np.empty(2, np.bool_), np.empty(2, np.bool_))


def test_regression_merge_pieces_huge_point_count():
    # UBSan: signed integer overflow: 9223372036854775807 + 3 (the points of the pieces, summed)
    n = 3
    out = [np.empty(11, np.int64), np.empty(n + 1, np.int64), np.empty(n, np.int64), np.empty(n, np.int64),
           np.empty(n, np.bool_), np.empty(n), np.empty(n, np.int64)]
    with pytest.raises(ValueError):
        _core.merge_pieces(np.ones(3, np.bool_), i64(0, 1, 1), i64(0, 0, 2), i64(3, 2**63 - 1, 4294967297),
                           np.zeros(22), *out, True)


def test_regression_pieces_offsets_overflow():
    # UBSan: signed integer overflow: -9223372036854775808 - 4 (the points of a chain, from its offsets)
    with pytest.raises(ValueError, match="offsets"):
        _core.pieces(i64(0, 3, 4, -2**63, 7), np.zeros(4, np.bool_), np.zeros(21), np.ones(7), 0.5,
                     np.zeros(7, np.bool_), i64(), f64(), np.r_[np.eye(3).reshape(-1), 0, 0, -5.0], 100.0, 100.0,
                     50.0, True)


def test_regression_pieces_nan_crossing_parameter():
    # a NaN crossing parameter made a NaN cut position: sorted and deduplicated
    # with the others, it dropped the cut after it (here the one at point 1)
    res = _core.pieces(i64(0, 3), np.zeros(1, np.bool_), np.arange(9.0), np.ones(3), 0.5, np.array([0, 1, 0], np.bool_),
                       i64(0), f64(NAN), np.r_[np.eye(3).reshape(-1), 0, 0, -5.0], 100.0, 100.0, 50.0, True)
    assert np.frombuffer(res[1], np.int64).tolist() == [2, 2]


def test_regression_pieces_near_plane_with_infinite_depth():
    # (zn - za) / (zb - za) with an infinite depth: a NaN cut, as above
    res = _core.pieces(i64(0, 2), np.zeros(1, np.bool_), np.arange(6.0), f64(-INF, 2.0), 0.5, np.zeros(2, np.bool_),
                       i64(), f64(), np.r_[np.eye(3).reshape(-1), 0, 0, -5.0], 100.0, 100.0, 50.0, True)
    assert np.frombuffer(res[1], np.int64).tolist() == [2]  # (the cut falls on an end)


def test_regression_edge_rows_corner_sum_overflow():
    # UBSan: signed integer overflow in the far corner of the second face (its unchecked ids summed)
    E = 1
    args = [i64(0), np.ones(1, np.bool_), i64(0, 1), i64(0, 1), None, i64(0, 1, 2, 2**62, 2**62, 2**62),
            np.zeros(9), f64(0, 0, 1, 0, 0, 1), np.empty(2, np.int64), np.empty(2, np.int64), np.empty(1),
            np.empty(1, np.int8), i64(2), np.zeros(2, np.bool_), 0.0]
    assert len(args[12]) == E
    with pytest.raises(ValueError, match="out of range"):
        _core.edge_rows(*args)


def test_regression_output_over_input_is_refused():
    # ASan: heap-buffer-overflow in edge_topology's placement, perm passed as faces too: the half-edge ids
    # written into perm were read back as vertex ids
    F = np.array([0, 1, 2] * 3, np.int64)
    with pytest.raises(ValueError, match="perm must not share memory with faces"):
        _core.edge_topology(F, 3, None, F, np.empty(10, np.int64), np.empty(18, np.int64), np.empty(18, np.int64),
                            np.empty(9, np.bool_), np.empty(9, np.int64))
    # the same memory under another dtype is refused too
    pairs = i64(0, 1, 1, 2, 2, 3)
    with pytest.raises(ValueError, match="must not share memory"):
        _core.components(pairs, None, 4, pairs.view(np.float64).view(np.int64)[1:])


def test_regression_exception_types():
    # IndexError, not one of the documented types; and a float64 array taken as a byte output
    with pytest.raises(ValueError):
        _core.path_elements(np.zeros(2), i64(5), i64(0, 1), i64(0), i64(0), "")
    with pytest.raises(ValueError):
        _core.edge_rows(i64(3), np.ones(1, np.bool_), i64(0, 1), i64(0, -1), None, i64(0, 1, 2), np.zeros(9),
                        np.zeros(3), np.empty(2, np.int64), np.empty(2, np.int64), np.empty(1), np.empty(1, np.int8),
                        i64(1), np.zeros(1, np.bool_), 0.0)
    with pytest.raises(TypeError):
        _core.repeated_corners(i64(0, 1, 1), np.empty(1))
    with pytest.raises(ValueError):  # (out too small was silently not written)
        _core.bounds(np.zeros(3), np.empty(2))


@pytest.mark.skipif(not HAVE_EMBREE, reason="no Embree")
def test_regression_scene_unknown_build_quality():
    # Embree throws a C++ exception from rtcSetSceneBuildQuality (quality 57): an abort under ASan, and in
    # a normal build a MemoryError "could not build the scene (out of memory?)"
    V, F = tri_scene()
    with pytest.raises(ValueError, match="quality"):
        _rays.scene(V.reshape(-1), F.reshape(-1), None, 0.5, 0.5, 0.5, 0.5, 57, 1)


@pytest.mark.skipif(not HAVE_EMBREE, reason="no Embree")
def test_regression_scene_face_id_out_of_range():
    # Embree drops such a triangle (its own check); no longer left to it
    V, F = tri_scene()
    F = F.reshape(-1).copy()
    F[4] = 10**9
    with pytest.raises(ValueError, match="out of range"):
        _rays.scene(V.reshape(-1), F, None, 0.5, 0.5, 0.5, 0.5, 0, 0)


def test_regression_empty_buffer_at_an_odd_address():
    """An empty array may start anywhere: numpy on Python 3.13 gives
    ``np.frombuffer`` of an empty bytearray (the contour pass's ids of a view
    with no contour) an unaligned start.  Nothing is read from it, so the
    kernels take it (the alignment check refused it: two tests failed on a
    fresh 3.13 set-up)."""
    odd = np.ndarray(shape=(0,), dtype=np.int64, buffer=bytearray(9), offset=1)
    assert odd.size == 0 and odd.ctypes.data % 8
    labels, count = _kernels.components(odd.reshape(0, 2), 3)
    assert count == 3 and labels.tolist() == [0, 1, 2]
