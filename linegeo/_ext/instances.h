/* instances.c: a scene's mesh instances in world coordinates (part of linegeo._core). */
#ifndef LINEGEO_INSTANCES_H
#define LINEGEO_INSTANCES_H
#include "buffers.h"

/* (described at its definition in instances.c) */
PyObject *lg_place_instances(PyObject *self, PyObject *args);

#endif
