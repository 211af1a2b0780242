/*
 * intersect.c: where surfaces cross (part of linegeo._core), for
 * linegeo._kernels:
 *
 *   face_tree(V, F, degenerate) -> capsule
 *       the search structure over a mesh's faces, built once per model and
 *       reused by the two queries below
 *   triangle_intersections(V, F, objects, self, degenerate, tree)
 *       the segments where faces of different objects (or, with self, of
 *       one object) cross, with a topological key per end
 *   segment_pierces(tree, A, B, own)
 *       where line segments pass through faces
 *
 * Exactness.  Every decision is the sign of an orient3d determinant:
 * which side of a face's plane a vertex lies on, and on which side of an
 * edge line another line passes (a line meets a triangle where it passes
 * its three edge lines the same way: the Plücker test).  A sign is taken
 * from floating point where Shewchuk's static error bound (orient3d's
 * "A" bound) proves it, and else exactly, with the expansion arithmetic of
 * Shewchuk (1997): two-sum, two-product, expansion sum and scaling,
 * written here from the paper.  Exact for coordinates within +-1e30 whose
 * products do not underflow; beyond LIMIT a face or segment is skipped.
 *
 * Exact zeros (degenerate configurations) are broken by symbolic
 * perturbation, so that the answer is the exact answer of an
 * infinitesimally moved input:
 *  - a vertex on the plane of the other face counts as on its positive
 *    side, as if lifted off it along the face's positive normal.  So
 *    coplanar faces never cross, and solids that touch from outside
 *    (outward-wound) give no line;
 *  - where two edge lines meet (an edge-edge determinant is zero) the same
 *    lift decides when a vertex of the determinant lies on the other
 *    face's plane (a curve along a mesh edge); otherwise every vertex v is
 *    moved by eps * delta^v * (1, eta, eta^2) (delta, eta infinitesimal:
 *    an order by vertex id, then by axis), one global perturbation, so
 *    every pair that meets the same edges decides alike;
 *  - segment_pierces moves the segment by eps * (1, eta, eta^2): a segment
 *    through a shared edge or vertex pierces exactly one of the faces there.
 *
 * Intersection segments.  The segment of faces T and U lies on the line L
 * where their planes meet: T's part of L runs between the two points where
 * T's edges cross U's plane, U's part between the two where U's edges cross
 * T's plane, and the segment is their overlap.  Each end is one of those
 * four candidate points: where an edge (a, b) of one face crosses the plane
 * of the other face f, and it is an end exactly when the edge line passes
 * through f.  That test depends on (a, b, f) alone, as does the point,
 * computed from a < b in that order; so the neighbouring pair across edge
 * (a, b) finds the same end, bit for bit, under the same key (a, b, f), and
 * the caller chains segments by keys.  A segment whose ends coincide in the
 * unperturbed input (a vertex touching a plane, a curve through a vertex)
 * is not output, but its two keys are merged (union-find), so the curve
 * that runs through it stays one chain.
 *
 * The search structure.  A bounding-volume hierarchy of the faces, packed:
 * the faces sorted along a Morton curve of their box centres (a 30-bit
 * code, three radix passes), and each level above a box for every run of at
 * most FAN consecutive nodes of the level below that touch (group_level),
 * so a node's children are a range of the level below (first[]).  Built in
 * a few linear passes (0.11 s for 1.3M faces on 2 cores, cold) and queried
 * with a short stack.  Boxes are float32,
 * relative to an origin, rounded outwards, so a pruned box never holds an
 * answer.  Why not a pierce query on the Embree scene rays.c builds per
 * model: its float32 ray-triangle test can miss the face the exact test
 * owns (a segment through a shared edge), so every hit would need its
 * neighbours tested too, and the query must collect every hit; measured on
 * 1e6 mesh edges of the 1.3M-face sphere, the whole exact query here takes
 * 0.57-0.65 s on 2 cores, Embree's first-hit query alone 0.61-0.76 s, and
 * the builds cost about the same (0.09-0.13 s here, 0.07-0.10 s Embree's)
 * (benchmarks/bench_intersections.py).
 *
 * Intersections search.  Pairs come from a dual traversal of the tree with
 * itself: two nodes whose boxes meet are opened, unless both hold faces of
 * one and the same object (and self-intersections are not asked).  Without
 * a given tree only candidate faces go into one (lg_triangle_intersections
 * says which).
 */
#include "buffers.h"
#include "platform.h"
#include "grow.h"
#include "intersect.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <float.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#if defined(__clang__)
/* (the error-free transforms below must not be contracted into fused
 * multiply-adds; GCC contracts only where the target has FMA, where
 * two_product uses fma() itself) */
#pragma STDC FP_CONTRACT OFF
#endif

#if defined(FP_FAST_FMA) || defined(__FP_FAST_FMA) || defined(__FMA__) || defined(__aarch64__) || defined(_M_ARM64)
#define LG_HAVE_FMA 1
#endif

/* coordinates beyond this make a face or a segment count as degenerate:
 * products of four of them stay far from overflow, and float32 boxes hold them */
#define LIMIT 1e30

