/* Private: the triangles of a prop's shape in its own frame, for the Embree query scene. */
#ifndef SCUTTLE_SHAPE_H
#define SCUTTLE_SHAPE_H

#include "scuttle/props.h"

/* a triangle mesh owned by the caller of sc_shape_triangles */
typedef struct sc_shape {
    double *positions;
    int32_t *triangles;
    int vertex_count, triangle_count;
} sc_shape;

/* tessellates a prop's box, sphere, capsule or cylinder, or copies its convex or mesh triangles */
sc_status sc_shape_triangles(const sc_prop_def *def, sc_shape *out, char *err, size_t err_len);

/* frees what sc_shape_triangles allocated */
void sc_shape_free(sc_shape *shape);

#endif
