/* Private adapter over Embree 3: ray casts and nearest-point queries on the static environment
 * and on the props (instances whose transforms follow the rigid bodies). */
#ifndef SCUTTLE_QUERY_H
#define SCUTTLE_QUERY_H

#include "scuttle/base.h"

typedef struct sc_query sc_query;

/* what a query hit: a static mesh (in the order added) or a prop; the other is -1 */
typedef struct sc_query_hit {
    int mesh;
    int prop;
    int behind; /* nearest-point queries: the point lies behind the triangle's front (winding) */
} sc_query_hit;

/* creates an empty query scene with its own Embree device */
sc_status sc_query_create(sc_query **out, char *err, size_t err_len);

/* adds a triangle mesh (copied); positions[3 * vertex_count], triangles[3 * triangle_count] */
sc_status sc_query_add_mesh(sc_query *query, const double *positions, int vertex_count,
                            const int32_t *triangles, int triangle_count, char *err,
                            size_t err_len);

/* builds the BVH; queries are valid after this */
sc_status sc_query_commit(sc_query *query, char *err, size_t err_len);

/* first hit of origin + t * dir, t in [0, max_t]; the normal faces the ray's origin */
int sc_query_raycast(const sc_query *query, sc_vec3 origin, sc_vec3 dir, double max_t,
                     double *out_t, sc_vec3 *out_normal);

/* nearest surface point to p within max_distance and the triangle's normal facing p */
int sc_query_nearest(const sc_query *query, sc_vec3 p, double max_distance, sc_vec3 *out_point,
                     sc_vec3 *out_normal);

/* sc_query_nearest that starts from the distance to seen, a surface point found before (or NULL):
 * the same answer, faster when seen is close */
int sc_query_nearest_from(const sc_query *query, sc_vec3 p, double max_distance,
                          const sc_vec3 *seen, sc_vec3 *out_point, sc_vec3 *out_normal);

/* adds a prop's shape in its own frame and instances it at position, rotation; the first call
 * reserves room for capacity props */
sc_status sc_query_add_prop(sc_query *query, const double *positions, int vertex_count,
                            const int32_t *triangles, int triangle_count, sc_vec3 position,
                            sc_quat rotation, int capacity, int *out_id, char *err, size_t err_len);

/* moves a prop's instance unless no point of it would move more than tolerance metres from
 * where the queries see it; the change is seen after sc_query_update */
void sc_query_set_prop_pose(sc_query *query, int prop, sc_vec3 position, sc_quat rotation,
                            double tolerance);

/* re-commits the props scene when a prop moved (the static scene is never rebuilt); returns
 * whether it did */
int sc_query_update(sc_query *query);

/* sc_query_raycast that also tells which mesh or prop was hit */
int sc_query_raycast_hit(const sc_query *query, sc_vec3 origin, sc_vec3 dir, double max_t,
                         double *out_t, sc_vec3 *out_normal, sc_query_hit *out_hit);

/* the first hits of count rays cast together (Embree's packets of 8): out_found[k] tells whether
 * ray k (origins[k] + t * dirs[k], t in [0, max_t[k]]) hit, with its t, the normal facing its
 * origin and, unless out_hit is NULL, what it hit */
void sc_query_raycast_many(const sc_query *query, int count, const sc_vec3 *origins,
                           const sc_vec3 *dirs, const double *max_t, int *out_found, double *out_t,
                           sc_vec3 *out_normal, sc_query_hit *out_hit);

/* whether any of count rays hits within its max_t (shadow rays, cast 8 at a time) */
int sc_query_any_hit(const sc_query *query, int count, const sc_vec3 *origins, const sc_vec3 *dirs,
                     const double *max_t);

/* sc_query_nearest that also tells which mesh or prop was found */
int sc_query_nearest_hit(const sc_query *query, sc_vec3 p, double max_distance, sc_vec3 *out_point,
                         sc_vec3 *out_normal, sc_query_hit *out_hit);

/* number of static meshes and of props added so far */
int sc_query_mesh_count(const sc_query *query);
int sc_query_prop_count(const sc_query *query);

/* number of triangles added so far */
int sc_query_triangle_count(const sc_query *query);

/* releases the scene and the device; NULL is allowed */
void sc_query_free(sc_query *query);

#endif
