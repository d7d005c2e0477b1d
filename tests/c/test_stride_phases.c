/* Stride paths: the ellipse is highest at 25 %, furthest at 50 %, retracting after (paper §5.3). */
#include <math.h>

#include "scuttle/stride.h"
#include "testing.h"

int main(void)
{
    sc_stride_path ellipse = sc_stride_ellipse();
    double best_y = -1, best_y_phase = -1, best_x = -1, best_x_phase = -1;
    for (int i = 0; i <= 1000; i++) {
        double p = i / 1000.0, x, y;
        sc_stride_eval(&ellipse, p, &x, &y);
        if (y > best_y)
            best_y = y, best_y_phase = p;
        if (x > best_x)
            best_x = x, best_x_phase = p;
    }
    CHECKF(fabs(best_y_phase - 0.25) < 1e-9, "highest at %g", best_y_phase);
    CHECKF(fabs(best_x_phase - 0.5) < 1e-9, "furthest at %g", best_x_phase);
    CHECK(fabs(best_y - 1.0) < 1e-12 && fabs(best_x - 1.0) < 1e-12);

    /* starts at the origin, back on the ground line at 50 %, below it while retracting */
    double x, y;
    sc_stride_eval(&ellipse, 0.0, &x, &y);
    CHECK(fabs(x) < 1e-12 && fabs(y) < 1e-12);
    sc_stride_eval(&ellipse, 0.5, &x, &y);
    CHECK(fabs(y) < 1e-12);
    sc_stride_eval(&ellipse, 0.75, &x, &y);
    CHECK(y < -0.99 && fabs(x - 0.5) < 1e-9);

    /* the tangent is the derivative of the path */
    for (int i = 1; i < 100; i++) {
        double p = i / 100.0, dx, dy, x0, y0, x1, y1, h = 1e-6;
        sc_stride_tangent(&ellipse, p, &dx, &dy);
        sc_stride_eval(&ellipse, p - h, &x0, &y0);
        sc_stride_eval(&ellipse, p + h, &x1, &y1);
        CHECKF(fabs(dx - (x1 - x0) / (2 * h)) < 1e-5 && fabs(dy - (y1 - y0) / (2 * h)) < 1e-5,
               "tangent at %g", p);
    }

    /* a spliced Bezier path is continuous at the splice and ends at its last control point */
    sc_stride_path spliced = {SC_STRIDE_SPLICED,
                              2,
                              {{{0, 0}, {0, 0.8}, {0.3, 1.2}, {0.5, 1.0}},
                               {{0.5, 1.0}, {0.7, 0.8}, {1.0, 0.5}, {1.0, -0.2}}}};
    double xa, ya, xb, yb;
    sc_stride_eval(&spliced, 0.5 - 1e-9, &xa, &ya);
    sc_stride_eval(&spliced, 0.5 + 1e-9, &xb, &yb);
    CHECK(fabs(xa - xb) < 1e-6 && fabs(ya - yb) < 1e-6);
    sc_stride_eval(&spliced, 1.0, &x, &y);
    CHECK(fabs(x - 1.0) < 1e-12 && fabs(y + 0.2) < 1e-12);
    return sc_test_finish("stride phases");
}
