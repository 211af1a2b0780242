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
 * headers we compile against); it is opened with dlopen at run time from the
 * path Python finds, so nothing links against its hashed file name.
 */
#include "buffers.h"
#include <dlfcn.h>
#include <math.h>
#include <string.h>
#include <embree4/rtcore.h>

/* Embree entry points, looked up once by load() */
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
} E;

static RTCDevice device = NULL;

/* load(path): open the Embree library and create the device. */
static PyObject *load(PyObject *self, PyObject *args)
{
    const char *path;
    if (!PyArg_ParseTuple(args, "s", &path))
        return NULL;
    if (device)
        Py_RETURN_NONE;
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        PyErr_Format(PyExc_OSError, "cannot open Embree (%s)", dlerror());
        return NULL;
    }
#define SYM(field, name)                                                            \
    if (!(*(void **)&E.field = dlsym(lib, name))) {                                 \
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

/* occluders(scene, P (3R,), D (3R,) or None, dist (R,) or None, exclude (kR,), k,
 *           near (R,) or None, cam (7,), persp, cx, cy, cz, scale, limit, step, touch,
 *           graze, qi out (R,))
 *
 * For each point P (model units) and unit direction D towards the eye, over
 * the distance dist: the number of faces crossed, up to limit.  Hits closer
 * together than step (scene units) along a ray are one surface (a ray
 * through an edge meets both of its faces); faces whose plane passes within
 * touch of the point are surfaces through it, not in front; faces at less
 * than graze |cos| to the ray are seen edge-on and do not count.
 *
 * With D and dist None, the rays go to the camera cam = (eye, forward,
 * zmin): towards the eye (persp) or against forward over the depth
 * (orthographic), and a point whose depth (P - eye) . forward is not above
 * zmin is behind the eye and gets limit.  Made here, per ray, they cost no
 * (R, 3) temporaries: on a rough mesh there are ten million rays.
 */
static PyObject *occluders(PyObject *self, PyObject *args)
{
    PyObject *so, *po, *dobj, *ro, *eo, *no, *co, *qo;
    int k, limit, persp;
    double cx, cy, cz, s, step, touch, graze;
    if (!PyArg_ParseTuple(args, "OOOOOiOOpddddidddO", &so, &po, &dobj, &ro, &eo, &k, &no, &co, &persp, &cx, &cy,
                          &cz, &s, &limit, &step, &touch, &graze, &qo))
        return NULL;
    int to_eye = dobj == Py_None;
    if (to_eye != (ro == Py_None)) {
        PyErr_SetString(PyExc_ValueError, "occluders: give both directions and distances, or neither");
        return NULL;
    }
    const scene_t *st = (const scene_t *)PyCapsule_GetPointer(so, "linegeo.embree");
    if (!st)
        return NULL;
    RTCScene sc = st->scene;
    Py_buffer pb, db, rb, eb, nb, qb;
    int have_near = no != Py_None;
    double cam[7];
    {
        Py_buffer cb;
        if (get_f64(co, &cb, 0, "cam") < 0)
            return NULL;
        int short_cam = cb.len / 8 < 7;
        if (!short_cam) memcpy(cam, cb.buf, sizeof cam);
        PyBuffer_Release(&cb);
        if (short_cam) { PyErr_SetString(PyExc_ValueError, "occluders: cam needs 7 numbers"); return NULL; }
    }
    if (get_f64(po, &pb, 0, "points") < 0)
        return NULL;
    /* without directions, stand-in buffers that are never read */
    if (get_f64(to_eye ? po : dobj, &db, 0, "directions") < 0)
        goto fail_p;
    if (get_f64(to_eye ? po : ro, &rb, 0, "distances") < 0)
        goto fail_d;
    if (get_i64(eo, &eb, 0, "exclude") < 0)
        goto fail_r;
    if (have_near && get_f64(no, &nb, 0, "near") < 0)
        goto fail_e;
    if (get_i64(qo, &qb, 1, "qi") < 0)
        goto fail_n;

    const double *P = (const double *)pb.buf, *D = (const double *)db.buf, *dist = (const double *)rb.buf;
    const double *near = have_near ? (const double *)nb.buf : NULL;
    const i64 *ex = (const i64 *)eb.buf;
    i64 *qi = (i64 *)qb.buf;
    i64 R = qb.len / 8;
    if (limit < 1)
        limit = 1;
    if (k < 0 || pb.len / 24 < R || db.len / 24 < R || rb.len / 8 < R || eb.len / 8 < (i64)k * R
        || (have_near && nb.len / 8 < R)) {
        PyErr_SetString(PyExc_ValueError, "occluders: buffers too small");
        PyBuffer_Release(&qb);
        goto fail_n;
    }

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
            double dx, dy, dz, far;
            if (to_eye) {
                double ex = cam[0] - p[0], ey = cam[1] - p[1], ez = cam[2] - p[2];
                double depth = -(ex * cam[3] + ey * cam[4] + ez * cam[5]);
                if (persp) {
                    far = sqrt(ex * ex + ey * ey + ez * ez);
                    dx = ex / far; dy = ey / far; dz = ez / far;
                } else {
                    far = depth;
                    dx = -cam[3]; dy = -cam[4]; dz = -cam[5];
                }
                if (!(depth > cam[6]) || !(far > 0) || !isfinite(dx) || !isfinite(dy) || !isfinite(dz)) {
                    qi[r] = limit;  /* behind the eye: not seen */
                    continue;
                }
            } else {
                dx = D[3 * r]; dy = D[3 * r + 1]; dz = D[3 * r + 2];
                far = dist[r];
            }
            ray.org_x = (float)((p[0] - cx) * s);
            ray.org_y = (float)((p[1] - cy) * s);
            ray.org_z = (float)((p[2] - cz) * s);
            ray.dir_x = q.dx = (float)dx;
            ray.dir_y = q.dy = (float)dy;
            ray.dir_z = q.dz = (float)dz;
            ray.tnear = 0.0f;
            ray.tfar = (float)(far * s);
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
                int b = a - 1;
                while (b >= 0 && q.t[b] > v) { q.t[b + 1] = q.t[b]; b--; }
                q.t[b + 1] = v;
            }
            int c = 0;
            float last = -INFINITY;
            for (int a = 0; a < q.n && c < limit; a++)
                if (q.t[a] > last + (float)step) { c++; last = q.t[a]; }
            qi[r] = c;
        }
    }
    Py_END_ALLOW_THREADS

    PyBuffer_Release(&qb);
    PyBuffer_Release(&pb); PyBuffer_Release(&db); PyBuffer_Release(&rb); PyBuffer_Release(&eb);
    if (have_near) PyBuffer_Release(&nb);
    Py_RETURN_NONE;

fail_n:
    if (have_near) PyBuffer_Release(&nb);
fail_e:
    PyBuffer_Release(&eb);
fail_r:
    PyBuffer_Release(&rb);
fail_d:
    PyBuffer_Release(&db);
fail_p:
    PyBuffer_Release(&pb);
    return NULL;
}

static PyMethodDef methods[] = {
    {"load", load, METH_VARARGS, "Open the Embree library at a path and create the device."},
    {"scene", scene, METH_VARARGS, "Build an Embree scene of a triangle mesh."},
    {"occluders", occluders, METH_VARARGS, "Count the faces between points and the eye."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_rays", NULL, -1, methods};

PyMODINIT_FUNC PyInit__rays(void) { return PyModule_Create(&module); }
