/*
 * svg.c: the SVG writer's kernels (part of linegeo._core), for svg.py:
 * order_paths, the pen plotter's greedy path order, and path_elements, the
 * path elements' text (with put_fixed3, a fast "%.3f").
 */
#include "buffers.h"
#include "platform.h"
#include "svg.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif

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

PyObject *lg_order_paths(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_path_elements(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
        if (lg_mul_overflow_size((size_t)(off[i + 1] - off[i]), per, &room) ||
            lg_add_overflow_size(room, fixed, &room) || lg_add_overflow_size(start[i], room, &start[i + 1])) {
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
