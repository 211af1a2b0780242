/*
 * Differential quantities at the vertices, for linegeo/model.py and
 * linegeo/curvature.py:
 *
 *   vertex_normals  unit normals with Max's (1999) weights
 *   vertex_neighbours  every vertex's neighbours (CSR)
 *   smooth_normals  passes of averaging with the neighbours (noisy scans)
 *   radial_curvature  a view's radial curvature and rtsc's suggestive test
 *   view_curvature  a view's view-dependent curvature (apparent ridges)
 *   curvature       principal curvatures, directions and the derivative of
 *                   curvature (Rusinkiewicz 2004)
 *
 * Why compiled: numpy's bincounts made the normals 1.2 s of a 1.31M-face
 * mesh; here they are one pass (the same sums in the same order: the
 * same bits).
 *
 * Why compiled: the whole-array numpy form of the same estimate took 7-9 s
 * on the 1.31M-face noisy sphere, slower than one igl.principal_curvature
 * (benchmarks/bench_curvature.py); here it is two passes over the faces.
 *
 * The estimate (curvature.py's docstring says what it is):
 *  1. every vertex a tangent frame;
 *  2. every corner's mixed Voronoi area (Meyer et al. 2003), summed per
 *     vertex: a corner's weight is its share of its vertex's area; and in
 *     the same pass every face fits the form (e, f, g) in its frame (t
 *     along its first side, b = n x t) to the normal differences along its
 *     sides (least squares: II (u, v) = dn); the form turned into each
 *     corner's vertex frame is added, weighted; each vertex's sum is
 *     diagonalised;
 *  3. every face fits the cubic form (a, b, c, d) to the differences of
 *     its corners' forms along its sides (the off-diagonal entry's
 *     equation weighted twice, as it stands for two entries); turned into
 *     each corner's principal frame, weighted, added.
 * A frame is turned into another plane by the rotation about the planes'
 * common line.  Faces not ok (no area) and faces whose fit is singular
 * add nothing.
 */
#include "curvature.h"
#include "platform.h"
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif

typedef struct { double x, y, z; } v3;

