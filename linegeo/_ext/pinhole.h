/* The camera's projection, shared by contours.c (project) and pieces.c. */
#ifndef LINEGEO_PINHOLE_H
#define LINEGEO_PINHOLE_H
#include <math.h>

/* Pixel (*px, *py) and depth *z of world point p: camera coordinates
 * c = R (p - eye) with M = (R row-major, eye), then Blender's pinhole
 * px = cx + f x/z, py = cy - f y/z (NaN at or behind the eye), or for an
 * orthographic camera px = cx + f x, py = cy - f y. */
static inline void pinhole(const double *M, double cx, double cy, double f, int persp, const double *p,
                           double *px, double *py, double *z)
{
    const double *r = M, *e = M + 9;
    double dx = p[0] - e[0], dy = p[1] - e[1], dz = p[2] - e[2];
    double x = r[0] * dx + r[1] * dy + r[2] * dz;
    double y = r[3] * dx + r[4] * dy + r[5] * dz;
    double w = r[6] * dx + r[7] * dy + r[8] * dz;
    if (persp) {
        double inv = w > 0 ? 1.0 / w : NAN;
        x *= inv; y *= inv;
    }
    *px = cx + x * f;
    *py = cy - y * f;
    *z = w;
}

#endif
