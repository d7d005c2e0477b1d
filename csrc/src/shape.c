/* Tessellation of prop shapes for the query scene (done once, when a prop is added). */
#include "shape.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "error.h"
#include "vecmath.h"

/* segments around the axis of round shapes, and rings per hemisphere */
#define SHAPE_SIDES 16
#define SHAPE_RINGS 6

/* a surface of revolution about z through profile points (r, z), from bottom to top; a profile
   point with r = 0 is a pole (one vertex) */
static int lathe(const double (*profile)[2], int count, sc_shape *out)
{
    int max_vertices = count * SHAPE_SIDES, max_triangles = 2 * (count - 1) * SHAPE_SIDES;
    out->positions = malloc(sizeof(double) * 3 * (size_t)max_vertices);
    out->triangles = malloc(sizeof(int32_t) * 3 * (size_t)max_triangles);
    if (!out->positions || !out->triangles)
        return 0;
    int first[64];
    for (int k = 0; k < count; k++) {
        first[k] = out->vertex_count;
        int ring = profile[k][0] > 0 ? SHAPE_SIDES : 1;
        for (int s = 0; s < ring; s++) {
            double a = 2 * SC_PI * s / SHAPE_SIDES;
            double *v = out->positions + 3 * out->vertex_count++;
            v[0] = profile[k][0] * cos(a), v[1] = profile[k][0] * sin(a), v[2] = profile[k][1];
        }
    }
    for (int k = 0; k + 1 < count; k++) {
        int pole_a = profile[k][0] <= 0, pole_b = profile[k + 1][0] <= 0;
        for (int s = 0; s < SHAPE_SIDES; s++) {
            int t = (s + 1) % SHAPE_SIDES;
            int a0 = first[k] + (pole_a ? 0 : s), a1 = first[k] + (pole_a ? 0 : t);
            int b0 = first[k + 1] + (pole_b ? 0 : s), b1 = first[k + 1] + (pole_b ? 0 : t);
            /* counter-clockwise seen from outside */
            if (!pole_a) {
                int32_t *tri = out->triangles + 3 * out->triangle_count++;
                tri[0] = a0, tri[1] = a1, tri[2] = b0;
            }
            if (!pole_b) {
                int32_t *tri = out->triangles + 3 * out->triangle_count++;
                tri[0] = a1, tri[1] = b1, tri[2] = b0;
            }
        }
    }
    return 1;
}

sc_status sc_shape_triangles(const sc_prop_def *def, sc_shape *out, char *err, size_t err_len)
{
    memset(out, 0, sizeof *out);
    double profile[2 * SHAPE_RINGS + 4][2];
    int count = 0, ok = 1;
    double r = def->size.x, half = 0.5 * def->size.z;
    switch (def->shape) {
    case SC_SHAPE_BOX: {
        out->positions = malloc(sizeof(double) * 24);
        out->triangles = malloc(sizeof(int32_t) * 36);
        if (!out->positions || !out->triangles) {
            ok = 0;
            break;
        }
        for (int k = 0; k < 8; k++) {
            out->positions[3 * k] = (k & 1 ? 0.5 : -0.5) * def->size.x;
            out->positions[3 * k + 1] = (k & 2 ? 0.5 : -0.5) * def->size.y;
            out->positions[3 * k + 2] = (k & 4 ? 0.5 : -0.5) * def->size.z;
        }
        static const int32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                            {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
        for (int f = 0; f < 6; f++) {
            int32_t *t = out->triangles + 6 * f;
            t[0] = faces[f][0], t[1] = faces[f][1], t[2] = faces[f][2];
            t[3] = faces[f][0], t[4] = faces[f][2], t[5] = faces[f][3];
        }
        out->vertex_count = 8;
        out->triangle_count = 12;
        break;
    }
    case SC_SHAPE_SPHERE:
    case SC_SHAPE_CAPSULE: {
        double offset = def->shape == SC_SHAPE_CAPSULE ? half : 0;
        /* the lower cap from the pole up to the equator, then the upper one */
        for (int k = 0; k <= SHAPE_RINGS; k++) {
            double a = -0.5 * SC_PI + 0.5 * SC_PI * k / SHAPE_RINGS;
            profile[count][0] = k == 0 ? 0 : r * cos(a);
            profile[count++][1] = r * sin(a) - offset;
        }
        for (int k = def->shape == SC_SHAPE_CAPSULE ? 0 : 1; k <= SHAPE_RINGS; k++) {
            double a = 0.5 * SC_PI * k / SHAPE_RINGS;
            profile[count][0] = k == SHAPE_RINGS ? 0 : r * cos(a);
            profile[count++][1] = r * sin(a) + offset;
        }
        ok = lathe((const double(*)[2])profile, count, out);
        break;
    }
    case SC_SHAPE_CYLINDER: {
        double p[4][2] = {{0, -half}, {r, -half}, {r, half}, {0, half}};
        ok = lathe((const double(*)[2])p, 4, out);
        break;
    }
    case SC_SHAPE_CONVEX:
    case SC_SHAPE_MESH:
        out->positions = malloc(sizeof(double) * 3 * (size_t)def->vertex_count);
        out->triangles = malloc(sizeof(int32_t) * 3 * (size_t)def->triangle_count);
        if (!out->positions || !out->triangles) {
            ok = 0;
            break;
        }
        memcpy(out->positions, def->positions, sizeof(double) * 3 * (size_t)def->vertex_count);
        memcpy(out->triangles, def->triangles, sizeof(int32_t) * 3 * (size_t)def->triangle_count);
        out->vertex_count = def->vertex_count;
        out->triangle_count = def->triangle_count;
        break;
    }
    if (!ok) {
        sc_shape_free(out);
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory tessellating a prop");
    }
    return SC_OK;
}

void sc_shape_free(sc_shape *shape)
{
    free(shape->positions);
    free(shape->triangles);
    shape->positions = NULL;
    shape->triangles = NULL;
}