static inline int nthreads_max(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

static inline int thread_num(void)
{
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

/* ------------------------------------------------------------------------
 * Exact arithmetic: expansions are arrays of doubles, nonoverlapping, in
 * increasing magnitude, zeros dropped (length 0 is zero); the sign of one
 * is the sign of its last (largest) component.
 */

static inline void two_sum(double a, double b, double *x, double *y)
{
    double s = a + b, bv = s - a, av = s - bv;
    *x = s;
    *y = (a - av) + (b - bv);
}

static inline void two_product(double a, double b, double *x, double *y)
{
    double p = a * b;
#ifdef LG_HAVE_FMA
    *y = fma(a, b, -p);
#else
    /* Dekker's product: the halves of a and b multiply exactly */
    const double split = 134217729.0;  /* 2^27 + 1 */
    double c = split * a, ahi = c - (c - a), alo = a - ahi;
    c = split * b;
    double bhi = c - (c - b), blo = b - bhi;
    *y = alo * blo - (((p - ahi * bhi) - alo * bhi) - ahi * blo);
#endif
    *x = p;
}

/* h = e + f (Shewchuk's FAST-EXPANSION-SUM, with two_sum at every step);
 * h has room for elen + flen */
static int exp_sum(int elen, const double *e, int flen, const double *f, double *h)
{
    int i = 0, j = 0, k = 0;
    if (elen + flen == 0) return 0;
    double q = (j >= flen || (i < elen && fabs(e[i]) < fabs(f[j]))) ? e[i++] : f[j++], hh;
    while (i < elen || j < flen) {
        double g = (j >= flen || (i < elen && fabs(e[i]) < fabs(f[j]))) ? e[i++] : f[j++];
        two_sum(q, g, &q, &hh);
        if (hh != 0.0) h[k++] = hh;
    }
    if (q != 0.0) h[k++] = q;
    return k;
}

/* h = b e (SCALE-EXPANSION); h has room for 2 elen */
static int exp_scale(int elen, const double *e, double b, double *h)
{
    int k = 0;
    if (elen == 0 || b == 0.0) return 0;
    double q, hh, p1, p0, s;
    two_product(e[0], b, &q, &hh);
    if (hh != 0.0) h[k++] = hh;
    for (int i = 1; i < elen; i++) {
        two_product(e[i], b, &p1, &p0);
        two_sum(q, p0, &s, &hh);
        if (hh != 0.0) h[k++] = hh;
        two_sum(p1, s, &q, &hh);
        if (hh != 0.0) h[k++] = hh;
    }
    if (q != 0.0) h[k++] = q;
    return k;
}

/* acc += e f; t has room for 2 elen, u and v for 2 elen flen + alen (the
 * result is left in acc, which must have as much room) */
static int exp_mul_acc(int elen, const double *e, int flen, const double *f, double *acc, int alen, double *t,
                       double *u)
{
    for (int i = 0; i < flen; i++) {
        int tlen = exp_scale(elen, e, f[i], t);
        int ulen = exp_sum(alen, acc, tlen, t, u);
        memcpy(acc, u, (size_t)ulen * sizeof(double));
        alen = ulen;
    }
    return alen;
}

static inline int exp_sign(int n, const double *e)
{
    return n == 0 ? 0 : (e[n - 1] > 0) - (e[n - 1] < 0);
}

/* a 3-vector of expansions */
#define EV 32
typedef struct { double c[3][EV]; int n[3]; } ev_t;

/* r = p - q exactly (two terms a coordinate) */
static void ev_diff(const double *p, const double *q, ev_t *r)
{
    for (int k = 0; k < 3; k++) {
        double x = p[k] - q[k], bv = p[k] - x, av = x + bv, y = (p[k] - av) + (bv - q[k]);
        int n = 0;
        if (y != 0.0) r->c[k][n++] = y;
        if (x != 0.0) r->c[k][n++] = x;
        r->n[k] = n;
    }
}

/* w = u x v for differences u, v (two terms each: 16 a coordinate) */
static void ev_cross(const ev_t *u, const ev_t *v, ev_t *w)
{
    double t[8], s[16], m1[16], m2[16];
    for (int k = 0; k < 3; k++) {
        int i = (k + 1) % 3, j = (k + 2) % 3;
        int n1 = exp_mul_acc(u->n[i], u->c[i], v->n[j], v->c[j], m1, 0, t, s);
        int n2 = exp_mul_acc(u->n[j], u->c[j], v->n[i], v->c[i], m2, 0, t, s);
        for (int q = 0; q < n2; q++) m2[q] = -m2[q];
        w->n[k] = exp_sum(n1, m1, n2, m2, w->c[k]);
    }
}

/* acc += sign * (u . v), u at most 16 terms a coordinate, v at most EV
 * (a product 1024 at most); scratch has room for the result */
static int ev_dot_acc(const ev_t *u, const ev_t *v, int sign, double *acc, int alen, double *scratch)
{
    double t[2 * EV], prod[1024], tmp[1024];
    for (int k = 0; k < 3; k++) {
        int np = exp_mul_acc(v->n[k], v->c[k], u->n[k], u->c[k], prod, 0, t, tmp);
        if (sign < 0)
            for (int q = 0; q < np; q++) prod[q] = -prod[q];
        int no = exp_sum(alen, acc, np, prod, scratch);
        memcpy(acc, scratch, (size_t)no * sizeof(double));
        alen = no;
    }
    return alen;
}

static int orient3d_exact(const double *a, const double *b, const double *c, const double *d)
{
    ev_t ad, bd, cd, x;
    double acc[192], scratch[192];  /* (3 products of 2 x 16 terms) */
    ev_diff(a, d, &ad);
    ev_diff(b, d, &bd);
    ev_diff(c, d, &cd);
    ev_cross(&bd, &cd, &x);
    int n = ev_dot_acc(&ad, &x, 1, acc, 0, scratch);
    return exp_sign(n, acc);
}

/* orient3d(a, b, c, d) = det[a - d; b - d; c - d] in floating point, with
 * Shewchuk's bound on its error: positive when d lies below the plane of
 * a, b, c seen counter-clockwise from above */
static inline double orient3d_fast(const double *a, const double *b, const double *c, const double *d, double *err)
{
    double adx = a[0] - d[0], ady = a[1] - d[1], adz = a[2] - d[2];
    double bdx = b[0] - d[0], bdy = b[1] - d[1], bdz = b[2] - d[2];
    double cdx = c[0] - d[0], cdy = c[1] - d[1], cdz = c[2] - d[2];
    double bc = bdx * cdy, cb = cdx * bdy, ca = cdx * ady, ac = adx * cdy, ab = adx * bdy, ba = bdx * ady;
    double det = adz * (bc - cb) + bdz * (ca - ac) + cdz * (ab - ba);
    double perm = (fabs(bc) + fabs(cb)) * fabs(adz) + (fabs(ca) + fabs(ac)) * fabs(bdz) +
                  (fabs(ab) + fabs(ba)) * fabs(cdz);
    *err = 7.7715611723761027e-16 * perm;  /* (7 + 56 eps) eps, eps = 2^-53 */
    return det;
}

static inline int orient3d_sign(const double *a, const double *b, const double *c, const double *d)
{
    double err, v = orient3d_fast(a, b, c, d, &err);
    if (v > err) return 1;
    if (-v > err) return -1;
    return orient3d_exact(a, b, c, d);
}

/* The side of face q's plane that point x lies on: -orient3d(q0, q1, q2, x),
 * positive on the side N = (q1 - q0) x (q2 - q0) points to (outside, for an
 * outward-wound mesh).  Returns a value of that sign for the crossing
 * parameters (0 where exactly zero), its sign in *sign. */
static inline double plane_value(const double *q0, const double *q1, const double *q2, const double *x, int *sign)
{
    double err, v = -orient3d_fast(q0, q1, q2, x, &err);
    if (v > err) { *sign = 1; return v; }
    if (-v > err) { *sign = -1; return v; }
    int s = -orient3d_exact(q0, q1, q2, x);
    *sign = s;
    if (s == 0) return 0.0;
    /* (the rounded value may have the wrong sign: the exact one wins) */
    return (v > 0) == (s > 0) && v != 0.0 ? v : s * DBL_MIN;
}

/* ------------------------------------------------------------------------
 * Tie-breaks for an edge-edge determinant D = orient3d(a, b, c, d) that is
 * exactly zero.  Its gradients, by point: d/da = (b-d) x (c-d),
 * d/db = (c-d) x (a-d), d/dc = (a-d) x (b-d), d/dd = (c-a) x (b-a).
 */
static void gradient(const double *const *p, int which, ev_t *g)
{
    static const int other[4][3] = {{1, 3, 2}, {2, 3, 0}, {0, 3, 1}, {2, 0, 1}};
    /* d/dp[w] = (p[o0] - p[o1]) x (p[o2] - p[o1]), with the o's above */
    ev_t u, v;
    const int *o = other[which];
    ev_diff(p[o[0]], p[o[1]], &u);
    ev_diff(p[o[2]], p[o[1]], &v);
    ev_cross(&u, &v, g);
}

/* The global perturbation: vertex v moves by eps delta^v (1, eta, eta^2),
 * so the sign is that of the first non-zero gradient coordinate, vertex by
 * vertex in id order.  (Four distinct vertices; else, or where all four are
 * collinear, +1.) */
static int tie_by_ids(const double *const *p, const i64 *id)
{
    int order[4] = {0, 1, 2, 3};
    for (int i = 1; i < 4; i++)
        for (int j = i; j > 0 && id[order[j]] < id[order[j - 1]]; j--) {
            int t = order[j]; order[j] = order[j - 1]; order[j - 1] = t;
        }
    for (int i = 1; i < 4; i++)
        if (id[order[i]] == id[order[i - 1]]) return 1;
    for (int i = 0; i < 4; i++) {
        ev_t g;
        gradient(p, order[i], &g);
        for (int k = 0; k < 3; k++) {
            int s = exp_sign(g.n[k], g.c[k]);
            if (s) return s;
        }
    }
    return 1;
}

/* The lift: points of D on the other face's plane move off it to its
 * positive side, along that face's N = (q1 - q0) x (q2 - q0) (plane_value
 * grows along N).  lift[i] is 0, or 1 for a point of the first edge on
 * plane qa, 2 for one of the second edge on plane qb.  Returns the sign of
 * the first-order change of D, 0 if it has none. */
static int tie_by_lift(const double *const *p, const int *lift, const double *const *qa, const double *const *qb)
{
    ev_t g[2], gr, n, u, v;
    int used[2] = {0, 0};
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 3; k++) g[s].n[k] = 0;
    for (int i = 0; i < 4; i++) {
        if (!lift[i]) continue;
        int s = lift[i] - 1;
        gradient(p, i, &gr);
        for (int k = 0; k < 3; k++) {
            double tmp[EV];
            int len = exp_sum(g[s].n[k], g[s].c[k], gr.n[k], gr.c[k], tmp);
            memcpy(g[s].c[k], tmp, (size_t)len * sizeof(double));
            g[s].n[k] = len;
        }
        used[s] = 1;
    }
    /* (2 x 3 products of 1024 terms at most: on the heap, this path is rare) */
    double *acc = (double *)malloc(2 * 6 * 1024 * sizeof(double)), *scratch = acc + 6 * 1024;
    if (!acc) return 0;
    int alen = 0;
    for (int s = 0; s < 2; s++) {
        if (!used[s]) continue;
        const double *const *q = s == 0 ? qa : qb;
        ev_diff(q[1], q[0], &u);
        ev_diff(q[2], q[0], &v);
        ev_cross(&u, &v, &n);
        alen = ev_dot_acc(&n, &g[s], 1, acc, alen, scratch);
    }
    int sign = exp_sign(alen, acc);
    free(acc);
    return sign;
}

/* ------------------------------------------------------------------------
 * Boxes: float32, relative to an origin o, rounded outwards (the relative
 * margin beats float32's half-unit rounding and the double subtraction's).
 */
static inline float f_down(double v) { return (float)(v - fabs(v) * 2.5e-7 - 1e-36); }
static inline float f_up(double v) { return (float)(v + fabs(v) * 2.5e-7 + 1e-36); }

static inline int finite_point(const double *p)
{
    return fabs(p[0]) <= LIMIT && fabs(p[1]) <= LIMIT && fabs(p[2]) <= LIMIT;  /* (false for NaN) */
}

/* The box of face f (ids already checked), or 0 where the face is
 * degenerate: a repeated vertex, or a coordinate beyond LIMIT. */
static inline int face_box(const double *V, const i64 *F, i64 f, const double *o, float *box)
{
    const i64 *v = F + 3 * f;
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return 0;
    const double *a = V + 3 * v[0], *b = V + 3 * v[1], *c = V + 3 * v[2];
    if (!finite_point(a) || !finite_point(b) || !finite_point(c)) return 0;
    for (int k = 0; k < 3; k++) {
        double lo = a[k], hi = a[k];
        if (b[k] < lo) lo = b[k]; else if (b[k] > hi) hi = b[k];
        if (c[k] < lo) lo = c[k]; else if (c[k] > hi) hi = c[k];
        box[k] = f_down(lo - o[k]);
        box[k + 3] = f_up(hi - o[k]);
    }
    return 1;
}

static inline int boxes_meet(const float *a, const float *b)
{
    return !(a[0] > b[3] || b[0] > a[3] || a[1] > b[4] || b[1] > a[4] || a[2] > b[5] || b[2] > a[5]);
}

/* ------------------------------------------------------------------------
 * The tree.
 */
#define FAN 4
#define MAXLEV 40
#define TREE_NAME "linegeo.facetree"
typedef int32_t i32;

typedef struct {
    i64 n, m;                  /* the mesh: vertices, faces */
    const double *V;           /* (3n,) */
    const i64 *F;              /* (3m,): a capsule's arrays may change after the build, so */
                               /* every id read from F is checked before it is used */
    Py_buffer held[2];         /* a capsule's: the buffers of V and F, held (not copied) */
    int holding;
    double o[3];               /* the origin of the boxes */
    int nlev;                  /* levels: 0 the items (faces) .. nlev - 1 the root (0: empty) */
    i64 count[MAXLEV];
    float *box[MAXLEV];        /* 6 floats a node: lo x y z, hi x y z (box[0]: NULL in a lean tree) */
    i32 *first[MAXLEV];        /* l >= 1: node j holds nodes first[l][j] .. first[l][j + 1] - 1 below */
    i32 *face;                 /* the face of each item */
    void *face_mem;            /* (face's allocation) */
    float item_extent;         /* the items' mean box extent (with item boxes) */
} tree_t;

static void tree_clear(tree_t *t)
{
    for (int l = 0; l < MAXLEV; l++) {
        free(t->box[l]); free(t->first[l]);
        t->box[l] = NULL; t->first[l] = NULL;
    }
    free(t->face_mem);
    t->face_mem = NULL; t->face = NULL;
    t->nlev = 0;
}

static inline uint32_t spread10(uint32_t v)
{
    v &= 1023u;
    v = (v | (v << 16)) & 0x030000FFu;
    v = (v | (v << 8)) & 0x0300F00Fu;
    v = (v | (v << 4)) & 0x030C30C3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

/* The Morton key (30-bit code << 32 | f) of a box's centre in the domain
 * lo + [0, 1023] / scale */
static inline uint64_t morton_key(const float *b, const double *lo, const double *scale, i64 f)
{
    uint32_t code = 0;
    for (int a = 0; a < 3; a++) {
        double q = (0.5 * (double)b[a] + 0.5 * (double)b[a + 3] - lo[a]) * scale[a];
        q = q >= 0 ? (q <= 1023 ? q : 1023) : 0;  /* (NaN: 0) */
        code |= spread10((uint32_t)q) << (2 - a);
    }
    return ((uint64_t)code << 32) | (uint64_t)f;
}

static void morton_domain(const float *lo, const float *hi, double *dlo, double *scale)
{
    for (int a = 0; a < 3; a++) {
        dlo[a] = lo[a];
        scale[a] = hi[a] > lo[a] ? 1023.0 / ((double)hi[a] - (double)lo[a]) : 0.0;
    }
}

/* Block q of nq even blocks of [0, n) */
static inline void block(i64 n, int q, int nq, i64 *lo, i64 *hi)
{
    *lo = n / nq * q + (q < n % nq ? q : n % nq);
    *hi = *lo + n / nq + (q < n % nq);
}

/* Stable LSD radix sort by bits 32..61 (three passes of ten bits).  The
 * first pass reads the regions rlo[r] .. rlo[r] + rn[r] of a (a thread's
 * output each), the others whole arrays; returns the sorted array (tmp),
 * or NULL when out of memory. */
static uint64_t *radix_sort(uint64_t *a, uint64_t *tmp, const i64 *rlo, const i64 *rn, int nreg, i64 n, int nt)
{
    LG_UNUSED(nt);  /* (in the pragmas: unused without OpenMP) */
    i64 *hist = (i64 *)malloc((size_t)nreg * (1024 + 2) * sizeof(i64));
    if (!hist) return NULL;
    i64 *slo = hist + (size_t)nreg * 1024, *sn = slo + nreg;
    for (int r = 0; r < nreg; r++) { slo[r] = rlo[r]; sn[r] = rn[r]; }
    for (int pass = 0; pass < 3; pass++) {
        const int shift = 32 + 10 * pass;
        if (pass == 1)
            for (int r = 0; r < nreg; r++) {
                i64 hi;
                block(n, r, nreg, &slo[r], &hi);
                sn[r] = hi - slo[r];
            }
        #pragma omp parallel for num_threads(nt) schedule(static, 1) if (n > 50000)
        for (int r = 0; r < nreg; r++) {
            i64 *h = hist + 1024 * r;
            memset(h, 0, 1024 * sizeof(i64));
            for (i64 i = slo[r]; i < slo[r] + sn[r]; i++) h[(a[i] >> shift) & 1023]++;
        }
        i64 sum = 0;
        for (int d = 0; d < 1024; d++)
            for (int r = 0; r < nreg; r++) {
                i64 c = hist[1024 * r + d];
                hist[1024 * r + d] = sum;
                sum += c;
            }
        #pragma omp parallel for num_threads(nt) schedule(static, 1) if (n > 50000)
        for (int r = 0; r < nreg; r++) {
            i64 *h = hist + 1024 * r;
            for (i64 i = slo[r]; i < slo[r] + sn[r]; i++) tmp[h[(a[i] >> shift) & 1023]++] = a[i];
        }
        uint64_t *s = a; a = tmp; tmp = s;
    }
    free(hist);
    return a;
}

/* The box of node j of level l (an item's from its face in a lean tree) */
static inline void node_box(const tree_t *t, int l, i64 j, float *b)
{
    if (t->box[l]) memcpy(b, t->box[l] + 6 * j, 6 * sizeof(float));
    else if (!face_box(t->V, t->F, t->face[j], t->o, b))  /* (checked at the build: never) */
        for (int a = 0; a < 3; a++) { b[a] = INFINITY; b[a + 3] = -INFINITY; }
}

static inline float extent(const float *b)
{
    float e = b[3] - b[0];
    if (b[4] - b[1] > e) e = b[4] - b[1];
    if (b[5] - b[2] > e) e = b[5] - b[2];
    return e;
}

/* Level l over level l - 1: runs of at most FAN consecutive nodes, a node
 * joining the run while their joint box is no wider than the two apart (it
 * touches the run).  A Morton order jumps where it leaves a region of the
 * mesh for another; fixed runs of FAN there made boxes across the scene
 * (the widest 1 % of 4-face runs of the benchmark scene spanned 14 faces,
 * some all of it), and every such box met hundreds of others.  Where that
 * rule does not halve the level (no two nodes touch: the top levels of
 * separate parts), fixed runs.  The threads group blocks; -1 when out of
 * memory. */
static int group_level(tree_t *t, int l, int nt)
{
    const i64 c = t->count[l - 1];
    /* (blocks of a thread each on large levels; a block's runs end at its
     * end, which must not keep a small level from halving) */
    const int nb = c > 20000 ? nt : 1;
    float *bx = (float *)malloc((size_t)c * 6 * sizeof(float));
    i32 *first = (i32 *)malloc((size_t)(c + 1) * sizeof(i32));
    i64 *ng = (i64 *)calloc((size_t)nb, sizeof(i64));
    if (!bx || !first || !ng) { free(bx); free(first); free(ng); return -1; }
    i64 total = 0;
    for (int fixed = 0; fixed < 2; fixed++) {
        #pragma omp parallel for num_threads(nb) schedule(static, 1) if (nb > 1)
        for (int q = 0; q < nb; q++) {
            i64 lo, hi, g = 0, cnt = 0;
            block(c, q, nb, &lo, &hi);
            float cur[6], b[6], u[6];
            for (i64 j = lo; j < hi; j++) {
                node_box(t, l - 1, j, b);
                if (cnt > 0 && cnt < FAN) {
                    for (int a = 0; a < 3; a++) {
                        u[a] = b[a] < cur[a] ? b[a] : cur[a];
                        u[a + 3] = b[a + 3] > cur[a + 3] ? b[a + 3] : cur[a + 3];
                    }
                    if (fixed || extent(u) <= extent(cur) + extent(b)) {
                        memcpy(cur, u, sizeof u);
                        cnt++;
                        continue;
                    }
                }
                if (cnt > 0) memcpy(bx + 6 * (lo + g++), cur, sizeof cur);
                first[lo + g] = (i32)j;
                memcpy(cur, b, sizeof b);
                cnt = 1;
            }
            if (cnt > 0) memcpy(bx + 6 * (lo + g++), cur, sizeof cur);
            ng[q] = g;
        }
        total = 0;
        for (int q = 0; q < nb; q++) total += ng[q];
        if (2 * total <= c + 1) break;
    }
    /* the blocks' runs joined */
    i64 pos = 0;
    for (int q = 0; q < nb; q++) {
        i64 lo, hi;
        block(c, q, nb, &lo, &hi);
        if (pos != lo) {
            memmove(first + pos, first + lo, (size_t)ng[q] * sizeof(i32));
            memmove(bx + 6 * pos, bx + 6 * lo, (size_t)ng[q] * 6 * sizeof(float));
        }
        pos += ng[q];
    }
    first[total] = (i32)c;
    free(ng);
    t->box[l] = bx;
    t->first[l] = first;
    t->count[l] = total;
    return 0;
}

/* The tree of the faces whose Morton keys lie in the regions (rlo, rn) of
 * keys (tmp as large: both taken over, freed or kept); with_items keeps the
 * items' boxes (the queries' first filter).  Returns 0, or -1 when out of
 * memory (t cleared). */
static int tree_build(tree_t *t, uint64_t *keys, uint64_t *tmp, const i64 *rlo, const i64 *rn, int nreg,
                      int with_items, int nt)
{
    i64 k = 0;
    for (int r = 0; r < nreg; r++) k += rn[r];
    t->nlev = 0;
    if (k == 0) { free(keys); free(tmp); return 0; }
    const uint64_t *sorted = radix_sort(keys, tmp, rlo, rn, nreg, k, nt);
    if (!sorted) { free(keys); free(tmp); return -1; }
    /* the faces, in the other buffer */
    uint64_t *other = sorted == keys ? tmp : keys;
    t->face_mem = other;
    t->face = (i32 *)other;
    #pragma omp parallel for num_threads(nt) schedule(static) if (k > 50000)
    for (i64 i = 0; i < k; i++) t->face[i] = (i32)(sorted[i] & 0xffffffffu);
    free((void *)sorted);
    t->count[0] = k;
    if (with_items) {
        t->box[0] = (float *)malloc((size_t)k * 6 * sizeof(float));
        if (!t->box[0]) goto fail;
        float *b0 = t->box[0];
        double ext = 0.0;
        #pragma omp parallel for num_threads(nt) schedule(static) reduction(+ : ext) if (k > 50000)
        for (i64 i = 0; i < k; i++) {
            if (!face_box(t->V, t->F, t->face[i], t->o, b0 + 6 * i))
                for (int a = 0; a < 3; a++) { b0[6 * i + a] = INFINITY; b0[6 * i + a + 3] = -INFINITY; }
            else
                ext += extent(b0 + 6 * i);
        }
        t->item_extent = (float)(ext / (double)k);
    }
    int l = 1;
    while (t->count[l - 1] > 1) {
        if (l >= MAXLEV || group_level(t, l, nt) < 0) goto fail;  /* (levels at least halve: 32 at most) */
        l++;
    }
    t->nlev = l;
    return 0;
fail:
    tree_clear(t);
    return -1;
}

static void tree_capsule_free(PyObject *capsule)
{
    tree_t *t = (tree_t *)PyCapsule_GetPointer(capsule, TREE_NAME);
    if (!t) return;
    tree_clear(t);
    if (t->holding) release_buffers(t->held, 2);
    free(t);
}

/* The first vertex of a face with all ids in range and finite coordinates
 * (the boxes' origin: any point of the mesh keeps float32's precision
 * relative to the mesh's size), else 0. */
static void pick_origin(const double *V, i64 n, const i64 *F, i64 m, double *o)
{
    o[0] = o[1] = o[2] = 0.0;
    for (i64 f = 0; f < m; f++) {
        i64 v = F[3 * f];
        if (v >= 0 && v < n && finite_point(V + 3 * v)) {
            memcpy(o, V + 3 * v, 3 * sizeof(double));
            return;
        }
    }
}

/* Vertices (3n,) f64 and faces (3m,) i64 buffers: their sizes, or -1 with
 * a ValueError. */
static int mesh_sizes(const Py_buffer *vb, const Py_buffer *fb, const char *fn, i64 *n, i64 *m)
{
    if (vb->len % 24 || fb->len % 24) {
        PyErr_Format(PyExc_ValueError, "%s: vertices must hold 3 coordinates a vertex and faces 3 ids a face", fn);
        return -1;
    }
    *n = (i64)(vb->len / 24);
    *m = (i64)(fb->len / 24);
    if (*m >= ((i64)1 << 31) || *n >= ((i64)1 << 31)) {
        PyErr_Format(PyExc_ValueError, "%s: at most 2**31 - 1 vertices and faces", fn);
        return -1;
    }
    return 0;
}

static inline int ids_ok(const i64 *v, i64 n)
{
    return (uint64_t)v[0] < (uint64_t)n && (uint64_t)v[1] < (uint64_t)n && (uint64_t)v[2] < (uint64_t)n;
}

/* face_tree(V (3n,) f64, F (3m,) i64, degenerate (m,) u8 or None) -> capsule
 *
 * The tree over the faces, but those flagged degenerate and those with a
 * repeated vertex or a coordinate beyond LIMIT.  It holds V's and F's
 * buffers rather than copying them (46 MB for 1.3M faces, and in a fresh
 * process every page of a copy is a page fault: 20 ms for 24 MB here), so
 * a change to the arrays after the build gives wrong answers until the
 * tree is rebuilt, never a crash: every id the queries read is checked.
 */
PyObject *lg_face_tree(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 3 };
    PyObject *o[NB];
    if (!PyArg_ParseTuple(args, "OOO", &o[0], &o[1], &o[2])) return NULL;
    static const char *const names[NB] = {"vertices", "faces", "degenerate"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "dqb", 1u << 2, names) < 0) return NULL;
    i64 n, m;
    if (mesh_sizes(&b[0], &b[1], "face_tree", &n, &m) < 0) { release_buffers(b, NB); return NULL; }
    if (b[2].buf && b[2].len != m) {
        PyErr_SetString(PyExc_ValueError, "face_tree: degenerate must have one flag a face");
        release_buffers(b, NB);
        return NULL;
    }
    const double *V = (const double *)b[0].buf;
    const i64 *F = (const i64 *)b[1].buf;
    const unsigned char *deg = (const unsigned char *)b[2].buf;
    const int nt = nthreads_max();
    tree_t *t = (tree_t *)calloc(1, sizeof(tree_t));
    uint64_t *keys = (uint64_t *)malloc((size_t)(m + 1) * sizeof(uint64_t));
    uint64_t *tmp = (uint64_t *)malloc((size_t)(m + 1) * sizeof(uint64_t));
    i64 *reg = (i64 *)calloc((size_t)2 * nt, sizeof(i64));
    float *blo = (float *)malloc((size_t)nt * 6 * sizeof(float));
    int bad = 0, nomem = !t || !keys || !tmp || !reg || !blo;
    Py_BEGIN_ALLOW_THREADS
    if (!nomem) {
        t->n = n; t->m = m; t->V = V; t->F = F;
        pick_origin(V, n, F, m, t->o);
        /* the bounds of the faces' box centres (the Morton domain) */
        #pragma omp parallel num_threads(nt) reduction(| : bad)
        {
            float *lh = blo + 6 * thread_num(), bx[6];
            for (int a = 0; a < 3; a++) { lh[a] = INFINITY; lh[a + 3] = -INFINITY; }
            #pragma omp for schedule(static)
            for (i64 f = 0; f < m; f++) {
                if (!ids_ok(F + 3 * f, n)) { bad = 1; continue; }
                if ((deg && deg[f]) || !face_box(V, F, f, t->o, bx)) continue;
                for (int a = 0; a < 3; a++) {
                    float c = 0.5f * bx[a] + 0.5f * bx[a + 3];
                    if (c < lh[a]) lh[a] = c;
                    if (c > lh[a + 3]) lh[a + 3] = c;
                }
            }
        }
    }
    if (!nomem && !bad) {
        float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int q = 0; q < nt; q++)
            for (int a = 0; a < 3; a++) {
                if (blo[6 * q + a] < lo[a]) lo[a] = blo[6 * q + a];
                if (blo[6 * q + a + 3] > hi[a]) hi[a] = blo[6 * q + a + 3];
            }
        double dlo[3], scale[3];
        morton_domain(lo, hi, dlo, scale);
        i64 *rlo = reg, *rn = reg + nt;
        #pragma omp parallel num_threads(nt)
        {
            int q = thread_num();
            i64 flo, fhi, w;
            block(m, q, nt, &flo, &fhi);
            w = flo;
            float bx[6];
            for (i64 f = flo; f < fhi; f++)
                if (!(deg && deg[f]) && face_box(V, F, f, t->o, bx)) keys[w++] = morton_key(bx, dlo, scale, f);
            rlo[q] = flo;
            rn[q] = w - flo;
        }
        nomem = tree_build(t, keys, tmp, rlo, rn, nt, 1, nt) < 0;
        keys = tmp = NULL;
    }
    Py_END_ALLOW_THREADS
    free(keys); free(tmp); free(reg); free(blo);
    if (bad || nomem) {
        if (t) { tree_clear(t); free(t); }
        release_buffers(b, NB);
        if (bad) { PyErr_SetString(PyExc_ValueError, "face_tree: faces hold a vertex id out of range"); return NULL; }
        return PyErr_NoMemory();
    }
    /* (held: V and F; degenerate was read) */
    t->held[0] = b[0];
    t->held[1] = b[1];
    t->holding = 1;
    PyBuffer_Release(&b[2]);
    PyObject *cap = PyCapsule_New(t, TREE_NAME, tree_capsule_free);
    if (!cap) { tree_clear(t); release_buffers(t->held, 2); free(t); }
    return cap;
}

