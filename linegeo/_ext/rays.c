/*
 * linegeo._rays: quantitative invisibility by Embree, counted in one
 * traversal per ray.
 *
 * Why not embreex's Python API: its TriangleMesh and BVH took 0.95 s for
 * 1.3M faces in benchmarks/bench_rays.py (0.19 s here), and it returns
 * only the first hit, so counting the surfaces in front of a point took one
 * Python round trip per surface.  Here the mesh
 * goes into Embree's own buffers in one pass, and an occlusion query with a
 * filter callback sees every hit along the ray: the callback drops the faces
 * a point lies on and edge-on faces, and stops the traversal at the first
 * counted hit when only visible-or-hidden is asked.  Rays run on OpenMP
 * threads with the GIL released.
 *
 * The Embree library is the one embreex ships (its wheel also carries the
 * headers we compile against); it is opened at run time (dlopen, or
 * LoadLibrary on Windows: platform.h) from the path Python finds
 * (linegeo/rays.py), so nothing links against its hashed file name.
 */
#include "buffers.h"
#include "platform.h"
#include <math.h>
#include <string.h>
#include <embree4/rtcore.h>

/* Embree entry points, looked up once by load() (__typeof__: gcc, clang,
 * and MSVC from Visual Studio 2022 17.9 on) */
static struct {
    __typeof__(rtcNewDevice) *newDevice;
    __typeof__(rtcGetDeviceError) *getDeviceError;
    __typeof__(rtcNewScene) *newScene;
    __typeof__(rtcSetSceneFlags) *setSceneFlags;
    __typeof__(rtcSetSceneBuildQuality) *setSceneBuildQuality;
    __typeof__(rtcNewGeometry) *newGeometry;
    __typeof__(rtcSetNewGeometryBuffer) *setNewGeometryBuffer;
    __typeof__(rtcSetGeometryBuildQuality) *setGeometryBuildQuality;
    __typeof__(rtcCommitGeometry) *commitGeometry;
    __typeof__(rtcAttachGeometry) *attachGeometry;
    __typeof__(rtcReleaseGeometry) *releaseGeometry;
    __typeof__(rtcCommitScene) *commitScene;
    __typeof__(rtcReleaseScene) *releaseScene;
    __typeof__(rtcOccluded1) *occluded1;
    __typeof__(rtcIntersect1) *intersect1;
} E;

static RTCDevice device = NULL;

/* load(path): open the Embree library and create the device. */
static PyObject *load(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    const char *path;
    if (!PyArg_ParseTuple(args, "s", &path))
        return NULL;
    if (device)
        Py_RETURN_NONE;
    lg_lib lib = lg_lib_open(path);
    if (!lib) {
        char why[512];
        PyErr_Format(PyExc_OSError, "cannot open Embree (%s)", lg_lib_error(why, sizeof why));
        return NULL;
    }
#define SYM(field, name)                                                            \
    if (!(*(void **)&E.field = lg_lib_symbol(lib, name))) {                         \
        PyErr_Format(PyExc_OSError, "Embree library %s lacks %s", path, name);     \
        return NULL;                                                                \
    }
    SYM(newDevice, "rtcNewDevice")
    SYM(getDeviceError, "rtcGetDeviceError")
    SYM(newScene, "rtcNewScene")
    SYM(setSceneFlags, "rtcSetSceneFlags")
    SYM(setSceneBuildQuality, "rtcSetSceneBuildQuality")
    SYM(newGeometry, "rtcNewGeometry")
    SYM(setNewGeometryBuffer, "rtcSetNewGeometryBuffer")
    SYM(setGeometryBuildQuality, "rtcSetGeometryBuildQuality")
    SYM(commitGeometry, "rtcCommitGeometry")
    SYM(attachGeometry, "rtcAttachGeometry")
    SYM(releaseGeometry, "rtcReleaseGeometry")
    SYM(commitScene, "rtcCommitScene")
    SYM(releaseScene, "rtcReleaseScene")
    SYM(occluded1, "rtcOccluded1")
    SYM(intersect1, "rtcIntersect1")
#undef SYM
    device = E.newDevice(NULL);
    if (!device) {
        PyErr_SetString(PyExc_OSError, "Embree could not create a device");
        return NULL;
    }
    Py_RETURN_NONE;
}

/* A scene, and the model face id of each of its triangles when it holds
 * only some of the model's faces (NULL: all, in order). */
typedef struct {
    RTCScene scene;
    i64 *ids;
} scene_t;

