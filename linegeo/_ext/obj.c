/*
 * A fast reader for the geometry of Wavefront OBJ text (see obj.h).
 *
 * trimesh takes 2-4 s on a 1.3M-face OBJ.  Here the text is cut into
 * blocks at line ends and the blocks are parsed on OpenMP threads, each
 * into its own arrays; what one block needs from those before it (the
 * vertex count, for negative indices; the material and object in force; the face and
 * line numbers) is settled when the blocks are joined.
 */
#include "obj.h"
#include "platform.h"
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif

typedef struct { char *buf; size_t len, cap; } growbuf;

static int gb_push(growbuf *g, const void *data, size_t n)
{
    if (g->len + n > g->cap) {
        size_t cap = g->cap ? g->cap : 1 << 16;
        while (g->len + n > cap) cap *= 2;
        char *b = (char *)realloc(g->buf, cap);
        if (!b) return -1;
        g->buf = b; g->cap = cap;
    }
    memcpy(g->buf + g->len, data, n);
    g->len += n;
    return 0;
}

/* The number at q: a decimal with at most 19 significant digits and a
 * power of ten within 22 (the form every mesh exporter writes) is exact as
 * m * 10^e or m / 10^-e in double arithmetic (Clinger's fast path), which is
 * several times faster than strtod; anything else goes to strtod. */
