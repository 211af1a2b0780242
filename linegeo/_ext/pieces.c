/*
 * pieces(): chained lines cut where their visibility can change, with one
 * ray point per piece (visibility.classify).  Part of linegeo._core.
 *
 * Why compiled code: on a rough 1.3M-face mesh the lines are cut into ten
 * million pieces, and numpy's version (cut positions, a lexsort, the piece
 * points, their projection, the longest sub-segment of each) made some
 * forty temporaries of that length: seconds, more than the image crossings
 * and the rays together.  Here each chain is one independent walk.
 */
#include "buffers.h"
#include "platform.h"
#include "pieces.h"
#include "pinhole.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* cut positions closer than this (in segments) are one cut */
#define CUT_TOL 1e-9

typedef struct {
    const i64 *off;          /* (L+1,) point offsets of the chains */
    const unsigned char *closed, *cut;
    const double *P, *Z;     /* points (3P,), their camera depths (P,) */
    const i64 *seg_start;    /* (L+1,) first segment of each chain */
    const i64 *ia;           /* crossings: segment (ascending), 3D parameter */
    const double *t;
    i64 K;
    double zn;
    double M[12], cx, cy, fo;
    int persp;
} lines_t;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The kept cut positions of chain l (global segment units) into *buf; their number. */
static i64 chain_cuts(const lines_t *c, i64 l, double **buf, i64 *cap)
{
    i64 s0 = c->seg_start[l], s1 = c->seg_start[l + 1], ns = s1 - s0;
    if (ns <= 0) return 0;
    i64 p0 = c->off[l], np = c->off[l + 1] - p0;
    /* crossings of this chain's segments: a range of the ascending ia */
    i64 lo = 0, hi = c->K;
    while (lo < hi) { i64 mid = (lo + hi) / 2; if (c->ia[mid] < s0) lo = mid + 1; else hi = mid; }
    i64 k1 = lo;
    hi = c->K;
    while (lo < hi) { i64 mid = (lo + hi) / 2; if (c->ia[mid] < s1) lo = mid + 1; else hi = mid; }
    i64 k2 = lo;
    i64 need = 2 + (k2 - k1) + ns + np;
    if (need > *cap) {
        i64 grown = *cap ? *cap : 256;
        while (grown < need) grown *= 2;
        double *b = (double *)realloc(*buf, (size_t)grown * sizeof(double));
        if (!b) return -1;
        *buf = b; *cap = grown;
    }
    double *pos = *buf;
    i64 n = 0;
    pos[n++] = (double)s0;
    pos[n++] = (double)s1;
    for (i64 k = k1; k < k2; k++) {  /* a crossing at a segment's end is a cut at that vertex */
        double t = c->t[k];
        /* a NaN cuts nothing: every position must be a number in [s0, s1]
         * (a NaN breaks the sort and the dedup, and has no segment id) */
        if (isnan(t)) continue;
        t = t < 1e-7 ? 0.0 : (t > 1 - 1e-7 ? 1.0 : t);
        pos[n++] = (double)c->ia[k] + t;
    }
    /* where the chain passes the plane NEAR in front of the eye */
    for (i64 q = 0; q < ns; q++) {
        i64 a = p0 + q, b = q + 1 < np ? a + 1 : p0;
        double za = c->Z[a], zb = c->Z[b];
        if ((za - c->zn) * (zb - c->zn) < 0) {
            double f = (c->zn - za) / (zb - za);  /* NaN when a depth is infinite */
            pos[n++] = (double)(s0 + q) + (!(f > 0) ? 0.0 : f < 1 ? f : 1.0);
        }
    }
    for (i64 i = 0; i < np; i++)  /* vertices of occluding lines */
        if (c->cut[p0 + i]) pos[n++] = (double)(s0 + i);
    qsort(pos, (size_t)n, sizeof(double), cmp_double);
    i64 m = 1;
    for (i64 i = 1; i < n; i++)
        if (pos[i] - pos[i - 1] > CUT_TOL) pos[m++] = pos[i];
        /* (each compared with its sorted neighbour, kept or not) */
    return m;
}

