/* isolines.c: level sets of a vertex function across faces (part of linegeo._core). */
#ifndef LINEGEO_ISOLINES_H
#define LINEGEO_ISOLINES_H
#include "buffers.h"

/* (described at its definition in isolines.c) */
PyObject *lg_isolines(PyObject *self, PyObject *args);

#endif
