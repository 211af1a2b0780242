/*
 * linegeo._core: the three linear-time kernels that numpy cannot do fast.
 *
 * Why compiled code: grouping 3.9M half-edges of a 1.3M-face mesh into
 * unique edges costs 0.22-0.39 s with np.argsort alone (more than VTK's whole
 * feature-edge filter), and chaining or welding are walks/hash lookups with
 * no vectorized form.  Each kernel here is O(n): a counting sort, an
 * open-addressing hash, a walk.  benchmarks/bench_features.py measures them.
 *
 * No numpy C API: the Python side (linegeo/_kernels.py) passes C-contiguous
 * int64 / float64 buffers, output arrays preallocated at their upper bound,
 * and slices the result.  That keeps the build free of numpy headers.
 */
#include "buffers.h"
#include "pieces.h"
#include "obj.h"
#include "pinhole.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef __SSE2__
#include <emmintrin.h>
#endif

/* (hi, half-edge) pairs of one large bucket, sorted by hi then half-edge */
typedef struct { i64 hi, h; } hpair;

static int hpair_cmp(const void *a, const void *b)
{
    const hpair *x = (const hpair *)a, *y = (const hpair *)b;
    if (x->hi != y->hi) return x->hi < y->hi ? -1 : 1;
    return (x->h > y->h) - (x->h < y->h);
}

static void bucket_sort_large(i64 *perm, i64 *hik, i64 n)
{
    hpair *tmp = (hpair *)malloc((size_t)n * sizeof(hpair));
    if (!tmp) {  /* no memory: fall back to the insertion sort */
        for (i64 j = 1; j < n; j++) {
            i64 h = perm[j], key = hik[j], k = j - 1;
            while (k >= 0 && hik[k] > key) { perm[k + 1] = perm[k]; hik[k + 1] = hik[k]; k--; }
            perm[k + 1] = h; hik[k + 1] = key;
        }
        return;
    }
    for (i64 j = 0; j < n; j++) { tmp[j].hi = hik[j]; tmp[j].h = perm[j]; }
    qsort(tmp, (size_t)n, sizeof(hpair), hpair_cmp);
    for (i64 j = 0; j < n; j++) { hik[j] = tmp[j].hi; perm[j] = tmp[j].h; }
    free(tmp);
}

/* edge_topology(faces, n_vertices, he_edge, perm, offsets, edges, edge_faces, flipped, counts) -> (E, ...)
 *
 * faces:   (3m,) vertex ids; half-edge h = 3f + i runs F[f,i] -> F[f,(i+1)%3].
 * he_edge: out (3m,) the unique edge of every half-edge, or None: not made
 *          (a random scatter over 3m ids that feature edges never need).
 * perm:    out (3m,) half-edges grouped by edge, ascending half-edge id in a
 *          group, so perm // 3 lists each edge's faces in face order.
 * offsets: out (3m+1,) CSR offsets of the groups in perm (E + 1 used).
 * edges:   out (3m*2,) (lo, hi) per edge, edges sorted by (lo, hi).
 * edge_faces: out (3m*2,) the first two faces of each edge, -1 if none.
 * flipped: out (3m,) uint8/bool, 1 on a two-face edge whose sides run the
 *          same way (inconsistent winding), else 0.
 * counts:  out (3m,) faces of each edge.
 * Returns (E, edges with one face, with three or more, flipped edges).
 */
static PyObject *edge_topology(PyObject *self, PyObject *args)
{
    enum { NB = 8 };
    PyObject *o[NB];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "OnOOOOOOO", &o[0], &n, &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &o[7]))
        return NULL;
    static const char *const names[NB] = {"faces", "he_edge", "perm", "offsets", "edges", "edge_faces", "flipped",
                                          "counts"};
    Py_buffer b[NB];
    /* he_edge None: the face_edges scatter is skipped (feature edges never need it) */
    if (get_buffers(o, b, NB, "qQQQQQBQ", 1u << 1, names) < 0) return NULL;
    const i64 *F = (const i64 *)b[0].buf;
    i64 H = (i64)(b[0].len / 8);
    int have_he = b[1].buf != NULL;
    i64 *he = (i64 *)b[1].buf, *perm = (i64 *)b[2].buf, *off = (i64 *)b[3].buf;
    i64 *ed = (i64 *)b[4].buf;
    i64 *ef = (i64 *)b[5].buf;
    unsigned char *fl = (unsigned char *)b[6].buf;
    i64 *CNT = (i64 *)b[7].buf;
    i64 E = -1, ones = 0, manys = 0, flips = 0;
    i64 *start = NULL, *hik = NULL;
    if (H % 3 || (have_he && b[1].len / 8 < H) || b[2].len / 8 < H || b[3].len / 8 < H + 1 || b[4].len / 8 < 2 * H
        || b[5].len / 8 < 2 * H || b[6].len < H || b[7].len / 8 < H) {
        PyErr_SetString(PyExc_ValueError, "edge_topology: output buffers too small");
        goto done;
    }
    if (n < 0) {
        PyErr_SetString(PyExc_ValueError, "edge_topology: n_vertices must not be negative");
        goto done;
    }
    /* Every id is an index below: checked in one pass first (x | ~(x - n)
     * has its top bit clear exactly when 0 <= x < n: compare-free, so SSE2
     * vectorizes it, where it does not an unsigned 64-bit max).  The buckets
     * are only needed up to the largest id: where n_vertices is far above
     * the face count (a mesh has fewer vertices than corners), a second pass
     * finds it, so a huge n_vertices with few faces allocates nothing big. */
    uint64_t acc = 0, top = 0;
    const uint64_t un = (uint64_t)n;
    Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(static) reduction(| : acc) if (H >= 600000)
    for (i64 j = 0; j < H; j++) acc |= (uint64_t)F[j] | ~((uint64_t)F[j] - un);
    if (!(acc >> 63) && n > H + 1024)
        for (i64 j = 0; j < H; j++) top = (uint64_t)F[j] > top ? (uint64_t)F[j] : top;
    Py_END_ALLOW_THREADS
    if (acc >> 63) {
        PyErr_SetString(PyExc_ValueError, "edge_topology: faces hold a vertex id out of range(n_vertices)");
        goto done;
    }
    if (n > H + 1024) n = H ? (Py_ssize_t)top + 1 : 0;
    start = (i64 *)calloc((size_t)n + 1, sizeof(i64));
    /* the upper vertex of each placed half-edge, beside perm, so the bucket
     * sort below reads contiguous memory instead of chasing faces; it lives
     * in the edge_faces output, which is written only after its last use
     * (one array fewer to fault in: fresh pages cost more than the work) */
    hik = ef;
    if (!start) { PyErr_NoMemory(); goto done; }

    Py_BEGIN_ALLOW_THREADS
    /* Counting sort of the half-edges by their lower vertex.  With two
     * threads, each counts and places the half-edges of one half of the
     * faces; the first half's go first in every bucket, so each bucket stays
     * in ascending half-edge order either way. */
    int two_halves = 0;
#ifdef _OPENMP
    two_halves = H >= 600000 && omp_get_max_threads() >= 2;
#endif
    i64 *c1 = two_halves ? (i64 *)calloc((size_t)n + 1, sizeof(i64)) : NULL;
    if (!c1) two_halves = 0;
    i64 mid = two_halves ? (H / 6) * 3 : H;
    /* a loop over the halves, not a region per thread: a runtime that gives
     * fewer threads than asked still does both */
#pragma omp parallel for num_threads(two_halves ? 2 : 1) schedule(static, 1)
    for (int me = 0; me < (two_halves ? 2 : 1); me++) {
        i64 *cnt = me ? c1 : start;
        for (i64 h = me ? mid : 0; h < (me ? H : mid); h += 3) {
            i64 a = F[h], b = F[h + 1], c = F[h + 2];
            cnt[(a < b ? a : b) + 1]++;
            cnt[(b < c ? b : c) + 1]++;
            cnt[(c < a ? c : a) + 1]++;
        }
    }
    if (two_halves) {
        /* begin of bucket v for the first half, and after its share for the
         * second; each entry is read (as a count) before it is overwritten */
        i64 run = 0;
        for (i64 v = 0; v < n; v++) {
            i64 k0 = start[v + 1], k1 = c1[v + 1];
            start[v] = run;
            c1[v] = run + k0;
            run += k0 + k1;
        }
    } else {
        for (i64 v = 0; v < n; v++) start[v + 1] += start[v];
    }
#pragma omp parallel for num_threads(two_halves ? 2 : 1) schedule(static, 1)
    for (int me = 0; me < (two_halves ? 2 : 1); me++) {
        i64 *at = me ? c1 : start;
        for (i64 h = me ? mid : 0; h < (me ? H : mid); h += 3) {
            i64 x[4] = {F[h], F[h + 1], F[h + 2], F[h]};
            for (int i = 0; i < 3; i++) {
                i64 a2 = x[i], b2 = x[i + 1];
                i64 pos = at[a2 < b2 ? a2 : b2]++;
                perm[pos] = h + i;
                hik[pos] = a2 > b2 ? a2 : b2;
            }
        }
    }
    if (two_halves) {  /* the second half's pointers ended at each bucket's end */
        memcpy(start, c1, (size_t)n * sizeof(i64));
        free(c1);
    }
    /* start[v] now holds the end of bucket v; bucket v begins at start[v-1].
     * The buckets are split into T ranges of about equal size: each thread
     * sorts and counts its range, then numbers its edges from a prefix. */
    int T = 1;
#ifdef _OPENMP
    T = omp_get_max_threads();
    if (T > 16) T = 16;
    if (H < 200000) T = 1;
#endif
    i64 vb[17], cnt[17];
    vb[0] = 0;
    for (int t = 1; t < T; t++) {
        i64 target = H * t / T, lo_v = vb[t - 1], hi_v = n;
        while (lo_v < hi_v) { i64 mid = (lo_v + hi_v) / 2; if (start[mid] < target) lo_v = mid + 1; else hi_v = mid; }
        vb[t] = lo_v;
    }
    vb[T] = n;
#pragma omp parallel for num_threads(T) schedule(static, 1)
    for (int t = 0; t < T; t++) {
        i64 c = 0;
        for (i64 v = vb[t]; v < vb[t + 1]; v++) {
            i64 begin = v ? start[v - 1] : 0, end = start[v];
            /* stable sort of the half-edges of bucket v by hi (placement left
             * them in ascending half-edge order): insertion sort for the few
             * of an ordinary vertex, qsort for a hub with many */
            if (end - begin > 32) {
                bucket_sort_large(perm + begin, hik + begin, end - begin);
                goto counted;
            }
            for (i64 j = begin + 1; j < end; j++) {
                i64 h = perm[j], key = hik[j];
                i64 k = j - 1;
                while (k >= begin && hik[k] > key) {
                    perm[k + 1] = perm[k];
                    hik[k + 1] = hik[k];
                    k--;
                }
                perm[k + 1] = h;
                hik[k + 1] = key;
            }
        counted:
            for (i64 j = begin; j < end; j++) c += (j == begin || hik[j] != hik[j - 1]);
        }
        cnt[t] = c;
    }
    i64 base[17];
    base[0] = 0;
    for (int t = 0; t < T; t++) base[t + 1] = base[t] + cnt[t];
#pragma omp parallel for num_threads(T) schedule(static, 1)
    for (int t = 0; t < T; t++) {
        i64 e = base[t];
        for (i64 v = vb[t]; v < vb[t + 1]; v++) {
            i64 begin = v ? start[v - 1] : 0, end = start[v];
            for (i64 j = begin; j < end; j++) {
                if (j == begin || hik[j] != hik[j - 1]) {
                    off[e] = j;
                    ed[2 * e] = v;
                    ed[2 * e + 1] = hik[j];
                    e++;
                }
                if (he) he[perm[j]] = e - 1;
            }
        }
    }
    i64 e = base[T];
    off[e] = H;
    E = e;
#pragma omp parallel for num_threads(T) schedule(static) reduction(+ : ones, manys, flips)
    for (i64 k = 0; k < E; k++) {
        i64 s0 = off[k], cnt = off[k + 1] - s0;
        i64 h0 = perm[s0], h1 = cnt >= 2 ? perm[s0 + 1] : -1;
        ef[2 * k] = h0 / 3;
        ef[2 * k + 1] = h1 >= 0 ? h1 / 3 : -1;
        fl[k] = cnt == 2 && ((F[h0] == ed[2 * k]) == (F[h1] == ed[2 * k]));
        CNT[k] = cnt;
        ones += cnt == 1;
        manys += cnt >= 3;
        flips += fl[k];
    }
    Py_END_ALLOW_THREADS

