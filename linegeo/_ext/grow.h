/*
 * Arrays the kernels grow by doubling as they find what they return
 * (crossings, intersection segments, pierces): one helper, so the growth
 * and its overflow and out-of-memory checks are written once.
 */
#ifndef LINEGEO_GROW_H
#define LINEGEO_GROW_H
#include <stdint.h>
#include <stdlib.h>
#include "platform.h"

/* `buf`, with room for item `n` (of `item` bytes): itself while `n < *cap`,
 * else reallocated to twice `*cap` (`first` items at the start) and `*cap`
 * updated.  NULL when out of memory, with `buf` and `*cap` unchanged. */
static inline void *lg_grow(void *buf, int64_t n, int64_t *cap, size_t item, int64_t first)
{
    if (n < *cap) return buf;
    int64_t c = *cap ? 2 * *cap : first;
    size_t bytes;
    if (c <= n || lg_mul_overflow_size((size_t)c, item, &bytes)) return NULL;
    void *grown = realloc(buf, bytes);
    if (grown) *cap = c;
    return grown;
}

#endif