/* Points of a piece from s0 to s1: its ends and the chain vertices between. */
static inline i64 piece_points(double s0, double s1)
{
    i64 first = (i64)floor(s0) + 1, last = (i64)ceil(s1) - 1;
    i64 inner = last - first + 1;
    return (inner > 0 ? inner : 0) + 2;
}

/* The 3D point at position s of chain l, and its segment (clamped to the chain's). */
static inline i64 point_at(const lines_t *c, i64 l, double s, double out[3])
{
    i64 s0 = c->seg_start[l], s1 = c->seg_start[l + 1];
    i64 i = (i64)floor(s);
    if (i < s0) i = s0;
    if (i > s1 - 1) i = s1 - 1;
    double t = s - (double)i;
    i64 p0 = c->off[l], np = c->off[l + 1] - p0, q = i - s0;
    i64 a = p0 + q, b = q + 1 < np ? a + 1 : p0;
    const double *A = c->P + 3 * a, *B = c->P + 3 * b;
    for (int d = 0; d < 3; d++) out[d] = (B[d] - A[d]) * t + A[d];
    return i;
}

static inline double finite_or(double v)
{
    if (isnan(v)) return 0.0;
    if (isinf(v)) return v > 0 ? 1.79769313486231570815e308 : -1.79769313486231570815e308;
    return v;
}