done:
    free(start);
    release_buffers(b, NB);
    if (E < 0) return NULL;
    return Py_BuildValue("(LLLL)", (long long)E, (long long)ones, (long long)manys, (long long)flips);
}

/* weld(V, lo, tol, inverse, first) -> U
 *
 * Merge vertices that fall in the same cell of a grid of size tol from lo
 * (cell = floor((v - lo) / tol + 0.5) per axis); tol == 0 merges exact
 * duplicates only (the bits of the coordinates are the key, -0.0 as 0.0).
 * A NaN, infinite or huge coordinate (or a tiny tol) has no integer cell,
 * and a C cast of one is undefined.  The cast is x86's cvttsd2si, here
 * called as an intrinsic: defined (all of those become INT64_MIN, one cell
 * per axis) at the cost of the cast, where a range check per coordinate
 * cost weld 11%.  floor goes by another name since GCC inlines a floor()
 * whose result is not cast, slower than libm's (SSE4.1 where there is one).
 * inverse: out (n,) the new id of every vertex, ids in first-seen order;
 * first: out (n,) for each new id the first vertex with that key.
 * An open-addressing table of (vertex, 32-bit fingerprint) slots; keys are
 * recomputed from V rather than stored (half the memory traffic of numpy's
 * key array plus a hash).
 */
static inline uint64_t mix(uint64_t x)
{
    x ^= x >> 33; x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33; x *= 0xc4ceb9fe1a85ec53ULL;
    x ^= x >> 33;
    return x;
}

extern double libm_floor(double) __asm__("floor");

static inline void weld_key(const double *p, const double *lo, double inv_tol, int exact, i64 *k)
{
    for (int d = 0; d < 3; d++) {
        if (exact) { double v = p[d] + 0.0; memcpy(&k[d], &v, 8); continue; }
        double c = libm_floor((p[d] - lo[d]) * inv_tol + 0.5);
#ifdef __SSE2__
        k[d] = _mm_cvttsd_si64(_mm_set_sd(c));
#else
        k[d] = fabs(c) < 9.2e18 ? (i64)c : INT64_MIN;
#endif
    }
}

static PyObject *weld(PyObject *self, PyObject *args)
{
    PyObject *ov, *olo, *oinv, *ofirst;
    double tol;
    if (!PyArg_ParseTuple(args, "OOdOO", &ov, &olo, &tol, &oinv, &ofirst)) return NULL;
    static const char *const names[4] = {"V", "lo", "inverse", "first"};
    PyObject *o[4] = {ov, olo, oinv, ofirst};
    Py_buffer b[4];
    if (get_buffers(o, b, 4, "ddQQ", 0, names) < 0) return NULL;
    Py_buffer bv = b[0], blo = b[1], binv = b[2], bfirst = b[3];
    const double *V = (const double *)bv.buf, *lo = (const double *)blo.buf;
    i64 n = (i64)(bv.len / 24);
    i64 *inv = (i64 *)binv.buf, *first = (i64 *)bfirst.buf;
    i64 U = -1;
    /* Partitioned hashing: the vertices go to NPART partitions by the top
     * bits of their key's hash (sequential streams), then each partition is
     * hashed in a table small enough for the cache.  Within a partition the
     * vertices keep their input order, so a key's first vertex is its
     * representative; new ids follow the representatives' input order.
     * An entry is the vertex and 32 bits of its hash; keys are recomputed
     * from the coordinates only when those bits match.  The hashes live in
     * `first` and the representatives in `inverse` until each is written:
     * fresh memory costs more than the hashing here. */
    enum { NPART = 256 };
    typedef struct { uint32_t idx, fp; } wentry;
    wentry *ent = NULL;
    uint32_t *table = NULL;
    uint64_t *hash = (uint64_t *)first;
    i64 *rep = inv, pstart[NPART + 1];
    if (binv.len / 8 < n || bfirst.len / 8 < n || blo.len / 8 < 3) {
        PyErr_SetString(PyExc_ValueError, "weld: lo needs 3 items, inverse and first one per vertex of V");
        goto done;
    }
    if (n >= ((i64)1 << 31) || !(tol >= 0)) {
        PyErr_SetString(PyExc_ValueError, n >= ((i64)1 << 31) ? "weld: V has 2**31 vertices or more"
                                                               : "weld: tol must be a number >= 0");
        goto done;
    }
    ent = (wentry *)malloc((size_t)(n + 1) * sizeof(wentry));
    if (!ent) { PyErr_NoMemory(); goto done; }

    Py_BEGIN_ALLOW_THREADS
    int exact = tol == 0;
    double inv_tol = exact ? 0 : 1.0 / tol;
    memset(pstart, 0, sizeof pstart);
    for (i64 i = 0; i < n; i++) {
        i64 k[3];
        weld_key(V + 3 * i, lo, inv_tol, exact, k);
        uint64_t h = mix((uint64_t)k[0] * 0x9E3779B97F4A7C15ULL ^ mix((uint64_t)k[1] + 0x632BE59BD9B4E019ULL)
                         ^ mix((uint64_t)k[2] * 0x85EBCA77C2B2AE63ULL + 1));
        hash[i] = h;
        pstart[(h >> 56) + 1]++;
    }
    for (int p = 0; p < NPART; p++) pstart[p + 1] += pstart[p];
    i64 fill[NPART];
    memcpy(fill, pstart, sizeof fill);
    for (i64 i = 0; i < n; i++) {
        wentry *e = ent + fill[hash[i] >> 56]++;
        e->idx = (uint32_t)i;
        e->fp = (uint32_t)(hash[i] >> 24);
    }
    i64 biggest = 0;
    for (int p = 0; p < NPART; p++) biggest = pstart[p + 1] - pstart[p] > biggest ? pstart[p + 1] - pstart[p] : biggest;
    uint64_t size = 16;
    while (size < (uint64_t)(2 * biggest)) size <<= 1;
    table = (uint32_t *)malloc(size * sizeof(uint32_t));  /* local entry + 1; 0 = empty */
    if (table) {
        uint64_t mask = size - 1;
        for (int p = 0; p < NPART; p++) {
            wentry *E0 = ent + pstart[p];
            i64 cnt = pstart[p + 1] - pstart[p];
            memset(table, 0, size * sizeof(uint32_t));
            for (i64 q = 0; q < cnt; q++) {
                const wentry *e = E0 + q;
                uint64_t sl = e->fp & mask;
                for (;;) {
                    uint32_t slot = table[sl];
                    if (slot == 0) { table[sl] = (uint32_t)(q + 1); rep[e->idx] = e->idx; break; }
                    const wentry *o = E0 + (slot - 1);
                    if (o->fp == e->fp) {
                        i64 ka[3], kb[3];
                        weld_key(V + 3 * (i64)o->idx, lo, inv_tol, exact, ka);
                        weld_key(V + 3 * (i64)e->idx, lo, inv_tol, exact, kb);
                        if (ka[0] == kb[0] && ka[1] == kb[1] && ka[2] == kb[2]) {
                            rep[e->idx] = o->idx;
                            break;
                        }
                    }
                    sl = (sl + 1) & mask;
                }
            }
        }
        /* rep (in inverse) to new ids in place: rep[i] < i is already one */
        i64 u = 0;
        for (i64 i = 0; i < n; i++) {
            if (rep[i] == i) { first[u] = i; inv[i] = u++; }
            else inv[i] = inv[rep[i]];
        }
        U = u;
    }
    Py_END_ALLOW_THREADS
    if (U < 0 && !PyErr_Occurred()) PyErr_NoMemory();

done:
    free(ent); free(table);
    release_buffers(b, 4);
    if (U < 0) return NULL;
    return PyLong_FromLongLong(U);
}

/* chain(pairs, kinds, n_points, pts, segs, pt_off, seg_off, closed, first) -> (L, P)
 *
 * pairs: (2K,) point ids of K segments (no segment may join a point to itself).
 * kinds: (K,) a code per segment; chains never mix codes.
 * A point passes a chain through only when exactly two segments meet there
 * and they have the same code; every other point with segments ends chains.
 * pts:     out (2K,) point ids of the chains, concatenated.
 * segs:    out (K,) segment ids in chain order; segs[j] joins the j-th and
 *          next point of its chain (the last one of a closed chain wraps).
 * pt_off:  out (K+1,) CSR offsets into pts.  seg_off: out (K+1,) into segs.
 * closed:  out (K,) 1 for a closed loop (its first point is not repeated).
 * first:   a code whose chains come first (the walk is the same, only the
 *          order of the chains changes), or -1.
 */
static PyObject *chain(PyObject *self, PyObject *args)
{
    PyObject *op, *ok, *opts, *osegs, *opo, *oso, *ocl;
    Py_ssize_t n;
    long long first;
    if (!PyArg_ParseTuple(args, "OOnOOOOOL", &op, &ok, &n, &opts, &osegs, &opo, &oso, &ocl, &first)) return NULL;
    Py_buffer b[7];
    PyObject *objs[7] = {op, ok, opts, osegs, opo, oso, ocl};
    static const char *const names[7] = {"pairs", "kinds", "pts", "segs", "pt_off", "seg_off", "closed"};
    if (get_buffers(objs, b, 7, "qqQQQQQ", 0, names) < 0) return NULL;
    int got = 7;
    PyObject *result = NULL;
    i64 *deg = NULL, *adj = NULL;
    unsigned char *used = NULL, *pass = NULL;

    const i64 *P = (const i64 *)b[0].buf, *kind = (const i64 *)b[1].buf;
    i64 K = (i64)(b[0].len / 16);
    i64 *pts = (i64 *)b[2].buf, *segs = (i64 *)b[3].buf, *po = (i64 *)b[4].buf, *so = (i64 *)b[5].buf, *cl = (i64 *)b[6].buf;
    if (b[1].len / 8 < K || b[2].len / 8 < 2 * K || b[3].len / 8 < K || b[4].len / 8 < K + 1 || b[5].len / 8 < K + 1 || b[6].len / 8 < K) {
        PyErr_SetString(PyExc_ValueError, "chain: buffers too small");
        goto done;
    }
    if (n < 0) { PyErr_SetString(PyExc_ValueError, "chain: n_points must not be negative"); goto done; }
    for (i64 e = 0; e < 2 * K; e++) {
        if (P[e] < 0 || P[e] >= n) { PyErr_SetString(PyExc_ValueError, "chain: pairs hold a point id out of range(n_points)"); goto done; }
    }
    /* the per-point tables are only needed up to the largest id: where
     * n_points is far above the segments, it is found, so that a huge
     * n_points allocates nothing big */
    if (n > 2 * K + 1024) {
        i64 top = -1;
        for (i64 e = 0; e < 2 * K; e++) top = P[e] > top ? P[e] : top;
        n = (Py_ssize_t)(top + 1);
    }
    for (i64 e = 0; e < K; e++) {
        if (P[2 * e] == P[2 * e + 1]) { PyErr_SetString(PyExc_ValueError, "chain: a segment joins a point to itself"); goto done; }
    }
    deg = (i64 *)calloc((size_t)n + 1, sizeof(i64));
    adj = (i64 *)malloc((size_t)(2 * K + 1) * sizeof(i64));
    used = (unsigned char *)calloc((size_t)K + 1, 1);
    pass = (unsigned char *)calloc((size_t)n + 1, 1);
    if (!deg || !adj || !used || !pass) { PyErr_NoMemory(); goto done; }

    i64 L = 0, np_ = 0, ns = 0;
    Py_BEGIN_ALLOW_THREADS
    /* CSR adjacency point -> segments; deg[v] ends up as the end of v's run */
    for (i64 j = 0; j < 2 * K; j++) deg[P[j] + 1]++;
    for (i64 v = 0; v < n; v++) deg[v + 1] += deg[v];
    for (i64 j = 0; j < 2 * K; j++) adj[deg[P[j]]++] = j / 2;
    /* now the run of v is adj[(v ? deg[v-1] : 0) .. deg[v]) */
    for (i64 v = 0; v < n; v++) {
        i64 s = v ? deg[v - 1] : 0;
        if (deg[v] - s == 2 && kind[adj[s]] == kind[adj[s + 1]]) pass[v] = 1;
    }
    po[0] = 0; so[0] = 0;
    /* in two rounds when the chains of code `first` come first */
    for (int round = first < 0 ? 1 : 0; round < 2; round++) {
    /* open chains: start at every end point, along each unused segment */
    for (i64 v = 0; v < n; v++) {
        if (pass[v]) continue;
        i64 s0 = v ? deg[v - 1] : 0;
        for (i64 a = s0; a < deg[v]; a++) {
            i64 e = adj[a];
            if (used[e] || (round == 0 && kind[e] != first)) continue;
            i64 cur = v;
            pts[np_++] = cur;
            for (;;) {
                used[e] = 1;
                segs[ns++] = e;
                cur = P[2 * e] == cur ? P[2 * e + 1] : P[2 * e];
                pts[np_++] = cur;
                if (!pass[cur]) break;
                i64 s = cur ? deg[cur - 1] : 0;
                e = adj[s] == e ? adj[s + 1] : adj[s];
                if (used[e]) break;
            }
            cl[L] = 0;
            L++;
            po[L] = np_; so[L] = ns;
        }
    }
    /* what is left (of the round's code) is closed loops of pass-through points */
    for (i64 e0 = 0; e0 < K; e0++) {
        if (used[e0] || (round == 0 && kind[e0] != first)) continue;
        i64 start = P[2 * e0], cur = start, e = e0;
        pts[np_++] = cur;
        for (;;) {
            used[e] = 1;
            segs[ns++] = e;
            cur = P[2 * e] == cur ? P[2 * e + 1] : P[2 * e];
            if (cur == start) break;
            pts[np_++] = cur;
            i64 s = cur ? deg[cur - 1] : 0;
            e = adj[s] == e ? adj[s + 1] : adj[s];
        }
        cl[L] = 1;
        L++;
        po[L] = np_; so[L] = ns;
    }
    }
    Py_END_ALLOW_THREADS
    result = Py_BuildValue("(LL)", (long long)L, (long long)np_);

done:
    free(deg); free(adj); free(used); free(pass);
    for (int i = 0; i < got; i++) PyBuffer_Release(&b[i]);
    return result;
}


