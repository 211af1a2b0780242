/* curvature.c: vertex normals, curvature and its derivative (part of linegeo._core). */
#ifndef LINEGEO_CURVATURE_H
#define LINEGEO_CURVATURE_H
#include "buffers.h"

/* (described at its definition in curvature.c) */
PyObject *lg_vertex_normals(PyObject *self, PyObject *args);
PyObject *lg_vertex_neighbours(PyObject *self, PyObject *args);
PyObject *lg_smooth_normals(PyObject *self, PyObject *args);
PyObject *lg_radial_curvature(PyObject *self, PyObject *args);
PyObject *lg_view_curvature(PyObject *self, PyObject *args);
PyObject *lg_curvature(PyObject *self, PyObject *args);

#endif