/* face_tree_info(tree) -> (n_vertices, n_faces, n_items, n_levels) */
PyObject *lg_face_tree_info(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *cap;
    if (!PyArg_ParseTuple(args, "O", &cap)) return NULL;
    const tree_t *t = (const tree_t *)PyCapsule_GetPointer(cap, TREE_NAME);
    if (!t) return NULL;
    return Py_BuildValue("LLLi", (long long)t->n, (long long)t->m, (long long)(t->nlev ? t->count[0] : 0), t->nlev);
}

/* ------------------------------------------------------------------------
 * Intersection segments of two faces.
 */
typedef struct { double p[2][3]; i64 f[2]; i64 k[2][3]; } seg_t;
typedef struct { i64 k[2][3]; } zseg_t;

typedef struct {
    seg_t *s; i64 ns, cs;
    zseg_t *z; i64 nz, cz;
    i64 odd;      /* pairs with an odd number of ends: the perturbation did not resolve them */
    int failed;
} out_t;

static int push_seg(out_t *o, const seg_t *s)
{
    seg_t *g = (seg_t *)lg_grow(o->s, o->ns, &o->cs, sizeof *g, 256);
    if (!g) return -1;
    o->s = g;
    o->s[o->ns++] = *s;
    return 0;
}

static int push_zseg(out_t *o, const zseg_t *s)
{
    zseg_t *g = (zseg_t *)lg_grow(o->z, o->nz, &o->cz, sizeof *g, 64);
    if (!g) return -1;
    o->z = g;
    o->z[o->nz++] = *s;
    return 0;
}