static void scene_free(PyObject *capsule)
{
    scene_t *sc = (scene_t *)PyCapsule_GetPointer(capsule, "linegeo.embree");
    if (!sc)
        return;
    E.releaseScene(sc->scene);
    free(sc->ids);
    free(sc);
}

/* scene(V (3n,) f64, F (3m,) i64, ids (m,) i64 or None, cx, cy, cz, scale, quality, robust) -> capsule
 *
 * Vertices go in as float32 after (v - centre) * scale, so the unit box
 * keeps the precision the model has.  ids, when F is a subset of the
 * model's faces, gives each one's model face id (hits report those, so the
 * faces a ray excludes stay model ids).  quality is Embree's build
 * quality; robust asks for watertight ray-triangle tests.
 */
static PyObject *scene(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    PyObject *vo, *fo, *io;
    double cx, cy, cz, s;
    int quality, robust;
    if (!PyArg_ParseTuple(args, "OOOddddii", &vo, &fo, &io, &cx, &cy, &cz, &s, &quality, &robust))
        return NULL;
    if (!device) {
        PyErr_SetString(PyExc_RuntimeError, "Embree is not loaded");
        return NULL;
    }
    Py_buffer vb, fb;
    if (get_f64(vo, &vb, 0, "vertices") < 0)
        return NULL;
    if (get_i64(fo, &fb, 0, "faces") < 0) {
        PyBuffer_Release(&vb);
        return NULL;
    }
    const double *V = (const double *)vb.buf;
    const i64 *F = (const i64 *)fb.buf;
    i64 n = vb.len / 24, m = fb.len / 24;
    i64 *ids = NULL;
    /* Embree takes 32-bit indices and counts; its build qualities are 0..2
     * (it throws a C++ exception at another); the vertices go in as
     * (v - centre) * scale.  The face ids are checked here rather than left
     * to Embree's own check (which drops such a triangle). */
    const char *bad = NULL;
    if (n > (i64)UINT32_MAX || m > (i64)UINT32_MAX) bad = "scene: more than 2**32 - 1 vertices or faces";
    else if (quality < RTC_BUILD_QUALITY_LOW || quality > RTC_BUILD_QUALITY_HIGH) bad = "scene: quality must be 0, 1 or 2";
    else if (!(isfinite(cx) && isfinite(cy) && isfinite(cz) && isfinite(s) && s > 0))
        bad = "scene: the centre must be finite and the scale finite and positive";
    for (i64 j = 0; !bad && j < 3 * m; j++)
        if ((uint64_t)F[j] >= (uint64_t)n) bad = "scene: faces hold a vertex id out of range";
    if (bad) {
        PyBuffer_Release(&vb); PyBuffer_Release(&fb);
        PyErr_SetString(PyExc_ValueError, bad);
        return NULL;
    }
    if (io != Py_None) {
        Py_buffer ib;
        if (get_i64(io, &ib, 0, "ids") < 0) {
            PyBuffer_Release(&vb); PyBuffer_Release(&fb);
            return NULL;
        }
        ids = (i64 *)malloc((size_t)(m + 1) * sizeof(i64));
        if (ids && ib.len / 8 >= m)
            memcpy(ids, ib.buf, (size_t)m * sizeof(i64));
        int short_ids = ib.len / 8 < m;
        PyBuffer_Release(&ib);
        if (!ids || short_ids) {
            free(ids);
            PyBuffer_Release(&vb); PyBuffer_Release(&fb);
            if (short_ids) { PyErr_SetString(PyExc_ValueError, "scene: fewer ids than faces"); return NULL; }
            return PyErr_NoMemory();
        }
    }
    RTCScene sc = NULL;
    RTCGeometry g = NULL;
    const char *fail = NULL;

    Py_BEGIN_ALLOW_THREADS
    sc = E.newScene(device);
    g = sc ? E.newGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE) : NULL;
    if (!g) {
        fail = "Embree could not create the scene";
    } else {
        E.setSceneFlags(sc, RTC_SCENE_FLAG_FILTER_FUNCTION_IN_ARGUMENTS | (robust ? RTC_SCENE_FLAG_ROBUST : 0));
        E.setSceneBuildQuality(sc, (enum RTCBuildQuality)quality);
        E.setGeometryBuildQuality(g, (enum RTCBuildQuality)quality);
        float *vbuf = (float *)E.setNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                      3 * sizeof(float), (size_t)n);
        unsigned *ibuf = (unsigned *)E.setNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), (size_t)m);
        if (!vbuf || !ibuf) {
            fail = "Embree could not allocate the mesh buffers";
        } else {
            #pragma omp parallel for schedule(static)
            for (i64 i = 0; i < n; i++) {
                vbuf[3 * i] = (float)((V[3 * i] - cx) * s);
                vbuf[3 * i + 1] = (float)((V[3 * i + 1] - cy) * s);
                vbuf[3 * i + 2] = (float)((V[3 * i + 2] - cz) * s);
            }
            #pragma omp parallel for schedule(static)
            for (i64 i = 0; i < 3 * m; i++)
                ibuf[i] = (unsigned)F[i];
            E.commitGeometry(g);
            E.attachGeometry(sc, g);
            E.commitScene(sc);
            if (E.getDeviceError(device) != RTC_ERROR_NONE)
                fail = "Embree could not build the scene (out of memory?)";
        }
    }
    if (g)
        E.releaseGeometry(g);
    if (fail && sc) {
        E.releaseScene(sc);
        sc = NULL;
    }
    Py_END_ALLOW_THREADS

    PyBuffer_Release(&vb);
    PyBuffer_Release(&fb);
    scene_t *out = fail ? NULL : (scene_t *)malloc(sizeof(scene_t));
    if (!out) {
        if (sc) E.releaseScene(sc);
        free(ids);
        PyErr_SetString(PyExc_MemoryError, fail ? fail : "out of memory");
        return NULL;
    }
    out->scene = sc;
    out->ids = ids;
    PyObject *cap = PyCapsule_New(out, "linegeo.embree", scene_free);
    if (!cap) { E.releaseScene(sc); free(ids); free(out); }
    return cap;
}