static inline v3 at(const double *A, i64 i) { v3 r = {A[3 * i], A[3 * i + 1], A[3 * i + 2]}; return r; }
static inline v3 sub(v3 a, v3 b) { v3 r = {a.x - b.x, a.y - b.y, a.z - b.z}; return r; }
static inline v3 add(v3 a, v3 b) { v3 r = {a.x + b.x, a.y + b.y, a.z + b.z}; return r; }
static inline v3 mul(v3 a, double s) { v3 r = {a.x * s, a.y * s, a.z * s}; return r; }
static inline double dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline v3 cross(v3 a, v3 b)
{
    v3 r = {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    return r;
}
static inline v3 unit(v3 a)
{
    double l = sqrt(dot(a, a));
    return l > 0 ? mul(a, 1.0 / l) : a;
}
static inline void put(double *A, i64 i, v3 a) { A[3 * i] = a.x; A[3 * i + 1] = a.y; A[3 * i + 2] = a.z; }

/* A right-handed unit tangent frame at the unit normal nv. */
static void tangent_frame(v3 nv, v3 *u, v3 *v)
{
    double ax = fabs(nv.x), ay = fabs(nv.y), az = fabs(nv.z);
    v3 h = {0, 0, 0};
    if (ax <= ay && ax <= az) h.x = 1; else if (ay <= az) h.y = 1; else h.z = 1;
    *u = unit(cross(h, nv));
    if (dot(*u, *u) == 0) { v3 e = {1, 0, 0}; *u = e; }
    *v = cross(nv, *u);
}

/* (u, v) turned about the line where its plane meets the plane of normal nf. */
static void rotate_into(v3 u, v3 v, v3 nf, v3 *ru, v3 *rv)
{
    v3 n0 = cross(u, v);
    double d = dot(n0, nf);
    if (d <= -1.0 + 1e-12) { *ru = mul(u, -1); *rv = mul(v, -1); return; }
    v3 perp = sub(nf, mul(n0, d));
    v3 dperp = mul(add(n0, nf), 1.0 / (1.0 + d));
    *ru = sub(u, mul(dperp, dot(perp, u)));
    *rv = sub(v, mul(dperp, dot(perp, v)));
}

/* Mixed Voronoi areas of the corners of the triangle with sides e[j]
 * opposite corner j and area A. */
static void corner_areas(const v3 e[3], double A, double c[3])
{
    double l2[3], ew[3];
    for (int j = 0; j < 3; j++) l2[j] = dot(e[j], e[j]);
    for (int j = 0; j < 3; j++) ew[j] = l2[j] * (l2[(j + 1) % 3] + l2[(j + 2) % 3] - l2[j]);
    for (int j = 0; j < 3; j++)
        if (ew[j] <= 0) {  /* obtuse at j: the other corners take a quarter along their sides */
            int a = (j + 1) % 3, b = (j + 2) % 3;
            double da = dot(e[j], e[b]), db = dot(e[j], e[a]);
            c[a] = da != 0 ? -0.25 * l2[b] * A / da : 0;
            c[b] = db != 0 ? -0.25 * l2[a] * A / db : 0;
            c[j] = A - c[a] - c[b];
            return;
        }
    double s = ew[0] + ew[1] + ew[2];
    s = s > 0 ? 0.5 * A / s : 0;
    for (int j = 0; j < 3; j++) c[j] = s * (ew[(j + 1) % 3] + ew[(j + 2) % 3]);
}

/* Solve the symmetric positive definite k x k system M x = r in place:
 * Gaussian elimination without pivoting (every pivot is checked); 0 when a
 * pivot is not clearly positive (a singular fit) or the answer is not finite. */
static int solve_sym(double *M, double *r, int k)
{
    double scale = 0;
    for (int i = 0; i < k; i++) scale += fabs(M[i * k + i]);
    if (!(scale > 0) || !isfinite(scale)) return 0;
    for (int p = 0; p < k; p++) {
        double piv = M[p * k + p];
        if (!(piv > 1e-12 * scale)) return 0;
        for (int i = p + 1; i < k; i++) {
            double l = M[i * k + p] / piv;
            if (l == 0) continue;
            for (int q = p; q < k; q++) M[i * k + q] -= l * M[p * k + q];
            r[i] -= l * r[p];
        }
    }
    for (int p = k - 1; p >= 0; p--) {
        double s = r[p];
        for (int q = p + 1; q < k; q++) s -= M[p * k + q] * r[q];
        r[p] = s / M[p * k + p];
    }
    for (int p = 0; p < k; p++) if (!isfinite(r[p])) return 0;
    return 1;
}

/* The sides of face f (opposite each corner), its frame, and the (u, v)
 * of each side in that frame; 0 when the face has no area. */
static int face_frame(const double *V, const i64 *F, i64 f, v3 e[3], v3 *t, v3 *b, v3 *nf, double u[3],
                      double w[3], double *A)
{
    v3 p[3] = {at(V, F[3 * f]), at(V, F[3 * f + 1]), at(V, F[3 * f + 2])};
    for (int j = 0; j < 3; j++) e[j] = sub(p[(j + 2) % 3], p[(j + 1) % 3]);
    v3 n = cross(e[0], e[1]);
    double a2 = sqrt(dot(n, n)), l0 = sqrt(dot(e[0], e[0]));
    if (!(a2 > 0) || !(l0 > 0) || !isfinite(a2)) return 0;
    *nf = mul(n, 1.0 / a2);
    *t = mul(e[0], 1.0 / l0);
    *b = cross(*nf, *t);
    for (int j = 0; j < 3; j++) { u[j] = dot(e[j], *t); w[j] = dot(e[j], *b); }
    *A = 0.5 * a2;
    return 1;
}

/* vertex_normals(V, F, N) -> None
 *
 * N (3n) out: every corner adds (a x b) / (|a|^2 |b|^2) for its sides a, b
 * to its vertex, then each sum is made unit (zero stays zero).  The sums
 * are numpy's bincounts': per corner index in face order, then added. */
PyObject *lg_vertex_normals(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *o[3];
    if (!PyArg_ParseTuple(args, "OOO", &o[0], &o[1], &o[2])) return NULL;
    static const char *const names[3] = {"V", "F", "N"};
    Py_buffer bf[3];
    if (get_buffers(o, bf, 3, "dqD", 0, names) < 0) return NULL;
    const double *V = (const double *)bf[0].buf;
    const i64 *F = (const i64 *)bf[1].buf;
    double *N = (double *)bf[2].buf, *part = NULL;
    i64 n = (i64)(bf[0].len / 24), m = (i64)(bf[1].len / 24);
    PyObject *result = NULL;
    int bad = 0;
    if (bf[0].len % 24 || bf[1].len % 24 || bf[2].len / 24 != n) {
        PyErr_SetString(PyExc_ValueError, "vertex_normals: V and N need 3 items per vertex, F 3 per face");
        goto done;
    }
    part = (double *)calloc((size_t)(3 * n + 1), sizeof(double));
    if (!part) { PyErr_NoMemory(); goto done; }
    Py_BEGIN_ALLOW_THREADS
    for (i64 j = 0; j < 3 * m; j++) if (F[j] < 0 || F[j] >= n) { bad = 1; break; }
    if (!bad) {
        memset(N, 0, (size_t)(3 * n) * sizeof(double));
        for (int i = 0; i < 3; i++) {
            if (i) memset(part, 0, (size_t)(3 * n) * sizeof(double));
            for (i64 f = 0; f < m; f++) {
                i64 c = F[3 * f + i];
                v3 p = at(V, c), a = sub(at(V, F[3 * f + (i + 1) % 3]), p), b = sub(at(V, F[3 * f + (i + 2) % 3]), p);
                double w = (a.x * a.x + a.y * a.y + a.z * a.z) * (b.x * b.x + b.y * b.y + b.z * b.z);
                v3 x = cross(a, b);
                if (w > 0) { part[3 * c] += x.x / w; part[3 * c + 1] += x.y / w; part[3 * c + 2] += x.z / w; }
                else { part[3 * c] += 0.0 * x.x; part[3 * c + 1] += 0.0 * x.y; part[3 * c + 2] += 0.0 * x.z; }
            }
            for (i64 k = 0; k < 3 * n; k++) N[k] += part[k];
        }
        for (i64 k = 0; k < n; k++) {
            double l = sqrt(N[3 * k] * N[3 * k] + N[3 * k + 1] * N[3 * k + 1] + N[3 * k + 2] * N[3 * k + 2]);
            for (int j = 0; j < 3; j++) N[3 * k + j] = l > 0 ? N[3 * k + j] / l : 0.0;
        }
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "vertex_normals: F holds a vertex id outside V");
        goto done;
    }
    result = Py_None;
    Py_INCREF(result);
done:
    free(part);
    release_buffers(bf, 3);
    return result;
}

