/* The world: environment meshes in both engines, creature instances, stepping and outputs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "creature.h"
#include "error.h"
#include "scuttle/material.h"
#include "scuttle/props.h"
#include "shape.h"
#include "vecmath.h"

#define WORLD_MAX_MESHES 1024

struct sc_world {
    sc_world_def def;
    sc_physics *physics;
    sc_query *query;
    int committed;
    double frame_dt; /* the last step's dt */
    int creature_count;
    sc_creature *creatures; /* def.max_creatures slots, reserved at creation */
    int *sweep_order;       /* creatures by body x, kept from step to step (hull gating) */
    double *sweep_x;        /* their body x this substep */
    uint8_t *sweep_near;    /* whether another creature is near each one this substep */
    /* materials and what has which */
    int material_count;
    sc_material_def materials[SC_MAX_MATERIALS];
    int mesh_count;
    int mesh_material[WORLD_MAX_MESHES];
    int prop_count;
    int *prop_material; /* def.max_props slots, reserved with the first prop */
    int dynamic_props;  /* props that physics moves */
    int surfaces_used;  /* a material or a prop was added: feet look up what they strike */
    /* dusty strikes of the last step; room for every leg in every substep, reserved when a
       creature is added */
    sc_strike_sink strikes;
};

sc_world_def sc_default_world_def(void)
{
    sc_world_def def;
    def.gravity = v3(0, 0, -9.81);
    def.substeps = 4;
    def.max_creatures = 256;
    def.max_props = 1024;
    def.prop_tolerance = 0.0005;
    return def;
}

sc_prop_def sc_default_prop_def(void)
{
    sc_prop_def def;
    memset(&def, 0, sizeof def);
    def.shape = SC_SHAPE_BOX;
    def.size = v3(0.1, 0.1, 0.1);
    def.dynamic = 0;
    def.mass = 1;
    def.rotation = quat(1, 0, 0, 0);
    def.material = 0;
    return def;
}

sc_material_def sc_default_material_def(void)
{
    /* a constant, not filled in on each call: the feet read its adhesion every substep */
    static const sc_material_def def = {"default", 0.8, 0, 1000, 180, 0};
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
    sc_creature_env env = {w->physics, w->query, w->def.gravity, w->frame_dt, {0}, NULL};
    if (w->surfaces_used) {
        env.surfaces.materials = w->materials;
        env.surfaces.mesh_material = w->mesh_material;
        env.surfaces.prop_material = w->prop_material;
        env.surfaces.any = 1;
    }
    env.strikes = (sc_strike_sink *)&w->strikes;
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
    if (!(d.prop_tolerance >= 0 && d.prop_tolerance < 1e3))
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: prop_tolerance must be 0..1000 m");
    if (d.max_props < 0 || d.max_props > 1000000)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: max_props must be 0..1000000");
    sc_world *w = calloc(1, sizeof *w);
    if (!w)
        return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory creating the world");
    w->def = d;
    w->material_count = 1;
    w->materials[0] = sc_default_material_def();
    w->creatures = calloc((size_t)d.max_creatures, sizeof(sc_creature));
    w->sweep_order = calloc((size_t)d.max_creatures, sizeof(int));
    w->sweep_x = calloc((size_t)d.max_creatures, sizeof(double));
    w->sweep_near = calloc((size_t)d.max_creatures, sizeof(uint8_t));
    sc_status st = w->creatures && w->sweep_order && w->sweep_x && w->sweep_near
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
    free(w->sweep_order);
    free(w->sweep_x);
    free(w->sweep_near);
    free(w->prop_material);
    free(w->strikes.items);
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
    if (w->mesh_count >= WORLD_MAX_MESHES)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: more than %d meshes",
                       WORLD_MAX_MESHES);
    sc_status st = sc_query_add_mesh(w->query, positions, vertex_count, triangles, triangle_count,
                                     err, err_len);
    if (st != SC_OK)
        return st;
    st = sc_physics_add_static_mesh(w->physics, positions, vertex_count, triangles, triangle_count,
                                    err, err_len);
    if (st == SC_OK)
        w->mesh_material[w->mesh_count++] = 0;
    return st;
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
    /* room for a strike of every leg in every substep */
    int room = (w->creature_count + 1) * SC_MAX_LEGS * w->def.substeps;
    if (room > w->strikes.capacity) {
        sc_strike *grown = realloc(w->strikes.items, sizeof *grown * (size_t)room);
        if (!grown)
            return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory adding a creature");
        w->strikes.items = grown;
        w->strikes.capacity = room;
    }
    sc_creature_env env = env_of(w);
    sc_status st =
        sc_creature_init(&w->creatures[w->creature_count], model, &d, &env, err, err_len);
    if (st != SC_OK)
        return st;
    w->creatures[w->creature_count].id = w->creature_count;
    sc_creature_solve_pose(&w->creatures[w->creature_count], &env);
    if (out_id)
        *out_id = w->creature_count;
    w->sweep_order[w->creature_count] = w->creature_count;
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

