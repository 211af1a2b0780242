/*
 * Buffer-protocol helpers shared by the C kernels: the Python side passes
 * C-contiguous buffers of the types below, so no numpy headers are needed.
 */
#ifndef LINEGEO_BUFFERS_H
#define LINEGEO_BUFFERS_H
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

typedef int64_t i64;

/* A C-contiguous buffer of items of `itemsize` bytes whose struct format
 * (byte-order prefix aside) is one of the characters in `formats`; `what`
 * names the type in the error.  Every failure is a TypeError naming the
 * argument (numpy says ValueError or BufferError for a strided or read-only
 * array, without the name).  The start of a non-empty buffer must be
 * aligned to the item: the kernels read the items through typed pointers,
 * and a misaligned one (np.frombuffer at an odd offset) is undefined
 * behaviour. */
static inline int get_buffer(PyObject *obj, Py_buffer *view, int writable, const char *name, Py_ssize_t itemsize,
                      const char *formats, const char *what)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) {
        if (PyErr_ExceptionMatches(PyExc_MemoryError)) return -1;
        PyObject *type, *value, *tb;
        PyErr_Fetch(&type, &value, &tb);
        PyErr_Format(PyExc_TypeError, "%s must be a %sC-contiguous %s buffer, not %.100s (%S)", name,
                     writable ? "writable " : "", what, Py_TYPE(obj)->tp_name, value ? value : Py_None);
        Py_XDECREF(type); Py_XDECREF(value); Py_XDECREF(tb);
        return -1;
    }
    const char *f = view->format ? view->format : "B";
    if (*f == '<' || *f == '=' || *f == '@') f++;
    if (view->itemsize != itemsize || f[0] == '\0' || !strchr(formats, f[0]) || f[1] != '\0') {
        PyErr_Format(PyExc_TypeError, "%s must be a contiguous %s buffer", name, what);
        PyBuffer_Release(view);
        return -1;
    }
    /* (an empty buffer is never read: numpy 2.5 gives zero-size arrays an
     * unaligned start on some builds, Python 3.13's among them) */
    if (view->len > 0 && (uintptr_t)view->buf % (uintptr_t)itemsize) {
        PyErr_Format(PyExc_TypeError, "%s must be an aligned %s buffer (its start is not a multiple of %zd bytes)",
                     name, what, itemsize);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static inline int get_i64(PyObject *obj, Py_buffer *view, int writable, const char *name)
{
    return get_buffer(obj, view, writable, name, 8, "lq", "int64");
}

static inline int get_f64(PyObject *obj, Py_buffer *view, int writable, const char *name)
{
    return get_buffer(obj, view, writable, name, 8, "d", "float64");
}

static inline int get_i32(PyObject *obj, Py_buffer *view, int writable, const char *name)
{
    return get_buffer(obj, view, writable, name, 4, "i", "int32");
}

/* one byte per item: uint8, int8 or bool */
static inline int get_u8(PyObject *obj, Py_buffer *view, int writable, const char *name)
{
    return get_buffer(obj, view, writable, name, 1, "B?b", "uint8, int8 or bool");
}

/* The buffers of objs[0..n-1], one type letter each in `types`: d f64,
 * q i64, i i32, b one byte (uint8, int8, bool), upper case when written.  Bit i of `optional`
 * lets objs[i] be None, giving an empty view (buf NULL, len 0).  On failure
 * nothing stays held.  release_buffers lets go of all n.
 *
 * A buffer that is written may not share memory with any other: the
 * kernels check their inputs (ids in range, sizes) before the writes, and
 * an output over an input would change the checked values under them. */
static inline void release_buffers(Py_buffer *views, int n)
{
    for (int i = 0; i < n; i++) PyBuffer_Release(&views[i]);  /* (a no-op on an empty view) */
}

static inline int buffers_overlap(const Py_buffer *a, const Py_buffer *b)
{
    if (!a->buf || !b->buf || a->len <= 0 || b->len <= 0) return 0;
    const char *p = (const char *)a->buf, *q = (const char *)b->buf;
    return p < q + b->len && q < p + a->len;
}

/* 0, or -1 with a ValueError when a written view (types upper case) overlaps another */
static inline int check_disjoint(const Py_buffer *views, int n, const char *types, const char *const *names)
{
    for (int i = 0; i < n; i++) {
        if (!(types[i] >= 'A' && types[i] <= 'Z')) continue;
        for (int j = 0; j < n; j++)
            if (j != i && buffers_overlap(&views[i], &views[j])) {
                PyErr_Format(PyExc_ValueError, "%s must not share memory with %s", names[i], names[j]);
                return -1;
            }
    }
    return 0;
}

static inline int get_buffers(PyObject *const *objs, Py_buffer *views, int n, const char *types,
                              unsigned optional, const char *const *names)
{
    for (int i = 0; i < n; i++) {
        char t = types[i];
        int w = t >= 'A' && t <= 'Z', r;
        if (objs[i] == Py_None && (optional >> i & 1u)) {
            memset(&views[i], 0, sizeof views[i]);
            continue;
        }
        if (w) t = (char)(t - 'A' + 'a');
        r = t == 'd' ? get_f64(objs[i], &views[i], w, names[i])
          : t == 'q' ? get_i64(objs[i], &views[i], w, names[i])
          : t == 'i' ? get_i32(objs[i], &views[i], w, names[i])
                     : get_u8(objs[i], &views[i], w, names[i]);
        if (r < 0) {
            release_buffers(views, i);
            return -1;
        }
    }
    if (check_disjoint(views, n, types, names) < 0) {
        release_buffers(views, n);
        return -1;
    }
    return 0;
}

#endif
