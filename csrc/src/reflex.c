/* Reflexes (paper §6): the search reflex probes in widening circles; the stance reflex re-steps. */
#include <math.h>

#include "creature.h"
#include "vecmath.h"

/* probes per ring of the search and the number of rings before giving up */
#define SEARCH_PROBES_PER_RING 6
#define SEARCH_RINGS 4

/* whether a leg from coxa may hold the surface at point: it faces the coxa, lies within reach,
   and the coxa sees it (nothing lies between them short of margin). A probe inside a solid finds
   its faces from within, facing the probe; what the coxa cannot see the leg cannot hold */
static int holdable(const sc_creature_env *env, sc_vec3 coxa, sc_vec3 point, sc_vec3 normal,
                    double reach, double margin)
{
    sc_vec3 d = v3_sub(point, coxa);
    double distance = v3_len(d), t;
    if (v3_dot(normal, d) >= 0 || distance > reach)
        return 0;
    return distance <= margin || !sc_query_raycast(env->query, coxa, v3_scale(d, 1.0 / distance),
                                                   distance - margin, &t, NULL);
}

/* the nearest surface within distance of probe, if the leg from coxa may hold it (holdable);
   1 with its point and normal */
static int nearest_holdable(const sc_creature_env *env, sc_vec3 probe, double distance,
                            sc_vec3 coxa, double reach, double margin, sc_vec3 *out_point,
                            sc_vec3 *out_normal)
{
    sc_vec3 hit, normal;
    if (!sc_query_nearest(env->query, probe, distance, &hit, &normal) ||
        !holdable(env, coxa, hit, normal, reach, margin))
        return 0;
    *out_point = hit;
    *out_normal = normal;
    return 1;
}

int sc_reflex_search(sc_creature *c, const sc_creature_env *env, int leg_index, sc_vec3 position,
                     sc_quat rotation, sc_vec3 *out_point, sc_vec3 *out_normal)
{
    const sc_model_leg *leg = &c->model->legs[leg_index];
    sc_leg_sim *sim = &c->legs[leg_index];
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 forward = quat_rotate(rotation, v3(1, 0, 0));
    sc_vec3 side = v3_cross(up, forward);
    double length = leg->info.length * c->scale;
    int ring = sim->search_probe / SEARCH_PROBES_PER_RING;
    if (ring >= SEARCH_RINGS)
        return -1;
    /* a random angle on a ring that widens with every round */
    double radius = (ring + 1) * 0.15 * length;
    double angle = 2 * SC_PI * sc_creature_random(c);
    sim->search_probe++;
    sc_vec3 centre = sc_physics_position(env->physics, sim->body);
    sc_vec3 probe = v3_add(centre, v3_add(v3_scale(forward, radius * cos(angle)),
                                          v3_scale(side, radius * sin(angle))));
    sc_vec3 coxa = sc_creature_coxa_in_view(c, env, leg_index, position, rotation);
    double reach = 0.95 * leg->reach * c->scale;
    /* the nearest surface within the ring's radius (a wall or the face below an edge), then the
       ground under the probe, looked for from a little above it, then the nearest surface within
       the leg's reach of the probe: a foot that went out over an edge ends its swing in the air,
       farther from the face below the edge than the first rings reach */
    double margin = 2 * c->foot_radius;
    if (nearest_holdable(env, probe, radius, coxa, reach, margin, out_point, out_normal))
        return 1;
    sc_vec3 from = v3_madd(probe, up, 0.3 * length), normal;
    double t;
    if (sc_query_raycast(env->query, from, v3_scale(up, -1), 1.5 * length, &t, &normal)) {
        sc_vec3 hit = v3_madd(from, up, -t);
        if (holdable(env, coxa, hit, normal, reach, margin)) {
            *out_point = hit;
            *out_normal = normal;
            return 1;
        }
    }
    return nearest_holdable(env, probe, reach, coxa, reach, margin, out_point, out_normal);
}

int sc_reflex_stance(const sc_creature *c, int leg_index, sc_vec3 position, sc_quat rotation)
{
    const sc_model_leg *leg = &c->model->legs[leg_index];
    const sc_leg_sim *sim = &c->legs[leg_index];
    sc_vec3 up = quat_rotate(rotation, v3(0, 0, 1));
    sc_vec3 rest = v3_add(position, quat_rotate(rotation, v3_scale(leg->rest_foot_body, c->scale)));
    sc_vec3 offset = v3_reject(v3_sub(sim->contact, rest), up);
    double threshold = 0.35 * c->model->attributes.legs[leg_index].max_stride * c->scale;
    return v3_len(offset) > threshold;
}
