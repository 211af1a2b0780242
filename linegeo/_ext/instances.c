/*
 * place_instances: every instance of a scene's meshes moved to world
 * coordinates, with its triangles renumbered, for reading.py.
 *
 * Why compiled: on a glTF scene of 2000 nodes (332k triangles), numpy's
 * gathers of the instances' rows and the column-by-column products took
 * 75 ms of a 0.19 s load, more than trimesh's glTF reader itself
 * (benchmarks/bench_scene_load.py); this is one pass over the output.
 */
#include "instances.h"
#include "platform.h"

/* place_instances(V0, F0, nv, nf, gi, T, flip, V, F) -> int
 *
 * V0 (N0*3) float64 and F0 (M0*3) int64: the meshes' vertices and
 * triangles one after another, mesh g with nv[g] vertices and nf[g]
 * triangles, its corners numbered from 0 within the mesh.  Instance k is
 * mesh gi[k] moved by the row-major 4x4 matrix T[k] (x' = T[:3, :3] x +
 * T[:3, 3]), its triangles reversed where flip[k] (a mirroring matrix).
 * Writes the instances' vertices to V and triangles to F, one instance
 * after another, corners numbered in V.  Returns -1, or the first mesh with
 * a corner outside its own vertices (nothing is written then). */
PyObject *lg_place_instances(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *o[9];
    if (!PyArg_ParseTuple(args, "OOOOOOOOO", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &o[7], &o[8]))
        return NULL;
    static const char *const names[9] = {"V0", "F0", "nv", "nf", "gi", "T", "flip", "V", "F"};
    Py_buffer b[9];
    if (get_buffers(o, b, 9, "dqqqqdbDQ", 0, names) < 0) return NULL;
    const double *V0 = (const double *)b[0].buf, *T = (const double *)b[5].buf;
    const i64 *F0 = (const i64 *)b[1].buf, *nv = (const i64 *)b[2].buf, *nf = (const i64 *)b[3].buf;
    const i64 *gi = (const i64 *)b[4].buf;
    const uint8_t *flip = (const uint8_t *)b[6].buf;
    double *V = (double *)b[7].buf;
    i64 *F = (i64 *)b[8].buf;
    i64 G = (i64)(b[2].len / 8), K = (i64)(b[4].len / 8);
    i64 *vstart = NULL, *fstart = NULL, bad = -1;
    PyObject *result = NULL;
    if (b[3].len != b[2].len || b[5].len / 128 != K || b[6].len != K) {
        PyErr_SetString(PyExc_ValueError, "place_instances: nv and nf need one item per mesh, T 16 and flip one "
                                          "per instance");
        goto done;
    }
    vstart = (i64 *)malloc((size_t)(G + 1) * sizeof(i64));
    fstart = (i64 *)malloc((size_t)(G + 1) * sizeof(i64));
    if (!vstart || !fstart) { PyErr_NoMemory(); goto done; }
    /* sizes checked against the buffers as they are summed (no sum wraps) */
    vstart[0] = fstart[0] = 0;
    for (i64 g = 0; g < G; g++) {
        if (nv[g] < 0 || nf[g] < 0 || nv[g] > b[0].len / 24 - vstart[g] || nf[g] > b[1].len / 24 - fstart[g]) {
            PyErr_SetString(PyExc_ValueError, "place_instances: nv and nf must be >= 0 and sum to V0's and F0's rows");
            goto done;
        }
        vstart[g + 1] = vstart[g] + nv[g];
        fstart[g + 1] = fstart[g] + nf[g];
    }
    i64 room_v = (i64)(b[7].len / 24), room_f = (i64)(b[8].len / 24), sv = 0, sf = 0;
    for (i64 k = 0; k < K; k++) {
        if (gi[k] < 0 || gi[k] >= G || nv[gi[k]] > room_v - sv || nf[gi[k]] > room_f - sf) {
            PyErr_SetString(PyExc_ValueError, "place_instances: gi must index the meshes, and V and F hold every "
                                              "instance's rows");
            goto done;
        }
        sv += nv[gi[k]];
        sf += nf[gi[k]];
    }
    Py_BEGIN_ALLOW_THREADS
    for (i64 g = 0; g < G && bad < 0; g++)  /* each mesh's corners within its own vertices */
        for (i64 i = 3 * fstart[g]; i < 3 * fstart[g + 1]; i++)
            if (F0[i] < 0 || F0[i] >= nv[g]) { bad = g; break; }
    if (bad < 0) {
        i64 ov = 0, of = 0;
        for (i64 k = 0; k < K; k++) {
            i64 g = gi[k];
            const double *M = T + 16 * k, *p = V0 + 3 * vstart[g];
            double *q = V + 3 * ov;
            for (i64 i = 0; i < nv[g]; i++, p += 3, q += 3)
                for (int r = 0; r < 3; r++) {  /* the order numpy's column products added in */
                    double x = M[4 * r + 3] + p[0] * M[4 * r];
                    x += p[1] * M[4 * r + 1];
                    q[r] = x + p[2] * M[4 * r + 2];
                }
            const i64 *f = F0 + 3 * fstart[g];
            i64 *h = F + 3 * of;
            for (i64 i = 0; i < nf[g]; i++, f += 3, h += 3) {
                h[0] = (flip[k] ? f[2] : f[0]) + ov;
                h[1] = f[1] + ov;
                h[2] = (flip[k] ? f[0] : f[2]) + ov;
            }
            ov += nv[g];
            of += nf[g];
        }
    }
    Py_END_ALLOW_THREADS
    result = PyLong_FromLongLong((long long)bad);
done:
    free(vstart);
    free(fstart);
    release_buffers(b, 9);
    return result;
}