/* one pair's faces: vertex ids, points, and their sides of the other plane */
typedef struct {
    const double *V;
    const i64 *tv, *uv;
    const double *tp[3], *up[3];
    double tval[3], uval[3];
    int tz[3], uz[3];
} pair_t;

static inline int orient_of(i64 from, i64 to) { return from < to ? 1 : -1; }

/* D(E, F) for T's edge (T positions i, j) and U's edge (U positions k, l):
 * orient3d of the canonical orders (lower vertex id first), with the ties
 * broken; *zero is set where it is exactly zero. */
static int edge_edge(const pair_t *P, int i, int j, int k, int l, int *zero)
{
    if (P->tv[i] > P->tv[j]) { int s = i; i = j; j = s; }
    if (P->uv[k] > P->uv[l]) { int s = k; k = l; l = s; }
    const double *pt[4] = {P->tp[i], P->tp[j], P->up[k], P->up[l]};
    int s = orient3d_sign(pt[0], pt[1], pt[2], pt[3]);
    *zero = s == 0;
    if (s) return s;
    int lift[4] = {P->tz[i] ? 1 : 0, P->tz[j] ? 1 : 0, P->uz[k] ? 2 : 0, P->uz[l] ? 2 : 0};
    if (lift[0] || lift[1] || lift[2] || lift[3]) {
        s = tie_by_lift(pt, lift, P->up, P->tp);
        if (s) return s;
    }
    const i64 id[4] = {P->tv[i], P->tv[j], P->uv[k], P->uv[l]};
    return tie_by_ids(pt, id);
}

/* The point where the edge from A to B (the lower vertex id first) crosses
 * a plane on which they have the values va, vb of opposite signs (one may
 * be exactly 0: that end itself) */
static inline void edge_point(const double *A, double va, const double *B, double vb, double *p)
{
    if (va == 0.0) { memcpy(p, A, 3 * sizeof(double)); return; }
    if (vb == 0.0) { memcpy(p, B, 3 * sizeof(double)); return; }
    double t = va / (va - vb);
    if (!(t >= 0.0)) t = 0.0;
    if (t > 1.0) t = 1.0;
    for (int k = 0; k < 3; k++) p[k] = A[k] + t * (B[k] - A[k]);
}

/* The point of key (a, b, f): where edge a < b crosses face f's plane. */
static void key_point(const double *V, const i64 *F, const i64 *key, double *p)
{
    const i64 *q = F + 3 * key[2];
    const double *A = V + 3 * key[0], *B = V + 3 * key[1];
    int sa, sb;
    double va = plane_value(V + 3 * q[0], V + 3 * q[1], V + 3 * q[2], A, &sa);
    double vb = plane_value(V + 3 * q[0], V + 3 * q[1], V + 3 * q[2], B, &sb);
    edge_point(A, va, B, vb, p);
}

/* The segment of faces T < U, if they cross: pushed to o (or, with ends
 * that coincide, its keys to o's zero-length list). */
static void tri_pair(const double *V, const i64 *F, i64 T, i64 U, out_t *o)
{
    pair_t P;
    P.V = V;
    P.tv = F + 3 * T;
    P.uv = F + 3 * U;
    int ts[3], us[3], s;
    for (int i = 0; i < 3; i++) {
        P.tp[i] = V + 3 * P.tv[i];
        P.up[i] = V + 3 * P.uv[i];
    }
    for (int i = 0; i < 3; i++) {
        P.tval[i] = plane_value(P.up[0], P.up[1], P.up[2], P.tp[i], &s);
        P.tz[i] = s == 0;
        ts[i] = s >= 0 ? 1 : -1;  /* on the plane: the positive side */
    }
    if (ts[0] == ts[1] && ts[1] == ts[2]) return;
    for (int i = 0; i < 3; i++) {
        P.uval[i] = plane_value(P.tp[0], P.tp[1], P.tp[2], P.up[i], &s);
        P.uz[i] = s == 0;
        us[i] = s >= 0 ? 1 : -1;
    }
    if (us[0] == us[1] && us[1] == us[2]) return;
    /* the vertex alone on its side, and the two after it in the face's order */
    const int lt = ts[0] == ts[1] ? 2 : ts[0] == ts[2] ? 1 : 0, a1 = (lt + 1) % 3, a2 = (lt + 2) % 3;
    const int lu = us[0] == us[1] ? 2 : us[0] == us[2] ? 1 : 0, b1 = (lu + 1) % 3, b2 = (lu + 2) % 3;
    const i64 *tv = P.tv, *uv = P.uv;
    /* the faces' edges as each runs them: T's crossing edges E1 = lt->a1,
     * E2 = a2->lt and the other ET = a1->a2; U's F1, F2, FU alike */
    const int wE1 = orient_of(tv[lt], tv[a1]), wE2 = orient_of(tv[a2], tv[lt]), wET = orient_of(tv[a1], tv[a2]);
    const int wF1 = orient_of(uv[lu], uv[b1]), wF2 = orient_of(uv[b2], uv[lu]), wFU = orient_of(uv[b1], uv[b2]);
    int z11, z12, z21, z22, zz;
    const int d11 = edge_edge(&P, lt, a1, lu, b1, &z11), d12 = edge_edge(&P, lt, a1, lu, b2, &z12);
    const int d21 = edge_edge(&P, lt, a2, lu, b1, &z21), d22 = edge_edge(&P, lt, a2, lu, b2, &z22);
    /* an edge line passes through the other face where it passes its three
     * edges alike (the third determinant only where the first two agree) */
    int m[4];  /* X1, X2 (T's edges E1, E2 on U), Y1, Y2 (U's F1, F2 on T) */
    m[0] = d11 * wF1 == d12 * wF2 && edge_edge(&P, lt, a1, b1, b2, &zz) * wFU == d11 * wF1;
    m[1] = d21 * wF1 == d22 * wF2 && edge_edge(&P, lt, a2, b1, b2, &zz) * wFU == d21 * wF1;
    m[2] = d11 * wE1 == d21 * wE2 && edge_edge(&P, a1, a2, lu, b1, &zz) * wET == d11 * wE1;
    m[3] = d12 * wE1 == d22 * wE2 && edge_edge(&P, a1, a2, lu, b2, &zz) * wET == d12 * wE1;
    int nm = m[0] + m[1] + m[2] + m[3];
    if (nm == 0) return;
    if (nm != 2) { o->odd++; return; }
    int e0 = -1, e1 = -1;
    for (int i = 0; i < 4; i++)
        if (m[i]) { if (e0 < 0) e0 = i; else e1 = i; }
    /* ends that coincide without the perturbation */
    int zero;
    if (e0 == 0 && e1 == 1) zero = P.tz[lt];
    else if (e0 == 2 && e1 == 3) zero = P.uz[lu];
    else {
        const int zs[2][2] = {{z11, z12}, {z21, z22}};
        zero = zs[e0][e1 - 2];
    }
    seg_t sg;
    const int ends[2] = {e0, e1};
    for (int q = 0; q < 2; q++) {
        int e = ends[q];
        int x = e < 2 ? lt : lu, y = e < 2 ? (e == 0 ? a1 : a2) : (e == 2 ? b1 : b2);
        const i64 *ids = e < 2 ? tv : uv;
        const double *vals = e < 2 ? P.tval : P.uval;
        const double *const *pts = e < 2 ? P.tp : P.up;
        if (ids[x] > ids[y]) { int t = x; x = y; y = t; }
        sg.k[q][0] = ids[x];
        sg.k[q][1] = ids[y];
        sg.k[q][2] = e < 2 ? U : T;
        if (!zero) edge_point(pts[x], vals[x], pts[y], vals[y], sg.p[q]);
    }
    if (zero) {
        zseg_t z;
        memcpy(z.k, sg.k, sizeof z.k);
        if (push_zseg(o, &z) < 0) o->failed = 1;
        return;
    }
    sg.f[0] = T;
    sg.f[1] = U;
    if (push_seg(o, &sg) < 0) o->failed = 1;
}