/* Hits a query keeps for counting; a ray with more stops there. */
#define HIT_CAP 128

typedef struct {
    struct RTCRayQueryContext ctx; /* first: Embree hands this pointer back */
    const i64 *ids;                /* model face id of each triangle, or NULL */
    const i64 *exclude;            /* faces not to count, -1 padded */
    int k;
    float near;                    /* hits nearer than this do not count */
    float graze;                   /* |cos| between ray and face below this: edge-on */
    float touch;                   /* plane distance of a face through the point */
    float dx, dy, dz;              /* the unit ray direction */
    int stop_at;                   /* counted hits that end the traversal */
    int n;
    float t[HIT_CAP];              /* distances of the counted hits */
} Query;

/* Filter callback: decide whether a hit is a surface in front of the point.
 * Rejected hits (valid = 0) let the traversal go on; an accepted one ends an
 * occlusion query. */
static void count_hit(const struct RTCFilterFunctionNArguments *a)
{
    Query *q = (Query *)a->context;
    const unsigned N = a->N;
    const float *ray = (const float *)a->ray, *hit = (const float *)a->hit;
    for (unsigned i = 0; i < N; i++) {
        if (a->valid[i] == 0)
            continue;
        float t = ray[8 * N + i]; /* the candidate's distance, during the callback */
        i64 prim = (i64)((const unsigned *)a->hit)[5 * N + i];
        if (q->ids)
            prim = q->ids[prim];
        int counted = t >= q->near;
        for (int j = 0; counted && j < q->k; j++)
            if (q->exclude[j] == prim)
                counted = 0;
        if (counted) {
            /* |cos| between ray and face: below graze, the face is edge-on;
             * t |cos| is the point's distance from the face's plane, and a
             * face whose plane passes through the point (a coincident copy
             * of its own faces) is not in front of it, however far along a
             * grazing ray float32 puts the hit */
            float nx = hit[i], ny = hit[N + i], nz = hit[2 * N + i];
            float c = fabsf(nx * q->dx + ny * q->dy + nz * q->dz) / sqrtf(nx * nx + ny * ny + nz * nz);
            counted = c > q->graze && t * c > q->touch;
        }
        if (counted && q->n < HIT_CAP)
            q->t[q->n++] = t;
        if (!counted || q->n < q->stop_at)
            a->valid[i] = 0;
    }
}

/* occluders(scene, P (3R,), exclude (kR,), k, near (R,) or None, cam (7,), persp,
 *           cx, cy, cz, scale, limit, step, touch, graze, qi out (R,))
 *
 * For each point P (model units): the number of faces crossed by the ray
 * towards the eye of cam = (eye, forward, zmin), up to limit.  The ray
 * goes to the eye (persp) or against forward over the depth (orthographic);
 * a point whose depth (P - eye) . forward is not above zmin is behind the
 * eye and gets limit.  Made here, per ray, the rays cost no (R, 3)
 * temporaries: on a rough mesh there are ten million of them
 * (benchmarks/bench_rays.py's rays_to_eye makes the same rays in numpy).  Hits closer together
 * than step (scene units) along a ray are one surface (a ray through an
 * edge meets both of its faces); faces whose plane passes within touch of
 * the point are surfaces through it, not in front; faces at less than
 * graze |cos| to the ray are seen edge-on and do not count.
 */
