/*
 * contours.c: the per-view passes (part of linegeo._core): project, the
 * camera transform of camera.py (Camera.project); plane_offsets, the face
 * plane offsets the perspective test needs (topology.py, once per model);
 * contour_edges, the front faces and contour edges of a view (contours.py).
 */
#include "buffers.h"
#include "platform.h"
#include "contours.h"
#include "pinhole.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* plane_offsets(V (3n,) f64, F (3m,) i64, normals (3m,) f64, out (m,) f64) -> None
 *
 * n_f . v0_f per face, the offset of its plane, on OpenMP threads (numpy's
 * gather of 1.3M first corners and einsum took 0.1 s cold).  The caller
 * built normals from these faces, so their ids are known to be valid.
 */
PyObject *lg_plane_offsets(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_project(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
PyObject *lg_contour_edges(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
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
                                LG_PREFETCH((const void *)((uintptr_t)(PR + 2 * k8) + 8 * PAIR_BLOCK));
                                for (i64 k = k8, ke = k8 + 8 < k1 ? k8 + 8 : k1; k < ke; k++) {
                                    out[n] = k;
                                    n += FR[PR[2 * k]] != FR[PR[2 * k + 1]];
                                }
                            }
                        } else {
                            if ((bad = ids_out_of_range64((const uint64_t *)(PW + 2 * k0), 2 * (k1 - k0), m))) break;
                            for (i64 k8 = k0; k8 < k1; k8 += 8) {
                                LG_PREFETCH((const void *)((uintptr_t)(PW + 2 * k8) + 16 * blk));
                                LG_PREFETCH((const void *)((uintptr_t)(PW + 2 * k8) + 16 * blk + 64));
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
