/* Test scenes: flat ground and the staircase, model loading, hashing. */
#include "scenes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scuttle/attributes.h"
#include "scuttle/skeleton.h"
#include "testing.h"

static void add_vertex(test_mesh *m, const double p[3])
{
    m->positions = realloc(m->positions, sizeof(double) * 3 * (size_t)(m->vertex_count + 1));
    for (int k = 0; k < 3; k++)
        m->positions[3 * m->vertex_count + k] = p[k];
    m->vertex_count++;
}

static void add_triangle(test_mesh *m, int a, int b, int c)
{
    m->triangles = realloc(m->triangles, sizeof(int32_t) * 3 * (size_t)(m->triangle_count + 1));
    m->triangles[3 * m->triangle_count] = a;
    m->triangles[3 * m->triangle_count + 1] = b;
    m->triangles[3 * m->triangle_count + 2] = c;
    m->triangle_count++;
}

void test_mesh_quad(test_mesh *m, const double a[3], const double b[3], const double c[3],
                    const double d[3])
{
    int base = m->vertex_count;
    add_vertex(m, a);
    add_vertex(m, b);
    add_vertex(m, c);
    add_vertex(m, d);
    add_triangle(m, base, base + 1, base + 2);
    add_triangle(m, base, base + 2, base + 3);
}

void test_mesh_free(test_mesh *m)
{
    free(m->positions);
    free(m->triangles);
}

void test_mesh_box(test_mesh *m, const double lo[3], const double hi[3])
{
    double p[8][3];
    for (int k = 0; k < 8; k++) {
        p[k][0] = (k & 1) ? hi[0] : lo[0];
        p[k][1] = (k & 2) ? hi[1] : lo[1];
        p[k][2] = (k & 4) ? hi[2] : lo[2];
    }
    /* corners by bit: 1 = +x, 2 = +y, 4 = +z */
    test_mesh_quad(m, p[4], p[5], p[7], p[6]); /* top */
    test_mesh_quad(m, p[0], p[2], p[3], p[1]); /* bottom */
    test_mesh_quad(m, p[1], p[3], p[7], p[5]); /* +x */
    test_mesh_quad(m, p[0], p[4], p[6], p[2]); /* -x */
    test_mesh_quad(m, p[2], p[6], p[7], p[3]); /* +y */
    test_mesh_quad(m, p[0], p[1], p[5], p[4]); /* -y */
}

/* v rotated by the unit quaternion q */
sc_vec3 test_rotate(sc_quat q, sc_vec3 v)
{
    /* t = 2 (q.xyz x v); v' = v + w t + q.xyz x t */
    double tx = 2 * (q.y * v.z - q.z * v.y), ty = 2 * (q.z * v.x - q.x * v.z),
           tz = 2 * (q.x * v.y - q.y * v.x);
    return (sc_vec3){v.x + q.w * tx + q.y * tz - q.z * ty, v.y + q.w * ty + q.z * tx - q.x * tz,
                     v.z + q.w * tz + q.x * ty - q.y * tx};
}

test_mesh test_flat_ground(double half)
{
    test_mesh m = {0};
    test_mesh_quad(&m, (double[]){-half, -half, 0}, (double[]){half, -half, 0},
                   (double[]){half, half, 0}, (double[]){-half, half, 0});
    return m;
}

test_mesh test_stairs(void)
{
    test_mesh m = {0};
    double w = 0.5;
    /* ground before the first riser */
    test_mesh_quad(&m, (double[]){-2, -w, 0}, (double[]){STAIRS_START, -w, 0},
                   (double[]){STAIRS_START, w, 0}, (double[]){-2, w, 0});
    for (int k = 0; k < STAIRS_STEPS; k++) {
        double x0 = STAIRS_START + k * STAIRS_TREAD, x1 = x0 + STAIRS_TREAD;
        double z0 = k * STAIRS_RISER, z1 = z0 + STAIRS_RISER;
        if (k == STAIRS_STEPS - 1)
            x1 = x0 + 2.0; /* a landing at the top */
        /* riser facing -x, then the tread facing +z */
        test_mesh_quad(&m, (double[]){x0, w, z0}, (double[]){x0, -w, z0}, (double[]){x0, -w, z1},
                       (double[]){x0, w, z1});
        test_mesh_quad(&m, (double[]){x0, -w, z1}, (double[]){x1, -w, z1}, (double[]){x1, w, z1},
                       (double[]){x0, w, z1});
    }
    return m;
}