/* ------------------------------------------------------------------------
 * The dual traversal.
 */
typedef struct { int l; i64 i, j; } task_t;

typedef struct {
    const tree_t *t;
    int32_t *obj[MAXLEV];      /* l >= 1, per node: its faces' one object, or -1 (several) */
    int self;
    const unsigned char *deg;  /* (m,) or NULL */
    const i64 *objects;        /* (m,) or NULL (all 0) */
} join_t;

static inline int share_vertex(const i64 *a, const i64 *b)
{
    for (int i = 0; i < 3; i++)
        if (a[i] == b[0] || a[i] == b[1] || a[i] == b[2]) return 1;
    return 0;
}

static inline i64 object_of(const join_t *J, i64 f) { return J->objects ? J->objects[f] : 0; }

static inline int32_t node_object(const join_t *J, int l, i64 c)
{
    return l == 0 ? (int32_t)object_of(J, J->t->face[c]) : J->obj[l][c];
}

static void leaf_pair(const join_t *J, i64 fa, i64 fb, out_t *o)
{
    const tree_t *t = J->t;
    if (J->deg && (J->deg[fa] || J->deg[fb])) return;
    const i64 *va = t->F + 3 * fa, *vb = t->F + 3 * fb;
    if (!ids_ok(va, t->n) || !ids_ok(vb, t->n)) return;  /* (a capsule's F changed since its build) */
    /* faces that share a vertex meet there: never a crossing (and the lift
     * of one vertex off two planes at once has no consistent answer) */
    if ((object_of(J, fa) == object_of(J, fb) && !J->self) || share_vertex(va, vb)) return;
    if (fa > fb) { i64 s = fa; fa = fb; fb = s; }
    tri_pair(t->V, t->F, fa, fb, o);
}

/* The child pairs of node pair (l, i, j), l >= 1: leaf pairs tested, node
 * pairs pushed to st (room for FAN * FAN more) */
static int expand(const join_t *J, task_t tk, task_t *st, int top, out_t *o)
{
    const tree_t *t = J->t;
    const int l = tk.l - 1;
    const i32 *first = t->first[tk.l];
    const i64 i0 = first[tk.i], i1 = first[tk.i + 1], j0 = first[tk.j], j1 = first[tk.j + 1];
    float bi[FAN][6], bj[FAN][6];
    int32_t oi[FAN], oj[FAN];
    for (i64 c = i0; c < i1; c++) { node_box(t, l, c, bi[c - i0]); oi[c - i0] = node_object(J, l, c); }
    for (i64 c = j0; c < j1; c++) { node_box(t, l, c, bj[c - j0]); oj[c - j0] = node_object(J, l, c); }
    for (i64 ci = i0; ci < i1; ci++)
        for (i64 cj = tk.i == tk.j ? ci : j0; cj < j1; cj++) {
            if (l == 0 && ci == cj) continue;
            int32_t a = oi[ci - i0], b = oj[cj - j0];
            if (!J->self && a >= 0 && a == b) continue;
            if (!boxes_meet(bi[ci - i0], bj[cj - j0])) continue;
            if (l == 0) leaf_pair(J, t->face[ci], t->face[cj], o);
            else st[top++] = (task_t){l, ci, cj};
        }
    return top;
}

static void run_task(const join_t *J, task_t tk, out_t *o)
{
    task_t st[MAXLEV * FAN * FAN + FAN * FAN];
    int top = 0;
    st[top++] = tk;
    while (top > 0 && !o->failed) {
        task_t x = st[--top];
        top = expand(J, x, st, top, o);
    }
}

/* Object summaries of the tree's nodes for the join; -1 when out of memory */
static int summarize(join_t *J, int nt)
{
    LG_UNUSED(nt);
    const tree_t *t = J->t;
    for (int l = 1; l < t->nlev; l++) {
        J->obj[l] = (int32_t *)malloc((size_t)(t->count[l] + 1) * sizeof(int32_t));
        if (!J->obj[l]) return -1;
        int32_t *dst = J->obj[l];
        const i32 *first = t->first[l];
        i64 c = t->count[l];
        #pragma omp parallel for num_threads(nt) schedule(static) if (c > 20000)
        for (i64 j = 0; j < c; j++) {
            int32_t v = node_object(J, l - 1, first[j]);
            for (i64 ch = first[j] + 1; ch < first[j + 1] && v >= 0; ch++)
                if (node_object(J, l - 1, ch) != v) v = -1;
            dst[j] = v;
        }
    }
    return 0;
}

static int cmp_seg(const void *a, const void *b)
{
    const seg_t *x = (const seg_t *)a, *y = (const seg_t *)b;
    if (x->f[0] != y->f[0]) return x->f[0] < y->f[0] ? -1 : 1;
    return (x->f[1] > y->f[1]) - (x->f[1] < y->f[1]);
}

static inline int key_less(const i64 *a, const i64 *b)
{
    if (a[0] != b[0]) return a[0] < b[0];
    if (a[1] != b[1]) return a[1] < b[1];
    return a[2] < b[2];
}

static inline uint64_t key_hash(const i64 *k)
{
    uint64_t h = (uint64_t)k[0] * 0x9E3779B97F4A7C15ull;
    h ^= (uint64_t)k[1] + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= (uint64_t)k[2] * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    return h ^ (h >> 31);
}

/* The keys of the zero-length segments z[0..nz) in classes (union-find,
 * each class named by its least key, so the names do not depend on the
 * order the threads found them in), and every end of s[0..ns) in a class
 * renamed, its point moved to that key's.  -1 when out of memory. */
static int merge_keys(const double *V, const i64 *F, const zseg_t *z, i64 nz, seg_t *s, i64 ns)
{
    i64 cap = 16;
    while (cap < 4 * nz) cap *= 2;
    i64 *slot = (i64 *)malloc((size_t)cap * sizeof(i64));
    i64 *key = (i64 *)malloc((size_t)(2 * nz) * 3 * sizeof(i64));
    i64 *parent = (i64 *)malloc((size_t)(2 * nz) * sizeof(i64));
    if (!slot || !key || !parent) { free(slot); free(key); free(parent); return -1; }
    for (i64 i = 0; i < cap; i++) slot[i] = -1;
    i64 nk = 0;
    for (i64 i = 0; i < nz; i++) {
        i64 node[2];
        for (int e = 0; e < 2; e++) {
            const i64 *k = z[i].k[e];
            uint64_t h = key_hash(k) & (uint64_t)(cap - 1);
            while (slot[h] >= 0 && memcmp(key + 3 * slot[h], k, 3 * sizeof(i64)))
                h = (h + 1) & (uint64_t)(cap - 1);
            if (slot[h] < 0) {
                slot[h] = nk;
                memcpy(key + 3 * nk, k, 3 * sizeof(i64));
                parent[nk] = nk;
                nk++;
            }
            node[e] = slot[h];
        }
        i64 r0 = node[0], r1 = node[1];
        while (parent[r0] != r0) r0 = parent[r0] = parent[parent[r0]];
        while (parent[r1] != r1) r1 = parent[r1] = parent[parent[r1]];
        if (r0 != r1) {
            if (key_less(key + 3 * r0, key + 3 * r1)) parent[r1] = r0;
            else parent[r0] = r1;
        }
    }
    for (i64 i = 0; i < ns; i++)
        for (int e = 0; e < 2; e++) {
            i64 *k = s[i].k[e];
            uint64_t h = key_hash(k) & (uint64_t)(cap - 1);
            while (slot[h] >= 0 && memcmp(key + 3 * slot[h], k, 3 * sizeof(i64)))
                h = (h + 1) & (uint64_t)(cap - 1);
            if (slot[h] < 0) continue;
            i64 r = slot[h];
            while (parent[r] != r) r = parent[r] = parent[parent[r]];
            if (r == slot[h]) continue;
            memcpy(k, key + 3 * r, 3 * sizeof(i64));
            key_point(V, F, k, s[i].p[e]);
        }
    free(slot); free(key); free(parent);
    return 0;
}

/* Ends ordered along N_T x N_U, so a curve of consistently wound meshes
 * runs one way (a float judgement: only the output's look depends on it). */