/* vertex_neighbours(E, n, start, nbr) -> None
 *
 * The neighbours of every vertex of edges E (2k) among n: those of vertex v
 * are nbr[start[v] : start[v + 1]] (start n + 1, nbr 2k), in edge order (a
 * counting sort of the edges' ends). */
PyObject *lg_vertex_neighbours(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *o[3];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "OnOO", &o[0], &n, &o[1], &o[2])) return NULL;
    static const char *const names[3] = {"E", "start", "nbr"};
    Py_buffer bf[3];
    if (get_buffers(o, bf, 3, "qQQ", 0, names) < 0) return NULL;
    const i64 *E = (const i64 *)bf[0].buf;
    i64 *start = (i64 *)bf[1].buf, *nbr = (i64 *)bf[2].buf, *at = NULL;
    i64 k = (i64)(bf[0].len / 16);
    PyObject *result = NULL;
    int bad = 0;
    if (n < 0 || bf[0].len % 16 || bf[1].len / 8 != n + 1 || bf[2].len / 8 != 2 * k) {
        PyErr_SetString(PyExc_ValueError, "vertex_neighbours: E needs 2 ids per edge, start n + 1 items, nbr 2 per edge");
        goto done;
    }
    at = (i64 *)malloc((size_t)(n + 1) * sizeof(i64));
    if (!at) { PyErr_NoMemory(); goto done; }
    Py_BEGIN_ALLOW_THREADS
    for (i64 j = 0; j < 2 * k; j++) if (E[j] < 0 || E[j] >= n) { bad = 1; break; }
    if (!bad) {
        memset(start, 0, (size_t)(n + 1) * sizeof(i64));
        for (i64 j = 0; j < 2 * k; j++) start[E[j] + 1]++;
        for (i64 v = 0; v < n; v++) start[v + 1] += start[v];
        memcpy(at, start, (size_t)n * sizeof(i64));
        for (i64 e = 0; e < k; e++) {
            nbr[at[E[2 * e]]++] = E[2 * e + 1];
            nbr[at[E[2 * e + 1]]++] = E[2 * e];
        }
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "vertex_neighbours: E holds a vertex id outside range(n)");
        goto done;
    }
    result = Py_None;
    Py_INCREF(result);
done:
    free(at);
    release_buffers(bf, 3);
    return result;
}

/* smooth_normals(start, nbr, N, passes, out) -> None
 *
 * N (3n) unit normals, the neighbours in CSR (vertex_neighbours); out
 * (3n): N averaged `passes` times with the neighbours' (each pass: the
 * vertex's normal plus the mean of its neighbours', made unit; a vertex
 * with no neighbour keeps its own).  Each pass is a gather per vertex, in
 * parallel. */
