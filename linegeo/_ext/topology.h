/* topology.c: the per-mesh tables of topology.py and features.py (part of linegeo._core). */
#ifndef LINEGEO_TOPOLOGY_H
#define LINEGEO_TOPOLOGY_H
#include "buffers.h"

/* (each described at its definition in topology.c) */
PyObject *lg_edge_topology(PyObject *self, PyObject *args);
PyObject *lg_components(PyObject *self, PyObject *args);
PyObject *lg_face_geometry(PyObject *self, PyObject *args);
PyObject *lg_edge_cos(PyObject *self, PyObject *args);
PyObject *lg_bounds(PyObject *self, PyObject *args);
PyObject *lg_count_flags(PyObject *self, PyObject *args);
PyObject *lg_edge_rows(PyObject *self, PyObject *args);
PyObject *lg_repeated_corners(PyObject *self, PyObject *args);
PyObject *lg_face_edges(PyObject *self, PyObject *args);

#endif
