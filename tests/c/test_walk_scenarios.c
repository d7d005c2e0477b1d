/* Scenario: a huntsman walks 1.5 m on flat ground and up a staircase in 10 s at 60 Hz; measured
   from the step outputs (root transform + bone rotations through forward kinematics). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenes.h"
#include "testing.h"

#define FRAMES 600
#define FPS 60.0

typedef struct walk_metrics {
    double final_distance; /* body to goal at the end, metres */
    double worst_slip;     /* largest drift of an anchored foot since it anchored, metres */
    double worst_depth;    /* deepest leg point below the surface, metres */
    int fewest_anchored;   /* fewest feet in stance at any frame */
    int non_finite;        /* frames with a NaN or infinity in the outputs */
    int reached_frame;     /* first frame within 0.1 m of the goal, or -1 */
} walk_metrics;

static double depth_of(int stairs, const double *p)
{
    return stairs ? test_stairs_depth(p[0], p[2]) : (p[2] < 0 ? -p[2] : 0);
}

static walk_metrics walk(sc_model *model, int stairs, sc_vec3 goal)
{
    walk_metrics result = {0, 0, 0, 99, 0, -1};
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
    for (int f = 0; f < FRAMES; f++) {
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
                    double d = depth_of(stairs, p);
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
    sc_world_free(world);
    return result;
}

static void check_walk(const char *name, walk_metrics m, int legs)
{
    printf("%-8s reached at frame %4d, final distance %.3f m, worst anchored slip %.3f mm, "
           "deepest leg point %.3f mm, fewest anchored %d/%d, non-finite frames %d\n",
           name, m.reached_frame, m.final_distance, m.worst_slip * 1e3, m.worst_depth * 1e3,
           m.fewest_anchored, legs, m.non_finite);
    CHECKF(m.reached_frame >= 0, "%s: goal not reached (%.3f m away at the end)", name,
           m.final_distance);
    CHECKF(m.worst_slip <= 1e-3, "%s: an anchored foot moved %.3f mm", name, m.worst_slip * 1e3);
    CHECKF(m.worst_depth <= 2e-3, "%s: a leg point %.3f mm below the surface", name,
           m.worst_depth * 1e3);
    CHECKF(m.fewest_anchored * 2 >= legs, "%s: only %d feet anchored", name, m.fewest_anchored);
    CHECKF(m.non_finite == 0, "%s: %d frames with non-finite output", name, m.non_finite);
}

int main(void)
{
    sc_model *huntsman = test_load_model("huntsman");
    CHECK(huntsman != NULL);
    if (!huntsman)
        return sc_test_finish("walk scenarios");
    int legs = sc_model_leg_count(huntsman);
    sc_body_frame frame = sc_model_body_frame(huntsman);
    (void)frame;

    walk_metrics flat = walk(huntsman, 0, (sc_vec3){1.5, 0, 0});
    check_walk("flat", flat, legs);

    double top_x = 1.5;
    walk_metrics stairs = walk(huntsman, 1, (sc_vec3){top_x, 0, test_stairs_height(top_x)});
    check_walk("stairs", stairs, legs);

    sc_model_free(huntsman);
    return sc_test_finish("walk scenarios");
}
