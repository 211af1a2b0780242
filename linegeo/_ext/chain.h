/* chain.c: the chaining walk of chain.py (part of linegeo._core). */
#ifndef LINEGEO_CHAIN_H
#define LINEGEO_CHAIN_H
#include "buffers.h"

/* (each described at its definition in chain.c) */
PyObject *lg_chain(PyObject *self, PyObject *args);

#endif