static PyObject *occluders(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 5 };
    PyObject *so, *o[NB];
    int k, limit, persp;
    double cx, cy, cz, s, step, touch, graze;
    if (!PyArg_ParseTuple(args, "OOOiOOpddddidddO", &so, &o[0], &o[1], &k, &o[2], &o[3], &persp, &cx, &cy, &cz,
                          &s, &limit, &step, &touch, &graze, &o[4]))
        return NULL;
    const scene_t *st = (const scene_t *)PyCapsule_GetPointer(so, "linegeo.embree");
    if (!st)
        return NULL;
    RTCScene sc = st->scene;
    static const char *const names[NB] = {"points", "exclude", "near", "cam", "qi"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "dqddQ", 1u << 2, names) < 0)
        return NULL;
    const double *P = (const double *)b[0].buf, *near = (const double *)b[2].buf;
    const i64 *ex = (const i64 *)b[1].buf;
    i64 *qi = (i64 *)b[4].buf;
    i64 R = b[4].len / 8;
    if (limit < 1)
        limit = 1;
    /* (k R by a division: the product may overflow) */
    if (k < 0 || b[0].len / 24 < R || (k && b[1].len / 8 / k < R) || (near && b[2].len / 8 < R) || b[3].len / 8 < 7) {
        PyErr_SetString(PyExc_ValueError, "occluders: buffers too small");
        release_buffers(b, NB);
        return NULL;
    }
    if (!(isfinite(cx) && isfinite(cy) && isfinite(cz) && isfinite(s))) {
        PyErr_SetString(PyExc_ValueError, "occluders: the scene's centre and scale must be finite");
        release_buffers(b, NB);
        return NULL;
    }
    double cam[7];
    memcpy(cam, b[3].buf, sizeof cam);

    Py_BEGIN_ALLOW_THREADS
    #pragma omp parallel
    {
        Query q;
        struct RTCOccludedArguments oa;
        rtcInitOccludedArguments(&oa);
        oa.flags = RTC_RAY_QUERY_FLAG_INCOHERENT | RTC_RAY_QUERY_FLAG_INVOKE_ARGUMENT_FILTER;
        oa.context = &q.ctx;
        oa.filter = count_hit;
        rtcInitRayQueryContext(&q.ctx);
        q.k = k;
        q.ids = st->ids;
        q.graze = (float)graze;
        q.touch = (float)touch;
        q.stop_at = limit == 1 ? 1 : HIT_CAP;
        #pragma omp for schedule(dynamic, 512)
        for (i64 r = 0; r < R; r++) {
            struct RTCRay ray;
            const double *p = P + 3 * r;
            double tx = cam[0] - p[0], ty = cam[1] - p[1], tz = cam[2] - p[2];
            double depth = -(tx * cam[3] + ty * cam[4] + tz * cam[5]);
            double dx, dy, dz, far;
            if (persp) {
                far = sqrt(tx * tx + ty * ty + tz * tz);
                dx = tx / far; dy = ty / far; dz = tz / far;
            } else {
                far = depth;
                dx = -cam[3]; dy = -cam[4]; dz = -cam[5];
            }
            if (!(depth > cam[6]) || !(far > 0) || !isfinite(dx) || !isfinite(dy) || !isfinite(dz)) {
                qi[r] = limit;  /* behind the eye: not seen */
                continue;
            }
            ray.org_x = (float)((p[0] - cx) * s);
            ray.org_y = (float)((p[1] - cy) * s);
            ray.org_z = (float)((p[2] - cz) * s);
            ray.tfar = (float)(far * s);
            /* a ray float32 cannot hold (a point beyond its range in scene
             * units) is not given to Embree, which wants finite rays: it is
             * not seen, as behind the eye */
            if (!(isfinite(ray.org_x) && isfinite(ray.org_y) && isfinite(ray.org_z) && ray.tfar >= 0)) {
                qi[r] = limit;
                continue;
            }
            ray.dir_x = q.dx = (float)dx;
            ray.dir_y = q.dy = (float)dy;
            ray.dir_z = q.dz = (float)dz;
            ray.tnear = 0.0f;
            ray.time = 0.0f;
            ray.mask = 0xFFFFFFFFu;
            ray.id = 0;
            ray.flags = 0;
            q.exclude = ex + (i64)k * r;
            q.near = near ? (float)(near[r] * s) : -INFINITY;
            q.n = 0;
            E.occluded1(sc, &ray, &oa);
            /* insertion sort of the few hits, then count those that are
             * more than a step beyond the last one counted */
            for (int a = 1; a < q.n; a++) {
                float v = q.t[a];
                int c = a - 1;
                while (c >= 0 && q.t[c] > v) { q.t[c + 1] = q.t[c]; c--; }
                q.t[c + 1] = v;
            }
            int c = 0;
            float last = -INFINITY;
            for (int a = 0; a < q.n && c < limit; a++)
                if (q.t[a] > last + (float)step) { c++; last = q.t[a]; }
            qi[r] = c;
        }
    }
    Py_END_ALLOW_THREADS

    release_buffers(b, NB);
    Py_RETURN_NONE;
}

