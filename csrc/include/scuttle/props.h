/* Scuttle props: rigid bodies (boxes, spheres, capsules, cylinders, convex hulls) and static
 * meshes that creatures stand on, push and climb, and that fall and stack. */
#ifndef SCUTTLE_PROPS_H
#define SCUTTLE_PROPS_H

#include "scuttle/world.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The collision shape of a prop, in the prop's own frame (centred on its origin, axis +Z). */
typedef enum sc_prop_shape {
    SC_SHAPE_BOX = 0,      /* size = full extents along x, y, z */
    SC_SHAPE_SPHERE = 1,   /* size.x = radius */
    SC_SHAPE_CAPSULE = 2,  /* size.x = radius, size.z = length of the straight part along z */
    SC_SHAPE_CYLINDER = 3, /* size.x = radius, size.z = length along z */
    SC_SHAPE_CONVEX = 4,   /* the triangles of a convex hull (positions, triangles) */
    SC_SHAPE_MESH = 5      /* any triangle mesh (positions, triangles); static props only */
} sc_prop_shape;

/** A prop; get defaults from sc_default_prop_def(). */
typedef struct sc_prop_def {
    sc_prop_shape shape;
    sc_vec3 size;             /* see sc_prop_shape, metres */
    const double *positions;  /* convex or mesh: [3 * vertex_count] in the prop's frame */
    int vertex_count;         /* convex or mesh */
    const int32_t *triangles; /* convex or mesh: [3 * triangle_count] */
    int triangle_count;       /* convex or mesh */
    int dynamic;              /* 1: a rigid body moved by physics; 0: static, never moves */
    double mass;              /* kg, > 0 for a dynamic prop */
    sc_vec3 position;         /* the prop frame's origin in world */
    sc_quat rotation;         /* the prop frame in world, wxyz */
    int material;             /* material id (material.h); 0 is the default material */
} sc_prop_def;

/** Returns the default prop: a static 10 cm box at the origin with the default material. */
sc_prop_def sc_default_prop_def(void);

/** Adds a prop before sc_world_commit; *out_id is its index (props are numbered in order). */
sc_status sc_world_add_prop(sc_world *world, const sc_prop_def *def, int *out_id, char *err,
                            size_t err_len);

/** Returns the number of props. */
int sc_world_prop_count(const sc_world *world);

/** Copies a prop's current frame (origin and wxyz rotation, world) into position and rotation.
 */
sc_status sc_world_read_prop(const sc_world *world, int id, double position[3], double rotation[4]);

/** Sets a dynamic prop's linear (m/s) and angular (rad/s, world axes) velocity and wakes it. */
sc_status sc_world_set_prop_velocity(sc_world *world, int id, sc_vec3 linear, sc_vec3 angular,
                                     char *err, size_t err_len);

/** Whether a dynamic prop is awake (moving); 0 for a sleeping or static prop. */
int sc_world_prop_awake(const sc_world *world, int id);

#ifdef __cplusplus
}
#endif

#endif
