/* obj.c: the Wavefront OBJ geometry reader (part of linegeo._core). */
#ifndef LINEGEO_OBJ_H
#define LINEGEO_OBJ_H
#include "buffers.h"

/* read_obj(bytes) -> (V, F, labels, polygon, names list, error str or None,
 *                    (lo x, y, z, hi x, y, z), nonfinite, objects,
 *                    object_names list)
 *
 * 'v' lines (the first three numbers), 'f' lines (i, i/j, i//k, i/j/k;
 * negative indices count back from the last vertex; polygons
 * fan-triangulated), 'usemtl' (the material of the faces that follow) and
 * 'o' and 'g' (their object); everything else is skipped.  V: bytearray,
 * float64 x 3 per vertex; F: bytearray, int64 x 3 per triangle (0-based,
 * checked against the vertex count); labels: bytearray, int64 per
 * triangle, an index into names (-1 before any usemtl), or one int when
 * every triangle has that label; polygon: bytearray, int64 per triangle,
 * its face line, or None when every face is a triangle (polygon =
 * triangle).  objects: as labels, an index into object_names, from the 'o'
 * lines, or from the 'g' lines where no line is an 'o' (-1 before the
 * first, and everywhere when there is neither).  A name is the rest of its
 * line trimmed of spaces, tabs and '\r' ("" for a bare 'o' or 'g'); names
 * become ids in order of first use, a repeated name the same id.  The box
 * is that of the finite vertices; nonfinite counts the others.  The first
 * error, with its line number, is returned instead of raised. */
PyObject *lg_read_obj(PyObject *self, PyObject *args);

#endif
