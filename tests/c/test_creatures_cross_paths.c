/* Several creatures in one world: two huntsmen whose straight paths cross at the same moment
   never interpenetrate (hull against hull, measured from the step outputs every frame), both
   reach their goals, and the run repeats bit for bit. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scenes.h"
#include "testing.h"

#define FRAMES 900
#define TOLERANCE 0.001 /* metres of overlap allowed (a hull is 3 mm thick, 6 mm wide) */

/* world corners of a creature's hull from its root transform */
static void hull_corners(const double hull[24], const sc_creature_output *out, double scale,
                         sc_vec3 corners[8])
{
    sc_quat q = {out->root_rotation[0], out->root_rotation[1], out->root_rotation[2],
                 out->root_rotation[3]};
    double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    q.w /= n, q.x /= n, q.y /= n, q.z /= n;
    for (int k = 0; k < 8; k++) {
        sc_vec3 v = {scale * hull[3 * k], scale * hull[3 * k + 1], scale * hull[3 * k + 2]};
        /* v' = q v q*, written out */
        sc_vec3 u = {q.x, q.y, q.z};
        sc_vec3 t = {2 * (u.y * v.z - u.z * v.y), 2 * (u.z * v.x - u.x * v.z),
                     2 * (u.x * v.y - u.y * v.x)};
        corners[k].x = out->root_position[0] + v.x + q.w * t.x + (u.y * t.z - u.z * t.y);
        corners[k].y = out->root_position[1] + v.y + q.w * t.y + (u.z * t.x - u.x * t.z);
        corners[k].z = out->root_position[2] + v.z + q.w * t.z + (u.x * t.y - u.y * t.x);
    }
}

static sc_vec3 sub(sc_vec3 a, sc_vec3 b)
{
    return (sc_vec3){a.x - b.x, a.y - b.y, a.z - b.z};
}

