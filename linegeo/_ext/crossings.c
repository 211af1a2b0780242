/*
 * crossings.c: the image-crossing grid (part of linegeo._core) that
 * visibility.py uses: crossing_grid puts a view's cutting segments in a
 * uniform grid, crossings finds where other segments pass behind them,
 * self_crossings where the grid's own segments pass behind each other.
 */
#include "buffers.h"
#include "platform.h"
#include "grow.h"
#include "crossings.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef __SSE2__
#include <emmintrin.h>
#endif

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

PyObject *lg_crossing_grid(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
    hit_t *grown = (hit_t *)lg_grow(*out, *n, cap, sizeof *grown, 1024);
    if (!grown) return -1;
    *out = grown;
    (*out)[*n].ia = ia;
    (*out)[(*n)++].t = t;
    return 0;
}

PyObject *lg_crossings(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_self_crossings(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
