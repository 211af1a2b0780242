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
 * names the type in the error. */
static inline int get_buffer(PyObject *obj, Py_buffer *view, int writable, const char *name, Py_ssize_t itemsize,
                      const char *formats, const char *what)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0)
        return -1;
    const char *f = view->format ? view->format : "B";
    if (*f == '<' || *f == '=' || *f == '@') f++;
    if (view->itemsize != itemsize || f[0] == '\0' || !strchr(formats, f[0]) || f[1] != '\0') {
        PyErr_Format(PyExc_TypeError, "%s must be a contiguous %s buffer", name, what);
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
 * nothing stays held.  release_buffers lets go of all n. */
static inline void release_buffers(Py_buffer *views, int n)
{
    for (int i = 0; i < n; i++) PyBuffer_Release(&views[i]);  /* (a no-op on an empty view) */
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
    return 0;
}

#endif
