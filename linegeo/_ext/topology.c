/*
 * topology.c: the per-mesh tables (part of linegeo._core), made once per
 * model.  topology.py calls edge_topology (half-edges grouped into unique
 * edges by a counting sort), components (union-find over edge_faces),
 * face_geometry (normals, areas, degenerate faces, component volumes) and
 * edge_cos; features.py and sources/base.py call count_flags and edge_rows
 * (the flags and rows of the feature edges); model.py, reading.py and
 * camera.py call bounds, model.py and hull.py repeated_corners (hull.py
 * edge_topology and edge_cos too, on its welded copy).
 */
#include "buffers.h"
#include "platform.h"
#include "topology.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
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
PyObject *lg_edge_topology(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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


/* components(pairs (2K,), mask (K,) u8 or None, n, labels) -> C
 *
 * Connected components of n nodes joined by pairs[2k]-pairs[2k+1] where
 * mask[k] (a negative end: no link), by union-find with path halving.
 * The pairs are a model's edge_faces as they are: no strided column to
 * copy.  labels: out (n,) component ids 0..C-1 in order of each
 * component's smallest node.
 */
PyObject *lg_components(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_face_geometry(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_edge_cos(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_bounds(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_count_flags(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_edge_rows(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_repeated_corners(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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


/* face_edges(halfedges, offsets, out) -> None: out (3m,) the edge of every
 * half-edge h = 3 f + i, from the CSR grouping of edge_topology (the
 * half-edges of edge e are halfedges[offsets[e] : offsets[e + 1]]).  One
 * scatter; numpy's repeat of the edge ids took 0.2 s on 1.31M faces. */
PyObject *lg_face_edges(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *o[3];
    if (!PyArg_ParseTuple(args, "OOO", &o[0], &o[1], &o[2])) return NULL;
    static const char *const names[3] = {"halfedges", "offsets", "out"};
    Py_buffer b[3];
    if (get_buffers(o, b, 3, "qqQ", 0, names) < 0) return NULL;
    const i64 *he = (const i64 *)b[0].buf, *off = (const i64 *)b[1].buf;
    i64 *out = (i64 *)b[2].buf;
    i64 H = (i64)(b[0].len / 8), E = (i64)(b[1].len / 8) - 1, bad = 0;
    PyObject *result = NULL;
    if (E < 0 || b[2].len / 8 != H) {
        PyErr_SetString(PyExc_ValueError, "face_edges: offsets needs one more item than the edges, out one per half-edge");
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    bad = off[0] != 0 || off[E] != H;
    for (i64 e = 0; e < E && !bad; e++) bad = off[e + 1] < off[e];
    for (i64 j = 0; j < H && !bad; j++) bad = he[j] < 0 || he[j] >= H;
    if (!bad) {
        for (i64 j = 0; j < H; j++) out[j] = -1;
        for (i64 e = 0; e < E; e++)
            for (i64 j = off[e]; j < off[e + 1]; j++) out[he[j]] = e;
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "face_edges: offsets and halfedges are not a grouping of the half-edges");
        goto done;
    }
    result = Py_None;
    Py_INCREF(result);
done:
    release_buffers(b, 3);
    return result;
}