PyObject *lg_smooth_normals(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *o[4];
    Py_ssize_t passes;
    if (!PyArg_ParseTuple(args, "OOOnO", &o[0], &o[1], &o[2], &passes, &o[3])) return NULL;
    static const char *const names[4] = {"start", "nbr", "N", "out"};
    Py_buffer bf[4];
    if (get_buffers(o, bf, 4, "qqdD", 0, names) < 0) return NULL;
    const i64 *start = (const i64 *)bf[0].buf, *nbr = (const i64 *)bf[1].buf;
    const double *N0 = (const double *)bf[2].buf;
    double *out = (double *)bf[3].buf, *tmp = NULL;
    i64 n = (i64)(bf[2].len / 24), K = (i64)(bf[1].len / 8);
    PyObject *result = NULL;
    int bad = 0;
    if (bf[2].len % 24 || bf[3].len != bf[2].len || bf[0].len / 8 != n + 1 || passes < 0 || passes > 100000) {
        PyErr_SetString(PyExc_ValueError, "smooth_normals: N and out need 3 items per vertex, start one more than "
                                          "the vertices, passes 0 to 100000");
        goto done;
    }
    tmp = (double *)malloc((size_t)(3 * n + 1) * sizeof(double));
    if (!tmp) { PyErr_NoMemory(); goto done; }
    Py_BEGIN_ALLOW_THREADS
    bad = n >= 0 && start[0] != 0;
    for (i64 v = 0; v < n && !bad; v++) bad = start[v + 1] < start[v] || start[v + 1] > K;
    for (i64 q = 0; q < K && !bad; q++) bad = nbr[q] < 0 || nbr[q] >= n;
    if (!bad) {
        memcpy(out, N0, (size_t)(3 * n) * sizeof(double));
        double *src = out, *dst = tmp;
        for (Py_ssize_t p = 0; p < passes; p++) {
#pragma omp parallel for schedule(static) if (n > 50000)
            for (i64 i = 0; i < n; i++) {
                i64 a = start[i], z = start[i + 1];
                if (z == a) {  /* no neighbour: its own */
                    for (int j = 0; j < 3; j++) dst[3 * i + j] = src[3 * i + j];
                    continue;
                }
                double acc[3] = {0, 0, 0}, x[3], l = 0;
                for (i64 q = a; q < z; q++)
                    for (int j = 0; j < 3; j++) acc[j] += src[3 * nbr[q] + j];
                for (int j = 0; j < 3; j++) { x[j] = src[3 * i + j] + acc[j] / (double)(z - a); l += x[j] * x[j]; }
                l = sqrt(l);
                for (int j = 0; j < 3; j++) dst[3 * i + j] = l > 0 ? x[j] / l : 0.0;
            }
            double *t = src; src = dst; dst = t;
        }
        if (src != out) memcpy(out, src, (size_t)(3 * n) * sizeof(double));
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "smooth_normals: start and nbr are not a CSR of neighbours of N's vertices");
        goto done;
    }
    result = Py_None;
    Py_INCREF(result);
done:
    free(tmp);
    release_buffers(bf, 4);
    return result;
}

/* The unit vector from p towards the eye at `view` (perspective), or
 * against the view direction `view` (orthographic). */
static inline v3 to_eye(v3 view, v3 p, int persp)
{
    return unit(persp ? sub(view, p) : mul(view, -1.0));
}

/* radial_curvature(V, N, d1, d2, k1, k2, dcurv, view, perspective, kr, num, ndotv) -> None
 *
 * Per vertex, for the eye at view[0:3] (perspective) or looking along
 * view[0:3] (orthographic): ndotv = n . v with v the unit vector to the
 * eye; kr = k1 u^2 + k2 w^2 with u, w = v . d1, v . d2 (kappa_r sin^2
 * theta); num = csc^2 theta (u^2 (u C0 + 3 w C1) + w^2 (3 u C2 + w C3)) -
 * 2 ndotv tau^2, tau = (k2 - k1) u w csc^2 theta (rtsc's; 0 where the view
 * is along the normal). */