static void orient_segment(const double *V, const i64 *F, seg_t *s)
{
    double n[2][3];
    for (int q = 0; q < 2; q++) {
        const i64 *f = F + 3 * s->f[q];
        const double *a = V + 3 * f[0], *b = V + 3 * f[1], *c = V + 3 * f[2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        n[q][0] = u[1] * v[2] - u[2] * v[1];
        n[q][1] = u[2] * v[0] - u[0] * v[2];
        n[q][2] = u[0] * v[1] - u[1] * v[0];
    }
    double d[3] = {n[0][1] * n[1][2] - n[0][2] * n[1][1], n[0][2] * n[1][0] - n[0][0] * n[1][2],
                   n[0][0] * n[1][1] - n[0][1] * n[1][0]};
    double along = 0;
    for (int k = 0; k < 3; k++) along += d[k] * (s->p[1][k] - s->p[0][k]);
    if (along < 0) {
        double p[3]; i64 k[3];
        memcpy(p, s->p[0], sizeof p); memcpy(s->p[0], s->p[1], sizeof p); memcpy(s->p[1], p, sizeof p);
        memcpy(k, s->k[0], sizeof k); memcpy(s->k[0], s->k[1], sizeof k); memcpy(s->k[1], k, sizeof k);
    }
}

/* The join over J's tree, the outputs of nt threads in outs; -1 when out
 * of memory. */
static int join(join_t *J, out_t *outs, int nt)
{
    const tree_t *t = J->t;
    if (t->nlev < 2) return 0;
    i64 n = 0;
    task_t *fr = (task_t *)malloc(sizeof(task_t));
    if (!fr) return -1;
    fr[n++] = (task_t){t->nlev - 1, 0, 0};
    /* breadth first until there are tasks enough for the threads */
    while (n > 0 && n < 64 * nt && fr[0].l > 1) {
        task_t *nx = (task_t *)malloc((size_t)n * FAN * FAN * sizeof(task_t));
        if (!nx) { free(fr); return -1; }
        i64 total = 0;
        for (i64 q = 0; q < n; q++) total += expand(J, fr[q], nx + total, 0, &outs[0]);
        free(fr);
        fr = nx;
        n = total;
    }
    int failed = 0;
    #pragma omp parallel num_threads(nt)
    {
        out_t *o = &outs[thread_num()];
        #pragma omp for schedule(dynamic, 1)
        for (i64 q = 0; q < n; q++)
            if (!o->failed) run_task(J, fr[q], o);
        if (o->failed) {
            #pragma omp atomic write
            failed = 1;
        }
    }
    free(fr);
    return failed ? -1 : 0;
}

/* The coarse grid of the candidate filter: per cell, a bit per object
 * whose faces' boxes meet it (R^3 cells over the vertices' box, relative
 * to the boxes' origin). */
#define GRID_R 64
typedef struct { float lo[3], inv[3]; uint64_t *mask; } occ_t;

static inline int occ_clamp(float x)
{
    /* (clamped first, without branches: min/max instructions; NaN gives 0) */
    x = x > 0.0f ? x : 0.0f;
    x = x < (float)(GRID_R - 1) ? x : (float)(GRID_R - 1);
    return (int)x;
}

static inline void occ_cells(const occ_t *g, const float *b, int *c0, int *c1)
{
    for (int a = 0; a < 3; a++) {
        c0[a] = occ_clamp((b[a] - g->lo[a]) * g->inv[a]);
        c1[a] = occ_clamp((b[a + 3] - g->lo[a]) * g->inv[a]);
    }
}

/* Mark the cells under box b with bit.  A cell is marked by the first face
 * of an object that meets it and only read by the others (neighbouring
 * faces share cells), so the atomic update is rare. */
static inline void occ_mark(occ_t *g, const float *b, uint64_t bit)
{
    int c0[3], c1[3];
    occ_cells(g, b, c0, c1);
    uint64_t *first = g->mask + ((size_t)c0[2] * GRID_R + (size_t)c0[1]) * GRID_R + (size_t)c0[0], cur;
    #pragma omp atomic read
    cur = *first;
    /* (most faces lie in one cell, and it is marked already) */
    if ((cur & bit) && c0[0] == c1[0] && c0[1] == c1[1] && c0[2] == c1[2]) return;
    for (int z = c0[2]; z <= c1[2]; z++)
        for (int y = c0[1]; y <= c1[1]; y++)
            for (int x = c0[0]; x <= c1[0]; x++) {
                uint64_t *cell = g->mask + ((size_t)z * GRID_R + (size_t)y) * GRID_R + (size_t)x, cur;
                #pragma omp atomic read
                cur = *cell;
                if (!(cur & bit)) {
                    #pragma omp atomic update
                    *cell |= bit;
                }
            }
}

/* Whether a cell under box b holds a face of an object other than bit's */
static inline int occ_other(const occ_t *g, const float *b, uint64_t bit)
{
    int c0[3], c1[3];
    occ_cells(g, b, c0, c1);
    for (int z = c0[2]; z <= c1[2]; z++)
        for (int y = c0[1]; y <= c1[1]; y++)
            for (int x = c0[0]; x <= c1[0]; x++)
                if (g->mask[((size_t)z * GRID_R + (size_t)y) * GRID_R + (size_t)x] & ~bit) return 1;
    return 0;
}

/* triangle_intersections(V (3n,) f64, F (3m,) i64, objects (m,) i64 or None,
 *                        self, degenerate (m,) u8 or None, tree or None)
 *   -> (points bytes (k, 2, 3) f64, faces (k, 2) i64, keys (k, 2, 3) i64,
 *       (zero-length segments merged, pairs left unresolved))
 *
 * Pairs of faces of different objects (objects None: all object 0), and
 * with self also pairs of one object, but never two faces that share a
 * vertex, nor flagged degenerate faces.  A tree (face_tree) must be of a mesh of n
 * vertices and m faces: it is searched instead, with its own arrays.
 * Segments in order of (faces[0], faces[1]), faces[0] < faces[1].
 *
 * Without a tree, only candidates go into one: with up to KMAX objects
 * (and no self), the faces whose box meets another object's box and, in a
 * coarse grid, a cell where another object's faces are.  One pass over the
 * faces takes the objects' boxes and marks the grid, a second the
 * candidates' Morton keys.  Of the benchmark scene's 0.98M faces, 0.43M
 * meet another object's box and 0.06M pass the grid: the sort, the tree
 * and the join are then small.  The tree keeps no item boxes (leaf pairs
 * take their faces' boxes as they meet them): in a fresh process each page
 * of memory is a fault of some microseconds (3 us here).
 */
PyObject *lg_triangle_intersections(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 4, KMAX = 64 };
    PyObject *o[NB], *otree;
    int selfx;
    if (!PyArg_ParseTuple(args, "OOOpOO", &o[0], &o[1], &o[2], &selfx, &o[3], &otree)) return NULL;
    const tree_t *given = NULL;
    if (otree != Py_None && !(given = (const tree_t *)PyCapsule_GetPointer(otree, TREE_NAME))) return NULL;
    static const char *const names[NB] = {"vertices", "faces", "objects", "degenerate"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "dqqb", (1u << 2) | (1u << 3), names) < 0) return NULL;
    i64 n, m;
    if (mesh_sizes(&b[0], &b[1], "triangle_intersections", &n, &m) < 0) { release_buffers(b, NB); return NULL; }
    const char *bad = NULL;
    if (b[2].buf && b[2].len / 8 != m) bad = "triangle_intersections: objects must have one id a face";
    else if (b[3].buf && b[3].len != m) bad = "triangle_intersections: degenerate must have one flag a face";
    else if (given && (given->n != n || given->m != m))
        bad = "triangle_intersections: the tree is of another mesh (its vertex or face count differs)";
    if (bad) {
        PyErr_SetString(PyExc_ValueError, bad);
        release_buffers(b, NB);
        return NULL;
    }
    const double *V = given ? given->V : (const double *)b[0].buf;
    const i64 *F = given ? given->F : (const i64 *)b[1].buf;
    const i64 *objects = (const i64 *)b[2].buf;
    const unsigned char *deg = (const unsigned char *)b[3].buf;
    const int nt = nthreads_max();
    tree_t own;
    memset(&own, 0, sizeof own);
    join_t J;
    memset(&J, 0, sizeof J);
    J.self = selfx;
    J.deg = deg;
    J.objects = objects;
    out_t *outs = (out_t *)calloc((size_t)nt, sizeof(out_t));
    i64 *reg = (i64 *)calloc((size_t)2 * nt, sizeof(i64));
    float *obox = (float *)malloc((size_t)nt * KMAX * 6 * sizeof(float));
    /* where an object's box meets another's (pair boxes C[o][..]), and their bounds I[o] */
    typedef struct { float C[KMAX][KMAX][6], I[KMAX][6]; int nC[KMAX]; } pairbox_t;
    pairbox_t *pb = (pairbox_t *)calloc(1, sizeof(pairbox_t));
    seg_t *all = NULL;
    zseg_t *zall = NULL;
    i64 ns = 0, nz = 0, odd = 0;
    int err = 0;  /* 1 ids, 2 objects, 3 memory */
    PyObject *result = NULL;
    if (!outs || !reg || !obox || !pb) err = 3;

    Py_BEGIN_ALLOW_THREADS
    if (!err && objects) {
        int ob = 0;
        #pragma omp parallel for num_threads(nt) schedule(static) reduction(| : ob) if (m > 100000)
        for (i64 f = 0; f < m; f++) ob |= (uint64_t)objects[f] >= (uint64_t)INT32_MAX;
        if (ob) err = 2;
    }
    if (!err && given) {
        J.t = given;
    } else if (!err) {
        own.n = n; own.m = m; own.V = V; own.F = F;
        pick_origin(V, n, F, m, own.o);
        /* the grid over the vertices' box (one cell where it is flat or empty) */
        occ_t occ;
        double vlo[3] = {INFINITY, INFINITY, INFINITY}, vhi[3] = {-INFINITY, -INFINITY, -INFINITY};
        int use_grid = objects && !selfx;
        occ.mask = use_grid ? (uint64_t *)calloc((size_t)GRID_R * GRID_R * GRID_R, sizeof(uint64_t)) : NULL;
        if (use_grid && !occ.mask) err = 3;
        if (!err && use_grid) {
            double l0 = INFINITY, l1 = INFINITY, l2 = INFINITY, h0 = -INFINITY, h1 = -INFINITY, h2 = -INFINITY;
            #pragma omp parallel for num_threads(nt) schedule(static) reduction(min : l0, l1, l2) \
                reduction(max : h0, h1, h2) if (n > 100000)
            for (i64 v = 0; v < n; v++) {
                const double *p = V + 3 * v;
                if (!finite_point(p)) continue;
                l0 = p[0] < l0 ? p[0] : l0; l1 = p[1] < l1 ? p[1] : l1; l2 = p[2] < l2 ? p[2] : l2;
                h0 = p[0] > h0 ? p[0] : h0; h1 = p[1] > h1 ? p[1] : h1; h2 = p[2] > h2 ? p[2] : h2;
            }
            vlo[0] = l0; vlo[1] = l1; vlo[2] = l2; vhi[0] = h0; vhi[1] = h1; vhi[2] = h2;
            for (int a = 0; a < 3; a++) {
                double lo = vlo[a] - own.o[a], hi = vhi[a] - own.o[a];
                occ.lo[a] = lo <= hi ? (float)lo : 0.0f;
                double inv = hi > lo ? GRID_R / (hi - lo) : 0.0;
                occ.inv[a] = inv < 1e30 ? (float)inv : 1e30f;
            }
        }
        /* pass 1: the ids checked, the objects' boxes, the grid marked */
        int many = 0, badid = 0;
        for (i64 q = 0; q < (i64)nt * KMAX; q++)
            for (int a = 0; a < 3; a++) { obox[6 * q + a] = INFINITY; obox[6 * q + a + 3] = -INFINITY; }
        #pragma omp parallel num_threads(nt) reduction(| : many, badid)
        {
            float *mine = obox + 6 * KMAX * thread_num(), bx[6];
            #pragma omp for schedule(static)
            for (i64 f = 0; f < m; f++) {
                if (!ids_ok(F + 3 * f, n)) { badid = 1; continue; }
                if ((deg && deg[f]) || !face_box(V, F, f, own.o, bx)) continue;
                i64 ob = objects ? objects[f] : 0;
                if (ob >= KMAX) { many = 1; continue; }
                if (use_grid) occ_mark(&occ, bx, (uint64_t)1 << ob);
                float *d = mine + 6 * ob;
                for (int a = 0; a < 3; a++) {
                    if (bx[a] < d[a]) d[a] = bx[a];
                    if (bx[a + 3] > d[a + 3]) d[a + 3] = bx[a + 3];
                }
            }
        }
        if (badid) err = 1;
        int filter = !many && !selfx;
        float dom[6] = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
        for (int q = 1; q < nt; q++)
            for (int ob = 0; ob < KMAX; ob++)
                for (int a = 0; a < 3; a++) {
                    float *d = obox + 6 * ob, *s = obox + 6 * (KMAX * q + ob);
                    if (s[a] < d[a]) d[a] = s[a];
                    if (s[a + 3] > d[a + 3]) d[a + 3] = s[a + 3];
                }
        for (int ob = 0; ob < KMAX; ob++)
            for (int a = 0; a < 3; a++) {
                if (obox[6 * ob + a] < dom[a]) dom[a] = obox[6 * ob + a];
                if (obox[6 * ob + a + 3] > dom[a + 3]) dom[a + 3] = obox[6 * ob + a + 3];
            }
        if (filter) {
            for (int a = 0; a < 6; a++) dom[a] = a < 3 ? INFINITY : -INFINITY;
            for (int ob = 0; ob < KMAX; ob++) {
                for (int a = 0; a < 3; a++) { pb->I[ob][a] = INFINITY; pb->I[ob][a + 3] = -INFINITY; }
                if (!(obox[6 * ob] <= obox[6 * ob + 3])) continue;
                for (int p = 0; p < KMAX; p++) {
                    float c[6];
                    int empty = p == ob;
                    for (int a = 0; a < 3 && !empty; a++) {
                        c[a] = fmaxf(obox[6 * ob + a], obox[6 * p + a]);
                        c[a + 3] = fminf(obox[6 * ob + a + 3], obox[6 * p + a + 3]);
                        empty = !(c[a] <= c[a + 3]);
                    }
                    if (empty) continue;
                    memcpy(pb->C[ob][pb->nC[ob]++], c, sizeof c);
                    for (int a = 0; a < 3; a++) {
                        if (c[a] < pb->I[ob][a]) pb->I[ob][a] = c[a];
                        if (c[a + 3] > pb->I[ob][a + 3]) pb->I[ob][a + 3] = c[a + 3];
                        if (c[a] < dom[a]) dom[a] = c[a];
                        if (c[a + 3] > dom[a + 3]) dom[a + 3] = c[a + 3];
                    }
                }
            }
        }
        /* pass 2: the candidates' Morton keys, each thread in its block's
         * part of keys (the radix sort reads them there) */
        i64 *rlo = reg, *rn = reg + nt, k = 0;
        uint64_t *keys = NULL, *tmp = NULL;
        if (!err) {
            double dlo[3], scale[3];
            morton_domain(dom, dom + 3, dlo, scale);
            keys = (uint64_t *)malloc((size_t)(m + 1) * sizeof(uint64_t));
            tmp = (uint64_t *)malloc((size_t)(m + 1) * sizeof(uint64_t));
            if (!keys || !tmp) err = 3;
            else {
                #pragma omp parallel num_threads(nt)
                {
                    int q = thread_num();
                    i64 flo, fhi, w;
                    block(m, q, nt, &flo, &fhi);
                    w = flo;
                    float bx[6];
                    for (i64 f = flo; f < fhi; f++) {
                        if ((deg && deg[f]) || !face_box(V, F, f, own.o, bx)) continue;
                        if (filter) {
                            i64 ob = objects ? objects[f] : 0;
                            if (!pb->nC[ob] || !boxes_meet(bx, pb->I[ob])) continue;
                            int hit = 0;
                            for (int c = 0; c < pb->nC[ob] && !hit; c++) hit = boxes_meet(bx, pb->C[ob][c]);
                            if (!hit || (use_grid && !occ_other(&occ, bx, (uint64_t)1 << ob))) continue;
                        }
                        keys[w++] = morton_key(bx, dlo, scale, f);
                    }
                    rlo[q] = flo;
                    rn[q] = w - flo;
                }
                for (int q = 0; q < nt; q++) k += rn[q];
            }
        }
        free(occ.mask);
        if (!err && k > 0) {
            if (tree_build(&own, keys, tmp, rlo, rn, nt, 1, nt) < 0) err = 3;
        } else {
            free(keys); free(tmp);
        }
        J.t = &own;
    }
    if (!err && summarize(&J, nt) < 0) err = 3;
    if (!err && join(&J, outs, nt) < 0) err = 3;
    for (int q = 0; q < nt && !err; q++) {
        if (outs[q].failed) err = 3;
        ns += outs[q].ns; nz += outs[q].nz; odd += outs[q].odd;
    }
    if (!err) {
        all = (seg_t *)malloc((size_t)(ns + 1) * sizeof(seg_t));
        zall = (zseg_t *)malloc((size_t)(nz + 1) * sizeof(zseg_t));
        if (!all || !zall) err = 3;
    }
    if (!err) {
        i64 a = 0, z = 0;
        for (int q = 0; q < nt; q++) {
            if (outs[q].ns) memcpy(all + a, outs[q].s, (size_t)outs[q].ns * sizeof(seg_t));
            if (outs[q].nz) memcpy(zall + z, outs[q].z, (size_t)outs[q].nz * sizeof(zseg_t));
            a += outs[q].ns; z += outs[q].nz;
        }
        if (nz && merge_keys(V, F, zall, nz, all, ns) < 0) err = 3;
    }
    if (!err) {
        for (i64 q = 0; q < ns; q++) orient_segment(V, F, all + q);
        qsort(all, (size_t)ns, sizeof(seg_t), cmp_seg);
    }
    Py_END_ALLOW_THREADS

    if (!err) {
        PyObject *P = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(ns * 48));
        PyObject *Fo = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(ns * 16));
        PyObject *Ko = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(ns * 48));
        if (P && Fo && Ko) {
            double *pp = (double *)PyByteArray_AS_STRING(P);
            i64 *ff = (i64 *)PyByteArray_AS_STRING(Fo), *kk = (i64 *)PyByteArray_AS_STRING(Ko);
            for (i64 q = 0; q < ns; q++) {
                memcpy(pp + 6 * q, all[q].p, 6 * sizeof(double));
                memcpy(ff + 2 * q, all[q].f, 2 * sizeof(i64));
                memcpy(kk + 6 * q, all[q].k, 6 * sizeof(i64));
            }
            result = Py_BuildValue("NNN(LL)", P, Fo, Ko, (long long)nz, (long long)odd);
        } else {
            Py_XDECREF(P); Py_XDECREF(Fo); Py_XDECREF(Ko);
        }
    } else if (err == 1) {
        PyErr_SetString(PyExc_ValueError, "triangle_intersections: faces hold a vertex id out of range");
    } else if (err == 2) {
        PyErr_SetString(PyExc_ValueError, "triangle_intersections: objects must be ids in 0 .. 2**31 - 2");
    } else {
        PyErr_NoMemory();
    }
    if (outs)
        for (int q = 0; q < nt; q++) { free(outs[q].s); free(outs[q].z); }
    free(outs); free(all); free(zall); free(reg); free(obox); free(pb);
    for (int l = 0; l < MAXLEV; l++) free(J.obj[l]);
    tree_clear(&own);
    release_buffers(b, NB);
    return result;
}

