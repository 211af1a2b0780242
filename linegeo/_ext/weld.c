/*
 * weld.c: vertex welding (part of linegeo._core): weld, an open-addressing
 * hash of grid cells, for model.py (Model.weld) and hull.py.
 */
#include "buffers.h"
#include "platform.h"
#include "weld.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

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

PyObject *lg_weld(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
