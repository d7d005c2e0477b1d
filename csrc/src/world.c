/* The world: environment meshes in both engines, creature instances, stepping and outputs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "creature.h"
#include "error.h"
#include "vecmath.h"

struct sc_world {
    sc_world_def def;
    sc_physics *physics;
    sc_query *query;
    int committed;
    double frame_dt; /* the last step's dt */
    int creature_count;
    sc_creature *creatures; /* def.max_creatures slots, reserved at creation */
};

sc_world_def sc_default_world_def(void)
{
    sc_world_def def;
    def.gravity = v3(0, 0, -9.81);
    def.substeps = 4;
    def.max_creatures = 256;
    return def;
}

sc_creature_def sc_default_creature_def(void)
{
    sc_creature_def def;
    def.position = v3(0, 0, 0);
    def.up = v3(0, 0, 0);
    def.heading_deg = 0;
    def.scale = 1;
    def.seed = 1;
    def.orient_mode = SC_ORIENT_FEET;
    def.orient_swing_rate = 0;
    return def;
}

static sc_creature_env env_of(const sc_world *w)
{
    sc_creature_env env = {w->physics, w->query, w->def.gravity, w->frame_dt};
    return env;
}

sc_status sc_world_create(const sc_world_def *def, sc_world **out, char *err, size_t err_len)
{
    sc_world_def d = def ? *def : sc_default_world_def();
    if (d.substeps < 1 || d.substeps > 64)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: substeps must be 1..64, not %d",
                       d.substeps);
    if (d.max_creatures < 1 || d.max_creatures > 65536)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: max_creatures must be 1..65536");
    if (!v3_finite(d.gravity))
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: gravity must be finite");
    sc_world *w = calloc(1, sizeof *w);
    if (!w)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory creating the world");
    w->def = d;
    w->creatures = calloc((size_t)d.max_creatures, sizeof(sc_creature));
    sc_status st = w->creatures
                       ? SC_OK
                       : sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory creating the world");
    if (st == SC_OK)
        st = sc_physics_create(d.gravity, d.max_creatures * (SC_MAX_LEGS + 1), &w->physics, err,
                               err_len);
    if (st == SC_OK)
        st = sc_query_create(&w->query, err, err_len);
    if (st != SC_OK) {
        sc_world_free(w);
        return st;
    }
    *out = w;
    return SC_OK;
}

void sc_world_free(sc_world *w)
{
    if (!w)
        return;
    for (int i = 0; i < w->creature_count; i++)
        sc_creature_release(&w->creatures[i]);
    free(w->creatures);
    sc_physics_free(w->physics);
    sc_query_free(w->query);
    free(w);
}

sc_status sc_world_add_mesh(sc_world *w, const double *positions, int vertex_count,
                            const int32_t *triangles, int triangle_count, char *err, size_t err_len)
{
    if (w->committed)
        return sc_fail(SC_ERR_STATE, err, err_len, "world: meshes must be added before commit");
    if (!positions || !triangles || vertex_count < 3 || triangle_count < 1)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "world: a mesh needs at least 3 vertices and 1 triangle (got %d, %d)",
                       vertex_count, triangle_count);
    for (int i = 0; i < 3 * vertex_count; i++)
        if (!isfinite(positions[i]))
            return sc_fail(SC_ERR_INVALID, err, err_len, "world: mesh vertex %d is not finite",
                           i / 3);
    for (int i = 0; i < 3 * triangle_count; i++)
        if (triangles[i] < 0 || triangles[i] >= vertex_count)
            return sc_fail(SC_ERR_INVALID, err, err_len,
                           "world: triangle %d refers to vertex %d of %d", i / 3, triangles[i],
                           vertex_count);
    sc_status st = sc_query_add_mesh(w->query, positions, vertex_count, triangles, triangle_count,
                                     err, err_len);
    if (st != SC_OK)
        return st;
    return sc_physics_add_static_mesh(w->physics, positions, vertex_count, triangles,
                                      triangle_count, err, err_len);
}

sc_status sc_world_commit(sc_world *w, char *err, size_t err_len)
{
    if (w->committed)
        return SC_OK;
    if (sc_query_triangle_count(w->query) == 0)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "world: the environment is empty (no triangles)");
    sc_status st = sc_query_commit(w->query, err, err_len);
    if (st == SC_OK)
        w->committed = 1;
    return st;
}

sc_status sc_world_add_creature(sc_world *w, const sc_model *model, const sc_creature_def *def,
                                int *out_id, char *err, size_t err_len)
{
    if (!w->committed)
        return sc_fail(SC_ERR_STATE, err, err_len,
                       "world: commit the environment before adding creatures");
    if (w->creature_count >= w->def.max_creatures)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: full (%d creatures)",
                       w->def.max_creatures);
    sc_creature_def d = def ? *def : sc_default_creature_def();
    sc_creature_env env = env_of(w);
    sc_status st =
        sc_creature_init(&w->creatures[w->creature_count], model, &d, &env, err, err_len);
    if (st != SC_OK)
        return st;
    sc_creature_solve_pose(&w->creatures[w->creature_count], &env);
    if (out_id)
        *out_id = w->creature_count;
    w->creature_count++;
    return SC_OK;
}

int sc_world_creature_count(const sc_world *w)
{
    return w->creature_count;
}

