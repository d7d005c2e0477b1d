/* Props: bodies at rest stay at rest (< 1 mm in 10 s), a dropped box lands, every shape rests,
   feet anchored on a prop follow it and let go when it tips too far, and it all repeats bit for
   bit. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenes.h"
#include "scuttle/props.h"
#include "testing.h"

static sc_world *make_world(const test_mesh *ground, sc_vec3 gravity)
{
    char err[512];
    sc_world_def def = sc_default_world_def();
    def.gravity = gravity;
    sc_world *w = NULL;
    if (sc_world_create(&def, &w, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(w, ground->positions, ground->vertex_count, ground->triangles,
                          ground->triangle_count, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_world_free(w);
        return NULL;
    }
    return w;
}

static int add_prop(sc_world *w, sc_prop_shape shape, sc_vec3 size, sc_vec3 at, sc_quat q,
                    double mass)
{
    char err[512];
    sc_prop_def d = sc_default_prop_def();
    d.shape = shape;
    d.size = size;
    d.position = at;
    d.rotation = q;
    d.dynamic = 1;
    d.mass = mass;
    int id = -1;
    if (sc_world_add_prop(w, &d, &id, err, sizeof err) != SC_OK)
        fprintf(stderr, "%s\n", err);
    return id;
}

static sc_vec3 prop_position(const sc_world *w, int id)
{
    double p[3], q[4];
    sc_world_read_prop(w, id, p, q);
    return (sc_vec3){p[0], p[1], p[2]};
}

/* a hexagonal prism rock as the triangles of its convex hull, radius r, height h, base at z=0 */
static void prism(double r, double h, double *pos, int32_t *tri)
{
    for (int k = 0; k < 6; k++) {
        double a = k * 3.14159265358979 / 3;
        for (int l = 0; l < 2; l++) {
            double *v = pos + 3 * (2 * k + l);
            v[0] = r * cos(a), v[1] = r * sin(a), v[2] = l * h;
        }
    }
    int t = 0;
    for (int k = 0; k < 6; k++) {
        int a0 = 2 * k, a1 = 2 * k + 1, b0 = 2 * ((k + 1) % 6), b1 = b0 + 1;
        int32_t side[6] = {a0, b0, b1, a0, b1, a1};
        memcpy(tri + 3 * t, side, sizeof side);
        t += 2;
    }
    for (int k = 1; k < 5; k++) {
        int32_t caps[6] = {0, 2 * (k + 1), 2 * k, 1, 2 * k + 1, 2 * (k + 1) + 1};
        memcpy(tri + 3 * t, caps, sizeof caps);
        t += 2;
    }
}

static void rest_and_fall(void)
{
    char err[512];
    test_mesh ground = test_flat_ground(3);
    sc_world *w = make_world(&ground, (sc_vec3){0, 0, -9.81});
    test_mesh_free(&ground);
    CHECK(w != NULL);
    if (!w)
        return;
    sc_quat up = {1, 0, 0, 0},
            lying = {cos(0.25 * 3.14159265358979), sin(0.25 * 3.14159265358979), 0, 0};
    int ids[10], n = 0;
    for (int k = 0; k < 3; k++)
        ids[n++] = add_prop(w, SC_SHAPE_BOX, (sc_vec3){0.1, 0.1, 0.1},
                            (sc_vec3){0, 0, 0.05 + 0.1 * k}, up, 0.2);
    ids[n++] =
        add_prop(w, SC_SHAPE_SPHERE, (sc_vec3){0.05, 0, 0}, (sc_vec3){0.4, 0, 0.05}, up, 0.1);
    ids[n++] =
        add_prop(w, SC_SHAPE_CYLINDER, (sc_vec3){0.04, 0, 0.1}, (sc_vec3){-0.4, 0, 0.05}, up, 0.1);
    ids[n++] = add_prop(w, SC_SHAPE_CAPSULE, (sc_vec3){0.03, 0, 0.1}, (sc_vec3){0, 0.4, 0.03},
                        lying, 0.05);
    double pos[36];
    int32_t tri[60];
    prism(0.05, 0.04, pos, tri);
    sc_prop_def rock = sc_default_prop_def();
    rock.shape = SC_SHAPE_CONVEX;
    rock.positions = pos;
    rock.vertex_count = 12;
    rock.triangles = tri;
    rock.triangle_count = 20;
    rock.dynamic = 1;
    rock.mass = 0.1;
    rock.position = (sc_vec3){0, -0.4, 0};
    CHECK(sc_world_add_prop(w, &rock, &ids[n], err, sizeof err) == SC_OK);
    n++;
    int dropped =
        add_prop(w, SC_SHAPE_BOX, (sc_vec3){0.1, 0.1, 0.1}, (sc_vec3){0.8, 0.8, 0.5}, up, 0.2);
    /* a static mesh prop does not move at all */
    sc_prop_def bad = sc_default_prop_def();
    bad.shape = SC_SHAPE_MESH;
    bad.positions = pos;
    bad.vertex_count = 12;
    bad.triangles = tri;
    bad.triangle_count = 20;
    bad.dynamic = 1;
    CHECK(sc_world_add_prop(w, &bad, NULL, err, sizeof err) == SC_ERR_INVALID);
    CHECK(strstr(err, "static") != NULL);
    CHECK(sc_world_commit(w, err, sizeof err) == SC_OK);
    CHECK(sc_world_prop_count(w) == n + 1);

    sc_vec3 start[10];
    for (int i = 0; i < n; i++)
        start[i] = prop_position(w, ids[i]);
    double worst = 0;
    int worst_id = -1;
    for (int f = 0; f < 600; f++) {
        CHECK(sc_world_step(w, 1.0 / 60, err, sizeof err) == SC_OK);
        for (int i = 0; i < n; i++) {
            double d = test_vec_distance(prop_position(w, ids[i]), start[i]);
            if (d > worst)
                worst = d, worst_id = i;
        }
    }
    printf("props at rest: worst drift in 10 s %.3f mm (prop %d)\n", 1000 * worst, worst_id);
    CHECKF(worst < 1e-3, "drift %.3f mm", 1000 * worst);
    /* the rock's frame has its origin at its base: resting, the base stays on the ground */
    CHECKF(fabs(prop_position(w, ids[n - 1]).z) < 1e-3, "rock base at %g",
           prop_position(w, ids[n - 1]).z);
    sc_vec3 landed = prop_position(w, dropped);
    printf("dropped box at z = %.4f m, awake %d\n", landed.z, sc_world_prop_awake(w, dropped));
    CHECKF(fabs(landed.z - 0.05) < 2e-3, "landed at %g", landed.z);
    CHECK(!sc_world_prop_awake(w, dropped));
    sc_world_free(w);
}