/* first_hits(scene, origins (3R,) f64, directions (3R,) f64, cx, cy, cz, scale, face out (R,) i64, t out (R,) f64)
 *
 * The first face each ray meets (model face id; -1 for none) and its
 * distance along the ray (model units, in the directions' units; inf for
 * none).  The planar map asks what each image region shows with these: a
 * few rays a view, so no filter and no threads.
 */
static PyObject *first_hits(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    enum { NB = 4 };
    PyObject *so, *o[NB];
    double cx, cy, cz, s;
    if (!PyArg_ParseTuple(args, "OOOddddOO", &so, &o[0], &o[1], &cx, &cy, &cz, &s, &o[2], &o[3]))
        return NULL;
    const scene_t *st = (const scene_t *)PyCapsule_GetPointer(so, "linegeo.embree");
    if (!st)
        return NULL;
    static const char *const names[NB] = {"origins", "directions", "face", "t"};
    Py_buffer b[NB];
    if (get_buffers(o, b, NB, "ddQD", 0, names) < 0)
        return NULL;
    const double *P = (const double *)b[0].buf, *D = (const double *)b[1].buf;
    i64 *face = (i64 *)b[2].buf;
    double *tout = (double *)b[3].buf;
    i64 R = b[2].len / 8;
    if (b[0].len / 24 < R || b[1].len / 24 < R || b[3].len / 8 < R) {
        PyErr_SetString(PyExc_ValueError, "first_hits: buffers too small");
        release_buffers(b, NB);
        return NULL;
    }
    if (!(isfinite(cx) && isfinite(cy) && isfinite(cz) && isfinite(s) && s > 0)) {
        PyErr_SetString(PyExc_ValueError, "first_hits: the scene's centre and scale must be finite, the scale > 0");
        release_buffers(b, NB);
        return NULL;
    }
    Py_BEGIN_ALLOW_THREADS
    struct RTCIntersectArguments ia;
    rtcInitIntersectArguments(&ia);
    for (i64 r = 0; r < R; r++) {
        const double *p = P + 3 * r, *d = D + 3 * r;
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        struct RTCRayHit rh;
        rh.ray.org_x = (float)((p[0] - cx) * s);
        rh.ray.org_y = (float)((p[1] - cy) * s);
        rh.ray.org_z = (float)((p[2] - cz) * s);
        rh.ray.dir_x = (float)(d[0] / n);
        rh.ray.dir_y = (float)(d[1] / n);
        rh.ray.dir_z = (float)(d[2] / n);
        face[r] = -1;
        tout[r] = INFINITY;
        /* Embree wants finite rays with a direction: others meet nothing */
        if (!(n > 0) || !isfinite(rh.ray.org_x) || !isfinite(rh.ray.org_y) || !isfinite(rh.ray.org_z)
            || !isfinite(rh.ray.dir_x) || !isfinite(rh.ray.dir_y) || !isfinite(rh.ray.dir_z))
            continue;
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = INFINITY;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        E.intersect1(st->scene, &rh, &ia);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
            continue;
        i64 prim = (i64)rh.hit.primID;
        face[r] = st->ids ? st->ids[prim] : prim;
        tout[r] = (double)rh.ray.tfar / s;
    }
    Py_END_ALLOW_THREADS
    release_buffers(b, NB);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"load", load, METH_VARARGS, "Open the Embree library at a path and create the device."},
    {"scene", scene, METH_VARARGS, "Build an Embree scene of a triangle mesh."},
    {"occluders", occluders, METH_VARARGS, "Count the faces between points and the eye."},
    {"first_hits", first_hits, METH_VARARGS, "The first face each ray meets, and its distance."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_rays",
    .m_size = -1,
    .m_methods = methods,
};

PyMODINIT_FUNC PyInit__rays(void) { return PyModule_Create(&module); }