sc_status sc_world_set_steering(sc_world *w, int id, const sc_steering *steering, char *err,
                                size_t err_len)
{
    if (id < 0 || id >= w->creature_count)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: no creature %d", id);
    if (steering->mode < SC_STEER_IDLE || steering->mode > SC_STEER_GOAL)
        return sc_fail(SC_ERR_INVALID, err, err_len, "steering: unknown mode %d",
                       (int)steering->mode);
    if (!v3_finite(steering->velocity) || !v3_finite(steering->goal) ||
        !isfinite(steering->speed) || !isfinite(steering->arrive_radius) || steering->speed < 0 ||
        steering->arrive_radius < 0)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "steering: velocity, goal, speed and arrive_radius must be finite, speed "
                       "and radius >= 0");
    w->creatures[id].steering = *steering;
    return SC_OK;
}

sc_status sc_world_step(sc_world *w, double dt, char *err, size_t err_len)
{
    if (!(dt > 0) || !isfinite(dt))
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: step dt must be > 0");
    if (!w->committed)
        return sc_fail(SC_ERR_STATE, err, err_len, "world: commit before stepping");
    w->frame_dt = dt;
    sc_creature_env env = env_of(w);
    double h = dt / w->def.substeps;
    for (int s = 0; s < w->def.substeps; s++) {
        for (int i = 0; i < w->creature_count; i++)
            sc_creature_pre_step(&w->creatures[i], &env, h);
        sc_physics_step(w->physics, h);
        for (int i = 0; i < w->creature_count; i++)
            sc_creature_post_step(&w->creatures[i], &env, h);
    }
    for (int i = 0; i < w->creature_count; i++) {
        sc_creature_solve_pose(&w->creatures[i], &env);
        sc_vec3 p;
        sc_quat q;
        sc_creature_body(&w->creatures[i], &env, &p, &q);
        if (!v3_finite(p) || !isfinite(q.w))
            return sc_fail(SC_ERR_ENGINE, err, err_len, "world: creature %d became non-finite", i);
    }
    return SC_OK;
}

sc_status sc_world_read_creature(const sc_world *w, int id, sc_creature_output *out)
{
    if (id < 0 || id >= w->creature_count)
        return SC_ERR_INVALID;
    const sc_creature *c = &w->creatures[id];
    const sc_model *m = c->model;
    sc_creature_env env = env_of(w);
    sc_vec3 p;
    sc_quat q;
    sc_creature_body(c, &env, &p, &q);
    sc_quat root = quat_normalize(quat_mul(q, m->root_in_body));
    out->root_position[0] = p.x, out->root_position[1] = p.y, out->root_position[2] = p.z;
    out->root_rotation[0] = root.w, out->root_rotation[1] = root.x;
    out->root_rotation[2] = root.y, out->root_rotation[3] = root.z;
    if (out->bone_rotations)
        memcpy(out->bone_rotations, c->bone_rotations,
               sizeof(double) * 4 * (size_t)m->skeleton.bone_count);
    for (int i = 0; i < m->leg_count; i++) {
        const sc_leg_sim *sim = &c->legs[i];
        sc_vec3 t = sc_physics_position(w->physics, sim->body);
        if (out->leg_states)
            out->leg_states[i] = sim->state;
        if (out->leg_flags)
            out->leg_flags[i] = sim->flags;
        if (out->phases)
            out->phases[i] = sim->phase;
        if (out->targets)
            out->targets[3 * i] = t.x, out->targets[3 * i + 1] = t.y, out->targets[3 * i + 2] = t.z;
        if (out->contacts)
            out->contacts[3 * i] = sim->contact.x, out->contacts[3 * i + 1] = sim->contact.y,
                              out->contacts[3 * i + 2] = sim->contact.z;
        if (out->contact_normals)
            out->contact_normals[3 * i] = sim->normal.x,
                                     out->contact_normals[3 * i + 1] = sim->normal.y,
                                     out->contact_normals[3 * i + 2] = sim->normal.z;
    }
    return SC_OK;
}

sc_status sc_world_body_state(const sc_world *w, int id, sc_body_state *out)
{
    if (id < 0 || id >= w->creature_count)
        return SC_ERR_INVALID;
    const sc_creature *c = &w->creatures[id];
    sc_creature_env env = env_of(w);
    sc_creature_body(c, &env, &out->position, &out->rotation);
    out->velocity = sc_physics_velocity(w->physics, c->body);
    sc_vec3 support = v3(0, 0, 0);
    int anchored = 0;
    for (int i = 0; i < c->model->leg_count; i++) {
        support = v3_add(support, c->legs[i].contact);
        anchored += c->legs[i].state == SC_LEG_STANCE;
    }
    support = v3_scale(support, 1.0 / c->model->leg_count);
    out->elevation = v3_dot(v3_sub(out->position, support), c->target_up);
    out->anchored = anchored;
    return SC_OK;
}

int sc_world_nearest_surface(const sc_world *w, sc_vec3 p, double max_distance, sc_vec3 *out_point,
                             sc_vec3 *out_normal)
{
    return sc_query_nearest(w->query, p, max_distance, out_point, out_normal);
}

int sc_world_raycast(const sc_world *w, sc_vec3 origin, sc_vec3 dir, double max_t, double *out_t,
                     sc_vec3 *out_normal)
{
    return sc_query_raycast(w->query, origin, v3_norm(dir), max_t, out_t, out_normal);
}