PyObject *lg_radial_curvature(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 11 };
    PyObject *o[NB];
    int persp;
    if (!PyArg_ParseTuple(args, "OOOOOOOOpOOO", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &o[7], &persp,
                          &o[8], &o[9], &o[10]))
        return NULL;
    static const char *const names[NB] = {"V", "N", "d1", "d2", "k1", "k2", "dcurv", "view", "kr", "num", "ndotv"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "dddddddd" "DDD", 0, names) < 0) return NULL;
    const double *V = (const double *)b[0].buf, *N = (const double *)b[1].buf, *D1 = (const double *)b[2].buf;
    const double *D2 = (const double *)b[3].buf, *K1 = (const double *)b[4].buf, *K2 = (const double *)b[5].buf;
    const double *C = (const double *)b[6].buf, *view = (const double *)b[7].buf;
    double *KR = (double *)b[8].buf, *NUM = (double *)b[9].buf, *ND = (double *)b[10].buf;
    i64 n = (i64)(b[0].len / 24);
    PyObject *result = NULL;
    if (b[0].len % 24 || b[1].len != b[0].len || b[2].len != b[0].len || b[3].len != b[0].len
        || b[4].len / 8 != n || b[5].len / 8 != n || b[6].len / 32 != n || b[7].len / 8 != 3
        || b[8].len / 8 != n || b[9].len / 8 != n || b[10].len / 8 != n) {
        PyErr_SetString(PyExc_ValueError, "radial_curvature: one row per vertex in every array, view 3 numbers");
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    v3 eye = at(view, 0);
    for (i64 i = 0; i < n; i++) {
        v3 v = to_eye(eye, at(V, i), persp);
        double nd = dot(at(N, i), v), u = dot(v, at(D1, i)), w = dot(v, at(D2, i));
        double u2 = u * u, w2 = w * w, s2 = u2 + w2, k1 = K1[i], k2 = K2[i];
        const double *c = C + 4 * i;
        KR[i] = k1 * u2 + k2 * w2;
        ND[i] = nd;
        if (s2 > 0) {
            double s = 1.0 / s2, tau = (k2 - k1) * u * w * s;
            double x = s * (u2 * (u * c[0] + 3 * w * c[1]) + w2 * (3 * u * c[2] + w * c[3])) - 2.0 * nd * tau * tau;
            NUM[i] = isfinite(x) ? x : 0.0;
        } else {
            NUM[i] = 0.0;  /* seen straight on: no direction, no test */
        }
    }
    Py_END_ALLOW_THREADS
    result = Py_None;
    Py_INCREF(result);
done:
    release_buffers(b, NB);
    return result;
}

/* view_curvature(V, F, N, d1, d2, k1, k2, view, perspective, q1, t1, dq) -> None
 *
 * Judd et al.'s view-dependent curvature per vertex for the eye at view
 * (or looking along it): q1, the squared largest singular value of the
 * shape operator seen through the projection (Q = S P^-1, P the
 * foreshortening along the projected view direction, by sec theta), its
 * unit direction t1 (3n), and dq, q1's derivative along t1: from each
 * face around a vertex that the line along t1 crosses, the difference to
 * where it meets the opposite side, over the distance there foreshortened
 * by |n . v| (rtsc's estimate), averaged. */