/* moves the props' Embree instances to where ODE has put the awake bodies, those that strayed
   more than the tolerance from where the queries see them, and re-commits the props scene at most
   once per frame (a re-commit costs about as much as the rest of a 16-creature step: see
   tests/bench/bench_props.c); returns whether it re-committed */
static int sync_props(sc_world *w)
{
    for (int i = 0; i < w->prop_count; i++) {
        if (!sc_physics_prop_awake(w->physics, i))
            continue;
        sc_vec3 p;
        sc_quat q;
        sc_physics_prop_pose(w->physics, i, &p, &q);
        sc_query_set_prop_pose(w->query, i, p, q, w->def.prop_tolerance);
    }
    return sc_query_update(w->query);
}

/* creatures near each other collide hull against hull (their boxes), whatever their whiskers
   feel; the boxes of creatures with nobody near stay out of the narrow phase, and a box is
   grown by the distance its corners may cover in the substep h, so that hulls meeting fast are
   caught before they overlap */
static void gate_hulls(sc_world *w, double h)
{
    int n = w->creature_count;
    double widest = 0;
    for (int i = 0; i < n; i++) {
        w->sweep_x[i] = sc_physics_position(w->physics, w->creatures[i].body).x;
        w->sweep_near[i] = 0;
        widest = fmax(widest, w->creatures[i].hull_radius);
    }
    /* sort and sweep along x: the order of the last substep is nearly right, so insertion sort
       takes about one pass */
    for (int k = 1; k < n; k++) {
        int moving = w->sweep_order[k], j = k - 1;
        while (j >= 0 && w->sweep_x[w->sweep_order[j]] > w->sweep_x[moving]) {
            w->sweep_order[j + 1] = w->sweep_order[j];
            j--;
        }
        w->sweep_order[j + 1] = moving;
    }
    for (int k = 0; k < n; k++) {
        int i = w->sweep_order[k];
        const sc_creature *a = &w->creatures[i];
        sc_vec3 pa = sc_physics_position(w->physics, a->body);
        /* pairs nearer than 1.5 times their bounding radii, among those close along x */
        for (int m = k + 1; m < n && w->sweep_x[w->sweep_order[m]] - pa.x < 3.0 * widest; m++) {
            int j = w->sweep_order[m];
            const sc_creature *b = &w->creatures[j];
            if (v3_dist(pa, sc_physics_position(w->physics, b->body)) <
                1.5 * (a->hull_radius + b->hull_radius))
                w->sweep_near[i] = w->sweep_near[j] = 1;
        }
    }
    for (int i = 0; i < n; i++) {
        const sc_creature *a = &w->creatures[i];
        double travel =
            (v3_len(sc_physics_velocity(w->physics, a->body)) +
             v3_len(sc_physics_angular_velocity(w->physics, a->body)) * a->hull_radius) *
            h;
        sc_physics_set_hull_contacts(w->physics, a->body, w->sweep_near[i], travel);
    }
}