/* components(pairs (2K,), mask (K,) u8 or None, n, labels) -> C
 *
 * Connected components of n nodes joined by pairs[2k]-pairs[2k+1] where
 * mask[k] (a negative end: no link), by union-find with path halving.
 * The pairs are a model's edge_faces as they are: no strided column to
 * copy.  labels: out (n,) component ids 0..C-1 in order of each
 * component's smallest node.
 */
static PyObject *components(PyObject *self, PyObject *args)
{
    PyObject *op, *om, *ol;
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "OOnO", &op, &om, &n, &ol)) return NULL;
    static const char *const names[3] = {"pairs", "mask", "labels"};
    PyObject *o[3] = {op, om, ol};
    Py_buffer b[3];
    if (get_buffers(o, b, 3, "qbQ", 1u << 1, names) < 0) return NULL;
    Py_buffer bp = b[0], bm = b[1], bl = b[2];
    int have_mask = om != Py_None;
    const i64 *P = (const i64 *)bp.buf;
    const unsigned char *M = have_mask ? (const unsigned char *)bm.buf : NULL;
    i64 K = (i64)(bp.len / 16);
    i64 *lab = (i64 *)bl.buf;
    i64 C = -1;
    if (n < 0) { PyErr_SetString(PyExc_ValueError, "components: n must not be negative"); goto done; }
    if (bl.len / 8 < n || (have_mask && bm.len < K)) { PyErr_SetString(PyExc_ValueError, "components: labels needs n items, mask one per pair"); goto done; }
    for (i64 j = 0; j < 2 * K; j++)
        if (P[j] >= n) { PyErr_SetString(PyExc_ValueError, "components: node out of range"); goto done; }
    Py_BEGIN_ALLOW_THREADS
    for (i64 v = 0; v < n; v++) lab[v] = v;
    for (i64 e = 0; e < K; e++) {
        i64 a = P[2 * e], b = P[2 * e + 1];
        if (a < 0 || b < 0 || (M && !M[e])) continue;
        while (lab[a] != a) { lab[a] = lab[lab[a]]; a = lab[a]; }
        while (lab[b] != b) { lab[b] = lab[lab[b]]; b = lab[b]; }
        if (a != b) { if (a < b) lab[b] = a; else lab[a] = b; }
    }
    /* roots are the smallest node of their set; number them in order */
    i64 c = 0;
    for (i64 v = 0; v < n; v++) {
        if (lab[v] == v) lab[v] = -(++c);          /* root: store -(id+1) */
        else {
            i64 r = lab[v];
            while (r >= 0 && lab[r] >= 0 && lab[r] != r) r = lab[r];
            lab[v] = lab[r];                         /* r < v is already final */
        }
    }
    for (i64 v = 0; v < n; v++) lab[v] = -lab[v] - 1;
    C = c;
    Py_END_ALLOW_THREADS
done:
    release_buffers(b, 3);
    if (C < 0) return NULL;
    return PyLong_FromLongLong(C);
}



/* plane_offsets(V (3n,) f64, F (3m,) i64, normals (3m,) f64, out (m,) f64) -> None
 *
 * n_f . v0_f per face, the offset of its plane, on OpenMP threads (numpy's
 * gather of 1.3M first corners and einsum took 0.1 s cold).  The caller
 * built normals from these faces, so their ids are known to be valid.
 */
static PyObject *plane_offsets(PyObject *self, PyObject *args)
{
    PyObject *o[4];
    if (!PyArg_ParseTuple(args, "OOOO", &o[0], &o[1], &o[2], &o[3])) return NULL;
    static const char *const names[4] = {"V", "F", "normals", "out"};
    Py_buffer b[4];
    if (get_buffers(o, b, 4, "dqdD", 0, names) < 0) return NULL;
    const double *V = (const double *)b[0].buf, *N = (const double *)b[2].buf;
    const i64 *F = (const i64 *)b[1].buf;
    double *out = (double *)b[3].buf;
    i64 m = (i64)(b[3].len / 8), n = (i64)(b[0].len / 24), bad = 0;
    int ok = b[1].len / 24 >= m && b[2].len / 24 >= m;
    if (ok) {
        Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(static) reduction(+ : bad) if (m > 100000)
        for (i64 f = 0; f < m; f++) {
            i64 a = F[3 * f];
            if (a < 0 || a >= n) { bad++; out[f] = NAN; continue; }
            const double *p = V + 3 * a, *q = N + 3 * f;
            out[f] = q[0] * p[0] + q[1] * p[1] + q[2] * p[2];
        }
        Py_END_ALLOW_THREADS
    }
    release_buffers(b, 4);
    if (!ok || bad) {
        PyErr_SetString(PyExc_ValueError, ok ? "plane_offsets: vertex id out of range" : "plane_offsets: buffers too small");
        return NULL;
    }
    Py_RETURN_NONE;
}


/* project(P (3N,) f64, M (12,) f64, W, H, f, persp, px out (2N,), z out (N,)) -> None
 *
 * Pixels and depth of world points: camera coordinates c = R (p - eye)
 * with M = (R row-major, eye), then Blender's pinhole
 * px = W/2 + f x/z, py = H/2 - f y/z (NaN at or behind the eye), or for an
 * orthographic camera px = W/2 + f x, py = H/2 - f y.  One threaded pass
 * where numpy makes eight temporaries.
 */
static PyObject *project(PyObject *self, PyObject *args)
{
    PyObject *o[4];
    double W, H, fo;
    int persp;
    if (!PyArg_ParseTuple(args, "OOdddpOO", &o[0], &o[1], &W, &H, &fo, &persp, &o[2], &o[3])) return NULL;
    static const char *const names[4] = {"P", "M", "px", "z"};
    Py_buffer b[4];
    if (get_buffers(o, b, 4, "ddDD", 0, names) < 0) return NULL;
    i64 N = (i64)(b[3].len / 8);
    int ok = b[0].len / 24 >= N && b[2].len / 16 >= N && b[1].len / 8 >= 12;
    if (ok) {
        const double *P = (const double *)b[0].buf;
        double *PX = (double *)b[2].buf, *Z = (double *)b[3].buf;
        double M[12];
        memcpy(M, b[1].buf, sizeof M);
        Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(static) if (N > 200000)
        for (i64 i = 0; i < N; i++)
            pinhole(M, W / 2.0, H / 2.0, fo, persp, P + 3 * i, PX + 2 * i, PX + 2 * i + 1, Z + i);
        Py_END_ALLOW_THREADS
    }
    release_buffers(b, 4);
    if (!ok) { PyErr_SetString(PyExc_ValueError, "project: buffers too small"); return NULL; }
    Py_RETURN_NONE;
}


/* face_geometry(V, F, tol, labels (m,) i64, normals out (3m,), areas out (m,),
 *               degenerate out (m,) u8, volume out (C,)) -> None
 *
 * Per face: the unit normal (zero where twice the area is at most tol),
 * the area, whether it is degenerate (twice the area at most tol); and per
 * component of labels (ids 0..C-1) six times its signed volume, the sum of
 * v0 . (v1 x v2) over its faces.  One pass (np.cross alone costs 0.2 s on
 * 1.3M faces); the volumes are summed per thread and then added, so no
 * (m,) array of face volumes is made (fresh pages cost more than the
 * arithmetic here).
 */
static PyObject *face_geometry(PyObject *self, PyObject *args)
{
    PyObject *ov, *of, *olab, *oc, *oa, *odg, *ovol;
    double tol;
    if (!PyArg_ParseTuple(args, "OOdOOOOO", &ov, &of, &tol, &olab, &oc, &oa, &odg, &ovol)) return NULL;
    Py_buffer b[7];
    PyObject *o[7] = {ov, of, olab, oc, oa, odg, ovol};
    static const char *const names[7] = {"V", "F", "labels", "normals", "areas", "degenerate", "volume"};
    PyObject *result = NULL;
    double *part = NULL;
    if (get_buffers(o, b, 7, "dqqDDBD", 0, names) < 0) return NULL;
    int got = 7;
    {
        const double *V = (const double *)b[0].buf;
        const i64 *F = (const i64 *)b[1].buf, *LAB = (const i64 *)b[2].buf;
        double *N = (double *)b[3].buf, *A = (double *)b[4].buf, *VOL = (double *)b[6].buf;
        unsigned char *DG = (unsigned char *)b[5].buf;
        i64 m = (i64)(b[1].len / 24), n = (i64)(b[0].len / 24), C = (i64)(b[6].len / 8);
        if (b[2].len / 8 < m || b[3].len / 8 < 3 * m || b[4].len / 8 < m || b[5].len < m) {
            PyErr_SetString(PyExc_ValueError, "face_geometry: buffers too small");
            goto rel;
        }
        for (i64 j = 0; j < 3 * m; j++)
            if (F[j] < 0 || F[j] >= n) { PyErr_SetString(PyExc_ValueError, "face_geometry: vertex id out of range"); goto rel; }
        for (i64 f = 0; f < m; f++)
            if (LAB[f] < 0 || LAB[f] >= C) { PyErr_SetString(PyExc_ValueError, "face_geometry: label out of range"); goto rel; }
        int T = 1;
#ifdef _OPENMP
        T = m > 100000 ? omp_get_max_threads() : 1;
#endif
        part = (double *)calloc((size_t)T * (size_t)(C ? C : 1), sizeof(double));
        if (!part) { PyErr_NoMemory(); goto rel; }
        Py_BEGIN_ALLOW_THREADS
#pragma omp parallel num_threads(T)
        {
            int tid = 0;
#ifdef _OPENMP
            tid = omp_get_thread_num();
#endif
            double *mine = part + (size_t)tid * (size_t)C;
#pragma omp for schedule(static)
            for (i64 f = 0; f < m; f++) {
                const double *a = V + 3 * F[3 * f], *bb = V + 3 * F[3 * f + 1], *c = V + 3 * F[3 * f + 2];
                double ux = bb[0] - a[0], uy = bb[1] - a[1], uz = bb[2] - a[2];
                double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
                double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
                double len = sqrt(cx * cx + cy * cy + cz * cz);
                double inv = len > tol ? 1.0 / len : 0.0;  /* zero-area faces get a zero normal */
                N[3 * f] = cx * inv; N[3 * f + 1] = cy * inv; N[3 * f + 2] = cz * inv;
                A[f] = 0.5 * len;
                DG[f] = len <= tol;
                mine[LAB[f]] += a[0] * (bb[1] * c[2] - bb[2] * c[1]) + a[1] * (bb[2] * c[0] - bb[0] * c[2])
                                + a[2] * (bb[0] * c[1] - bb[1] * c[0]);
            }
        }
        for (i64 k = 0; k < C; k++) {
            double v = 0.0;
            for (int t = 0; t < T; t++) v += part[(size_t)t * (size_t)C + k];
            VOL[k] = v;
        }
        Py_END_ALLOW_THREADS
        result = Py_None;
        Py_INCREF(result);
    }
rel:
    free(part);
    for (int i = 0; i < got; i++) PyBuffer_Release(&b[i]);
    return result;
}