static const double POW10[23] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                                 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* The numbers are read up to `end` (the line's end) and never past it: a
 * mapped file need not end in a line end or a NUL.  The slow paths copy the
 * token into a NUL-ended buffer for strtod / strtoll. */
static const char *copy_token(const char *q, const char *end, char *buf, size_t size)
{
    size_t n = 0;
    while (q + n < end && n + 1 < size && q[n] != '\n' && q[n] != '\r') { buf[n] = q[n]; n++; }
    buf[n] = '\0';
    return buf;
}

static double parse_double(const char *q, const char *end, char **stop)
{
    const char *s = q;
    while (s < end && (*s == ' ' || *s == '\t')) s++;
    int neg = 0;
    if (s < end && (*s == '-' || *s == '+')) neg = *s++ == '-';
    uint64_t m = 0;
    int digits = 0, e = 0, any = 0;
    while (s < end && *s >= '0' && *s <= '9') {
        if (digits < 19) { m = m * 10 + (uint64_t)(*s - '0'); if (m) digits++; }
        else e++;
        s++; any = 1;
    }
    if (s < end && *s == '.') {
        s++;
        while (s < end && *s >= '0' && *s <= '9') {
            if (digits < 19) { m = m * 10 + (uint64_t)(*s - '0'); if (m) digits++; e--; }
            s++; any = 1;
        }
    }
    int ends = s == end || *s == ' ' || *s == '\t' || *s == '\r' || *s == '\n' || *s == '\0';
    if (!any || !ends || m >= (1ULL << 53) || e < -22 || e > 22) {  /* exponents, nan, inf, hex... */
        char buf[128], *bstop;
        double v = strtod(copy_token(q, end, buf, sizeof buf), &bstop);
        *stop = (char *)q + (bstop - buf);
        return v;
    }
    *stop = (char *)s;
    double v = (double)m;
    v = e < 0 ? v / POW10[-e] : v * POW10[e];
    return neg ? -v : v;
}

/* A decimal integer at q (strtoll's job, without its locale and base work). */
static long long parse_int(const char *q, const char *end, char **stop)
{
    const char *s = q;
    while (s < end && (*s == ' ' || *s == '\t')) s++;
    int neg = 0;
    if (s < end && (*s == '-' || *s == '+')) neg = *s++ == '-';
    if (!(s < end && *s >= '0' && *s <= '9')) { *stop = (char *)q; return 0; }
    long long v = 0;
    int n = 0;
    while (s < end && *s >= '0' && *s <= '9') {
        v = v * 10 + (*s++ - '0');
        if (++n > 17) {
            char buf[128], *bstop;
            long long w = strtoll(copy_token(q, end, buf, sizeof buf), &bstop, 10);
            *stop = (char *)q + (bstop - buf);
            return w;
        }
    }
    *stop = (char *)s;
    return neg ? -v : v;
}

/* A negative (relative) index is stored as REL + its position among the
 * block's own vertices (which may be negative: a vertex of an earlier
 * block) until the blocks are joined; parse_int's 17 digits keep absolute
 * indices far below. */
#define REL ((i64)1 << 62)

/* The tags of one kind (usemtl, o, g) in a block, kept as runs: (first
 * triangle, slot) where the tag in force changes, a slot being one of the
 * block's own names of that kind, or -2 for the faces before its first
 * such line (they take the tag in force where the block starts).  Most
 * files have one material or none, and a label per triangle would be tens
 * of MB written and copied for nothing. */
typedef struct {
    growbuf runs;       /* (first triangle, slot) pairs, as two i64 */
    growbuf names;      /* (start, length) of each name in the block's text, as two i64 */
    i64 cur, run_cur;   /* the slot in force, and that of the last run (-3 before the first) */
} tags_t;

enum { TAG_MTL, TAG_O, TAG_G, NTAGS };

/* A tag line of the block: its name (start, length) becomes the slot in force. */
static int tag_name(tags_t *t, i64 start, i64 len)
{
    i64 span[2] = {start, len};
    t->cur = (i64)(t->names.len / sizeof span);
    return gb_push(&t->names, span, sizeof span);
}

/* A face, its first triangle `tri`: a new run where the slot changed. */
static int tag_face(tags_t *t, i64 tri)
{
    if (t->cur == t->run_cur) return 0;
    i64 run[2] = {tri, t->cur};
    t->run_cur = t->cur;
    return gb_push(&t->runs, run, sizeof run);
}

/* Whether the line [p, eol) is the keyword `key` (n letters) and its name:
 * the keyword followed by a space or tab (`usemtl` also by a name: a bare
 * `usemtl` changes nothing), or with `bare`, by '\r' or nothing (an empty
 * name); not another word that starts with it (`octave`, `group`).  The
 * name, [*s, *e), is the rest of the line trimmed of spaces, tabs and '\r'. */
static int tag_line(const char *p, const char *eol, const char *key, size_t n, int bare, const char **s,
                    const char **e)
{
    size_t len = (size_t)(eol - p);
    if (len < n || memcmp(p, key, n) != 0) return 0;
    if (len > n && p[n] != ' ' && p[n] != '\t' && !(bare && p[n] == '\r')) return 0;
    if (!bare && len < n + 2) return 0;
    const char *a = p + n, *b = eol;
    while (a < b && (*a == ' ' || *a == '\t' || *a == '\r')) a++;
    while (b > a && (b[-1] == ' ' || b[-1] == '\t' || b[-1] == '\r')) b--;
    *s = a;
    *e = b;
    return 1;
}

/* What a block parsed.  The polygon of each triangle is kept only once a
 * face with more than three corners appears (P, from then on; before it,
 * polygon and triangle are the same). */
typedef struct {
    const char *p, *end;
    growbuf V, F, P;
    tags_t tags[NTAGS];  /* usemtl, o, g */
    i64 nv, npoly, lines, err_line, max_index;
    double lo[3], hi[3]; /* box of the finite vertices */
    i64 nonfinite;       /* vertices with a NaN or infinite coordinate */
    int relative;        /* some face index was negative */
    int fans;            /* P is kept: some face had more than three corners */
    char err[96];
} block_t;

/* A line that may be a tag (usemtl, o, g): 1 when it is, its name the slot
 * in force for its kind.  This and tag_runs are kept out of line: inlined,
 * their rare code in the loop over vertex and face lines made a 1.3M-face
 * read 5% slower. */
static LG_NOINLINE int tag_parse(block_t *b, const char *p, const char *eol)
{
    const char *s, *e;
    int kind = tag_line(p, eol, "usemtl", 6, 0, &s, &e) ? TAG_MTL
             : tag_line(p, eol, "o", 1, 1, &s, &e)      ? TAG_O
             : tag_line(p, eol, "g", 1, 1, &s, &e)      ? TAG_G : -1;
    if (kind >= 0 && tag_name(&b->tags[kind], (i64)(s - b->p), (i64)(e - s)) < 0)
        snprintf(b->err, sizeof b->err, "out of memory");
    return kind >= 0;
}

/* The runs of the first face after a tag line: a new one for each kind whose slot changed. */
static LG_NOINLINE void tag_runs(block_t *b)
{
    for (int j = 0; j < NTAGS; j++)
        if (tag_face(&b->tags[j], (i64)(b->F.len / 24)) < 0) snprintf(b->err, sizeof b->err, "out of memory");
}

static int gb_reserve(growbuf *g, size_t cap)
{
    if (cap <= g->cap) return 0;
    char *b = (char *)realloc(g->buf, cap);
    if (!b) return -1;
    g->buf = b; g->cap = cap;
    return 0;
}

/* Room for the rows of a block, guessed from its first 64 kB (vertex and
 * face lines per byte, corners per face), so that the arrays seldom grow
 * (each doubling copied tens of MB); unused room is never touched. */
static void reserve_block(block_t *b)
{
    const char *p = b->p, *end = b->end, *stop = p + 65536 < end ? p + 65536 : end;
    double nv = 0, nt = 0;
    while (p < stop) {
        const char *eol = memchr(p, '\n', (size_t)(stop - p));
        if (!eol) break;
        if (p[0] == 'v' && (p[1] == ' ' || p[1] == '\t')) nv++;
        else if (p[0] == 'f' && (p[1] == ' ' || p[1] == '\t')) {
            int words = 0;
            for (const char *q = p + 1; q < eol; q++) words += (q[0] == ' ' || q[0] == '\t') && q[1] > ' ';
            nt += words > 2 ? words - 2 : 1;
        }
        p = eol + 1;
    }
    double scale = 1.1 * (double)(end - b->p) / (double)(p - b->p > 0 ? p - b->p : 1);
    gb_reserve(&b->V, (size_t)(nv * scale + 64) * 24);  /* a failure here only means growing later */
    gb_reserve(&b->F, (size_t)(nt * scale + 64) * 24);
}

static void parse_block(block_t *b)
{
    reserve_block(b);
    const char *p = b->p, *end = b->end;
    i64 line = 0;
    int tagged = 1;  /* a tag line since the last face (or the block's start): its runs to see to */
    for (int j = 0; j < NTAGS; j++) { b->tags[j].cur = -2; b->tags[j].run_cur = -3; }
    for (int k = 0; k < 3; k++) { b->lo[k] = INFINITY; b->hi[k] = -INFINITY; }
    i64 *poly = NULL;
    size_t polycap = 0;
    while (p < end && !b->err[0]) {
        line++;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol) eol = end;
        while (p < eol && (*p == ' ' || *p == '\t')) p++;
        if (p + 1 < eol && p[0] == 'v' && (p[1] == ' ' || p[1] == '\t')) {
            double xyz[3] = {0.0, 0.0, 0.0};  /* (a short line leaves some unread) */
            const char *q = p + 2;
            for (int k = 0; k < 3; k++) {
                char *stop;
                xyz[k] = parse_double(q, eol, &stop);
                if (stop == q || stop > eol) { snprintf(b->err, sizeof b->err, "a vertex needs three numbers"); break; }
                q = stop;
            }
            if (!b->err[0] && gb_push(&b->V, xyz, sizeof xyz) < 0) snprintf(b->err, sizeof b->err, "out of memory");
            if (b->err[0]) {
                /* the reading stops here */
            } else if (isfinite(xyz[0]) && isfinite(xyz[1]) && isfinite(xyz[2])) {
                for (int k = 0; k < 3; k++) {
                    if (xyz[k] < b->lo[k]) b->lo[k] = xyz[k];
                    if (xyz[k] > b->hi[k]) b->hi[k] = xyz[k];
                }
            } else {
                b->nonfinite++;
            }
            b->nv++;
        } else if (p + 1 < eol && p[0] == 'f' && (p[1] == ' ' || p[1] == '\t')) {
            const char *q = p + 2;
            size_t k = 0;
            while (q < eol) {
                while (q < eol && (*q == ' ' || *q == '\t' || *q == '\r')) q++;
                if (q >= eol) break;
                char *stop;
                long long idx = parse_int(q, eol, &stop);
                if (stop == q) { snprintf(b->err, sizeof b->err, "bad face index"); break; }
                if (idx == 0) { snprintf(b->err, sizeof b->err, "face index 0 (OBJ counts from 1)"); break; }
                if (idx > REL / 4 || idx < -REL / 4) {  /* (far apart from the relative ones below) */
                    snprintf(b->err, sizeof b->err, "face index %lld out of range", idx);
                    break;
                }
                i64 v = (i64)idx - 1;
                if (idx < 0) { v = REL + b->nv + (i64)idx; b->relative = 1; }
                else if (v > b->max_index) b->max_index = v;
                if (k == polycap) {
                    polycap = polycap ? 2 * polycap : 16;
                    i64 *grown = (i64 *)realloc(poly, polycap * sizeof(i64));
                    if (!grown) { snprintf(b->err, sizeof b->err, "out of memory"); break; }
                    poly = grown;
                }
                poly[k++] = v;
                q = stop;
                while (q < eol && *q != ' ' && *q != '\t' && *q != '\r') q++;  /* skip /vt/vn */
            }
            if (!b->err[0] && k < 3) snprintf(b->err, sizeof b->err, "a face needs at least 3 corners");
            if (tagged && !b->err[0]) {  /* (one test per face: a tag line is rare beside faces) */
                tag_runs(b);
                tagged = 0;
            }
            if (!b->err[0] && k > 3 && !b->fans) {  /* the first fan: triangles so far were polygons */
                b->fans = 1;
                for (i64 t = 0; t < b->npoly && !b->err[0]; t++)
                    if (gb_push(&b->P, &t, sizeof t) < 0) snprintf(b->err, sizeof b->err, "out of memory");
            }
            for (size_t j = 1; !b->err[0] && j + 1 < k; j++) {
                i64 tri[3] = {poly[0], poly[j], poly[j + 1]};
                if (gb_push(&b->F, tri, sizeof tri) < 0 || (b->fans && gb_push(&b->P, &b->npoly, sizeof b->npoly) < 0))
                    snprintf(b->err, sizeof b->err, "out of memory");
            }
            b->npoly++;
        } else if (p < eol && (p[0] == 'u' || p[0] == 'o' || p[0] == 'g')) {
            tagged |= tag_parse(b, p, eol);
        }
        p = eol + 1;
    }
    if (b->err[0]) b->err_line = line;
    b->lines = line;
    free(poly);
}