sc_status sc_world_step(sc_world *w, double dt, char *err, size_t err_len)
{
    if (!(dt > 0) || !isfinite(dt))
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: step dt must be > 0");
    if (!w->committed)
        return sc_fail(SC_ERR_STATE, err, err_len, "world: commit before stepping");
    w->frame_dt = dt;
    w->strikes.count = 0;
    sc_creature_env env = env_of(w);
    double h = dt / w->def.substeps;
    int synced = 0;
    for (int s = 0; s < w->def.substeps; s++) {
        for (int i = 0; i < w->creature_count; i++)
            sc_creature_pre_step(&w->creatures[i], &env, h);
        if (w->creature_count > 1)
            gate_hulls(w, h);
        if (!sc_physics_step(w->physics, h))
            return sc_fail(SC_ERR_ENGINE, err, err_len,
                           "world: the physics engine (ODE) failed inside a step; this world "
                           "can no longer be stepped");
        if (w->dynamic_props && !synced)
            synced = sync_props(w);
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
            out->leg_flags[i] = sim->flags | (sim->hopping ? SC_FLAG_HOP : 0);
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

sc_status sc_world_add_prop(sc_world *w, const sc_prop_def *def, int *out_id, char *err,
                            size_t err_len)
{
    if (w->committed)
        return sc_fail(SC_ERR_STATE, err, err_len, "world: props must be added before commit");
    if (!def)
        return sc_fail(SC_ERR_INVALID, err, err_len, "prop: no definition");
    if (w->prop_count >= w->def.max_props)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "prop %d: the world holds %d props (max_props)", w->prop_count,
                       w->def.max_props);
    const sc_prop_def *d = def;
    int id = w->prop_count;
    if (d->shape < SC_SHAPE_BOX || d->shape > SC_SHAPE_MESH)
        return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: unknown shape %d", id,
                       (int)d->shape);
    if (!v3_finite(d->position) || !isfinite(d->rotation.w) || !isfinite(d->rotation.x) ||
        !isfinite(d->rotation.y) || !isfinite(d->rotation.z))
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "prop %d: position and rotation must be finite", id);
    double qn = sqrt(d->rotation.w * d->rotation.w + d->rotation.x * d->rotation.x +
                     d->rotation.y * d->rotation.y + d->rotation.z * d->rotation.z);
    if (qn < 1e-9)
        return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: rotation is a zero quaternion", id);
    if (d->dynamic && !(d->mass > 0 && isfinite(d->mass)))
        return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: a dynamic prop needs mass > 0", id);
    if (d->material < 0 || d->material >= w->material_count)
        return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: no material %d", id, d->material);
    if (d->shape == SC_SHAPE_MESH && d->dynamic)
        return sc_fail(SC_ERR_INVALID, err, err_len,
                       "prop %d: a mesh prop must be static (use a convex hull for a body)", id);
    int needs_mesh = d->shape == SC_SHAPE_CONVEX || d->shape == SC_SHAPE_MESH;
    if (needs_mesh) {
        if (!d->positions || !d->triangles ||
            d->vertex_count < (d->shape == SC_SHAPE_CONVEX ? 4 : 3) ||
            d->triangle_count < (d->shape == SC_SHAPE_CONVEX ? 4 : 1))
            return sc_fail(SC_ERR_INVALID, err, err_len,
                           "prop %d: a convex or mesh prop needs vertices and triangles", id);
        for (int i = 0; i < 3 * d->vertex_count; i++)
            if (!isfinite(d->positions[i]))
                return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: vertex %d is not finite", id,
                               i / 3);
        for (int i = 0; i < 3 * d->triangle_count; i++)
            if (d->triangles[i] < 0 || d->triangles[i] >= d->vertex_count)
                return sc_fail(SC_ERR_INVALID, err, err_len,
                               "prop %d: triangle %d refers to vertex %d of %d", id, i / 3,
                               d->triangles[i], d->vertex_count);
    } else {
        int needs_z = d->shape == SC_SHAPE_BOX || d->shape == SC_SHAPE_CYLINDER ||
                      d->shape == SC_SHAPE_CAPSULE;
        int ok = d->size.x > 0 && isfinite(d->size.x) && isfinite(d->size.z) &&
                 isfinite(d->size.y) && (!needs_z || d->size.z > 0) &&
                 (d->shape != SC_SHAPE_BOX || d->size.y > 0);
        if (d->shape == SC_SHAPE_CAPSULE)
            ok = ok || (d->size.x > 0 && d->size.z == 0);
        if (!ok)
            return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: size must be > 0", id);
    }
    if (!w->prop_material) {
        w->prop_material = calloc((size_t)w->def.max_props, sizeof(int));
        if (!w->prop_material)
            return sc_fail(SC_ERR_NOMEM, err, err_len, "out of memory adding a prop");
    }
    sc_prop_def nd = *d;
    nd.rotation = quat_normalize(d->rotation);
    /* the shape's triangles for Embree, in the prop's frame */
    sc_shape shape;
    sc_status st = sc_shape_triangles(&nd, &shape, err, err_len);
    if (st != SC_OK)
        return st;
    int qid = -1, pid = -1;
    st = sc_query_add_prop(w->query, shape.positions, shape.vertex_count, shape.triangles,
                           shape.triangle_count, nd.position, nd.rotation, w->def.max_props, &qid,
                           err, err_len);
    sc_shape_free(&shape);
    if (st == SC_OK)
        st = sc_physics_add_prop(w->physics, &nd, w->def.max_props, &pid, err, err_len);
    if (st != SC_OK)
        return st;
    if (qid != id || pid != id)
        return sc_fail(SC_ERR_ENGINE, err, err_len, "prop %d: engines disagree on its index", id);
    w->prop_material[id] = d->material;
    w->dynamic_props += d->dynamic != 0;
    w->surfaces_used = 1;
    w->prop_count++;
    if (out_id)
        *out_id = id;
    return SC_OK;
}

