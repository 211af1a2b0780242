/*
 * isolines: the level sets g == c of a function given at the vertices, as
 * segments across faces, for linegeo/isolines.py (what isolines.py's
 * docstring says they are: crossings by linear interpolation on the
 * edges, a vertex at the level counting as above, the segment of a face
 * oriented with the side above on its left, seen from outside).
 *
 * Why compiled: numpy's gathers over every edge and face made a view's
 * isophotes and suggestive contours 50-100x the view's contour pass on the
 * 1.31M-face noisy sphere (benchmarks/bench_curvature.py).  Here every
 * vertex's band (how many levels lie at or below its value) is found once,
 * as a byte, and then one pass over the edges and one over the faces read
 * bytes, not doubles scattered over the whole array; ids are checked as
 * they are read.
 */
#include "isolines.h"
#include "platform.h"
#include "grow.h"
#include <math.h>

typedef struct { i64 e, k; double w; } point_t;
typedef struct { i64 p, q, f, k; } seg_t;

/* how many of the sorted levels c[0..L) lie at or below x (NaN: none) */
static inline i64 band_of(double x, const double *c, i64 L)
{
    i64 k = 0;
    while (k < L && c[k] <= x) k++;
    return k;
}

static inline int same_edge(const i64 *E, i64 e, i64 u, i64 v)
{
    return (E[2 * e] == u && E[2 * e + 1] == v) || (E[2 * e] == v && E[2 * e + 1] == u);
}

/* isolines(E, F, FE, g, levels, mask, corners) -> (points bytes, segments bytes)
 *
 * E (2k) the edges (a, b), F (3m) the faces, FE (3m) the edge of each side
 * F[f, i] -> F[f, (i + 1) % 3], g (n) the values, levels (L <= 254)
 * ascending, mask (m) u8 or None: the faces to cross, corners (n) u8 or
 * None: only faces with a corner where it is set.  Points: (edge,
 * level, weight) records, the point at E[e, 0] + w (E[e, 1] - E[e, 0]),
 * ascending by edge then level; segments: (p, q, face, level) records. */
