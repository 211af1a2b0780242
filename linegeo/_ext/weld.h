/* weld.c: vertex welding for model.py and hull.py (part of linegeo._core). */
#ifndef LINEGEO_WELD_H
#define LINEGEO_WELD_H
#include "buffers.h"

/* (each described at its definition in weld.c) */
PyObject *lg_weld(PyObject *self, PyObject *args);

#endif