int sc_world_prop_count(const sc_world *w)
{
    return w->prop_count;
}

sc_status sc_world_read_prop(const sc_world *w, int id, double position[3], double rotation[4])
{
    if (id < 0 || id >= w->prop_count)
        return SC_ERR_INVALID;
    sc_vec3 p;
    sc_quat q;
    sc_physics_prop_pose(w->physics, id, &p, &q);
    position[0] = p.x, position[1] = p.y, position[2] = p.z;
    rotation[0] = q.w, rotation[1] = q.x, rotation[2] = q.y, rotation[3] = q.z;
    return SC_OK;
}

/* ASCII case-insensitive equality */
static int same_name(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        int ca = (unsigned char)*a, cb = (unsigned char)*b;
        if (ca >= 'A' && ca <= 'Z')
            ca += 'a' - 'A';
        if (cb >= 'A' && cb <= 'Z')
            cb += 'a' - 'A';
        if (ca != cb)
            return 0;
    }
    return *a == *b;
}

sc_status sc_world_add_material(sc_world *w, const sc_material_def *def, int *out_id, char *err,
                                size_t err_len)
{
    if (!def)
        return sc_fail(SC_ERR_INVALID, err, err_len, "material: no definition");
    size_t len = strnlen(def->name, sizeof def->name);
    if (len == 0 || len > SC_MATERIAL_NAME_MAX)
        return sc_fail(SC_ERR_INVALID, err, err_len, "material: name must be 1..%d bytes",
                       SC_MATERIAL_NAME_MAX);
    const char *name = def->name;
    if (w->material_count >= SC_MAX_MATERIALS)
        return sc_fail(SC_ERR_INVALID, err, err_len, "material %.*s: more than %d materials",
                       (int)len, name, SC_MAX_MATERIALS);
    if (sc_world_find_material(w, name) >= 0)
        return sc_fail(SC_ERR_INVALID, err, err_len, "material %.*s: already defined", (int)len,
                       name);
    struct {
        const char *key;
        double value, lo, hi;
    } checks[] = {
        {"friction", def->friction, 0, 1e3}, {"restitution", def->restitution, 0, 1},
        {"adhesion", def->adhesion, 0, 1e9}, {"slip_angle", def->slip_angle_deg, 0, 180},
        {"dust", def->dust, 0, 1e9},
    };
    for (size_t k = 0; k < sizeof checks / sizeof checks[0]; k++)
        if (!(checks[k].value >= checks[k].lo && checks[k].value <= checks[k].hi))
            return sc_fail(SC_ERR_INVALID, err, err_len, "material %.*s: %s must be %g..%g, not %g",
                           (int)len, name, checks[k].key, checks[k].lo, checks[k].hi,
                           checks[k].value);
    int id = w->material_count++;
    w->materials[id] = *def;
    w->materials[id].name[SC_MATERIAL_NAME_MAX] = 0;
    sc_physics_set_material(w->physics, id, def->friction, def->restitution);
    w->surfaces_used = 1;
    if (out_id)
        *out_id = id;
    return SC_OK;
}