PyObject *lg_pieces(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *o_off, *o_closed, *o_P, *o_Z, *o_cut, *o_ia, *o_t, *o_M;
    double zn, W, H, fo;
    int persp;
    if (!PyArg_ParseTuple(args, "OOOOdOOOOdddp", &o_off, &o_closed, &o_P, &o_Z, &zn, &o_cut, &o_ia, &o_t, &o_M,
                          &W, &H, &fo, &persp))
        return NULL;
    enum { NB = 8 };
    PyObject *objs[NB] = {o_off, o_closed, o_P, o_Z, o_cut, o_ia, o_t, o_M};
    static const char *const names[NB] = {"offsets", "closed", "points", "depths", "cut", "ia", "t", "M"};
    Py_buffer b[NB];
    int got = 0;
    PyObject *result = NULL, *outs[8] = {NULL};
    i64 *seg_start = NULL, *npc = NULL, *ptc = NULL;
    if (get_buffers(objs, b, NB, "qbddbqdd", 0, names) < 0) return NULL;
    got = NB;
    lines_t c;
    memset(&c, 0, sizeof c);
    i64 L = (i64)(b[0].len / 8) - 1, NP = (i64)(b[3].len / 8);
    c.K = (i64)(b[5].len / 8);
    if (L < 0 || b[1].len < L || b[2].len / 24 < NP || b[4].len < NP || b[6].len / 8 < c.K || b[7].len / 8 < 12) {
        PyErr_SetString(PyExc_ValueError, "pieces: buffers too small");
        goto done;
    }
    c.off = (const i64 *)b[0].buf;
    c.closed = (const unsigned char *)b[1].buf;
    c.P = (const double *)b[2].buf;
    c.Z = (const double *)b[3].buf;
    c.cut = (const unsigned char *)b[4].buf;
    c.ia = (const i64 *)b[5].buf;
    c.t = (const double *)b[6].buf;
    memcpy(c.M, b[7].buf, sizeof c.M);
    c.zn = zn; c.cx = W / 2.0; c.cy = H / 2.0; c.fo = fo; c.persp = persp;
    if (c.off[0] != 0 || c.off[L] != NP) {
        PyErr_SetString(PyExc_ValueError, "pieces: offsets must run from 0 to the number of points");
        goto done;
    }
    seg_start = (i64 *)malloc((size_t)(L + 1) * sizeof(i64));
    npc = (i64 *)calloc((size_t)L + 1, sizeof(i64));   /* pieces per chain, then their offsets */
    ptc = (i64 *)calloc((size_t)L + 1, sizeof(i64));   /* points per chain, then their offsets */
    if (!seg_start || !npc || !ptc) { PyErr_NoMemory(); goto done; }
    seg_start[0] = 0;
    for (i64 l = 0; l < L; l++) {
        /* compared before they are subtracted: arbitrary offsets could overflow */
        if (c.off[l + 1] < c.off[l] || c.off[l + 1] > NP) {
            PyErr_SetString(PyExc_ValueError, "pieces: offsets must not decrease");
            goto done;
        }
        i64 np = c.off[l + 1] - c.off[l];
        i64 ns = np - 1 + (c.closed[l] != 0);
        seg_start[l + 1] = seg_start[l] + (ns > 0 ? ns : 0);
    }
    c.seg_start = seg_start;
    for (i64 k = 0; k < c.K; k++)
        if (c.ia[k] < 0 || c.ia[k] >= seg_start[L] || (k && c.ia[k] < c.ia[k - 1])) {
            PyErr_SetString(PyExc_ValueError, "pieces: crossings must be ascending segment ids");
            goto done;
        }

    int nomem = 0;
    /* pass 1: pieces and points per chain */
    Py_BEGIN_ALLOW_THREADS
#pragma omp parallel reduction(| : nomem)
    {
        double *buf = NULL;
        i64 cap = 0;
#pragma omp for schedule(dynamic, 64)
        for (i64 l = 0; l < L; l++) {
            i64 m = chain_cuts(&c, l, &buf, &cap);
            if (m < 0) { nomem = 1; continue; }
            i64 pts = 0;
            for (i64 i = 0; i + 1 < m; i++) pts += piece_points(buf[i], buf[i + 1]);
            npc[l + 1] = m > 1 ? m - 1 : 0;
            ptc[l + 1] = pts;
        }
        free(buf);
    }
    Py_END_ALLOW_THREADS
    if (nomem) { PyErr_NoMemory(); goto done; }
    for (i64 l = 0; l < L; l++) { npc[l + 1] += npc[l]; ptc[l + 1] += ptc[l]; }
    i64 n = npc[L], npt = ptc[L];
    /* pc, npts, mseg (n) i64; X (3n) f64; P3 (3 npt), pix (2 npt), depth (npt) f64; si (npt) i64 */
    const Py_ssize_t sizes[8] = {8 * n, 8 * n, 8 * n, 24 * n, 24 * npt, 16 * npt, 8 * npt, 8 * npt};
    for (int k = 0; k < 8; k++)
        if (!(outs[k] = PyByteArray_FromStringAndSize(NULL, sizes[k]))) goto done;
    i64 *PC = (i64 *)PyByteArray_AS_STRING(outs[0]), *NPTS = (i64 *)PyByteArray_AS_STRING(outs[1]);
    i64 *MSEG = (i64 *)PyByteArray_AS_STRING(outs[2]);
    double *X = (double *)PyByteArray_AS_STRING(outs[3]), *P3 = (double *)PyByteArray_AS_STRING(outs[4]);
    double *PIX = (double *)PyByteArray_AS_STRING(outs[5]), *DEP = (double *)PyByteArray_AS_STRING(outs[6]);
    i64 *SI = (i64 *)PyByteArray_AS_STRING(outs[7]);

    /* pass 2: the same cuts, now written out */
    Py_BEGIN_ALLOW_THREADS
#pragma omp parallel reduction(| : nomem)
    {
        double *buf = NULL, *pp = NULL;
        i64 cap = 0, ppcap = 0;
#pragma omp for schedule(dynamic, 64)
        for (i64 l = 0; l < L; l++) {
            i64 m = chain_cuts(&c, l, &buf, &cap);
            if (m < 0) { nomem = 1; continue; }
            i64 piece = npc[l], at = ptc[l];
            i64 s_end = seg_start[l + 1];
            for (i64 i = 0; i + 1 < m; i++, piece++) {
                double s0 = buf[i], s1 = buf[i + 1];
                i64 k = piece_points(s0, s1);
                if (k > ppcap) {
                    i64 grown = ppcap ? ppcap : 64;
                    while (grown < k) grown *= 2;
                    double *g = (double *)realloc(pp, (size_t)grown * sizeof(double));
                    if (!g) { nomem = 1; break; }
                    pp = g; ppcap = grown;
                }
                i64 first = (i64)floor(s0) + 1;
                pp[0] = s0;
                for (i64 j = 1; j + 1 < k; j++) pp[j] = (double)(first + j - 1);
                pp[k - 1] = s1;
                PC[piece] = l;
                NPTS[piece] = k;
                /* points, their segments, pixels and depths; the ray starts in
                 * the middle of the longest sub-segment in the image (3D length
                 * breaks ties, so a piece seen end-on still gets a point) */
                double best = -1.0;
                i64 pick = 0;
                for (i64 j = 0; j < k; j++) {
                    double *q = P3 + 3 * (at + j);
                    i64 si = point_at(&c, l, pp[j], q);
                    if (c.closed[l] && pp[j] >= (double)s_end) si = seg_start[l];
                    SI[at + j] = si;
                    pinhole(c.M, c.cx, c.cy, c.fo, c.persp, q, PIX + 2 * (at + j), PIX + 2 * (at + j) + 1, DEP + at + j);
                    if (j) {
                        const double *a = P3 + 3 * (at + j - 1), *ap = PIX + 2 * (at + j - 1);
                        double dx = finite_or(PIX[2 * (at + j)] - ap[0]), dy = finite_or(PIX[2 * (at + j) + 1] - ap[1]);
                        double ex = q[0] - a[0], ey = q[1] - a[1], ez = q[2] - a[2];
                        double len = sqrt(dx * dx + dy * dy) + 1e-9 * sqrt(ex * ex + ey * ey + ez * ez);
                        if (len > best) { best = len; pick = j - 1; }
                    }
                }
                double mid = 0.5 * (pp[pick] + pp[pick + 1]);
                MSEG[piece] = point_at(&c, l, mid, X + 3 * piece);
                at += k;
            }
        }
        free(buf);
        free(pp);
    }
    Py_END_ALLOW_THREADS
    if (nomem) { PyErr_NoMemory(); goto done; }
    result = PyTuple_New(8);
    if (result)
        for (int k = 0; k < 8; k++) { PyTuple_SET_ITEM(result, k, outs[k]); outs[k] = NULL; }
done:
    for (int k = 0; k < 8; k++) Py_XDECREF(outs[k]);
    free(seg_start); free(npc); free(ptc);
    for (int i = 0; i < got; i++) PyBuffer_Release(&b[i]);
    return result;
}