PyObject *lg_view_curvature(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 11 };
    PyObject *o[NB];
    int persp;
    if (!PyArg_ParseTuple(args, "OOOOOOOOpOOO", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &o[7], &persp,
                          &o[8], &o[9], &o[10]))
        return NULL;
    static const char *const names[NB] = {"V", "F", "N", "d1", "d2", "k1", "k2", "view", "q1", "t1", "dq"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "dqdddddd" "DDD", 0, names) < 0) return NULL;
    const double *V = (const double *)b[0].buf, *N = (const double *)b[2].buf, *D1 = (const double *)b[3].buf;
    const double *D2 = (const double *)b[4].buf, *K1 = (const double *)b[5].buf, *K2 = (const double *)b[6].buf;
    const double *view = (const double *)b[7].buf;
    const i64 *F = (const i64 *)b[1].buf;
    double *Q1 = (double *)b[8].buf, *T1 = (double *)b[9].buf, *DQ = (double *)b[10].buf, *nd = NULL, *cnt = NULL;
    i64 n = (i64)(b[0].len / 24), m = (i64)(b[1].len / 24);
    PyObject *result = NULL;
    int bad = 0;
    if (b[0].len % 24 || b[1].len % 24 || b[2].len != b[0].len || b[3].len != b[0].len || b[4].len != b[0].len
        || b[5].len / 8 != n || b[6].len / 8 != n || b[7].len / 8 != 3 || b[8].len / 8 != n || b[9].len != b[0].len
        || b[10].len / 8 != n) {
        PyErr_SetString(PyExc_ValueError, "view_curvature: one row per vertex in every array, F 3 ids per face, "
                                          "view 3 numbers");
        goto done;
    }
    nd = (double *)malloc((size_t)(n + 1) * sizeof(double));
    cnt = (double *)calloc((size_t)(n + 1), sizeof(double));
    if (!nd || !cnt) { PyErr_NoMemory(); goto done; }
    Py_BEGIN_ALLOW_THREADS
    for (i64 j = 0; j < 3 * m; j++) if (F[j] < 0 || F[j] >= n) { bad = 1; break; }
    if (!bad) {
        v3 eye = at(view, 0);
#pragma omp parallel for schedule(static) if (n > 50000)
        for (i64 i = 0; i < n; i++) {
            v3 v = to_eye(eye, at(V, i), persp);
            double ndv = dot(at(N, i), v), u = dot(v, at(D1, i)), w = dot(v, at(D2, i)), s2 = u * u + w * w;
            double U = s2 > 0 ? u / sqrt(s2) : 1.0, W = s2 > 0 ? w / sqrt(s2) : 0.0;
            double sec = 1.0 / fabs(ndv) - 1.0;
            if (!isfinite(sec)) sec = 0.0;
            double k1 = K1[i], k2 = K2[i];
            double q11 = k1 * (1 + sec * U * U), q12 = k1 * sec * U * W, q21 = k2 * sec * U * W;
            double q22 = k2 * (1 + sec * W * W);
            double m1 = q11 * q11 + q21 * q21, m12 = q11 * q12 + q21 * q22, m2 = q12 * q12 + q22 * q22;
            double q = 0.5 * (m1 + m2) + sqrt(m12 * m12 + 0.25 * (m2 - m1) * (m2 - m1));
            double tx = m2 - q, ty = -m12, tn = hypot(tx, ty);
            if (tn > 0) { tx /= tn; ty /= tn; } else { tx = 0.0; ty = 1.0; }
            Q1[i] = q;
            put(T1, i, add(mul(at(D1, i), tx), mul(at(D2, i), ty)));
            nd[i] = ndv;
            DQ[i] = 0.0;
        }
        for (i64 f = 0; f < m; f++)
            for (int c = 0; c < 3; c++) {
                i64 i0 = F[3 * f + c], i1 = F[3 * f + (c + 1) % 3], i2 = F[3 * f + (c + 2) % 3];
                v3 p0 = at(V, i0), p1 = at(V, i1), p2 = at(V, i2), t1 = at(T1, i0), t2 = cross(at(N, i0), t1);
                double den = dot(sub(p2, p1), t2);
                if (den == 0) continue;
                double a = dot(sub(p2, p0), t2) / den;
                if (!(a >= 0 && a < 1)) continue;
                v3 P = add(mul(p1, a), mul(p2, 1 - a));
                double dist = dot(sub(P, p0), t1) * fabs(nd[i0]);
                double est = (a * Q1[i1] + (1 - a) * Q1[i2] - Q1[i0]) / dist;
                if (!isfinite(est)) continue;
                DQ[i0] += est;
                cnt[i0] += 1;
            }
        for (i64 i = 0; i < n; i++) if (cnt[i] > 0) DQ[i] /= cnt[i];
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "view_curvature: F holds a vertex id outside V");
        goto done;
    }
    result = Py_None;
    Py_INCREF(result);
done:
    free(nd);
    free(cnt);
    release_buffers(b, NB);
    return result;
}

/* curvature(V, F, N, ok, k1, k2, d1, d2, dcurv, weight) -> None
 *
 * V (3n), N (3n) unit vertex normals, F (3m) ids in range(n), ok (m)
 * faces to use; out: k1, k2 (n), d1, d2 (3n), dcurv (4n), and weight (n):
 * each vertex's summed corner area (0: no usable face). */
