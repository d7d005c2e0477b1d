/* Stride paths (paper §5.2-5.3): the ellipse of Fig. 3 and cubic Bezier paths, in unit coordinates.
 */
#include <math.h>

#include "scuttle/stride.h"
#include "vecmath.h"

sc_stride_path sc_stride_ellipse(void)
{
    sc_stride_path path = {0};
    path.shape = SC_STRIDE_ELLIPSE;
    return path;
}

static double clamp01(double p)
{
    if (!(p > 0.0))
        return 0.0;
    return p < 1.0 ? p : 1.0;
}

/* which spliced segment holds phase, and the local parameter within it */
static int bezier_segment(const sc_stride_path *path, double phase, double *u)
{
    int count = path->segment_count > 0 ? path->segment_count : 1;
    if (count > SC_STRIDE_MAX_SEGMENTS)
        count = SC_STRIDE_MAX_SEGMENTS;
    double scaled = clamp01(phase) * count;
    int segment = (int)scaled;
    if (segment >= count)
        segment = count - 1;
    *u = scaled - segment;
    return segment;
}

void sc_stride_eval(const sc_stride_path *path, double phase, double *x, double *y)
{
    double p = clamp01(phase);
    if (path->shape == SC_STRIDE_ELLIPSE) {
        /* ellipse centred on (0.5, 0): top at p = 0.25, far end at p = 0.5, below start after */
        *x = 0.5 - 0.5 * cos(2.0 * SC_PI * p);
        *y = sin(2.0 * SC_PI * p);
        return;
    }
    double u;
    const double(*c)[2] = path->control[bezier_segment(path, p, &u)];
    double a = 1 - u;
    double b0 = a * a * a, b1 = 3 * a * a * u, b2 = 3 * a * u * u, b3 = u * u * u;
    *x = b0 * c[0][0] + b1 * c[1][0] + b2 * c[2][0] + b3 * c[3][0];
    *y = b0 * c[0][1] + b1 * c[1][1] + b2 * c[2][1] + b3 * c[3][1];
}

void sc_stride_tangent(const sc_stride_path *path, double phase, double *dx, double *dy)
{
    double p = clamp01(phase);
    if (path->shape == SC_STRIDE_ELLIPSE) {
        *dx = SC_PI * sin(2.0 * SC_PI * p);
        *dy = 2.0 * SC_PI * cos(2.0 * SC_PI * p);
        return;
    }
    double u;
    int count = path->segment_count > 0 ? path->segment_count : 1;
    const double(*c)[2] = path->control[bezier_segment(path, p, &u)];
    double a = 1 - u;
    /* derivative of the cubic, times the segment count for d(phase) */
    double d0 = 3 * a * a, d1 = 6 * a * u, d2 = 3 * u * u;
    *dx = count * (d0 * (c[1][0] - c[0][0]) + d1 * (c[2][0] - c[1][0]) + d2 * (c[3][0] - c[2][0]));
    *dy = count * (d0 * (c[1][1] - c[0][1]) + d1 * (c[2][1] - c[1][1]) + d2 * (c[3][1] - c[2][1]));
}
