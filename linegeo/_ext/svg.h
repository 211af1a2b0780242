/* svg.c: path order and path text for svg.py (part of linegeo._core). */
#ifndef LINEGEO_SVG_H
#define LINEGEO_SVG_H
#include "buffers.h"

/* (each described at its definition in svg.c) */
PyObject *lg_order_paths(PyObject *self, PyObject *args);
PyObject *lg_path_elements(PyObject *self, PyObject *args);

#endif