/* n0 . n1 of edge k's two faces, or NaN where it has not exactly two faces
 * or one is of zero area (edge_cos's value, made where it is needed by the
 * passes that would otherwise read a table of them: the table for every
 * edge is 16 MB of a 1.3M-face mesh written once and read once). */
static inline double cos_of(i64 k, const i64 *EF, const i64 *CNT, const unsigned char *DG, const double *N)
{
    i64 a = EF[2 * k], b = EF[2 * k + 1];
    if (CNT[k] != 2 || a < 0 || b < 0 || DG[a] || DG[b]) return NAN;
    const double *p = N + 3 * a, *q = N + 3 * b;
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
}

/* edge_cos(normals, edge_faces, degenerate, out)
 *
 * out: (E,) n0 . n1 of every edge with exactly two faces, both of non-zero
 * area; NaN elsewhere.  edge_faces: (2E,); degenerate: (m,) 0/1; a second
 * face of -1 means a boundary.  counts: (E,) faces per edge.
 */
static PyObject *edge_cos(PyObject *self, PyObject *args)
{
    PyObject *on, *oef, *ocnt, *odeg, *oout;
    if (!PyArg_ParseTuple(args, "OOOOO", &on, &oef, &ocnt, &odeg, &oout)) return NULL;
    static const char *const names[5] = {"normals", "edge_faces", "counts", "degenerate", "out"};
    PyObject *o[5] = {on, oef, ocnt, odeg, oout};
    Py_buffer b[5];
    if (get_buffers(o, b, 5, "dqqbD", 0, names) < 0) return NULL;
    Py_buffer bn = b[0], bef = b[1], bcnt = b[2], bdeg = b[3], bout = b[4];
    const double *N = (const double *)bn.buf;
    const i64 *EF = (const i64 *)bef.buf, *CNT = (const i64 *)bcnt.buf;
    const unsigned char *DG = (const unsigned char *)bdeg.buf;
    double *out = (double *)bout.buf;
    i64 E = (i64)(bout.len / 8), m = (i64)bdeg.len;
    int ok = bef.len / 8 >= 2 * E && bcnt.len / 8 >= E && bn.len / 8 >= 3 * m;
    if (!ok) PyErr_SetString(PyExc_ValueError, "edge_cos: buffers too small");
    if (ok) {
        i64 bad = 0;
        Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(static) reduction(+ : bad) if (E > 100000)
        for (i64 k = 0; k < E; k++) {
            i64 a = EF[2 * k], b = EF[2 * k + 1];
            if (a >= m || b >= m) { bad++; out[k] = NAN; continue; }
            out[k] = cos_of(k, EF, CNT, DG, N);
        }
        Py_END_ALLOW_THREADS
        if (bad) { PyErr_SetString(PyExc_ValueError, "edge_cos: face id out of range"); ok = 0; }
    }
    release_buffers(b, 5);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}


/* bounds(V, out) -> number of vertices with a non-finite coordinate
 * out: (6,) min x, y, z then max x, y, z over the finite vertices. */
static PyObject *bounds(PyObject *self, PyObject *args)
{
    PyObject *ov, *oo;
    if (!PyArg_ParseTuple(args, "OO", &ov, &oo)) return NULL;
    static const char *const names[2] = {"V", "out"};
    PyObject *ob[2] = {ov, oo};
    Py_buffer b[2];
    if (get_buffers(ob, b, 2, "dD", 0, names) < 0) return NULL;
    Py_buffer bv = b[0], bo = b[1];
    const double *V = (const double *)bv.buf;
    double *o = (double *)bo.buf;
    i64 n = (i64)(bv.len / 24), bad = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    if (bo.len / 8 < 6) {
        release_buffers(b, 2);
        PyErr_SetString(PyExc_ValueError, "bounds: out needs 6 items");
        return NULL;
    }
    {
        for (i64 i = 0; i < n; i++) {
            const double *p = V + 3 * i;
            if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]))) { bad++; continue; }
            for (int d = 0; d < 3; d++) {
                lo[d] = p[d] < lo[d] ? p[d] : lo[d];
                hi[d] = p[d] > hi[d] ? p[d] : hi[d];
            }
        }
        for (int d = 0; d < 3; d++) { o[d] = lo[d]; o[3 + d] = hi[d]; }
    }
    release_buffers(b, 2);
    return PyLong_FromLongLong(bad);
}


/* Image-space crossings, in two calls: crossing_grid(B, zb, x0, y0, cell,
 * gx, gy) puts the cutting segments B (M x 4 pixels: ax ay bx by, with end
 * depths zb, M x 2) into a uniform grid of gx x gy cells of size `cell` from
 * (x0, y0), once per view; crossings(grid, A, za, near, perspective) then
 * finds where segments A pass behind them, batch by batch.
 *
 * Each A visits the cells of its box, and a pair is tested only in the cell
 * holding the lower corner of the overlap of the two boxes, so each pair is
 * tested once (cells clamp at the grid's edges, consistently).  Parallel
 * pairs never cross; both image parameters must lie in [0, 1]; non-finite
 * segments are skipped.  The image parameters become 3D ones (a perspective
 * image divides by depth), and a crossing is kept only where B lies in
 * front of A there (or less than near[i] behind it).  Output: bytes of
 * (i64 ia, f64 t), t the 3D parameter along A, ordered by ia: the A
 * segments are split between OpenMP threads in contiguous blocks, so their
 * outputs join in order.
 */
typedef struct { i64 ia; double t; } hit_t;

/* A grid entry: segment j's end pixels and depths, copied in cell order
 * so that a query reads its cell's segments one after another (the dense
 * contours of a noisy mesh put ~40 of them in a cell, and a random read of
 * each was most of the query's time). */
typedef struct { double x0, y0, x1, y1, w0, w1; } item_t;

/* Beside the items, their boxes in float32 rounded outwards, stored as
 * (xl, -xh, yl, -yh): a box misses A's when any lane exceeds A's key
 * (axh, -axl, ayh, -ayl), one SSE compare instead of four branches.  The
 * scan of a cell (a cell of a rough mesh's rim holds hundreds) is most of
 * the query; only the boxes that pass load the item.  Outward rounding keeps
 * the test conservative, so the answer is the exact one.  (cx, cy) is the
 * cell of B's lower corner: the pair is tested in the cell of the overlap's
 * lower corner, whose cell is the larger of A's and B's (cell_of is
 * monotone), so an integer compare drops the pair in every other cell
 * before the item is read. */
typedef struct { float xl, nxh, yl, nyh; int32_t cx, cy; } box_t;

static inline float down_f(double v)
{
    float f = (float)v;
    return (double)f > v ? nextafterf(f, -INFINITY) : f;
}

static inline float up_f(double v)
{
    float f = (float)v;
    return (double)f < v ? nextafterf(f, INFINITY) : f;
}

typedef struct {
    i64 M, gx, gy;
    double x0, y0, cell;
    i64 *start;            /* start[c] is the end of cell c; its begin start[c-1] */
    item_t *items;
    box_t *boxes;
    i64 *ids;              /* the segment (row of B) of each item */
} grid_t;

static inline i64 cell_of(double v, double v0, double cell, i64 n)
{
    double c = floor((v - v0) / cell);
    if (!(c >= 0)) return 0;  /* (NaN too: it has no integer value) */
    if (c >= (double)n) return n - 1;
    return (i64)c;
}

static void grid_free(PyObject *capsule)
{
    grid_t *g = (grid_t *)PyCapsule_GetPointer(capsule, "linegeo.grid");
    if (!g) return;
    free(g->start); free(g->items); free(g->boxes); free(g->ids); free(g);
}

static PyObject *crossing_grid(PyObject *self, PyObject *args)
{
    PyObject *ob, *ozb;
    double x0, y0, cell;
    Py_ssize_t gx, gy;
    if (!PyArg_ParseTuple(args, "OOdddnn", &ob, &ozb, &x0, &y0, &cell, &gx, &gy)) return NULL;
    if (gx <= 0 || gy <= 0 || gx > (1 << 30) || gy > (1 << 30) || !(cell > 0) || !isfinite(cell) || !isfinite(x0)
        || !isfinite(y0)) {
        PyErr_SetString(PyExc_ValueError, "crossing_grid: gx, gy must be in 1..2**30, cell > 0, cell, x0, y0 finite");
        return NULL;
    }
    Py_buffer bb, bzb;
    if (get_f64(ob, &bb, 0, "B") < 0) return NULL;
    if (get_f64(ozb, &bzb, 0, "zb") < 0) { PyBuffer_Release(&bb); return NULL; }
    i64 M = (i64)(bb.len / 32), ncell = (i64)gx * (i64)gy;
    /* The cells are counted and then walked whether or not they hold
     * anything: bounded by the segments (visibility makes about one cell per
     * segment, 4097 x 4097 at most), so a huge gx * gy is refused rather
     * than gigabytes of empty cells zeroed. */
    if (ncell > ((i64)1 << 26) + 16 * M) {
        PyBuffer_Release(&bb); PyBuffer_Release(&bzb);
        PyErr_Format(PyExc_ValueError, "crossing_grid: gx * gy = %lld cells for %lld segments: more than 2**26 + 16 per segment",
                     (long long)ncell, (long long)M);
        return NULL;
    }
    grid_t *g = (grid_t *)calloc(1, sizeof(grid_t));
    int nomem = !g;
    if (g) {
        g->M = M; g->gx = gx; g->gy = gy; g->x0 = x0; g->y0 = y0; g->cell = cell;
        g->start = (i64 *)calloc((size_t)ncell + 1, sizeof(i64));
        nomem = !g->start;
    }
    if (!nomem && bzb.len / 16 < M) {
        free(g->start); free(g);
        PyBuffer_Release(&bb); PyBuffer_Release(&bzb);
        PyErr_SetString(PyExc_ValueError, "crossing_grid: zb too small");
        return NULL;
    }
    Py_BEGIN_ALLOW_THREADS
    if (!nomem) {
        const double *B = (const double *)bb.buf, *ZB = (const double *)bzb.buf;
        i64 *start = g->start;
        for (int pass = 0; pass < 2 && !nomem; pass++) {
            for (i64 j = 0; j < M; j++) {
                const double *s = B + 4 * j;
                if (!(isfinite(s[0]) && isfinite(s[1]) && isfinite(s[2]) && isfinite(s[3]))) continue;
                i64 cx0 = cell_of(s[0] < s[2] ? s[0] : s[2], x0, cell, gx), cx1 = cell_of(s[0] < s[2] ? s[2] : s[0], x0, cell, gx);
                i64 cy0 = cell_of(s[1] < s[3] ? s[1] : s[3], y0, cell, gy), cy1 = cell_of(s[1] < s[3] ? s[3] : s[1], y0, cell, gy);
                for (i64 cy = cy0; cy <= cy1; cy++)
                    for (i64 cx = cx0; cx <= cx1; cx++) {
                        i64 c = cy * gx + cx;
                        if (pass == 0) { start[c + 1]++; continue; }
                        box_t *bx = g->boxes + start[c];
                        g->ids[start[c]] = j;
                        item_t *it = g->items + start[c]++;
                        it->x0 = s[0]; it->y0 = s[1]; it->x1 = s[2]; it->y1 = s[3];
                        it->w0 = ZB[2 * j]; it->w1 = ZB[2 * j + 1];
                        bx->xl = down_f(s[0] < s[2] ? s[0] : s[2]); bx->nxh = -up_f(s[0] < s[2] ? s[2] : s[0]);
                        bx->yl = down_f(s[1] < s[3] ? s[1] : s[3]); bx->nyh = -up_f(s[1] < s[3] ? s[3] : s[1]);
                        bx->cx = (int32_t)cx0; bx->cy = (int32_t)cy0;
                    }
            }
            if (pass == 0) {
                for (i64 c = 0; c < ncell; c++) start[c + 1] += start[c];
                g->items = (item_t *)malloc((size_t)(start[ncell] + 1) * sizeof(item_t));
                g->boxes = (box_t *)malloc((size_t)(start[ncell] + 1) * sizeof(box_t));
                g->ids = (i64 *)malloc((size_t)(start[ncell] + 1) * sizeof(i64));
                if (!g->items || !g->boxes || !g->ids) nomem = 1;
            }
        }
    }
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&bb); PyBuffer_Release(&bzb);
    if (nomem) {
        if (g) { free(g->start); free(g->items); free(g->boxes); free(g->ids); free(g); }
        return PyErr_NoMemory();
    }
    PyObject *cap = PyCapsule_New(g, "linegeo.grid", grid_free);
    if (!cap) { free(g->start); free(g->items); free(g->boxes); free(g->ids); free(g); }
    return cap;
}

