/* pieces.c: the line cutting of visibility.classify (part of linegeo._core). */
#ifndef LINEGEO_PIECES_H
#define LINEGEO_PIECES_H
#include "buffers.h"

/* pieces(offsets (L+1,) i64, closed (L,) u8, points (3P,) f64, depths (P,) f64, near_z,
 *        cut (P,) u8, ia (K,) i64, t (K,) f64, M (12,) f64, W, H, f, persp)
 *   -> (pc, npts, mseg, X, P3, pix, depth, si) as bytearrays
 *
 * Chains (CSR offsets, closed flags, points and their camera depths) are
 * cut at their ends, at the image crossings (ia, t: segment ids ascending,
 * in segments() order, and the 3D parameter along each), where they pass
 * the depth near_z, and at the points flagged in cut; cuts closer than
 * 1e-9 segments are one.  Per piece: its chain pc, its point count npts,
 * and the ray point X in the middle of its longest sub-segment in the
 * image, on segment mseg.  Per piece point: the 3D point P3, the segment
 * si that runs from it (at a closed chain's end, the chain's first), and
 * its pixel and depth under the camera M = (R row-major, eye), W, H, f,
 * persp (Camera.project). */
PyObject *lg_pieces(PyObject *self, PyObject *args);

/* merge_pieces(closed (L,) u8, pc (n,) i64, qi (n,) i64, npts (n,) i64, pixels (2N,) f64,
 *              src out, run_offsets out (n+1,), run_qi out, run_chain out, run_closed out u8,
 *              run_length out (n,) f64, run_segments out (n,) i64, keep_hidden)
 *   -> (runs, points)
 *
 * Consecutive pieces of a chain (pc ascending) with the same qi join into
 * runs; on a closed chain whose last piece has the QI of its first, the
 * last run leads (it goes on into the first), and a closed chain of one QI
 * stays a closed run.  src lists, run after run, the piece points kept
 * (ids into the pieces' points, in piece order): a piece that goes on with
 * a run drops its first point, a closed run its last.  Without keep_hidden
 * the runs of qi > 0 keep no points.  Every run gets its length in the
 * image (the pieces' pixels; non-finite segments count 0) and its number of
 * segments. */
PyObject *lg_merge_pieces(PyObject *self, PyObject *args);

#endif