double test_stairs_height(double x)
{
    if (x < STAIRS_START)
        return 0;
    int k = (int)floor((x - STAIRS_START) / STAIRS_TREAD);
    if (k >= STAIRS_STEPS)
        k = STAIRS_STEPS - 1;
    return (k + 1) * STAIRS_RISER;
}

double test_stairs_depth(double x, double z)
{
    double h = test_stairs_height(x);
    if (z >= h)
        return 0;
    double depth = h - z;
    if (x >= STAIRS_START) {
        /* the way out backwards through this step's riser, when above the step below */
        int k = (int)floor((x - STAIRS_START) / STAIRS_TREAD);
        if (k >= STAIRS_STEPS)
            k = STAIRS_STEPS - 1;
        double below = k * STAIRS_RISER;
        double riser_x = STAIRS_START + k * STAIRS_TREAD;
        if (z > below && x - riser_x < depth)
            depth = x - riser_x;
    }
    return depth;
}

sc_model *test_load_model(const char *name)
{
    char err[512], path[256];
    sc_skeleton *skeleton = NULL;
    sc_attributes attributes;
    sc_axis_def axes = sc_default_axis_def();
    snprintf(path, sizeof path, "rigs/%s.skeleton.xml", name);
    if (sc_skeleton_load_xml(sc_test_path(path), &axes, &skeleton, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        return NULL;
    }
    snprintf(path, sizeof path, "presets/%s.json", name);
    if (sc_attributes_load_json(sc_test_path(path), &attributes, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_skeleton_free(skeleton);
        return NULL;
    }
    sc_model *model = NULL;
    sc_model_def def = sc_default_model_def();
    if (sc_model_compile(skeleton, &attributes, &def, &model, err, sizeof err) != SC_OK)
        fprintf(stderr, "%s\n", err);
    sc_skeleton_free(skeleton);
    return model;
}

sc_world *test_world(const test_mesh *mesh, int substeps)
{
    char err[512];
    sc_world_def def = sc_default_world_def();
    def.substeps = substeps;
    def.max_creatures = 300;
    sc_world *world = NULL;
    if (sc_world_create(&def, &world, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(world, mesh->positions, mesh->vertex_count, mesh->triangles,
                          mesh->triangle_count, err, sizeof err) != SC_OK ||
        sc_world_commit(world, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_world_free(world);
        return NULL;
    }
    return world;
}

int test_stairs_track(const sc_model *model, const char *species, sc_vec3 start, double heading_deg,
                      sc_vec3 goal, int seed, int frames, double *x, double *z,
                      sc_quat *final_rotation)
{
    test_mesh mesh = test_stairs();
    sc_world *world = test_world(&mesh, 4);
    test_mesh_free(&mesh);
    if (!world)
        return -1;
    char err[512];
    int id = -1, status = 0;
    sc_creature_def def = sc_default_creature_def();
    def.position = start;
    def.heading_deg = heading_deg;
    def.seed = (uint64_t)seed;
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, goal, 0.0, 0.03};
    if (sc_world_add_creature(world, model, &def, &id, err, sizeof err) != SC_OK ||
        sc_world_set_steering(world, id, &steer, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s: %s\n", species, err);
        sc_world_free(world);
        return -1;
    }
    sc_creature_output out = {0};
    for (int f = 0; f < frames; f++) {
        if (sc_world_step(world, 1.0 / 60.0, err, sizeof err) != SC_OK) {
            fprintf(stderr, "%s seed %d, frame %d: %s\n", species, seed, f, err);
            status = -1;
            break;
        }
        sc_world_read_creature(world, id, &out);
        x[f] = out.root_position[0];
        z[f] = out.root_position[2];
        if (!isfinite(x[f]) || !isfinite(z[f])) {
            fprintf(stderr, "%s seed %d, frame %d: a non-finite root\n", species, seed, f);
            status = -1;
            break;
        }
    }
    if (final_rotation) {
        sc_body_state body;
        *final_rotation = sc_world_body_state(world, id, &body) == SC_OK ? body.rotation
                                                                         : (sc_quat){NAN, 0, 0, 0};
    }
    sc_world_free(world);
    return status;
}

uint64_t test_hash(uint64_t hash, const void *data, size_t size)
{
    const unsigned char *bytes = data;
    for (size_t i = 0; i < size; i++) {
        hash ^= bytes[i];
        hash *= 0x100000001b3ULL;
    }
    return hash;
}

double test_quat_distance(sc_quat a, sc_quat b)
{
    double d1 = fabs(a.w - b.w) + fabs(a.x - b.x) + fabs(a.y - b.y) + fabs(a.z - b.z);
    double d2 = fabs(a.w + b.w) + fabs(a.x + b.x) + fabs(a.y + b.y) + fabs(a.z + b.z);
    return d1 < d2 ? d1 : d2;
}

double test_vec_distance(sc_vec3 a, sc_vec3 b)
{
    return fabs(a.x - b.x) + fabs(a.y - b.y) + fabs(a.z - b.z);
}

/* every bone of a is in b with the same parent (by name), transform within tol */
void test_check_same_skeleton(const sc_skeleton *a, const sc_skeleton *b, double tol,
                              const char *what)
{
    CHECKF(a->bone_count == b->bone_count, "%s: %d vs %d bones", what, a->bone_count,
           b->bone_count);
    for (int i = 0; i < a->bone_count; i++) {
        const sc_bone *x = &a->bones[i];
        int j = sc_skeleton_find(b, x->name);
        CHECKF(j >= 0, "%s: bone %s lost", what, x->name);
        if (j < 0)
            continue;
        const sc_bone *y = &b->bones[j];
        if (x->parent < 0)
            CHECKF(y->parent < 0, "%s: %s should be a root", what, x->name);
        else
            CHECKF(y->parent >= 0 &&
                       strcmp(b->bones[y->parent].name, a->bones[x->parent].name) == 0,
                   "%s: %s parent changed", what, x->name);
        CHECKF(test_vec_distance(x->position, y->position) < tol, "%s: %s position moved by %g",
               what, x->name, test_vec_distance(x->position, y->position));
        CHECKF(test_quat_distance(x->rotation, y->rotation) < tol, "%s: %s rotation changed by %g",
               what, x->name, test_quat_distance(x->rotation, y->rotation));
        CHECKF(test_vec_distance(x->scale, y->scale) < tol, "%s: %s scale changed", what, x->name);
    }
}

/* the walk scenario's length at 60 Hz: 10 s on flat ground; 15 s up the stairs, whose climb
   (1.5 m along, 0.5 m up, ten risers each a wall to the huntsman) takes 9.5-11.5 s depending on
   the seed */
#define FLAT_FRAMES 600
#define STAIRS_FRAMES 900
#define FPS 60.0

static double walk_depth_of(int stairs, const double *p)
{
    return stairs ? test_stairs_depth(p[0], p[2]) : (p[2] < 0 ? -p[2] : 0);
}

walk_metrics test_walk(sc_model *model, int stairs, sc_vec3 goal, double heading_deg)
{
    walk_metrics result = {0, 0, 0, 99, 0, -1, 0};
    test_mesh mesh = stairs ? test_stairs() : test_flat_ground(5);
    sc_world *world = test_world(&mesh, 4);
    test_mesh_free(&mesh);
    if (!world) {
        result.non_finite = 1;
        return result;
    }
    char err[512];
    int id;
    sc_creature_def def = sc_default_creature_def();
    def.position = (sc_vec3){0, 0, 0.05};
    def.seed = 7;
    def.heading_deg = heading_deg;
    if (sc_world_add_creature(world, model, &def, &id, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        result.non_finite = 1;
        sc_world_free(world);
        return result;
    }
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, goal, 0.0, 0.03};
    sc_world_set_steering(world, id, &steer, err, sizeof err);

    int bones = sc_model_bone_count(model), legs = sc_model_leg_count(model);
    double *rotations = malloc(sizeof(double) * 4 * (size_t)bones);
    double *positions = malloc(sizeof(double) * 3 * (size_t)bones);
    double *previous_rotations = malloc(sizeof(double) * 4 * (size_t)bones);
    int32_t states[SC_MAX_LEGS], previous_states[SC_MAX_LEGS];
    double anchored_at[SC_MAX_LEGS][3];
    sc_leg_info info[SC_MAX_LEGS];
    for (int l = 0; l < legs; l++) {
        sc_model_leg_info(model, l, &info[l]);
        previous_states[l] = -1;
    }
    sc_creature_output out = {0};
    out.bone_rotations = rotations;
    out.leg_states = states;
    int frames = stairs ? STAIRS_FRAMES : FLAT_FRAMES;
    for (int f = 0; f < frames; f++) {
        if (sc_world_step(world, 1.0 / FPS, err, sizeof err) != SC_OK) {
            fprintf(stderr, "frame %d: %s\n", f, err);
            result.non_finite++;
            break;
        }
        sc_world_read_creature(world, id, &out);
        sc_vec3 root = {out.root_position[0], out.root_position[1], out.root_position[2]};
        sc_quat root_rot = {out.root_rotation[0], out.root_rotation[1], out.root_rotation[2],
                            out.root_rotation[3]};
        sc_model_forward_kinematics(model, &root, &root_rot, 1.0, rotations, positions);
        int finite = 1;
        for (int i = 0; i < 3 * bones; i++)
            finite &= isfinite(positions[i]);
        for (int i = 0; i < 4 * bones; i++)
            finite &= isfinite(rotations[i]);
        result.non_finite += !finite;
        /* each bone's turn since the last frame: the angle of the rotation between the two */
        for (int b = 0; f > 0 && b < bones; b++) {
            const double *q = rotations + 4 * b, *p = previous_rotations + 4 * b;
            double dot = fabs(q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] * p[3]);
            double turn = 2.0 * acos(fmin(1.0, dot)) * 180.0 / acos(-1.0);
            if (turn > result.largest_turn)
                result.largest_turn = turn;
        }
        memcpy(previous_rotations, rotations, sizeof(double) * 4 * (size_t)bones);

        int anchored = 0;
        for (int l = 0; l < legs; l++) {
            const double *foot = positions + 3 * info[l].bones[info[l].joint_count];
            if (states[l] == SC_LEG_STANCE) {
                anchored++;
                if (previous_states[l] != SC_LEG_STANCE) {
                    memcpy(anchored_at[l], foot, sizeof anchored_at[l]);
                } else {
                    double d = sqrt(pow(foot[0] - anchored_at[l][0], 2) +
                                    pow(foot[1] - anchored_at[l][1], 2) +
                                    pow(foot[2] - anchored_at[l][2], 2));
                    if (d > result.worst_slip)
                        result.worst_slip = d;
                }
            }
            previous_states[l] = states[l];
            /* every point along the leg's segments, from the coxa base to the foot */
            for (int k = 0; k < info[l].joint_count; k++) {
                const double *a = positions + 3 * info[l].bones[k];
                const double *b = positions + 3 * info[l].bones[k + 1];
                for (int s = 0; s <= 8; s++) {
                    double p[3];
                    for (int c = 0; c < 3; c++)
                        p[c] = a[c] + (b[c] - a[c]) * s / 8.0;
                    double d = walk_depth_of(stairs, p);
                    if (d > result.worst_depth)
                        result.worst_depth = d;
                }
            }
        }
        if (anchored < result.fewest_anchored)
            result.fewest_anchored = anchored;
        double dist =
            sqrt(pow(root.x - goal.x, 2) + pow(root.y - goal.y, 2) + pow(root.z - goal.z, 2));
        if (dist < 0.1 && result.reached_frame < 0)
            result.reached_frame = f;
        result.final_distance = dist;
    }
    free(rotations);
    free(positions);
    free(previous_rotations);
    sc_world_free(world);
    return result;
}

void test_check_walk(const char *name, walk_metrics m, int legs)
{
    printf("%-8s reached at frame %4d, final distance %.3f m, worst anchored slip %.3f mm, "
           "deepest leg point %.3f mm, fewest anchored %d/%d, non-finite frames %d, "
           "largest bone turn %.1f deg\n",
           name, m.reached_frame, m.final_distance, m.worst_slip * 1e3, m.worst_depth * 1e3,
           m.fewest_anchored, legs, m.non_finite, m.largest_turn);
    CHECKF(m.reached_frame >= 0, "%s: goal not reached (%.3f m away at the end)", name,
           m.final_distance);
    CHECKF(m.worst_slip <= 1e-3, "%s: an anchored foot moved %.3f mm", name, m.worst_slip * 1e3);
    CHECKF(m.worst_depth <= 2e-3, "%s: a leg point %.3f mm below the surface", name,
           m.worst_depth * 1e3);
    CHECKF(m.fewest_anchored * 2 >= legs, "%s: only %d feet anchored", name, m.fewest_anchored);
    CHECKF(m.non_finite == 0, "%s: %d frames with non-finite output", name, m.non_finite);
    CHECKF(m.largest_turn <= 30.0, "%s: a bone turned %.1f degrees in one frame", name,
           m.largest_turn);
}

/* material scenes: a pane of one material rising from a floor */
sc_material_def test_glass(void)
{
    sc_material_def m = sc_default_material_def();
    strcpy(m.name, "glass");
    m.friction = 0.1;
    m.adhesion = 0.0001;
    m.slip_angle_deg = 30;
    return m;
}

sc_material_def test_wood(void)
{
    sc_material_def m = sc_default_material_def();
    strcpy(m.name, "wood");
    m.friction = 0.9;
    m.adhesion = 0.01;
    m.slip_angle_deg = 180;
    return m;
}

double test_climb_pane(sc_model *model, const sc_material_def *material, double slope_deg,
                       double *pane_length)
{
    char err[512];
    const double x0 = 0.03, length = 0.2, half = 0.1;
    double a = slope_deg * 3.14159265358979 / 180;
    test_mesh floor = {0}, pane = {0};
    test_mesh_quad(&floor, (double[]){-0.3, -half, 0}, (double[]){x0, -half, 0},
                   (double[]){x0, half, 0}, (double[]){-0.3, half, 0});
    double x1 = x0 + length * cos(a), z1 = length * sin(a);
    test_mesh_quad(&pane, (double[]){x0, -half, 0}, (double[]){x1, -half, z1},
                   (double[]){x1, half, z1}, (double[]){x0, half, 0});
    sc_world_def def = sc_default_world_def();
    sc_world *w = NULL;
    int mat = -1, id = -1;
    double best = -1;
    if (sc_world_create(&def, &w, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(w, floor.positions, floor.vertex_count, floor.triangles,
                          floor.triangle_count, err, sizeof err) != SC_OK ||
        sc_world_add_mesh(w, pane.positions, pane.vertex_count, pane.triangles, pane.triangle_count,
                          err, sizeof err) != SC_OK ||
        sc_world_add_material(w, material, &mat, err, sizeof err) != SC_OK ||
        sc_world_set_mesh_material(w, 1, mat, err, sizeof err) != SC_OK ||
        sc_world_commit(w, err, sizeof err) != SC_OK)
        goto done;
    sc_creature_def cd = sc_default_creature_def();
    cd.position = (sc_vec3){-0.03, 0, 0};
    if (sc_world_add_creature(w, model, &cd, &id, err, sizeof err) != SC_OK)
        goto done;
    /* the goal: near the top of the pane */
    sc_vec3 goal = {x0 + 0.8 * length * cos(a), 0, 0.8 * length * sin(a)};
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, goal, 0, 0.005};
    sc_world_set_steering(w, id, &steer, err, sizeof err);
    best = 0;
    for (int f = 0; f < 600; f++) {
        if (sc_world_step(w, 1.0 / 60, err, sizeof err) != SC_OK)
            goto done;
        sc_body_state b;
        sc_world_body_state(w, id, &b);
        best = fmax(best, b.position.z);
    }
done:
    if (best < 0)
        fprintf(stderr, "%s\n", err);
    if (pane_length)
        *pane_length = length;
    sc_world_free(w);
    test_mesh_free(&floor);
    test_mesh_free(&pane);
    return best;
}

int test_add_walkers(sc_world *world, const sc_model *model, int count)
{
    char err[512];
    int side = (int)ceil(sqrt(count));
    for (int k = 0; k < count; k++) {
        sc_creature_def def = sc_default_creature_def();
        def.position =
            (sc_vec3){-1.5 + 3.0 * (k % side) / side, -1.5 + 3.0 * (k / side) / side, 0.05};
        def.seed = (uint64_t)k + 1;
        int id;
        if (sc_world_add_creature(world, model, &def, &id, err, sizeof err) != SC_OK) {
            fprintf(stderr, "%s\n", err);
            return -1;
        }
        sc_steering steer = {SC_STEER_VELOCITY, {0.12, 0.04, 0}, {0, 0, 0}, 0, 0};
        sc_world_set_steering(world, id, &steer, err, sizeof err);
    }
    return 0;
}