/* Where image segments a and b (x0 y0 x1 y1; rx, ry: a's direction) cross:
 * their parameters t along a and u along b, both in [0, 1]; 0 where they do
 * not (parallel and collinear pairs never cross). */
static inline int segments_cross(const double *a, double rx, double ry, const double *b, double *t, double *u)
{
    double sx = b[2] - b[0], sy = b[3] - b[1];
    double den = rx * sy - ry * sx;
    double scale = sqrt((rx * rx + ry * ry) * (sx * sx + sy * sy));
    if (!(fabs(den) > 1e-12 * scale)) return 0;
    double qx = b[0] - a[0], qy = b[1] - a[1];
    *t = (qx * sy - qy * sx) / den;
    *u = (qx * ry - qy * rx) / den;
    return !(*t < 0 || *t > 1 || *u < 0 || *u > 1);
}

/* The 3D parameter of the image parameter s along a segment whose ends lie
 * at depths z0, z1 (a perspective image divides by depth). */
static inline double param_3d(double s, double z0, double z1) { return s * z0 / ((1 - s) * z1 + s * z0); }

/* Append (ia, t) to a thread's growing hit buffer; -1 when out of memory. */
static int push_hit(hit_t **out, i64 *n, i64 *cap, i64 ia, double t)
{
    if (*n == *cap) {
        i64 ncap = *cap ? 2 * *cap : 1024;
        hit_t *grown = (hit_t *)realloc(*out, (size_t)ncap * sizeof(hit_t));
        if (!grown) return -1;
        *out = grown;
        *cap = ncap;
    }
    (*out)[*n].ia = ia;
    (*out)[(*n)++].t = t;
    return 0;
}

static PyObject *crossings(PyObject *self, PyObject *args)
{
    PyObject *og, *oa, *oza, *onear;
    int perspective;
    if (!PyArg_ParseTuple(args, "OOOOi", &og, &oa, &oza, &onear, &perspective)) return NULL;
    const grid_t *g = (const grid_t *)PyCapsule_GetPointer(og, "linegeo.grid");
    if (!g) return NULL;
    Py_buffer ba, bza, bn;
    int have_near = onear != Py_None;
    if (get_f64(oa, &ba, 0, "A") < 0) return NULL;
    if (get_f64(oza, &bza, 0, "za") < 0) { PyBuffer_Release(&ba); return NULL; }
    if (have_near && get_f64(onear, &bn, 0, "near") < 0) { PyBuffer_Release(&ba); PyBuffer_Release(&bza); return NULL; }
    const double *A = (const double *)ba.buf, *ZA = (const double *)bza.buf;
    const double *NEAR = have_near ? (const double *)bn.buf : NULL;
    const double x0 = g->x0, y0 = g->y0, cell = g->cell;
    const i64 *start = g->start, gx = g->gx, gy = g->gy;
    const item_t *items = g->items;
    const box_t *boxes = g->boxes;
    i64 N = (i64)(ba.len / 32);
    if (bza.len / 16 < N || (have_near && bn.len / 8 < N)) {
        PyErr_SetString(PyExc_ValueError, "crossings: za or near too small");
        PyBuffer_Release(&ba); PyBuffer_Release(&bza);
        if (have_near) PyBuffer_Release(&bn);
        return NULL;
    }
    int nthreads = 1;
#ifdef _OPENMP
    nthreads = omp_get_max_threads();
#endif
    hit_t **outs = (hit_t **)calloc((size_t)nthreads, sizeof(hit_t *));
    i64 *nouts = (i64 *)calloc((size_t)nthreads, sizeof(i64));
    PyObject *result = NULL;
    int nomem = !outs || !nouts;

    Py_BEGIN_ALLOW_THREADS
    if (!nomem) {
        #pragma omp parallel num_threads(nthreads)  /* outs has a slot per thread */
        {
            int tid = 0;
#ifdef _OPENMP
            tid = omp_get_thread_num();
#endif
            hit_t *out = NULL;
            i64 nout = 0, cap = 0;
            int failed = 0;
            #pragma omp for schedule(static)
            for (i64 i = 0; i < N; i++) {
                if (failed) continue;
                const double *a = A + 4 * i;
                if (!(isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]) && isfinite(a[3]))) continue;
                double axl = a[0] < a[2] ? a[0] : a[2], axh = a[0] < a[2] ? a[2] : a[0];
                double ayl = a[1] < a[3] ? a[1] : a[3], ayh = a[1] < a[3] ? a[3] : a[1];
                i64 cx0 = cell_of(axl, x0, cell, gx), cx1 = cell_of(axh, x0, cell, gx);
                i64 cy0 = cell_of(ayl, y0, cell, gy), cy1 = cell_of(ayh, y0, cell, gy);
                double rx = a[2] - a[0], ry = a[3] - a[1];
                double z0 = ZA[2 * i], z1 = ZA[2 * i + 1], slack = NEAR ? NEAR[i] : 0.0;
                const float key[4] = {up_f(axh), -down_f(axl), up_f(ayh), -down_f(ayl)};
#ifdef __SSE2__
                const __m128 akey = _mm_loadu_ps(key);
#endif
                for (i64 cy = cy0; cy <= cy1; cy++)
                    for (i64 cx = cx0; cx <= cx1; cx++) {
                        i64 c = cy * gx + cx;
                        for (i64 k = c ? start[c - 1] : 0; k < start[c]; k++) {
#ifdef __SSE2__
                            if (_mm_movemask_ps(_mm_cmpgt_ps(_mm_loadu_ps(&boxes[k].xl), akey))) continue;
#else
                            const box_t *bx = boxes + k;
                            if (bx->xl > key[0] || bx->nxh > key[1] || bx->yl > key[2] || bx->nyh > key[3]) continue;
#endif
                            /* test the pair only in the cell of the overlap's lower corner */
                            if ((cx0 > boxes[k].cx ? cx0 : boxes[k].cx) != cx || (cy0 > boxes[k].cy ? cy0 : boxes[k].cy) != cy)
                                continue;
                            const item_t *it = items + k;
                            const double b[4] = {it->x0, it->y0, it->x1, it->y1};
                            double bxl = b[0] < b[2] ? b[0] : b[2], bxh = b[0] < b[2] ? b[2] : b[0];
                            double byl = b[1] < b[3] ? b[1] : b[3], byh = b[1] < b[3] ? b[3] : b[1];
                            if (bxl > axh || bxh < axl || byl > ayh || byh < ayl) continue;
                            double w0 = it->w0, w1 = it->w1;
                            /* B wholly behind A (with a margin for the rounding of the
                             * interpolated depths below) cannot pass in front */
                            double wmin = w0 < w1 ? w0 : w1, zmax = (z0 > z1 ? z0 : z1) + slack;
                            if (wmin - zmax > 1e-12 * (fabs(wmin) + fabs(zmax))) continue;
                            double t, u;
                            if (!segments_cross(a, rx, ry, b, &t, &u)) continue;
                            if (perspective) {
                                t = param_3d(t, z0, z1);
                                u = param_3d(u, w0, w1);
                            }
                            /* QI changes only where B passes in front */
                            if (!((1 - u) * w0 + u * w1 < (1 - t) * z0 + t * z1 + slack)) continue;
                            if (push_hit(&out, &nout, &cap, i, t) < 0) { failed = 1; break; }
                        }
                    }
            }
            outs[tid] = out;
            nouts[tid] = nout;
            if (failed) {
                #pragma omp atomic write
                nomem = 1;
            }
        }
    }
    Py_END_ALLOW_THREADS
    if (nomem) { PyErr_NoMemory(); goto done; }
    {
        i64 n = 0;
        for (int k = 0; k < nthreads; k++) n += nouts[k];
        result = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(n * (i64)sizeof(hit_t)));
        if (result) {
            char *dst = PyBytes_AS_STRING(result);
            for (int k = 0; k < nthreads; k++) {
                if (nouts[k]) memcpy(dst, outs[k], (size_t)nouts[k] * sizeof(hit_t));
                dst += nouts[k] * (i64)sizeof(hit_t);
            }
        }
    }

done:
    if (outs) for (int k = 0; k < nthreads; k++) free(outs[k]);
    free(outs); free(nouts);
    PyBuffer_Release(&ba); PyBuffer_Release(&bza);
    if (have_near) PyBuffer_Release(&bn);
    return result;
}


/* self_crossings(grid, perspective) -> bytes of (i64 j, f64 t), ordered by j
 *
 * The crossings of the grid's own segments among themselves: for every
 * pair that crosses in the image, the one behind is cut there (j: its row
 * of B, t: the 3D parameter along it).  Each pair is met once, in the cell
 * of the lower corner of the overlap of their boxes, where crossings()
 * meets it twice (once as each one's A).  A tie in depth cuts neither.
 * Cells go to the OpenMP threads as they come free; the hits are then
 * put in order of j by a counting sort.
 */