PyObject *lg_isolines(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 7 };
    PyObject *o[NB];
    if (!PyArg_ParseTuple(args, "OOOOOOO", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6])) return NULL;
    static const char *const names[NB] = {"E", "F", "FE", "g", "levels", "mask", "corners"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "qqqddbb", (1u << 5) | (1u << 6), names) < 0) return NULL;
    const i64 *E = (const i64 *)b[0].buf, *F = (const i64 *)b[1].buf, *FE = (const i64 *)b[2].buf;
    const double *g = (const double *)b[3].buf, *c = (const double *)b[4].buf;
    const uint8_t *mask = (const uint8_t *)b[5].buf, *corners = (const uint8_t *)b[6].buf;
    i64 k = (i64)(b[0].len / 16), m = (i64)(b[1].len / 24), n = (i64)(b[3].len / 8), L = (i64)(b[4].len / 8);
    i64 *base = NULL, np_ = 0, ns = 0, cp = 0, cs = 0;
    uint8_t *band = NULL;
    point_t *pts = NULL;
    seg_t *segs = NULL;
    PyObject *result = NULL;
    int bad = 0;
    if (b[0].len % 16 || b[1].len % 24 || b[2].len != b[1].len || (mask && b[5].len != m)
        || (corners && b[6].len != n)) {
        PyErr_SetString(PyExc_ValueError, "isolines: E needs 2 ids per edge, F and FE 3 per face, mask one per face, "
                                          "corners one per vertex of g");
        goto done;
    }
    int ascending = L <= 254;
    for (i64 i = 0; i < L && ascending; i++) ascending = isfinite(c[i]) && (i == 0 || c[i - 1] < c[i]);
    if (!ascending) {
        PyErr_SetString(PyExc_ValueError, "isolines: levels must be at most 254 finite numbers, ascending");
        goto done;
    }
    base = (i64 *)malloc((size_t)(k + 1) * sizeof(i64));
    band = (uint8_t *)malloc((size_t)(n + 1));
    if (!base || !band) { PyErr_NoMemory(); goto done; }
    Py_BEGIN_ALLOW_THREADS
    /* every vertex's band once: the passes below read a byte per corner */
    for (i64 v = 0; v < n; v++) band[v] = (uint8_t)band_of(g[v], c, L);
    /* the points: every edge and level it crosses */
    for (i64 e = 0; e < k && !bad; e++) {
        i64 a = E[2 * e], bb = E[2 * e + 1];
        if (a < 0 || a >= n || bb < 0 || bb >= n) { bad = 1; break; }
        i64 ba = band[a], bv = band[bb];
        i64 lo = ba < bv ? ba : bv, hi = ba < bv ? bv : ba;
        base[e] = np_ - lo;  /* the point of level lev on edge e is base[e] + lev */
        for (i64 lev = lo; lev < hi; lev++) {
            point_t *grown = (point_t *)lg_grow(pts, np_, &cp, sizeof *pts, 1024);
            if (!grown) { bad = 3; break; }
            pts = grown;
            pts[np_].e = e;
            pts[np_].k = lev;
            pts[np_].w = (c[lev] - g[a]) / (g[bb] - g[a]);
            np_++;
        }
    }
    /* the segments: every face and level it straddles */
    for (i64 f = 0; f < m && !bad; f++) {
        if (mask && !mask[f]) continue;
        i64 bf[3];
        for (int i = 0; i < 3; i++) {
            i64 v = F[3 * f + i];
            if (v < 0 || v >= n) { bad = 1; break; }
            bf[i] = band[v];
        }
        if (bad) break;
        if (corners && !(corners[F[3 * f]] || corners[F[3 * f + 1]] || corners[F[3 * f + 2]])) continue;
        i64 lo = bf[0], hi = bf[0];
        for (int i = 1; i < 3; i++) { lo = bf[i] < lo ? bf[i] : lo; hi = bf[i] > hi ? bf[i] : hi; }
        for (i64 lev = lo; lev < hi; lev++) {
            int up[3] = {bf[0] > lev, bf[1] > lev, bf[2] > lev};
            int lone = up[0] == up[1] ? 2 : (up[0] == up[2] ? 1 : 0);
            i64 eo = FE[3 * f + lone], ei = FE[3 * f + (lone + 2) % 3];
            if (eo < 0 || eo >= k || ei < 0 || ei >= k) { bad = 1; break; }
            /* each side's edge must be the side (else its point is another edge's) */
            if (!same_edge(E, eo, F[3 * f + lone], F[3 * f + (lone + 1) % 3])
                || !same_edge(E, ei, F[3 * f + (lone + 2) % 3], F[3 * f + lone])) { bad = 2; break; }
            seg_t *grown = (seg_t *)lg_grow(segs, ns, &cs, sizeof *segs, 1024);
            if (!grown) { bad = 3; break; }
            segs = grown;
            i64 p = base[eo] + lev, q = base[ei] + lev;
            segs[ns].p = up[lone] ? p : q;
            segs[ns].q = up[lone] ? q : p;
            segs[ns].f = f;
            segs[ns].k = lev;
            ns++;
        }
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        if (bad == 3) PyErr_NoMemory();
        else PyErr_SetString(PyExc_ValueError, bad == 2 ? "isolines: FE does not give the edges of F's sides"
                                                        : "isolines: an id of E, F or FE is out of range");
        goto done;
    }
    PyObject *po = PyBytes_FromStringAndSize((const char *)pts, (Py_ssize_t)(np_ * (i64)sizeof *pts));
    PyObject *so = po ? PyBytes_FromStringAndSize((const char *)segs, (Py_ssize_t)(ns * (i64)sizeof *segs)) : NULL;
    if (po && so) result = Py_BuildValue("NN", po, so);
    else { Py_XDECREF(po); Py_XDECREF(so); }
done:
    free(base);
    free(band);
    free(pts);
    free(segs);
    release_buffers(b, NB);
    return result;
}
