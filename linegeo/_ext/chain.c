/*
 * chain.c: the chaining walk (part of linegeo._core): chain joins segments
 * into maximal chains, for chain.py (through _kernels.chain_segments).
 */
#include "buffers.h"
#include "platform.h"
#include "chain.h"
#include <stdlib.h>
#include <string.h>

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
PyObject *lg_chain(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