/* ------------------------------------------------------------------------
 * Segment pierces.
 */
typedef struct { i64 seg; double t; i64 face; } pierce_t;

typedef struct { pierce_t *h; i64 n, cap; int failed; } pout_t;

static int push_pierce(pout_t *o, i64 seg, double t, i64 face)
{
    pierce_t *g = (pierce_t *)lg_grow(o->h, o->n, &o->cap, sizeof *g, 1024);
    if (!g) return -1;
    o->h = g;
    o->h[o->n].seg = seg;
    o->h[o->n].t = t;
    o->h[o->n++].face = face;
    return 0;
}

/* D(a, b, c, d) for the segment a -> b and a face edge c -> d, a zero broken
 * by moving the segment by eps (1, eta, eta^2): the sign of the first
 * non-zero coordinate of (b - a) x (c - d) */
static inline int segment_edge(const double *a, const double *b, const double *c, const double *d)
{
    int s = orient3d_sign(a, b, c, d);
    if (s) return s;
    ev_t u, v, w;
    ev_diff(b, a, &u);
    ev_diff(c, d, &v);
    ev_cross(&u, &v, &w);
    for (int k = 0; k < 3; k++)
        if ((s = exp_sign(w.n[k], w.c[k]))) return s;
    return 1;
}

/* Whether segment a -> b pierces face q (a and b strictly on two sides of
 * its plane, and its line through the triangle), and where (t) */
static inline int pierce(const double *a, const double *b, const double *const *q, double *t)
{
    int sa, sb;
    double va = plane_value(q[0], q[1], q[2], a, &sa);
    if (sa == 0) return 0;
    double vb = plane_value(q[0], q[1], q[2], b, &sb);
    if (sb != -sa) return 0;
    int s0 = segment_edge(a, b, q[0], q[1]);
    if (segment_edge(a, b, q[1], q[2]) != s0 || segment_edge(a, b, q[2], q[0]) != s0) return 0;
    double x = va / (va - vb);
    /* strictly inside (0, 1), as the exact crossing is */
    if (!(x > 0.0)) x = DBL_MIN;
    if (!(x < 1.0)) x = 1.0 - DBL_EPSILON / 2;
    *t = x;
    return 1;
}

/* a segment (relative to the tree's origin): its box, start, direction and
 * the direction's inverse (0 on an axis it does not move along) */
typedef struct { float lo[3], hi[3]; double p0[3], dir[3], inv[3]; int slab; } seg_box_t;

/* Whether the segment meets box x: the boxes (the segment's rounded
 * outwards to float32), then, for a segment long beside the faces, the slab
 * test, with slack for its rounding (a box passed by mistake costs a test,
 * never an answer).  A short segment's box is about as selective: the slab
 * test rejected 0.5 % more boxes for mesh edges, and cost more than that. */
