/* obj.c: the Wavefront OBJ geometry reader (part of linegeo._core). */
#ifndef LINEGEO_OBJ_H
#define LINEGEO_OBJ_H
#include "buffers.h"

/* read_obj(bytes) -> (V, F, labels, polygon as bytearrays, names list, error str or None)
 *
 * 'v' lines (the first three numbers), 'f' lines (i, i/j, i//k, i/j/k;
 * negative indices count back from the last vertex; polygons
 * fan-triangulated) and 'usemtl' (the material of the faces that follow);
 * everything else is skipped.  V: float64 x 3 per vertex; F: int64 x 3 per
 * triangle (0-based, checked against the vertex count by the caller);
 * labels: int64 per triangle, an index into names (-1 before any usemtl);
 * polygon: int64 per triangle, its face line.  The first error, with its
 * line number, is returned instead of raised. */
PyObject *lg_read_obj(PyObject *self, PyObject *args);

#endif
