/* intersect.c: intersection lines and segment pierce points (part of linegeo._core). */
#ifndef LINEGEO_INTERSECT_H
#define LINEGEO_INTERSECT_H
#include "buffers.h"

/* (each described at its definition in intersect.c) */
PyObject *lg_face_tree(PyObject *self, PyObject *args);
PyObject *lg_face_tree_info(PyObject *self, PyObject *args);
PyObject *lg_triangle_intersections(PyObject *self, PyObject *args);
PyObject *lg_segment_pierces(PyObject *self, PyObject *args);

#endif