static PyObject *self_crossings(PyObject *self, PyObject *args)
{
    PyObject *og;
    int perspective;
    if (!PyArg_ParseTuple(args, "Oi", &og, &perspective)) return NULL;
    const grid_t *g = (const grid_t *)PyCapsule_GetPointer(og, "linegeo.grid");
    if (!g) return NULL;
    const i64 *start = g->start, gx = g->gx, ncell = g->gx * g->gy;
    const item_t *items = g->items;
    const box_t *boxes = g->boxes;
    const i64 *ids = g->ids;
    int nthreads = 1;
#ifdef _OPENMP
    nthreads = omp_get_max_threads();
#endif
    hit_t **outs = (hit_t **)calloc((size_t)nthreads, sizeof(hit_t *));
    i64 *nouts = (i64 *)calloc((size_t)nthreads, sizeof(i64));
    i64 *at = (i64 *)calloc((size_t)g->M + 1, sizeof(i64));
    PyObject *result = NULL;
    int nomem = !outs || !nouts || !at;
    Py_BEGIN_ALLOW_THREADS
    if (!nomem) {
        #pragma omp parallel num_threads(nthreads)  /* outs has a slot per thread */
        {
            int tid = 0;
#ifdef _OPENMP
            tid = omp_get_thread_num();
#endif
            hit_t *out = NULL;
            i64 nout = 0, cap = 0;
            int failed = 0;
            #pragma omp for schedule(dynamic, 64)
            for (i64 c = 0; c < ncell; c++) {
                if (failed) continue;
                const i64 cx = c % gx, cy = c / gx, s0 = c ? start[c - 1] : 0, s1 = start[c];
                for (i64 k1 = s0; k1 < s1; k1++) {
                    const box_t *p = boxes + k1;
                    const item_t *a = items + k1;
                    const double av[4] = {a->x0, a->y0, a->x1, a->y1};
                    const double axl = a->x0 < a->x1 ? a->x0 : a->x1, axh = a->x0 < a->x1 ? a->x1 : a->x0;
                    const double ayl = a->y0 < a->y1 ? a->y0 : a->y1, ayh = a->y0 < a->y1 ? a->y1 : a->y0;
                    const double rx = a->x1 - a->x0, ry = a->y1 - a->y0;
                    for (i64 k2 = k1 + 1; k2 < s1; k2++) {
                        const box_t *q = boxes + k2;
                        /* float boxes rounded outwards: a miss here is a miss */
                        if (q->xl > -p->nxh || p->xl > -q->nxh || q->yl > -p->nyh || p->yl > -q->nyh) continue;
                        /* the pair is tested in the cell of the overlap's lower corner only */
                        if ((p->cx > q->cx ? p->cx : q->cx) != cx || (p->cy > q->cy ? p->cy : q->cy) != cy) continue;
                        const item_t *b = items + k2;
                        double bxl = b->x0 < b->x1 ? b->x0 : b->x1, bxh = b->x0 < b->x1 ? b->x1 : b->x0;
                        double byl = b->y0 < b->y1 ? b->y0 : b->y1, byh = b->y0 < b->y1 ? b->y1 : b->y0;
                        if (bxl > axh || bxh < axl || byl > ayh || byh < ayl) continue;
                        const double bv[4] = {b->x0, b->y0, b->x1, b->y1};
                        double t, u;
                        if (!segments_cross(av, rx, ry, bv, &t, &u)) continue;
                        if (perspective) {
                            t = param_3d(t, a->w0, a->w1);
                            u = param_3d(u, b->w0, b->w1);
                        }
                        double za = (1 - t) * a->w0 + t * a->w1, zb = (1 - u) * b->w0 + u * b->w1;
                        if (!(zb < za) && !(za < zb)) continue;
                        if (push_hit(&out, &nout, &cap, zb < za ? ids[k1] : ids[k2], zb < za ? t : u) < 0) {
                            failed = 1;
                            break;
                        }
                    }
                    if (failed) break;
                }
            }
            outs[tid] = out;
            nouts[tid] = nout;
            if (failed) {
                #pragma omp atomic write
                nomem = 1;
            }
        }
    }
    if (!nomem) {  /* counting sort by j into one buffer */
        for (int k = 0; k < nthreads; k++)
            for (i64 h = 0; h < nouts[k]; h++) at[outs[k][h].ia + 1]++;
        for (i64 j = 0; j < g->M; j++) at[j + 1] += at[j];
    }
    Py_END_ALLOW_THREADS
    if (nomem) { PyErr_NoMemory(); goto done; }
    result = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(at[g->M] * (i64)sizeof(hit_t)));
    if (result) {
        hit_t *dst = (hit_t *)PyBytes_AS_STRING(result);
        Py_BEGIN_ALLOW_THREADS
        for (int k = 0; k < nthreads; k++)
            for (i64 h = 0; h < nouts[k]; h++) dst[at[outs[k][h].ia]++] = outs[k][h];
        Py_END_ALLOW_THREADS
    }
done:
    if (outs) for (int k = 0; k < nthreads; k++) free(outs[k]);
    free(outs); free(nouts); free(at);
    return result;
}


/* order_paths(ends, closed, x0, y0, order, reversed) -> pen-up travel
 *
 * Greedy nearest-neighbour ordering of paths for a pen plotter.  ends:
 * (4n,) head x, y then tail x, y of each path; closed: (n,) 1 where the
 * path is a loop (it starts and ends at its head).  From (x0, y0), take the
 * nearest free end, draw that path (reversed when the end is its tail),
 * and go on from its other end.  The ends sit in a uniform grid of about
 * one end per cell, searched in growing rings, so each step costs about
 * the number of cells around the answer rather than n.
 */
/* The cell of coordinate v on an axis of g cells of size `cell` from lo,
 * clamped to the grid; 0 for NaN (converting a NaN or huge double to an
 * integer is undefined behaviour). */
static inline i64 grid_cell(double v, double lo, double cell, i64 g)
{
    double c = (v - lo) / cell;
    if (!(c >= 0)) return 0;
    if (c >= (double)g) return g - 1;
    return (i64)c;
}

/* Cells along an axis of width w: 1 when w / cell is NaN, at most 2**40
 * (the grid is then coarsened until gx * gy is small). */
static inline i64 grid_dim(double w, double cell)
{
    double c = w / cell;
    if (!(c < 1099511627776.0)) return c >= 1099511627776.0 ? (i64)1 << 40 : 1;
    return (i64)c + 1;
}

static PyObject *order_paths(PyObject *self, PyObject *args)
{
    PyObject *o[4];
    double x0, y0;
    if (!PyArg_ParseTuple(args, "OOddOO", &o[0], &o[1], &x0, &y0, &o[2], &o[3])) return NULL;
    static const char *const names[4] = {"ends", "closed", "order", "reversed"};
    Py_buffer b[4];
    if (get_buffers(o, b, 4, "dqQQ", 0, names) < 0) return NULL;
    const double *E = (const double *)b[0].buf;
    const i64 *CL = (const i64 *)b[1].buf;
    i64 *order = (i64 *)b[2].buf, *rev = (i64 *)b[3].buf;
    i64 n = (i64)(b[1].len / 8);
    double travel = 0.0;
    int failed = 1;
    i64 *start = NULL, *items = NULL;
    unsigned char *done = NULL;
    if (b[0].len / 8 / 4 < n || b[2].len / 8 < n || b[3].len / 8 < n) {
        PyErr_SetString(PyExc_ValueError, "order_paths: ends needs 4 items per path, order and reversed one");
        goto fin;
    }
    failed = 0;
    if (n == 0) goto fin;
    /* The grid spans the finite ends; the others (and a NaN start) fall in
     * its first cell and, at a NaN distance, are never the nearest: they are
     * taken in path order once no finite one is left. */
    double lox = INFINITY, hix = -INFINITY, loy = INFINITY, hiy = -INFINITY;
    for (i64 k = 0; k < 2 * n; k++) {
        double x = E[2 * k], y = E[2 * k + 1];
        if (!(isfinite(x) && isfinite(y))) continue;
        lox = x < lox ? x : lox; hix = x > hix ? x : hix;
        loy = y < loy ? y : loy; hiy = y > hiy ? y : hiy;
    }
    if (!(lox <= hix)) lox = hix = loy = hiy = 0.0;
    double w = hix - lox + 1e-9, h = hiy - loy + 1e-9;  /* (may overflow to inf: DBL_MAX then) */
    w = w > 1.79769313486231570815e308 ? 1.79769313486231570815e308 : w;
    h = h > 1.79769313486231570815e308 ? 1.79769313486231570815e308 : h;
    double cell = sqrt(w * h / (double)(2 * n)) + 1e-12;
    i64 gx = grid_dim(w, cell), gy = grid_dim(h, cell);
    while ((double)gx * (double)gy > 8.0 * (double)n + 64) { cell *= 1.5; gx = grid_dim(w, cell); gy = grid_dim(h, cell); }
    start = (i64 *)calloc((size_t)(gx * gy + 1), sizeof(i64));
    items = (i64 *)malloc((size_t)(2 * n) * sizeof(i64));
    done = (unsigned char *)calloc((size_t)n, 1);
    if (!start || !items || !done) { PyErr_NoMemory(); failed = 1; goto fin; }
    #define CX(x) grid_cell((x), lox, cell, gx)
    #define CY(y) grid_cell((y), loy, cell, gy)
    for (i64 k = 0; k < 2 * n; k++) start[CY(E[2 * k + 1]) * gx + CX(E[2 * k]) + 1]++;
    for (i64 c = 0; c < gx * gy; c++) start[c + 1] += start[c];
    for (i64 k = 0; k < 2 * n; k++) items[start[CY(E[2 * k + 1]) * gx + CX(E[2 * k])]++] = k;
    /* start[c] is now the end of cell c */
    double px = x0, py = y0;
    i64 next_free = 0;  /* the lowest path not yet taken */
    for (i64 step = 0; step < n; step++) {
        i64 cx = CX(px), cy = CY(py), best = -1;
        double bestd = INFINITY;
        for (i64 r = 0;; r++) {
            /* the ring r cells around (cx, cy); stop once no closer end can lie beyond it */
            if (best >= 0 && (double)(r - 1) * cell > sqrt(bestd)) break;
            if (cx - r < 0 && cy - r < 0 && cx + r >= gx && cy + r >= gy) break;
            for (i64 yy = cy - r; yy <= cy + r; yy++) {
                if (yy < 0 || yy >= gy) continue;
                int edge_row = (yy == cy - r || yy == cy + r);
                for (i64 xx = cx - r; xx <= cx + r; xx += (edge_row || r == 0) ? 1 : 2 * r) {
                    if (xx < 0 || xx >= gx) continue;
                    i64 c = yy * gx + xx;
                    for (i64 k = c ? start[c - 1] : 0; k < start[c]; k++) {
                        i64 e = items[k], pth = e % n;
                        if (done[pth]) continue;
                        double dx = E[2 * e] - px, dy = E[2 * e + 1] - py, d = dx * dx + dy * dy;
                        if (d < bestd || (d == bestd && e < best)) { bestd = d; best = e; }
                    }
                }
            }
        }
        while (done[next_free]) next_free++;
        if (best < 0) {  /* no end at a finite distance: the next path, as it is */
            best = next_free;
            double dx = E[2 * best] - px, dy = E[2 * best + 1] - py;
            bestd = dx * dx + dy * dy;
        }
        i64 pth = best % n;
        int at_tail = best >= n;
        done[pth] = 1;
        order[step] = pth;
        rev[step] = at_tail && !CL[pth];
        travel += sqrt(bestd);
        if (CL[pth]) { px = E[2 * pth]; py = E[2 * pth + 1]; }
        else if (at_tail) { px = E[2 * pth]; py = E[2 * pth + 1]; }
        else { px = E[2 * (pth + n)]; py = E[2 * (pth + n) + 1]; }
    }
    #undef CX
    #undef CY
fin:
    free(start); free(items); free(done);
    release_buffers(b, 4);
    if (failed) return NULL;
    return PyFloat_FromDouble(travel);
}


/* contour_edges(normals (3m,) f64, offsets (m,) f64, view (3,) f64, persp, tol,
 *               pairs (2K,) i32 or i64, wide, pair_ids (K,) i64 or None, front out (m,) u8,
 *               toward out (m,) u8 or None)
 *               -> bytearray of the i64 edge ids of the contours
 *
 * The per-view pass.  A face is front-facing when n . eye - d > tol
 * (perspective: d = n . v0 is its plane offset) or -n . view > tol
 * (orthographic); toward, when given, marks the faces above -tol (front
 * and edge-on: rays.exit_faces) in the same pass.  pairs lists the two faces of every two-face edge, once
 * per model (int32: a quarter of the bytes of the int64 edge_faces, which
 * the edge pass would otherwise stream), and pair_ids their edge ids; a pair
 * whose faces differ is a contour.  A model's first view streams its int64
 * edge_faces instead (wide; pair_ids None: every edge has two faces), as
 * the int32 table would cost more to build than it saves once.  Both passes run on OpenMP threads in
 * contiguous blocks, so the ids come out in pair order.  The pair pass is
 * branchless (a contour is a coin flip on a noisy mesh, so a branch would
 * mispredict): every row is written and the count advances by the test,
 * into a block the size of the thread's share, of which only the used
 * pages are touched.  The face ids of pairs are checked block by block
 * just before the block is read (so the pairs stream from memory once, and
 * the check is a vectorized pass over L1): a clamp of each id in the pair
 * loop itself made the loop twice as slow.
 */

/* 1 when an id among w[0..n) (int32 or int64 ids seen as unsigned) is not
 * in [0, m).  x | ~(x - m) has its top bit clear exactly when 0 <= x < m
 * (for m at most 2**31, resp. 2**63): a compare-free form that SSE2
 * vectorizes, which unsigned 64-bit compares are not. */
static inline int ids_out_of_range32(const uint32_t *w, i64 n, i64 m)
{
    const uint32_t um = (uint32_t)(m < ((i64)1 << 31) ? m : ((i64)1 << 31));
    uint32_t acc = 0;
    for (i64 j = 0; j < n; j++) acc |= w[j] | ~(w[j] - um);
    return (int)(acc >> 31);
}

static inline int ids_out_of_range64(const uint64_t *w, i64 n, i64 m)
{
    const uint64_t um = (uint64_t)m;
    uint64_t acc = 0;
    for (i64 j = 0; j < n; j++) acc |= w[j] | ~(w[j] - um);
    return (int)(acc >> 63);
}