static void block_free(block_t *b)
{
    free(b->V.buf); free(b->F.buf); free(b->P.buf);
    for (int j = 0; j < NTAGS; j++) { free(b->tags[j].runs.buf); free(b->tags[j].names.buf); }
}

/* One kind of tag over the whole file, once the blocks are parsed: its
 * names to ids in order of first use, each block's slots to those ids, the
 * id in force where each block starts, and whether every triangle has one
 * id (label) or the ids differ. */
typedef struct {
    int kind;
    PyObject *names;    /* list of str, by id */
    PyObject *ids;      /* dict: name -> id */
    i64 **slot;         /* per block: its slots' ids */
    i64 *inherit;       /* per block: the id in force where it starts */
    i64 label;          /* the id of the first triangle */
    int differ;         /* some triangle has another */
} merged_t;

static int merge_names(merged_t *m, const block_t *bl, i64 nb, int kind, int named)
{
    m->kind = kind;
    m->label = -1;
    if (!(m->names = PyList_New(0)) || !(m->ids = PyDict_New())) return -1;
    if (!(m->slot = (i64 **)calloc((size_t)nb, sizeof(i64 *))) ||
        !(m->inherit = (i64 *)calloc((size_t)nb, sizeof(i64)))) { PyErr_NoMemory(); return -1; }
    for (i64 k = 0; k < nb && named; k++) {  /* (none after an error: nothing is read) */
        const tags_t *t = &bl[k].tags[kind];
        i64 nm = (i64)(t->names.len / (2 * sizeof(i64)));
        const i64 *span = (const i64 *)t->names.buf;
        if (!(m->slot[k] = (i64 *)malloc((size_t)(nm + 1) * sizeof(i64)))) { PyErr_NoMemory(); return -1; }
        for (i64 j = 0; j < nm; j++) {  /* a dict: a file may have as many objects as faces */
            PyObject *name = PyUnicode_DecodeUTF8(bl[k].p + span[2 * j], span[2 * j + 1], "replace");
            if (!name) return -1;
            PyObject *id = PyDict_GetItemWithError(m->ids, name);  /* (borrowed) */
            if (!id && !PyErr_Occurred()) {
                id = PyLong_FromSsize_t(PyList_GET_SIZE(m->names));
                int bad = !id || PyList_Append(m->names, name) < 0 || PyDict_SetItem(m->ids, name, id) < 0;
                Py_XDECREF(id);  /* (the dict holds it) */
                if (bad) { Py_DECREF(name); return -1; }
            }
            Py_DECREF(name);
            if (!id) return -1;
            m->slot[k][j] = (i64)PyLong_AsSsize_t(id);
        }
    }
    return 0;
}