PyObject *lg_curvature(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 10 };
    PyObject *o[NB];
    if (!PyArg_ParseTuple(args, "OOOOOOOOOO", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6], &o[7], &o[8], &o[9]))
        return NULL;
    static const char *const names[NB] = {"V", "F", "N", "ok", "k1", "k2", "d1", "d2", "dcurv", "weight"};
    Py_buffer bf[NB];
    if (get_buffers(o, bf, NB, "dqdbDDDDDD", 0, names) < 0) return NULL;
    const double *V = (const double *)bf[0].buf, *N = (const double *)bf[2].buf;
    const i64 *F = (const i64 *)bf[1].buf;
    const uint8_t *ok = (const uint8_t *)bf[3].buf;
    double *K1 = (double *)bf[4].buf, *K2 = (double *)bf[5].buf, *D1 = (double *)bf[6].buf;
    double *D2 = (double *)bf[7].buf, *DC = (double *)bf[8].buf, *W = (double *)bf[9].buf;
    i64 n = (i64)(bf[0].len / 24), m = (i64)(bf[1].len / 24);
    PyObject *result = NULL;
    double *form = NULL, *second = NULL;
    int bad = 0;
    if (bf[1].len % 24 || bf[2].len / 24 != n || bf[3].len != m || bf[4].len / 8 != n || bf[5].len / 8 != n
        || bf[6].len / 24 != n || bf[7].len / 24 != n || bf[8].len / 32 != n || bf[9].len / 8 != n) {
        PyErr_SetString(PyExc_ValueError, "curvature: N, k1, k2, d1, d2, dcurv and weight need one row per vertex of V, "
                                          "ok one item per face of F");
        goto done;
    }
    /* Two halves of the faces, each adding into sums of its own, then the
     * second half's sums added to the first's: the same bits with one
     * thread or two (as edge_topology's halves). */
    form = (double *)calloc((size_t)(3 * n + 1), sizeof(double));
    second = (double *)calloc((size_t)(8 * n + 1), sizeof(double));  /* W, form, DC of the second half */
    if (!form || !second) { PyErr_NoMemory(); goto done; }
    double *W2 = second, *form2 = second + n, *DC2 = second + 4 * n;
    i64 mid = m / 2;
    Py_BEGIN_ALLOW_THREADS
    for (i64 j = 0; j < 3 * m; j++) if (F[j] < 0 || F[j] >= n) { bad = 1; break; }
    if (!bad) {
        /* 1. the tangent frames in d1, d2 */
        memset(W, 0, (size_t)n * sizeof(double));
        memset(DC, 0, (size_t)(4 * n) * sizeof(double));
#pragma omp parallel for schedule(static) if (n > 50000)
        for (i64 i = 0; i < n; i++) {
            v3 pu, pv;
            tangent_frame(at(N, i), &pu, &pv);
            put(D1, i, pu);
            put(D2, i, pv);
        }
        /* 2. the vertices' areas and the forms, in one pass: each corner's
         * form is added times its area, and each vertex's sum divided by
         * its whole area after (a face whose fit fails still counts in the
         * area, as it would in a pass of its own) */
#pragma omp parallel for num_threads(2) schedule(static, 1) if (m > 100000)
        for (int h = 0; h < 2; h++) {
          double *fh = h ? form2 : form, *Wh = h ? W2 : W;
          for (i64 f = h ? mid : 0; f < (h ? m : mid); f++) {
            v3 e[3], t, b, nf;
            double u[3], w[3], A, c[3], M[9] = {0}, r[3] = {0};
            if (!ok[f] || !face_frame(V, F, f, e, &t, &b, &nf, u, w, &A)) continue;
            corner_areas(e, A, c);
            for (int i = 0; i < 3; i++) if (isfinite(c[i])) Wh[F[3 * f + i]] += c[i];
            for (int j = 0; j < 3; j++) {
                v3 dn = sub(at(N, F[3 * f + (j + 2) % 3]), at(N, F[3 * f + (j + 1) % 3]));
                double dnu = dot(dn, t), dnv = dot(dn, b);
                M[0] += u[j] * u[j]; M[4] += u[j] * u[j] + w[j] * w[j]; M[8] += w[j] * w[j];
                M[1] += u[j] * w[j]; M[5] += u[j] * w[j];
                r[0] += u[j] * dnu; r[1] += w[j] * dnu + u[j] * dnv; r[2] += w[j] * dnv;
            }
            M[3] = M[1]; M[7] = M[5];
            if (!solve_sym(M, r, 3)) continue;
            for (int i = 0; i < 3; i++) {
                i64 vi = F[3 * f + i];
                if (!isfinite(c[i])) continue;
                double wt = c[i];
                v3 ru, rv;
                rotate_into(at(D1, vi), at(D2, vi), nf, &ru, &rv);
                double u1 = dot(ru, t), v1 = dot(ru, b), u2 = dot(rv, t), v2 = dot(rv, b);
                fh[3 * vi] += wt * (r[0] * u1 * u1 + 2 * r[1] * u1 * v1 + r[2] * v1 * v1);
                fh[3 * vi + 1] += wt * (r[0] * u1 * u2 + r[1] * (u1 * v2 + u2 * v1) + r[2] * v1 * v2);
                fh[3 * vi + 2] += wt * (r[0] * u2 * u2 + 2 * r[1] * u2 * v2 + r[2] * v2 * v2);
            }
          }
        }
        for (i64 i = 0; i < n; i++) {
            W[i] += W2[i];
            for (int j = 0; j < 3; j++) {
                form[3 * i + j] += form2[3 * i + j];
                if (W[i] > 0) form[3 * i + j] /= W[i];
                else form[3 * i + j] = 0.0;
            }
        }
        /* the principal curvatures and directions, |k1| >= |k2| */
#pragma omp parallel for schedule(static) if (n > 50000)
        for (i64 i = 0; i < n; i++) {
            double ku = form[3 * i], kuv = form[3 * i + 1], kv = form[3 * i + 2];
            double mid = 0.5 * (ku + kv), half = hypot(0.5 * (ku - kv), kuv);
            double big = mid + half, small = mid - half, th = 0.5 * atan2(2 * kuv, ku - kv);
            v3 pu = at(D1, i), pv = at(D2, i), nv = at(N, i);
            v3 db = add(mul(pu, cos(th)), mul(pv, sin(th)));
            if (fabs(small) > fabs(big)) {
                K1[i] = small; K2[i] = big;
                db = cross(nv, db);
            } else {
                K1[i] = big; K2[i] = small;
            }
            put(D1, i, db);
            put(D2, i, cross(nv, db));
        }
        /* 3. the cubic forms */
#pragma omp parallel for num_threads(2) schedule(static, 1) if (m > 100000)
        for (int h = 0; h < 2; h++) {
          double *Dh = h ? DC2 : DC;
          for (i64 f = h ? mid : 0; f < (h ? m : mid); f++) {
            v3 e[3], t, b, nf;
            double u[3], w[3], A, c[3], M[16] = {0}, r[4] = {0}, fr[3][4], kf[3][3];
            if (!ok[f] || !face_frame(V, F, f, e, &t, &b, &nf, u, w, &A)) continue;
            for (int i = 0; i < 3; i++) {  /* each corner's form, in the face frame */
                i64 vi = F[3 * f + i];
                v3 ru, rv;
                rotate_into(at(D1, vi), at(D2, vi), nf, &ru, &rv);
                double u1 = dot(ru, t), v1 = dot(ru, b), u2 = dot(rv, t), v2 = dot(rv, b);
                fr[i][0] = u1; fr[i][1] = v1; fr[i][2] = u2; fr[i][3] = v2;
                kf[i][0] = K1[vi] * u1 * u1 + K2[vi] * u2 * u2;
                kf[i][1] = K1[vi] * u1 * v1 + K2[vi] * u2 * v2;
                kf[i][2] = K1[vi] * v1 * v1 + K2[vi] * v2 * v2;
            }
            for (int j = 0; j < 3; j++) {
                int hi = (j + 2) % 3, lo = (j + 1) % 3;
                double uu = u[j] * u[j], ww = w[j] * w[j], uw = u[j] * w[j];
                double d0 = kf[hi][0] - kf[lo][0], d1 = kf[hi][1] - kf[lo][1], d2 = kf[hi][2] - kf[lo][2];
                /* the off-diagonal equation counts twice (kuv stands for two entries of the form) */
                M[0] += uu; M[5] += 2 * uu + ww; M[10] += uu + 2 * ww; M[15] += ww;
                M[1] += uw; M[6] += 2 * uw; M[11] += uw;
                r[0] += u[j] * d0; r[1] += w[j] * d0 + 2 * u[j] * d1; r[2] += 2 * w[j] * d1 + u[j] * d2;
                r[3] += w[j] * d2;
            }
            M[4] = M[1]; M[9] = M[6]; M[14] = M[11];
            if (!solve_sym(M, r, 4)) continue;
            corner_areas(e, A, c);
            double a = r[0], bb = r[1], cc = r[2], d = r[3];
            for (int i = 0; i < 3; i++) {
                i64 vi = F[3 * f + i];
                if (!(W[vi] > 0) || !isfinite(c[i])) continue;
                double wt = c[i] / W[vi], u1 = fr[i][0], v1 = fr[i][1], u2 = fr[i][2], v2 = fr[i][3];
                Dh[4 * vi] += wt * (a * u1 * u1 * u1 + 3 * bb * u1 * u1 * v1 + 3 * cc * u1 * v1 * v1 + d * v1 * v1 * v1);
                Dh[4 * vi + 1] += wt * (a * u1 * u1 * u2 + bb * (u1 * u1 * v2 + 2 * u2 * u1 * v1)
                                        + cc * (u2 * v1 * v1 + 2 * u1 * v1 * v2) + d * v1 * v1 * v2);
                Dh[4 * vi + 2] += wt * (a * u1 * u2 * u2 + bb * (u2 * u2 * v1 + 2 * u1 * u2 * v2)
                                        + cc * (u1 * v2 * v2 + 2 * u2 * v1 * v2) + d * v1 * v2 * v2);
                Dh[4 * vi + 3] += wt * (a * u2 * u2 * u2 + 3 * bb * u2 * u2 * v2 + 3 * cc * u2 * v2 * v2 + d * v2 * v2 * v2);
            }
          }
        }
        for (i64 i = 0; i < 4 * n; i++) DC[i] += DC2[i];
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "curvature: F holds a vertex id outside V");
        goto done;
    }
    result = Py_None;
    Py_INCREF(result);
done:
    free(form);
    free(second);
    release_buffers(bf, NB);
    return result;
}