static inline int meets(const seg_box_t *s, const float *x)
{
    /* (all six compares, one branch: their outcomes are a coin toss, and a
     * mispredicted branch each cost more than the compares) */
    int out = (s->lo[0] > x[3]) | (s->hi[0] < x[0]) | (s->lo[1] > x[4]) | (s->hi[1] < x[1]) | (s->lo[2] > x[5]) |
              (s->hi[2] < x[2]);
    if (out) return 0;
    if (!s->slab) return 1;
    double tn = 0.0, tf = 1.0;
    for (int q = 0; q < 3; q++) {
        if (s->dir[q] == 0.0) continue;
        double u0 = (x[q] - s->p0[q]) * s->inv[q], u1 = (x[q + 3] - s->p0[q]) * s->inv[q];
        if (u0 > u1) { double w = u0; u0 = u1; u1 = w; }
        if (u0 > tn) tn = u0;
        if (u1 < tf) tf = u1;
    }
    return tn <= tf + 1e-9;
}

static int cmp_hit(const void *a, const void *b)
{
    const pierce_t *x = (const pierce_t *)a, *y = (const pierce_t *)b;
    if (x->seg != y->seg) return x->seg < y->seg ? -1 : 1;
    if (x->t != y->t) return x->t < y->t ? -1 : 1;
    return (x->face > y->face) - (x->face < y->face);
}

/* segment_pierces(tree, A (3k,) f64, B (3k,) f64, own (2k,) i64)
 *   -> (seg bytes i64, t f64, face i64), ordered by (seg, t)
 *
 * Where segment A[i] -> B[i] passes through a face of the tree, strictly
 * between its ends: not through own[i] (the faces it lies on, -1 for none)
 * nor a face that shares a vertex with them (its ends are computed points
 * on their edges, a rounding away from those neighbours' planes).
 * Segments with a coordinate beyond LIMIT have none.
 */
PyObject *lg_segment_pierces(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 3 };
    PyObject *o[NB], *otree;
    if (!PyArg_ParseTuple(args, "OOOO", &otree, &o[0], &o[1], &o[2])) return NULL;
    const tree_t *t = (const tree_t *)PyCapsule_GetPointer(otree, TREE_NAME);
    if (!t) return NULL;
    static const char *const names[NB] = {"a", "b", "own"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "ddq", 0, names) < 0) return NULL;
    i64 k = (i64)(b[0].len / 24);
    if (b[0].len % 24 || b[1].len != b[0].len || b[2].len / 16 != k || b[2].len % 16) {
        PyErr_SetString(PyExc_ValueError, "segment_pierces: a and b must hold 3 coordinates a segment, own 2 faces");
        release_buffers(b, NB);
        return NULL;
    }
    const double *A = (const double *)b[0].buf, *B = (const double *)b[1].buf;
    const i64 *own = (const i64 *)b[2].buf;
    const int nt = nthreads_max();
    pout_t *outs = (pout_t *)calloc((size_t)nt, sizeof(pout_t));
    int err = outs ? 0 : 3, badown = 0;
    i64 total = 0;
    PyObject *result = NULL;
    pierce_t *hits = NULL;
    const i64 m = t->m;

    Py_BEGIN_ALLOW_THREADS
    if (!err) {
        #pragma omp parallel for num_threads(nt) schedule(static) reduction(| : badown) if (k > 100000)
        for (i64 i = 0; i < 2 * k; i++) badown |= own[i] < -1 || own[i] >= m;
        if (badown) err = 1;
    }
    /* Many segments go in the Morton order of their midpoints: a query
     * walks the tree where the one before it did, in cache (segments in a
     * random order took 4.8 us each, in the mesh's order 1.2 us, on the
     * 1.3M-face sphere); the few hits are put back in order at the end. */
    uint64_t *keys = NULL, *tmp = NULL;
    const uint64_t *order = NULL;
    if (!err && t->nlev > 0 && k >= 8192 && k < ((i64)1 << 31)) {  /* (the key holds the index in 32 bits) */
        keys = (uint64_t *)malloc((size_t)k * sizeof(uint64_t));
        tmp = (uint64_t *)malloc((size_t)k * sizeof(uint64_t));
        i64 *reg = (i64 *)malloc((size_t)2 * nt * sizeof(i64));
        if (keys && tmp && reg) {
            float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
            for (i64 s = 0; s < k; s += 1 + k / 4096)  /* (a sample bounds the domain: codes clamp) */
                if (finite_point(A + 3 * s) && finite_point(B + 3 * s))
                    for (int q = 0; q < 3; q++) {
                        float c = (float)(0.5 * (A[3 * s + q] + B[3 * s + q]) - t->o[q]);
                        if (c < lo[q]) lo[q] = c;
                        if (c > hi[q]) hi[q] = c;
                    }
            double dlo[3], scale[3];
            morton_domain(lo, hi, dlo, scale);
            #pragma omp parallel for num_threads(nt) schedule(static)
            for (i64 s = 0; s < k; s++) {
                float c[6];
                for (int q = 0; q < 3; q++)
                    c[q] = c[q + 3] = finite_point(A + 3 * s) && finite_point(B + 3 * s)
                                          ? (float)(0.5 * (A[3 * s + q] + B[3 * s + q]) - t->o[q]) : 0.0f;
                keys[s] = morton_key(c, dlo, scale, s);
            }
            for (int q = 0; q < nt; q++) {
                i64 hi2;
                block(k, q, nt, &reg[q], &hi2);
                reg[nt + q] = hi2 - reg[q];
            }
            order = radix_sort(keys, tmp, reg, reg + nt, nt, k, nt);
        }
        free(reg);
        if (!order) err = 3;
    }
    if (!err && t->nlev > 0) {
        const int top = t->nlev - 1;
        const double long_seg = 4.0 * (double)t->item_extent;
        #pragma omp parallel num_threads(nt) if (k > 2000)
        {
            pout_t *out = &outs[thread_num()];
            struct { int l; i64 j; } st[MAXLEV * FAN + FAN];
            #pragma omp for schedule(static)
            for (i64 r = 0; r < k; r++) {
                if (out->failed) continue;
                const i64 s = order ? (i64)(order[r] & 0xffffffffu) : r;
                if (order && r + 16 < k) {
                    /* (in Morton order the segments' rows are read at random: 15 % of the time
                     * went to waiting for them) */
                    i64 ahead = (i64)(order[r + 16] & 0xffffffffu);
                    LG_PREFETCH(A + 3 * ahead);
                    LG_PREFETCH(B + 3 * ahead);
                    LG_PREFETCH(own + 2 * ahead);
                }
                const double *a = A + 3 * s, *bb = B + 3 * s;
                if (!finite_point(a) || !finite_point(bb)) continue;
                /* the segment relative to the tree's origin, as its boxes */
                seg_box_t sb;
                double len = 0.0;
                for (int q = 0; q < 3; q++) {
                    double p1 = bb[q] - t->o[q];
                    sb.p0[q] = a[q] - t->o[q];
                    sb.lo[q] = f_down(sb.p0[q] < p1 ? sb.p0[q] : p1);
                    sb.hi[q] = f_up(sb.p0[q] < p1 ? p1 : sb.p0[q]);
                    sb.dir[q] = p1 - sb.p0[q];
                    sb.inv[q] = sb.dir[q] != 0.0 ? 1.0 / sb.dir[q] : 0.0;
                    if (fabs(sb.dir[q]) > len) len = fabs(sb.dir[q]);
                }
                sb.slab = len > long_seg;
                i64 ex[2] = {own[2 * s], own[2 * s + 1]}, exv[6];
                int nexv = 0;
                for (int q = 0; q < 2; q++)
                    if (ex[q] >= 0)
                        for (int c = 0; c < 3; c++) exv[nexv++] = t->F[3 * ex[q] + c];
                i64 first = out->n;
                /* the stack holds nodes whose box the segment meets */
                int sp = 0;
                if (meets(&sb, t->box[top])) { st[sp].l = top; st[sp++].j = 0; }
                while (sp > 0 && !out->failed) {
                    int l = st[--sp].l;
                    i64 j = st[sp].j;
                    i64 c0 = l == 0 ? j : t->first[l][j], c1 = l == 0 ? j + 1 : t->first[l][j + 1];
                    int cl = l == 0 ? 0 : l - 1;
                    for (i64 c = c0; c < c1; c++) {
                        if (l > 0 && !meets(&sb, t->box[cl] + 6 * c)) continue;
                        if (cl > 0) { st[sp].l = cl; st[sp++].j = c; continue; }
                        i64 f = t->face[c];
                        if (f == ex[0] || f == ex[1]) continue;
                        const i64 *fv = t->F + 3 * f;
                        if (!ids_ok(fv, t->n)) continue;  /* (the arrays changed since the build) */
                        int near = 0;
                        for (int q = 0; q < nexv && !near; q++)
                            near = fv[0] == exv[q] || fv[1] == exv[q] || fv[2] == exv[q];
                        if (near) continue;
                        const double *q3[3] = {t->V + 3 * fv[0], t->V + 3 * fv[1], t->V + 3 * fv[2]};
                        double tt;
                        if (pierce(a, bb, q3, &tt) && push_pierce(out, s, tt, f) < 0) { out->failed = 1; break; }
                    }
                }
                if (!order && out->n - first > 1)
                    qsort(out->h + first, (size_t)(out->n - first), sizeof(pierce_t), cmp_hit);
            }
        }
        for (int q = 0; q < nt; q++) {
            if (outs[q].failed) err = 3;
            total += outs[q].n;
        }
    }
    int sorted = order != NULL;
    free(keys); free(tmp);  /* (order is one of them) */
    keys = tmp = NULL;
    order = NULL;
    /* the hits joined (static blocks go to the threads in order), and, when
     * the segments went in Morton order, sorted back */
    if (!err) {
        hits = (pierce_t *)malloc((size_t)(total + 1) * sizeof(pierce_t));
        if (!hits) err = 3;
    }
    if (!err) {
        i64 w = 0;
        for (int q = 0; q < nt; q++) {
            if (outs[q].n) memcpy(hits + w, outs[q].h, (size_t)outs[q].n * sizeof(pierce_t));
            w += outs[q].n;
        }
        if (sorted) qsort(hits, (size_t)total, sizeof(pierce_t), cmp_hit);
    }
    Py_END_ALLOW_THREADS

    if (!err) {
        PyObject *So = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(total * 8));
        PyObject *To = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(total * 8));
        PyObject *Fo = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(total * 8));
        if (So && To && Fo) {
            i64 *ss = (i64 *)PyByteArray_AS_STRING(So), *ff = (i64 *)PyByteArray_AS_STRING(Fo);
            double *tt = (double *)PyByteArray_AS_STRING(To);
            for (i64 w = 0; w < total; w++) {
                ss[w] = hits[w].seg;
                tt[w] = hits[w].t;
                ff[w] = hits[w].face;
            }
            result = Py_BuildValue("NNN", So, To, Fo);
        } else {
            Py_XDECREF(So); Py_XDECREF(To); Py_XDECREF(Fo);
        }
    } else if (err == 1) {
        PyErr_SetString(PyExc_ValueError, "segment_pierces: own must hold face ids in -1 .. n_faces - 1");
    } else {
        PyErr_NoMemory();
    }
    if (outs)
        for (int q = 0; q < nt; q++) free(outs[q].h);
    free(outs); free(hits);
    release_buffers(b, NB);
    return result;
}
