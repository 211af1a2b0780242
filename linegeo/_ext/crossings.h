/* crossings.c: the image-crossing grid of visibility.py (part of linegeo._core). */
#ifndef LINEGEO_CROSSINGS_H
#define LINEGEO_CROSSINGS_H
#include "buffers.h"

/* (each described at its definition in crossings.c) */
PyObject *lg_crossing_grid(PyObject *self, PyObject *args);
PyObject *lg_crossings(PyObject *self, PyObject *args);
PyObject *lg_self_crossings(PyObject *self, PyObject *args);

#endif