enum { PAIR_BLOCK = 2048 };  /* int32 pairs checked at a time (16 kB; int64: half as many) */
static PyObject *contour_edges(PyObject *self, PyObject *args)
{
    enum { NB = 7 };
    PyObject *o[NB];
    int persp, wide;
    double tol;
    if (!PyArg_ParseTuple(args, "OOOpdOpOOO", &o[0], &o[1], &o[2], &persp, &tol, &o[3], &wide, &o[4], &o[5], &o[6]))
        return NULL;
    static const char *const names[NB] = {"normals", "offsets", "view", "pairs", "pair_ids", "front", "toward"};
    Py_buffer b[NB];
    PyObject *result = NULL;
    /* pair_ids and toward may be None */
    if (get_buffers(o, b, NB, wide ? "dddqqBB" : "dddiqBB", 1u << 4 | 1u << 6, names) < 0) return NULL;
    {
        const double *N = (const double *)b[0].buf, *D = (const double *)b[1].buf, *v = (const double *)b[2].buf;
        const int32_t *PR = wide ? NULL : (const int32_t *)b[3].buf;
        const i64 *PW = wide ? (const i64 *)b[3].buf : NULL;
        const i64 *PI = (const i64 *)b[4].buf;
        unsigned char *FR = (unsigned char *)b[5].buf, *TW = (unsigned char *)b[6].buf;
        i64 m = (i64)(b[1].len / 8), K = (i64)(b[3].len / (wide ? 16 : 8));
        if (b[0].len / 8 < 3 * m || b[2].len / 8 < 3 || (PI && b[4].len / 8 < K) || b[5].len < m ||
            (TW && b[6].len < m)) {
            PyErr_SetString(PyExc_ValueError, "contour_edges: buffers too small");
            goto rel;
        }
        if (K && !m) {
            PyErr_SetString(PyExc_ValueError, "contour_edges: pairs hold face ids but there are no faces");
            goto rel;
        }
        int T = 1;
#ifdef _OPENMP
        T = omp_get_max_threads();
#endif
        i64 **outs = (i64 **)calloc((size_t)T, sizeof(i64 *));
        i64 *nouts = (i64 *)calloc((size_t)T, sizeof(i64));
        int nomem = !outs || !nouts, bad = 0;
        Py_BEGIN_ALLOW_THREADS
        double vx = v[0], vy = v[1], vz = v[2];
        if (!nomem) {
#pragma omp parallel num_threads(T) reduction(| : bad)
            {
                /* one loop per camera kind, so each vectorizes */
                if (persp && !TW) {
#pragma omp for schedule(static)
                    for (i64 f = 0; f < m; f++)
                        FR[f] = N[3 * f] * vx + N[3 * f + 1] * vy + N[3 * f + 2] * vz - D[f] > tol;
                } else if (!TW) {
#pragma omp for schedule(static)
                    for (i64 f = 0; f < m; f++)
                        FR[f] = -(N[3 * f] * vx + N[3 * f + 1] * vy + N[3 * f + 2] * vz) > tol;
                } else {
#pragma omp for schedule(static)
                    for (i64 f = 0; f < m; f++) {
                        double d = N[3 * f] * vx + N[3 * f + 1] * vy + N[3 * f + 2] * vz;
                        double value = persp ? d - D[f] : -d;
                        FR[f] = value > tol;
                        TW[f] = value > -tol;
                    }
                }
                int tid = 0, team = 1;
#ifdef _OPENMP
                tid = omp_get_thread_num();
                team = omp_get_num_threads();  /* the runtime may give fewer than T */
#endif
                i64 lo = K * tid / team, hi = K * (tid + 1) / team, n = 0;
                i64 *out = (i64 *)malloc((size_t)(hi - lo + 1) * sizeof(i64));
                if (out) {
                    const i64 blk = PR ? PAIR_BLOCK : PAIR_BLOCK / 2;
                    for (i64 k0 = lo; k0 < hi && !bad; k0 += blk) {
                        i64 k1 = k0 + blk < hi ? k0 + blk : hi;
                        /* (the next block is fetched meanwhile, a line per 8 pairs, so that
                         * its check does not wait on memory; integer arithmetic, as the
                         * address may lie past the end, which prefetch allows) */
                        if (PR) {
                            if ((bad = ids_out_of_range32((const uint32_t *)(PR + 2 * k0), 2 * (k1 - k0), m))) break;
                            for (i64 k8 = k0; k8 < k1; k8 += 8) {
                                __builtin_prefetch((const void *)((uintptr_t)(PR + 2 * k8) + 8 * PAIR_BLOCK), 0, 2);
                                for (i64 k = k8, ke = k8 + 8 < k1 ? k8 + 8 : k1; k < ke; k++) {
                                    out[n] = k;
                                    n += FR[PR[2 * k]] != FR[PR[2 * k + 1]];
                                }
                            }
                        } else {
                            if ((bad = ids_out_of_range64((const uint64_t *)(PW + 2 * k0), 2 * (k1 - k0), m))) break;
                            for (i64 k8 = k0; k8 < k1; k8 += 8) {
                                __builtin_prefetch((const void *)((uintptr_t)(PW + 2 * k8) + 16 * blk), 0, 2);
                                __builtin_prefetch((const void *)((uintptr_t)(PW + 2 * k8) + 16 * blk + 64), 0, 2);
                                for (i64 k = k8, ke = k8 + 8 < k1 ? k8 + 8 : k1; k < ke; k++) {
                                    out[n] = k;
                                    n += FR[PW[2 * k]] != FR[PW[2 * k + 1]];
                                }
                            }
                        }
                    }
                    if (PI)
                        for (i64 j = 0; j < n; j++) out[j] = PI[out[j]];
                } else {
#pragma omp atomic write
                    nomem = 1;
                }
                outs[tid] = out;
                nouts[tid] = n;
            }
        }
        Py_END_ALLOW_THREADS
        if (nomem) {
            PyErr_NoMemory();
        } else if (bad) {
            PyErr_Format(PyExc_ValueError, "contour_edges: pairs hold a face id out of range(%lld)", (long long)m);
        } else {
            i64 total = 0;
            for (int t = 0; t < T; t++) total += nouts[t];
            result = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(total * 8));
            if (result) {
                char *dst = PyByteArray_AS_STRING(result);
                for (int t = 0; t < T; t++) {
                    if (nouts[t]) memcpy(dst, outs[t], (size_t)nouts[t] * 8);
                    dst += nouts[t] * 8;
                }
            }
        }
        if (outs) for (int t = 0; t < T; t++) free(outs[t]);
        free(outs); free(nouts);
    }
rel:
    release_buffers(b, NB);
    return result;
}


/* count_flags(count (E,) i64, cos (E,) f64 or None, edge_faces (2E,) i64, degenerate (m,) u8,
 *             normals (3m,) f64, cos_max, one, many, sharp, flags out (E,) u8) -> None
 *
 * Per edge the bit flags of the kinds that need no labels: `one` where the
 * edge has one face (boundary), `many` where it has three or more
 * (non-manifold), `sharp` where n0 . n1 <= cos_max (crease; NaN compares
 * False, so undefined angles are never creases).  The cosines come from
 * `cos` (Topology.edge_cos, once made) or, with None, from the normals as
 * they are needed.  A zero bit leaves its kind out.  One threaded pass
 * instead of numpy's mask-and-or per kind.
 */
static PyObject *count_flags(PyObject *self, PyObject *args)
{
    enum { NB = 6 };
    PyObject *o[NB];
    double cmax;
    int one, many, sharp;
    if (!PyArg_ParseTuple(args, "OOOOOdiiiO", &o[0], &o[1], &o[2], &o[3], &o[4], &cmax, &one, &many, &sharp, &o[5]))
        return NULL;
    static const char *const names[NB] = {"count", "cos", "edge_faces", "degenerate", "normals", "flags"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "qdqbdB", 1u << 1, names) < 0) return NULL;
    i64 E = (i64)b[5].len, m = (i64)b[3].len;
    int have_cos = b[1].buf != NULL;
    int ok = b[0].len / 8 >= E && (!sharp || (have_cos ? b[1].len / 8 >= E : b[2].len / 8 >= 2 * E && b[4].len / 24 >= m));
    if (!ok) {
        PyErr_SetString(PyExc_ValueError, "count_flags: buffers too small");
    } else {
        const i64 *C = (const i64 *)b[0].buf, *EF = (const i64 *)b[2].buf;
        const double *CS = (const double *)b[1].buf, *N = (const double *)b[4].buf;
        const unsigned char *DG = (const unsigned char *)b[3].buf;
        unsigned char *FL = (unsigned char *)b[5].buf;
        unsigned char b1 = (unsigned char)one, bm = (unsigned char)many, bs = (unsigned char)sharp;
        i64 bad = 0;
        Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(static) reduction(+ : bad) if (E > 100000)
        for (i64 k = 0; k < E; k++) {
            unsigned char f = (unsigned char)((C[k] == 1 ? b1 : 0) | (C[k] >= 3 ? bm : 0));
            if (bs) {
                double c;
                if (have_cos) c = CS[k];
                else if (EF[2 * k] >= m || EF[2 * k + 1] >= m) { bad++; c = NAN; }
                else c = cos_of(k, EF, C, DG, N);
                if (c <= cmax) f |= bs;
            }
            FL[k] = f;
        }
        Py_END_ALLOW_THREADS
        if (bad) { PyErr_SetString(PyExc_ValueError, "count_flags: face id out of range"); ok = 0; }
    }
    release_buffers(b, NB);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}


/* edge_rows(ids (K,) i64, want (K,) u8, edges (2E,) i64, edge_faces (2E,) i64,
 *           values (E,) f64 or None, faces (3m,) i64, V (3n,) f64, normals (3m,) f64,
 *           pairs out (2K,), faces out (2K,), values out (K,), bend out (K,) i8,
 *           counts (E,) i64, degenerate (m,) u8, tol) -> None
 *
 * The rows of the edges `ids` of the per-edge tables, in one pass on OpenMP
 * threads, and for the rows where `want` is set (creases, contours) how the
 * edge bends: 1 for a ridge (the vertex of the second face off the edge lies
 * behind the first face's plane), -1 for a valley (it lies more than `tol`
 * in front), else 0.  The values are the rows of `values` (edge_cos or
 * the dihedral angles, NaN where undefined) or, with None, the cosines made
 * from the normals (cos_of).  Selected edges are a sparse pick over tables of tens
 * of MB, so each row is a cache miss; numpy's takes pay them one table at a
 * time on one core.
 */
