/* Private adapter over ODE: rigid bodies (creature hulls, props), static meshes and the target
   nodes of the legs. */
#ifndef SCUTTLE_PHYSICS_H
#define SCUTTLE_PHYSICS_H

#include "scuttle/base.h"
#include "scuttle/props.h"

typedef struct sc_physics sc_physics;

/* creates an ODE world, a hash space and a contact group with room for max_bodies */
sc_status sc_physics_create(sc_vec3 gravity, int max_bodies, sc_physics **out, char *err,
                            size_t err_len);

/* adds a static trimesh (copied, preprocessed with face angles) */
sc_status sc_physics_add_static_mesh(sc_physics *physics, const double *positions, int vertex_count,
                                     const int32_t *triangles, int triangle_count, char *err,
                                     size_t err_len);

/* adds a dynamic body with a box-shaped convex hull spanning lo..hi in its own frame; returns its
 * handle */
int sc_physics_add_hull_body(sc_physics *physics, double mass, sc_vec3 lo, sc_vec3 hi,
                             sc_vec3 position, sc_quat rotation);

/* adds a target node at position: a point that moves with the velocity it is given (no mass, no
 * gravity, no collision); returns its handle */
int sc_physics_add_node(sc_physics *physics, sc_vec3 position);

/* turns a hull body's contacts on or off (off while nothing is near it, to skip the narrow phase)
 */
void sc_physics_set_colliding(sc_physics *physics, int body, int colliding);

/* turns a hull body's contacts with other creatures' hulls on or off (off when created); while
 * on, its box is grown by margin on every side */
void sc_physics_set_hull_contacts(sc_physics *physics, int body, int on, double margin);

/* holds a target node still (its foot anchored, moved only by the caller) or lets it move again */
void sc_physics_set_held(sc_physics *physics, int node, int held);

sc_vec3 sc_physics_position(const sc_physics *physics, int body);
sc_quat sc_physics_rotation(const sc_physics *physics, int body);
sc_vec3 sc_physics_velocity(const sc_physics *physics, int body);
sc_vec3 sc_physics_angular_velocity(const sc_physics *physics, int body);
void sc_physics_set_position(sc_physics *physics, int body, sc_vec3 position);
void sc_physics_set_velocity(sc_physics *physics, int body, sc_vec3 velocity);
void sc_physics_set_rotation(sc_physics *physics, int body, sc_quat rotation);
void sc_physics_set_angular_velocity(sc_physics *physics, int body, sc_vec3 angular_velocity);
void sc_physics_add_force(sc_physics *physics, int body, sc_vec3 force);
void sc_physics_add_torque(sc_physics *physics, int body, sc_vec3 torque);

/* mean principal moment of inertia of a body, kg m^2 */
double sc_physics_inertia(const sc_physics *physics, int body);

/* whether hull body's box met another creature's since the last call (which clears it) */
int sc_physics_take_pressed(sc_physics *physics, int body);

/* collides hulls with the environment and each other, then advances by dt; returns 0 (and keeps
   returning 0) once ODE has failed inside a step */
int sc_physics_step(sc_physics *physics, double dt);

/* sets a material's contact friction and restitution (materials are ids < SC_MAX_MATERIALS) */
void sc_physics_set_material(sc_physics *physics, int material, double friction,
                             double restitution);

/* gives the mesh-th static mesh a material */
void sc_physics_set_mesh_material(sc_physics *physics, int mesh, int material);

/* adds a prop (a body with its geom, or a static geom); the first call reserves capacity */
sc_status sc_physics_add_prop(sc_physics *physics, const sc_prop_def *def, int capacity,
                              int *out_id, char *err, size_t err_len);

/* whether a prop is a rigid body, and whether it is awake (moving or touched) */
int sc_physics_prop_dynamic(const sc_physics *physics, int prop);
int sc_physics_prop_awake(const sc_physics *physics, int prop);

/* the prop frame in world (its origin, not its centre of mass) */
void sc_physics_prop_pose(const sc_physics *physics, int prop, sc_vec3 *position,
                          sc_quat *rotation);

/* velocity of the prop's material point at a world point */
sc_vec3 sc_physics_prop_point_velocity(const sc_physics *physics, int prop, sc_vec3 point);

/* pushes a dynamic prop at a world point (and wakes it); static props ignore it */
void sc_physics_prop_add_force_at(sc_physics *physics, int prop, sc_vec3 force, sc_vec3 point);

/* sets a dynamic prop's velocities and wakes it */
void sc_physics_prop_set_velocity(sc_physics *physics, int prop, sc_vec3 linear, sc_vec3 angular);

/* releases the ODE world and everything in it; NULL is allowed */
void sc_physics_free(sc_physics *physics);

#endif