typedef struct follow_result {
    double worst_off; /* anchored contacts off the plank's top while it moved, metres */
    int released;     /* legs that let go after the plank tipped */
    int legs;
    uint64_t hash;
} follow_result;

/* a creature idle on a floating plank that starts to turn (no gravity, nothing else) */
static follow_result follow(sc_model *model)
{
    char err[512];
    follow_result r = {0, 0, 0, 0xcbf29ce484222325ULL};
    test_mesh ground = test_flat_ground(0.05);
    for (int i = 0; i < ground.vertex_count; i++)
        ground.positions[3 * i + 2] = -5; /* far below, so that only the plank is near */
    sc_world *w = make_world(&ground, (sc_vec3){0, 0, 0});
    test_mesh_free(&ground);
    if (!w)
        return r;
    int plank = add_prop(w, SC_SHAPE_BOX, (sc_vec3){1.0, 1.0, 0.04}, (sc_vec3){0, 0, -0.02},
                         (sc_quat){1, 0, 0, 0}, 5.0);
    sc_world_commit(w, err, sizeof err);
    sc_creature_def cd = sc_default_creature_def();
    cd.position = (sc_vec3){0, 0, 0.05};
    int id;
    if (sc_world_add_creature(w, model, &cd, &id, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_world_free(w);
        return r;
    }
    int legs = sc_model_leg_count(model);
    r.legs = legs;
    /* settle, then turn the plank about x at 1 rad/s */
    for (int f = 0; f < 20; f++)
        sc_world_step(w, 1.0 / 60, err, sizeof err);
    sc_world_set_prop_velocity(w, plank, (sc_vec3){0, 0, 0.05}, (sc_vec3){1, 0, 0}, err,
                               sizeof err);
    int left[SC_MAX_LEGS] = {0};
    for (int f = 0; f < 60; f++) {
        sc_world_step(w, 1.0 / 60, err, sizeof err);
        double p[3], q[4];
        sc_world_read_prop(w, plank, p, q);
        sc_quat rq = {q[0], q[1], q[2], q[3]};
        double angle = 2 * acos(fmin(1.0, fabs(q[0]))) * 180 / 3.14159265358979;
        sc_vec3 n = {2 * (rq.x * rq.z + rq.w * rq.y), 2 * (rq.y * rq.z - rq.w * rq.x),
                     1 - 2 * (rq.x * rq.x + rq.y * rq.y)};
        sc_vec3 top = {p[0] + 0.02 * n.x, p[1] + 0.02 * n.y, p[2] + 0.02 * n.z};
        int32_t states[SC_MAX_LEGS];
        double contacts[3 * SC_MAX_LEGS];
        sc_creature_output out = {0};
        out.leg_states = states;
        out.contacts = contacts;
        sc_world_read_creature(w, id, &out);
        r.hash = test_hash(r.hash, p, sizeof p);
        r.hash = test_hash(r.hash, q, sizeof q);
        r.hash = test_hash(r.hash, out.root_position, sizeof out.root_position);
        r.hash = test_hash(r.hash, contacts, sizeof(double) * 3 * (size_t)legs);
        for (int i = 0; i < legs; i++) {
            if (states[i] == SC_LEG_STANCE && angle < 30) {
                double off =
                    fabs((contacts[3 * i] - top.x) * n.x + (contacts[3 * i + 1] - top.y) * n.y +
                         (contacts[3 * i + 2] - top.z) * n.z);
                r.worst_off = fmax(r.worst_off, off);
            }
            if (states[i] != SC_LEG_STANCE && angle > 34 && !left[i]) {
                left[i] = 1;
                r.released++;
            }
        }
    }
    sc_world_free(w);
    return r;
}

int main(void)
{
    rest_and_fall();
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("props rest fall follow");
    follow_result a = follow(model), b = follow(model);
    printf("feet on a turning plank: worst %.3f mm off its top before 30 deg, %d of %d legs let "
           "go past 35 deg\n",
           1000 * a.worst_off, a.released, a.legs);
    CHECKF(a.worst_off < 1e-3, "contacts %.3f mm off the plank", 1000 * a.worst_off);
    CHECKF(a.released >= a.legs / 2, "%d legs let go", a.released);
    CHECKF(a.hash == b.hash, "two runs differ");
    sc_model_free(model);
    return sc_test_finish("props rest fall follow");
}