static PyObject *edge_rows(PyObject *self, PyObject *args)
{
    enum { NB = 14 };
    PyObject *o[NB];
    double tol;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOOOOOOd", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &o[7], &o[8],
                          &o[9], &o[10], &o[11], &o[12], &o[13], &tol))
        return NULL;
    Py_buffer b[NB];
    int got = 0;
    PyObject *result = NULL;
    static const char *const names[NB] = {"ids", "want", "edges", "edge_faces", "edge_cos", "faces", "V",
                                          "normals", "pairs", "faces out", "values out", "bend", "counts",
                                          "degenerate"};
    if (get_buffers(o, b, NB, "qbqqdqddQQDBqb", 1u << 4, names) < 0) return NULL;
    got = NB;
    {
        const i64 *I = (const i64 *)b[0].buf, *EV = (const i64 *)b[2].buf, *EF = (const i64 *)b[3].buf;
        const i64 *FA = (const i64 *)b[5].buf;
        const unsigned char *W = (const unsigned char *)b[1].buf;
        const double *EC = (const double *)b[4].buf, *V = (const double *)b[6].buf, *N = (const double *)b[7].buf;
        i64 *P = (i64 *)b[8].buf, *FO = (i64 *)b[9].buf;
        double *CO = (double *)b[10].buf;
        signed char *CV = (signed char *)b[11].buf;
        const i64 *CNT = (const i64 *)b[12].buf;
        const unsigned char *DG = (const unsigned char *)b[13].buf;
        i64 K = (i64)(b[0].len / 8), E = (i64)(b[12].len / 8), m = (i64)(b[5].len / 24), n = (i64)(b[6].len / 24);
        if (b[1].len < K || b[2].len / 8 < 2 * E || b[3].len / 8 < 2 * E || b[7].len / 24 < m ||
            b[8].len / 8 < 2 * K || b[9].len / 8 < 2 * K || b[10].len / 8 < K || b[11].len < K ||
            (EC && b[4].len / 8 < E) || b[13].len < m) {
            PyErr_SetString(PyExc_ValueError, "edge_rows: buffers too small");
            goto rel;
        }
        i64 bad = 0;
        Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(static) reduction(+ : bad) if (K > 20000)
        for (i64 k = 0; k < K; k++) {
            i64 e = I[k];
            if (e < 0 || e >= E) { bad++; continue; }
            i64 lo = EV[2 * e], hi = EV[2 * e + 1], f0 = EF[2 * e], f1 = EF[2 * e + 1];
            if (f0 >= m || f1 >= m) { bad++; continue; }
            double c = EC ? EC[e] : cos_of(e, EF, CNT, DG, N);
            P[2 * k] = lo; P[2 * k + 1] = hi;
            FO[2 * k] = f0; FO[2 * k + 1] = f1;
            CO[k] = c;
            CV[k] = 0;
            /* a finite cosine means two faces, both valid ids */
            if (!W[k] || !isfinite(c)) continue;
            if (f0 < 0 || f0 >= m || f1 < 0 || f1 >= m) { bad++; continue; }
            /* in unsigned arithmetic: the corners are not checked, and a
             * signed sum of arbitrary ids may overflow (undefined) */
            i64 opp = (i64)((uint64_t)FA[3 * f1] + (uint64_t)FA[3 * f1 + 1] + (uint64_t)FA[3 * f1 + 2]
                            - (uint64_t)lo - (uint64_t)hi);
            if (opp < 0 || opp >= n || lo < 0 || lo >= n) { bad++; continue; }
            const double *q = V + 3 * opp, *p = V + 3 * lo, *nn = N + 3 * f0;
            double d = (q[0] - p[0]) * nn[0] + (q[1] - p[1]) * nn[1] + (q[2] - p[2]) * nn[2];
            CV[k] = (signed char)(d < 0 ? 1 : d > tol ? -1 : 0);
        }
        Py_END_ALLOW_THREADS
        if (bad) {
            PyErr_Format(PyExc_ValueError, "edge_rows: %lld rows with an edge, face or vertex id out of range",
                         (long long)bad);
            goto rel;
        }
        result = Py_None;
        Py_INCREF(result);
    }
rel:
    for (int i = 0; i < got; i++) PyBuffer_Release(&b[i]);
    return result;
}


/* repeated_corners(F, out) -> count: out (m,) 1 where a triangle uses one
 * vertex twice (one pass; numpy's three strided compares cost 10 ms) */
static PyObject *repeated_corners(PyObject *self, PyObject *args)
{
    PyObject *of, *oo;
    if (!PyArg_ParseTuple(args, "OO", &of, &oo)) return NULL;
    static const char *const names[2] = {"F", "out"};
    PyObject *o[2] = {of, oo};
    Py_buffer b[2];
    if (get_buffers(o, b, 2, "qB", 0, names) < 0) return NULL;
    Py_buffer bf = b[0], bo = b[1];
    const i64 *F = (const i64 *)bf.buf;
    unsigned char *out = (unsigned char *)bo.buf;
    i64 m = (i64)(bf.len / 24), count = 0;
    if (bo.len < m) {
        PyErr_SetString(PyExc_ValueError, "repeated_corners: out too small");
        release_buffers(b, 2);
        return NULL;
    }
    for (i64 f = 0; f < m; f++) {
        i64 a = F[3 * f], b = F[3 * f + 1], c = F[3 * f + 2];
        out[f] = (a == b) | (b == c) | (c == a);
        count += out[f];
    }
    release_buffers(b, 2);
    return PyLong_FromLongLong(count);
}

/* x as printf's "%.3f" writes it (correctly rounded, ties to even on the
 * exact binary value, "-0.000" for small negatives; NaN as "nan", as
 * Python writes it), at dst; returns the
 * end.  The nearest integer to 1000 x is exact below 1e6 unless 1000 x lies
 * within 1e-6 of a half (its rounding error is below 1.2e-7 there): then,
 * and for huge or non-finite values, snprintf decides.  printf's exact
 * decimal expansion was most of the SVG writer's time. */
static char *put_fixed3(char *dst, double x)
{
    double r = x * 1000.0;
    if (isnan(x)) { memcpy(dst, "nan", 3); return dst + 3; }  /* (printf may write "-nan") */
    if (!(fabs(x) < 1e6)) return dst + sprintf(dst, "%.3f", x);
    double fl = floor(r), frac = r - fl;
    if (fabs(frac - 0.5) < 1e-6) return dst + sprintf(dst, "%.3f", x);
    long long n = (long long)fl + (frac > 0.5);
    unsigned long long a = (unsigned long long)(n < 0 ? -n : n);
    if (signbit(x)) *dst++ = '-';
    char tmp[24];
    int k = 0;
    unsigned long long ip = a / 1000;
    do { tmp[k++] = (char)('0' + ip % 10); ip /= 10; } while (ip);
    while (k) *dst++ = tmp[--k];
    unsigned f = (unsigned)(a % 1000);
    dst[0] = '.'; dst[1] = (char)('0' + f / 100); dst[2] = (char)('0' + f / 10 % 10); dst[3] = (char)('0' + f % 10);
    return dst + 4;
}

/* path_elements(pixels (2P,) f64, ids (K,) i64, offsets (n+1,) i64, closed (n,) i64, qi (n,) i64, head str)
 *     -> str
 *
 * The SVG path elements of n paths, one per line: head, the path's qi,
 * '" d="', its path data and '"/>'.  Path i is the points ids[offsets[i]:
 * offsets[i+1]]; its data "Mx y Lx y ... [Z]", coordinates with three
 * decimals as "%.3f" gives them (put_fixed3).  One string for a layer:
 * a Python string per path and their join cost more than the formatting.
 */
static PyObject *path_elements(PyObject *self, PyObject *args)
{
    PyObject *o[5];
    const char *head;
    Py_ssize_t hlen;
    if (!PyArg_ParseTuple(args, "OOOOOs#", &o[0], &o[1], &o[2], &o[3], &o[4], &head, &hlen)) return NULL;
    static const char *const names[5] = {"pixels", "ids", "offsets", "closed", "qi"};
    Py_buffer b[5];
    if (get_buffers(o, b, 5, "dqqqq", 0, names) < 0) return NULL;
    const double *P = (const double *)b[0].buf;
    const i64 *ids = (const i64 *)b[1].buf, *off = (const i64 *)b[2].buf, *cl = (const i64 *)b[3].buf;
    const i64 *QI = (const i64 *)b[4].buf;
    i64 n = b[2].len / 8 - 1, np_ = b[0].len / 16, K = b[1].len / 8;
    if (n < 0) n = 0;
    PyObject *out = NULL;
    char *buf = NULL;
    size_t *start = NULL, *len = NULL;
    int bad = b[3].len / 8 < n || b[4].len / 8 < n || (n && (off[0] < 0 || off[n] > K));
    for (i64 i = 0; !bad && i < n; i++) bad = off[i + 1] < off[i];
    double most = 1.0;  /* the largest coordinate printed, for the room a point takes */
    for (i64 k = 0; !bad && n && k < off[n]; k++) {
        bad = ids[k] < 0 || ids[k] >= np_;
        for (int d = 0; !bad && d < 2; d++) {
            double a = fabs(P[2 * ids[k] + d]);
            if (isfinite(a) && a > most) most = a;
        }
    }
    if (bad) { PyErr_SetString(PyExc_ValueError, "path_elements: bad offsets or point id out of range"); goto fin; }
    /* each path formatted into its own slot of one buffer, on OpenMP threads:
     * a point takes " L", two numbers of sign, digits, "." and three
     * decimals, and a space ("nan" and "inf" are shorter); the slots are
     * then closed up in place */
    size_t per = 2 * ((size_t)log10(most) + 7) + 4, fixed = (size_t)hlen + 48;
    start = (size_t *)malloc((size_t)(n + 1) * sizeof(size_t));
    len = (size_t *)malloc((size_t)(n + 1) * sizeof(size_t));
    if (!start || !len) { PyErr_NoMemory(); goto fin; }
    start[0] = 0;
    for (i64 i = 0; i < n; i++) {
        /* (a long head times many paths could wrap size_t) */
        size_t room;
        if (__builtin_mul_overflow((size_t)(off[i + 1] - off[i]), per, &room) ||
            __builtin_add_overflow(room, fixed, &room) || __builtin_add_overflow(start[i], room, &start[i + 1])) {
            PyErr_NoMemory();
            goto fin;
        }
    }
    if (start[n] >= (size_t)PY_SSIZE_T_MAX) { PyErr_NoMemory(); goto fin; }
    buf = (char *)malloc(start[n] + 1);
    if (!buf) { PyErr_NoMemory(); goto fin; }
    size_t total = 0;
    Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(dynamic, 256) if (n > 2000)
    for (i64 i = 0; i < n; i++) {
        char *dst = buf + start[i], *p = dst;
        if (i) *p++ = '\n';
        memcpy(p, head, (size_t)hlen);
        p += hlen;
        p += sprintf(p, "%lld\" d=\"", (long long)QI[i]);
        for (i64 k = off[i]; k < off[i + 1]; k++) {
            i64 v = ids[k];
            if (k == off[i]) *p++ = 'M';
            else { p[0] = ' '; p[1] = 'L'; p += 2; }
            p = put_fixed3(p, P[2 * v]);
            *p++ = ' ';
            p = put_fixed3(p, P[2 * v + 1]);
        }
        if (cl[i]) { memcpy(p, " Z", 2); p += 2; }
        memcpy(p, "\"/>", 3);
        p += 3;
        len[i] = (size_t)(p - dst);
    }
    for (i64 i = 0; i < n; i++) {
        memmove(buf + total, buf + start[i], len[i]);
        total += len[i];
    }
    Py_END_ALLOW_THREADS
    out = PyUnicode_DecodeASCII(buf, (Py_ssize_t)total, "strict");
fin:
    free(buf); free(start); free(len);
    release_buffers(b, 5);
    return out;
}

static PyMethodDef methods[] = {
    {"edge_topology", edge_topology, METH_VARARGS, "Group half-edges into unique edges (counting sort)."},
    {"weld", weld, METH_VARARGS, "Merge vertices in the same grid cell (hash), first-seen order."},
    {"face_geometry", face_geometry, METH_VARARGS, "Face normals, areas, degenerate flags; component volumes."},
    {"repeated_corners", repeated_corners, METH_VARARGS, "Triangles that use a vertex twice."},
    {"merge_pieces", lg_merge_pieces, METH_VARARGS, "Runs of consecutive pieces with one QI."},
    {"pieces", lg_pieces, METH_VARARGS, "Chains cut where visibility can change, with a ray point per piece."},
    {"plane_offsets", plane_offsets, METH_VARARGS, "Plane offset n . v0 of every face."},
    {"project", project, METH_VARARGS, "Pixels and depths of world points."},
    {"count_flags", count_flags, METH_VARARGS, "Boundary, non-manifold and crease flags of every edge."},
    {"edge_rows", edge_rows, METH_VARARGS, "Rows of chosen edges of the per-edge tables."},
    {"contour_edges", contour_edges, METH_VARARGS, "Front-facing faces and two-face contour edges of a view."},
    {"path_elements", path_elements, METH_VARARGS, "SVG path elements of point-id paths, one per line."},
    {"order_paths", order_paths, METH_VARARGS, "Greedy nearest-neighbour path order with reversal."},
    {"read_obj", lg_read_obj, METH_VARARGS, "Vertices, triangles and materials of OBJ text."},
    {"crossing_grid", crossing_grid, METH_VARARGS, "Uniform grid of the cutting segments of a view."},
    {"crossings", crossings, METH_VARARGS, "Where segments pass behind the grid's segments in the image."},
    {"self_crossings", self_crossings, METH_VARARGS, "Where the grid's segments pass behind each other."},
    {"bounds", bounds, METH_VARARGS, "Bounding box and count of non-finite vertices."},
    {"edge_cos", edge_cos, METH_VARARGS, "Cosine between the two face normals of each edge."},
    {"components", components, METH_VARARGS, "Union-find connected components."},
    {"chain", chain, METH_VARARGS, "Walk segments into maximal chains."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_core", NULL, -1, methods};

PyMODINIT_FUNC PyInit__core(void) { return PyModule_Create(&module); }
