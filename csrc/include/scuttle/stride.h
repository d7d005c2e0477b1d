/* Scuttle stride paths: the 2D curve a target node follows during a swing (paper §5.2-5.3). */
#ifndef SCUTTLE_STRIDE_H
#define SCUTTLE_STRIDE_H

#include "scuttle/base.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Kinds of stride path. */
typedef enum sc_stride_shape {
    SC_STRIDE_ELLIPSE = 0, /* highest at 25 %, furthest at 50 %, retracting after */
    SC_STRIDE_BEZIER = 1,  /* one cubic Bezier from lift-off to touch-down */
    SC_STRIDE_SPLICED = 2  /* several cubic Beziers spliced end to end */
} sc_stride_shape;

/** Largest number of cubic segments in a spliced path. */
#define SC_STRIDE_MAX_SEGMENTS 4

/** A stride path in unit coordinates: x along the step (1 = the step's length), y up (1 = its
 * height). */
typedef struct sc_stride_path {
    sc_stride_shape shape;
    int segment_count;                            /* Bezier kinds only */
    double control[SC_STRIDE_MAX_SEGMENTS][4][2]; /* Bezier kinds: control points (x, y) */
} sc_stride_path;

/** Returns the ellipse path of paper Fig. 3. */
sc_stride_path sc_stride_ellipse(void);

/** Evaluates the path at phase (elapsed / duration, any real; clamped to [0, 1]) into x, y. */
void sc_stride_eval(const sc_stride_path *path, double phase, double *x, double *y);

/** Derivative of the path with respect to phase at phase, into dx, dy. */
void sc_stride_tangent(const sc_stride_path *path, double phase, double *dx, double *dy);

#ifdef __cplusplus
}
#endif

#endif