static sc_vec3 cross(sc_vec3 a, sc_vec3 b)
{
    return (sc_vec3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

static double dot(sc_vec3 a, sc_vec3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

/* signed gap of two boxes (8 corners each, x fastest): the largest separation along the 15
   separating axes; negative is the depth of their overlap */
static double box_gap(const sc_vec3 a[8], const sc_vec3 b[8])
{
    sc_vec3 ea[3] = {sub(a[1], a[0]), sub(a[2], a[0]), sub(a[4], a[0])};
    sc_vec3 eb[3] = {sub(b[1], b[0]), sub(b[2], b[0]), sub(b[4], b[0])};
    sc_vec3 axes[15];
    int n = 0;
    for (int i = 0; i < 3; i++)
        axes[n++] = ea[i], axes[n++] = eb[i];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            axes[n++] = cross(ea[i], eb[j]);
    double gap = -1e300;
    for (int k = 0; k < n; k++) {
        double len = sqrt(dot(axes[k], axes[k]));
        if (len < 1e-12)
            continue;
        sc_vec3 axis = {axes[k].x / len, axes[k].y / len, axes[k].z / len};
        double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
        for (int c = 0; c < 8; c++) {
            double pa = dot(a[c], axis), pb = dot(b[c], axis);
            amin = fmin(amin, pa), amax = fmax(amax, pa);
            bmin = fmin(bmin, pb), bmax = fmax(bmax, pb);
        }
        gap = fmax(gap, fmax(bmin - amax, amin - bmax));
    }
    return gap;
}

typedef struct crossing {
    double closest; /* smallest hull gap over the run, metres */
    int closest_frame;
    double final[2]; /* each creature's distance to its goal at the end */
    int reached[2];  /* first frame within 0.1 m of the goal, or -1 */
    uint64_t hash;
} crossing;

/* one creature alone on the ground: its root position after frames, or its first frame past
   x = 0 when frames is negative (then returned in *frame) */
static sc_vec3 walk_alone(sc_model *model, sc_vec3 start, double heading_deg, sc_vec3 goal,
                          uint64_t seed, int frames, int *frame)
{
    char err[512];
    sc_vec3 at = start;
    test_mesh ground = test_flat_ground(3);
    sc_world *w = test_world(&ground, 4);
    test_mesh_free(&ground);
    if (!w)
        return at;
    sc_creature_def d = sc_default_creature_def();
    d.position = start;
    d.heading_deg = heading_deg;
    d.seed = seed;
    int id = -1;
    sc_steering s = {SC_STEER_GOAL, {0, 0, 0}, goal, 0, 0.05};
    if (sc_world_add_creature(w, model, &d, &id, err, sizeof err) == SC_OK &&
        sc_world_set_steering(w, id, &s, err, sizeof err) == SC_OK) {
        for (int f = 0; f < (frames < 0 ? FRAMES : frames); f++) {
            if (sc_world_step(w, 1.0 / 60, err, sizeof err) != SC_OK)
                break;
            sc_creature_output out = {0};
            sc_world_read_creature(w, id, &out);
            at = (sc_vec3){out.root_position[0], out.root_position[1], out.root_position[2]};
            if (frames < 0 && at.x >= 0) {
                *frame = f;
                break;
            }
        }
    }
    sc_world_free(w);
    return at;
}

static crossing cross_paths(sc_model *model, int head_on)
{
    char err[512];
    crossing r = {1e300, -1, {1e300, 1e300}, {-1, -1}, 0xcbf29ce484222325ULL};
    test_mesh ground = test_flat_ground(3);
    sc_world *w = test_world(&ground, 4);
    test_mesh_free(&ground);
    if (!w)
        return r;
    /* A walks +x; B walks -x toward it, 2 mm to the side, so that their bodies meet head on; or
       B walks +y from a start chosen so that it reaches A's path just as A does: each walked
       alone first, B is moved back by where it had got when A crossed x = 0 (the ground is flat,
       so a walk moved along it stays the same walk) */
    sc_vec3 starts[2] = {{-0.6, 0, 0.05}, {0.6, -0.002, 0.05}};
    sc_vec3 goals[2] = {{0.6, 0, 0}, {-0.6, -0.002, 0}};
    double headings[2] = {0, 180};
    if (!head_on) {
        int a_crosses = FRAMES;
        walk_alone(model, starts[0], headings[0], goals[0], 7, -1, &a_crosses);
        sc_vec3 b_then = walk_alone(model, (sc_vec3){0, -0.6, 0.05}, 90, (sc_vec3){0, 0.6, 0}, 8,
                                    a_crosses, NULL);
        starts[1] = (sc_vec3){0, -0.6 - b_then.y, 0.05};
        goals[1] = (sc_vec3){0, 0.6, 0};
        headings[1] = 90;
    }
    for (int i = 0; i < 2; i++) {
        sc_creature_def d = sc_default_creature_def();
        d.position = starts[i];
        d.heading_deg = headings[i];
        d.seed = (uint64_t)(7 + i);
        int id = -1;
        CHECKF(sc_world_add_creature(w, model, &d, &id, err, sizeof err) == SC_OK, "%s", err);
        sc_steering s = {SC_STEER_GOAL, {0, 0, 0}, goals[i], 0, 0.05};
        CHECK(sc_world_set_steering(w, id, &s, err, sizeof err) == SC_OK);
    }
    double hull[24];
    sc_model_body_hull(model, hull);
    int bones = sc_model_bone_count(model);
    double rotations[2][4 * 128];
    CHECK(bones <= 128);
    for (int f = 0; f < FRAMES; f++) {
        if (sc_world_step(w, 1.0 / 60, err, sizeof err) != SC_OK) {
            CHECKF(0, "step %d: %s", f, err);
            break;
        }
        sc_creature_output out[2];
        sc_vec3 corners[2][8];
        for (int i = 0; i < 2; i++) {
            memset(&out[i], 0, sizeof out[i]);
            out[i].bone_rotations = rotations[i];
            sc_world_read_creature(w, i, &out[i]);
            hull_corners(hull, &out[i], 1.0, corners[i]);
            r.hash = test_hash(r.hash, out[i].root_position, sizeof out[i].root_position);
            r.hash = test_hash(r.hash, out[i].root_rotation, sizeof out[i].root_rotation);
            r.hash = test_hash(r.hash, rotations[i], sizeof(double) * 4 * (size_t)bones);
            double dx = out[i].root_position[0] - goals[i].x,
                   dy = out[i].root_position[1] - goals[i].y;
            r.final[i] = sqrt(dx * dx + dy * dy);
            if (r.reached[i] < 0 && r.final[i] < 0.1)
                r.reached[i] = f;
        }
        double gap = box_gap(corners[0], corners[1]);
        if (gap < r.closest)
            r.closest = gap, r.closest_frame = f;
    }
    sc_world_free(w);
    return r;
}

int main(void)
{
    sc_model *huntsman = test_load_model("huntsman");
    CHECK(huntsman != NULL);
    if (!huntsman)
        return sc_test_finish("creatures cross paths");

    const char *names[2] = {"across", "head on"};
    for (int head_on = 0; head_on < 2; head_on++) {
        crossing a = cross_paths(huntsman, head_on);
        printf("%s: closest hull gap %.2f mm at frame %d; goals reached at frames %d, %d "
               "(final distances %.3f, %.3f m)\n",
               names[head_on], 1000 * a.closest, a.closest_frame, a.reached[0], a.reached[1],
               a.final[0], a.final[1]);
        CHECKF(a.closest >= -TOLERANCE, "%s: hulls overlap by %.2f mm at frame %d", names[head_on],
               -1000 * a.closest, a.closest_frame);
        CHECKF(a.closest < 0.005, "%s: the hulls never met (gap %.3f m): no test", names[head_on],
               a.closest);
        for (int i = 0; i < 2; i++)
            CHECKF(a.reached[i] >= 0 && a.final[i] < 0.1,
                   "%s: creature %d ends %.3f m from its goal", names[head_on], i, a.final[i]);
        crossing b = cross_paths(huntsman, head_on);
        CHECKF(a.hash == b.hash, "%s: two runs differ (%016llx vs %016llx)", names[head_on],
               (unsigned long long)a.hash, (unsigned long long)b.hash);
    }
    sc_model_free(huntsman);
    return sc_test_finish("creatures cross paths");
}
