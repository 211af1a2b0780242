/* contours.c: the per-view passes of camera.py and contours.py (part of linegeo._core). */
#ifndef LINEGEO_CONTOURS_H
#define LINEGEO_CONTOURS_H
#include "buffers.h"

/* (each described at its definition in contours.c) */
PyObject *lg_plane_offsets(PyObject *self, PyObject *args);
PyObject *lg_project(PyObject *self, PyObject *args);
PyObject *lg_contour_edges(PyObject *self, PyObject *args);

#endif