/* The id of run j of a block's runs of this kind. */
static inline i64 merge_id(const merged_t *m, i64 k, const i64 *run, i64 j)
{
    return run[2 * j + 1] == -2 ? m->inherit[k] : m->slot[k][run[2 * j + 1]];
}

/* What each block inherits, and one id for all or not (tbase: each block's first triangle). */
static void merge_join(merged_t *m, const block_t *bl, i64 nb, const i64 *tbase)
{
    i64 id = -1;
    for (i64 k = 0; k < nb; k++) {
        const tags_t *t = &bl[k].tags[m->kind];
        m->inherit[k] = id;
        i64 nm = (i64)(t->names.len / (2 * sizeof(i64)));
        if (nm) id = m->slot[k][nm - 1];
        const i64 *run = (const i64 *)t->runs.buf;
        for (i64 j = 0; j < (i64)(t->runs.len / 16); j++) {
            i64 g = merge_id(m, k, run, j);
            if (tbase[k] + run[2 * j] == 0) m->label = g;
            else m->differ |= g != m->label;
        }
    }
}

/* The ids of block k's triangles, into dst (its first triangle's place). */
static void merge_fill(const merged_t *m, const block_t *bl, i64 k, i64 *dst)
{
    const tags_t *t = &bl[k].tags[m->kind];
    const i64 *run = (const i64 *)t->runs.buf;
    i64 nr = (i64)(t->runs.len / 16), bt = (i64)(bl[k].F.len / 24);
    for (i64 j = 0; j < nr; j++) {
        i64 g = merge_id(m, k, run, j), stop = j + 1 < nr ? run[2 * j + 2] : bt;
        for (i64 i = run[2 * j]; i < stop; i++) dst[i] = g;
    }
}

