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

/* one byte per item: uint8 or bool */
static inline int get_u8(PyObject *obj, Py_buffer *view, int writable, const char *name)
{
    return get_buffer(obj, view, writable, name, 1, "B?", "uint8 or bool");
}

#endif