PyObject *lg_merge_pieces(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 12 };
    PyObject *o[NB];
    int keep_hidden;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOOOOp", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &o[7], &o[8],
                          &o[9], &o[10], &o[11], &keep_hidden))
        return NULL;
    static const char *const names[NB] = {"closed", "pc", "qi", "npts", "pixels", "src", "run_offsets", "run_qi",
                                          "run_chain", "run_closed", "run_length", "run_segments"};
    Py_buffer b[NB];
    PyObject *result = NULL;
    i64 *first = NULL;
    if (get_buffers(o, b, NB, "bqqqdQQQQBDQ", 0, names) < 0) return NULL;
    {
        const unsigned char *CL = (const unsigned char *)b[0].buf;
        const i64 *PC = (const i64 *)b[1].buf, *QI = (const i64 *)b[2].buf, *NP = (const i64 *)b[3].buf;
        const double *PIX = (const double *)b[4].buf;
        i64 *SRC = (i64 *)b[5].buf, *RO = (i64 *)b[6].buf, *RQ = (i64 *)b[7].buf, *RC = (i64 *)b[8].buf;
        unsigned char *RCL = (unsigned char *)b[9].buf;
        double *RLEN = (double *)b[10].buf;
        i64 *RSEG = (i64 *)b[11].buf;
        i64 L = (i64)b[0].len, n = (i64)(b[1].len / 8), total = 0;
        int ok = b[2].len / 8 >= n && b[3].len / 8 >= n && b[6].len / 8 >= n + 1 && b[7].len / 8 >= n &&
                 b[8].len / 8 >= n && b[9].len >= n && b[10].len / 8 >= n && b[11].len / 8 >= n;
        first = (i64 *)malloc((size_t)(n + 1) * sizeof(i64));  /* each piece's first point */
        if (!first) { PyErr_NoMemory(); goto done; }
        /* the points must fit src and pixels: checked as they are summed, so
         * that huge counts cannot overflow the sum */
        i64 room = b[5].len / 8 < b[4].len / 16 ? b[5].len / 8 : b[4].len / 16;
        for (i64 k = 0; ok && k < n; k++) {
            ok = PC[k] >= 0 && PC[k] < L && (k == 0 || PC[k] >= PC[k - 1]) && NP[k] >= 1 && NP[k] <= room - total;
            first[k] = total;
            total += ok ? NP[k] : 0;
        }
        if (!ok) {
            PyErr_SetString(PyExc_ValueError, "merge_pieces: pieces must be sorted by chain, buffers large enough");
            goto done;
        }
        i64 runs = 0, out = 0;
        Py_BEGIN_ALLOW_THREADS
        for (i64 s = 0; s < n;) {
            i64 l = PC[s], e = s;
            while (e < n && PC[e] == l) e++;
            i64 per = e - s, shift = 0;
            if (CL[l] && QI[s] == QI[e - 1]) {  /* the last run goes on into the first: it leads */
                i64 j = e - 1;
                while (j > s && QI[j - 1] == QI[e - 1]) j--;
                shift = j - s;
            }
            i64 nruns = 1;
            for (i64 r = 1; r < per; r++)
                nruns += QI[s + (r + shift) % per] != QI[s + (r - 1 + shift) % per];
            int run_closed = CL[l] && nruns == 1;
            for (i64 r = 0; r < per; r++) {
                i64 k = s + (r + shift) % per;
                int starts = r == 0 || QI[k] != QI[s + (r - 1 + shift) % per];
                if (starts) {
                    RO[runs] = out;
                    RQ[runs] = QI[k];
                    RC[runs] = l;
                    RCL[runs] = (unsigned char)run_closed;
                    RLEN[runs] = 0.0;
                    RSEG[runs] = 0;
                    runs++;
                }
                /* the run's image length and segments are its pieces' (joined
                 * pieces share their ends): non-finite segments add nothing */
                const double *p = PIX + 2 * first[k];
                double len = 0.0;
                for (i64 j = 0; j + 1 < NP[k]; j++) {
                    double d = hypot(p[2 * j + 2] - p[2 * j], p[2 * j + 3] - p[2 * j + 1]);
                    if (isfinite(d)) len += d;
                }
                RLEN[runs - 1] += len;
                RSEG[runs - 1] += NP[k] - 1;
                if (!keep_hidden && QI[k] != 0) continue;  /* a hidden run: no points */
                /* a piece that goes on with a run drops its first point (the
                 * last of the piece before); a closed run drops its very last */
                i64 a = starts ? 0 : 1, z = NP[k] - (run_closed && r == per - 1);
                for (i64 j = a; j < z; j++) SRC[out++] = first[k] + j;
            }
            s = e;
        }
        RO[runs] = out;
        Py_END_ALLOW_THREADS
        result = Py_BuildValue("(LL)", (long long)runs, (long long)out);
    }
done:
    free(first);
    release_buffers(b, NB);
    return result;
}