static void merge_free(merged_t *m, i64 nb)
{
    if (m->slot) for (i64 k = 0; k < nb; k++) free(m->slot[k]);
    free(m->slot);
    free(m->inherit);
    Py_XDECREF(m->names);
    Py_XDECREF(m->ids);
}

/* The per-triangle ids as a bytearray of int64 when they differ, else the one id. */
static PyObject *merge_out(const merged_t *m, i64 nt)
{
    return m->differ ? PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)nt * 8) : PyLong_FromLongLong(m->label);
}

PyObject *lg_read_obj(PyObject *self, PyObject *args)
{
    LG_UNUSED(self);
    (void)self; /* (a METH_VARARGS function's module argument) */
    Py_buffer text;
    if (!PyArg_ParseTuple(args, "y*", &text)) return NULL;
    const char *p = (const char *)text.buf, *end = p + text.len;
    PyObject *result = NULL, *outs[5] = {NULL};
    merged_t mat = {0}, obj = {0};  /* materials, and objects (by o, or by g where no line is an o) */
    i64 *vbase = NULL;
    /* blocks of at least 4 MB, four per thread at most */
    int T = 1;
#ifdef _OPENMP
    T = omp_get_max_threads();
#endif
    i64 nb = (i64)(text.len >> 22) + 1;
    if (nb > 4 * T) nb = 4 * T;  /* a few per thread, taken as threads come free: vertex and face
                                  * lines parse at different speeds, and the file has them apart */
    if (nb > 64) nb = 64;
    block_t *bl = (block_t *)calloc((size_t)nb, sizeof(block_t));
    if (!bl) { PyErr_NoMemory(); goto done; }
    for (i64 k = 0; k < nb; k++) {  /* cut after a line end */
        const char *a = k ? bl[k - 1].end : p;
        const char *e = k + 1 == nb ? end : p + (size_t)((double)text.len * (double)(k + 1) / (double)nb);
        if (e < a) e = a;
        if (e < end) {
            const char *nl = memchr(e, '\n', (size_t)(end - e));
            e = nl ? nl + 1 : end;
        }
        bl[k].p = a;
        bl[k].end = e;
    }
    Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(dynamic, 1) if (nb > 1)
    for (i64 k = 0; k < nb; k++) parse_block(&bl[k]);
    Py_END_ALLOW_THREADS

    char err[160] = {0};
    i64 lines_before = 0;
    for (i64 k = 0; k < nb; k++) {  /* the first error in the file */
        if (bl[k].err[0]) {
            snprintf(err, sizeof err, "line %lld: %s", (long long)(lines_before + bl[k].err_line), bl[k].err);
            break;
        }
        lines_before += bl[k].lines;
    }
    /* tag names to ids, in order of first use; each block's slots map to them */
    int okind = TAG_G;
    for (i64 k = 0; k < nb; k++)
        if (bl[k].tags[TAG_O].names.len) okind = TAG_O;
    if (merge_names(&mat, bl, nb, TAG_MTL, !err[0]) < 0 || merge_names(&obj, bl, nb, okind, !err[0]) < 0)
        goto done;
    {
        size_t nV = 0, nF = 0;
        int fans = 0;
        for (i64 k = 0; k < nb; k++) { nV += bl[k].V.len; nF += bl[k].F.len; fans |= bl[k].fans; }
        if (err[0]) nV = nF = 0;
        i64 nv = (i64)(nV / 24), nt = (i64)(nF / 24);
        /* where each block's rows go, and what it takes from the blocks before */
        vbase = (i64 *)calloc((size_t)nb * 3, sizeof(i64));
        if (!vbase) { PyErr_NoMemory(); goto done; }
        i64 *tbase = vbase + nb, *pbase = vbase + 2 * nb;
        for (i64 k = 0; k < nb; k++) {
            if (k) {
                vbase[k] = vbase[k - 1] + bl[k - 1].nv;
                tbase[k] = tbase[k - 1] + (i64)(bl[k - 1].F.len / 24);
                pbase[k] = pbase[k - 1] + bl[k - 1].npoly;
            }
            if (!err[0] && bl[k].max_index >= nv)
                snprintf(err, sizeof err, "faces index missing vertices (there are %lld)", (long long)nv);
        }
        if (!err[0]) {  /* (the slots are not made where a block has an error) */
            merge_join(&mat, bl, nb, tbase);
            merge_join(&obj, bl, nb, tbase);
        }
        if (err[0]) nv = nt = 0, nV = nF = 0, fans = 0, mat.differ = obj.differ = 0;
        /* bytearrays: numpy wraps them writable, with no second copy; one
         * label (or object) for every triangle comes back as that number,
         * and polygons that are all triangles as None */
        if (!(outs[0] = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)nV))) goto done;
        if (!(outs[1] = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)nF))) goto done;
        if (!(outs[2] = merge_out(&mat, nt))) goto done;
        if (fans) outs[3] = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)nt * 8);
        else { Py_INCREF(Py_None); outs[3] = Py_None; }
        if (!outs[3]) goto done;
        if (!(outs[4] = merge_out(&obj, nt))) goto done;
        i64 below = 0;
        if (!err[0]) {
            char *dV = PyByteArray_AS_STRING(outs[0]), *dF = PyByteArray_AS_STRING(outs[1]);
            i64 *dL = mat.differ ? (i64 *)PyByteArray_AS_STRING(outs[2]) : NULL;
            i64 *dP = fans ? (i64 *)PyByteArray_AS_STRING(outs[3]) : NULL;
            i64 *dO = obj.differ ? (i64 *)PyByteArray_AS_STRING(outs[4]) : NULL;
            Py_BEGIN_ALLOW_THREADS
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : below) if (nb > 1)
            for (i64 k = 0; k < nb; k++) {
                const block_t *b = &bl[k];
                i64 bt = (i64)(b->F.len / 24), t0 = tbase[k];
                if (b->V.len) memcpy(dV + 24 * vbase[k], b->V.buf, b->V.len);
                i64 *F = (i64 *)(dF + 24 * t0);
                if (b->F.len) memcpy(F, b->F.buf, b->F.len);
                if (b->relative)
                    for (i64 j = 0; j < 3 * bt; j++)
                        if (F[j] >= REL / 2) {
                            F[j] = F[j] - REL + vbase[k];
                            below += F[j] < 0;
                        }
                if (dL) merge_fill(&mat, bl, k, dL + t0);
                if (dO) merge_fill(&obj, bl, k, dO + t0);
                if (dP) {
                    const i64 *P = (const i64 *)b->P.buf;
                    if (b->fans) for (i64 t = 0; t < bt; t++) dP[t0 + t] = P[t] + pbase[k];
                    else for (i64 t = 0; t < bt; t++) dP[t0 + t] = t + pbase[k];
                }
            }
            Py_END_ALLOW_THREADS
        }
        if (below && !err[0])
            snprintf(err, sizeof err, "faces index missing vertices (a negative index before the first vertex)");
        /* the box of the finite vertices and how many are not finite */
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        i64 nonfinite = 0;
        for (i64 k = 0; k < nb; k++) {
            for (int c = 0; c < 3; c++) {
                if (bl[k].lo[c] < lo[c]) lo[c] = bl[k].lo[c];
                if (bl[k].hi[c] > hi[c]) hi[c] = bl[k].hi[c];
            }
            nonfinite += bl[k].nonfinite;
        }
        PyObject *err_obj = err[0] ? PyUnicode_FromString(err) : (Py_INCREF(Py_None), Py_None);
        if (!err_obj) goto done;
        result = Py_BuildValue("(OOOOOO(dddddd)LOO)", outs[0], outs[1], outs[2], outs[3], mat.names, err_obj,
                               lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], (long long)nonfinite, outs[4], obj.names);
        Py_DECREF(err_obj);
    }
done:
    for (int i = 0; i < 5; i++) Py_XDECREF(outs[i]);
    free(vbase);
    merge_free(&mat, nb);
    merge_free(&obj, nb);
    if (bl) for (i64 k = 0; k < nb; k++) block_free(&bl[k]);
    free(bl);
    PyBuffer_Release(&text);
    return result;
}