int sc_world_find_material(const sc_world *w, const char *name)
{
    if (!name)
        return -1;
    for (int i = 0; i < w->material_count; i++)
        if (same_name(w->materials[i].name, name))
            return i;
    return -1;
}

int sc_world_material_count(const sc_world *w)
{
    return w->material_count;
}

sc_status sc_world_set_mesh_material(sc_world *w, int mesh, int material, char *err, size_t err_len)
{
    if (mesh < 0 || mesh >= w->mesh_count)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: no mesh %d (%d meshes)", mesh,
                       w->mesh_count);
    if (material < 0 || material >= w->material_count)
        return sc_fail(SC_ERR_INVALID, err, err_len, "mesh %d: no material %d", mesh, material);
    w->mesh_material[mesh] = material;
    sc_physics_set_mesh_material(w->physics, mesh, material);
    return SC_OK;
}

int sc_world_mesh_count(const sc_world *w)
{
    return w->mesh_count;
}

int sc_world_strike_count(const sc_world *w)
{
    return w->strikes.count;
}

int sc_world_read_strikes(const sc_world *w, sc_strike *out, int capacity)
{
    int n = w->strikes.count < capacity ? w->strikes.count : capacity;
    if (n > 0 && out)
        memcpy(out, w->strikes.items, sizeof *out * (size_t)n);
    return n > 0 ? n : 0;
}

sc_status sc_world_set_prop_velocity(sc_world *w, int id, sc_vec3 linear, sc_vec3 angular,
                                     char *err, size_t err_len)
{
    if (id < 0 || id >= w->prop_count)
        return sc_fail(SC_ERR_INVALID, err, err_len, "world: no prop %d", id);
    if (!sc_physics_prop_dynamic(w->physics, id))
        return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: static props do not move", id);
    if (!v3_finite(linear) || !v3_finite(angular))
        return sc_fail(SC_ERR_INVALID, err, err_len, "prop %d: velocity must be finite", id);
    sc_physics_prop_set_velocity(w->physics, id, linear, angular);
    return SC_OK;
}

int sc_world_prop_awake(const sc_world *w, int id)
{
    return id >= 0 && id < w->prop_count && sc_physics_prop_awake(w->physics, id);
}

sc_status sc_world_read_strikes_at(const sc_world *w, int index, sc_strike *out)
{
    if (index < 0 || index >= w->strikes.count)
        return SC_ERR_INVALID;
    *out = w->strikes.items[index];
    return SC_OK;
}
