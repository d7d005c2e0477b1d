/* Scale independence (paper §3, Figs. 5-6): the same preset at creature scale 1 and 10, each on
   ground and toward a goal scaled with it, gives the same motion in relative terms. Distances
   scale with the creature; durations scale with the square root of the scale (dynamic
   similarity under the same gravity), so speeds scale with its square root too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenes.h"
#include "testing.h"

#define FPS 60.0
#define FRAMES 1200
/* the goal, in units of the creature's scale */
#define GOAL_X 0.6
/* m/s at scale 1: below the pace where a swing would have to last less than two frames (a bound
   set by the frame rate, which does not scale) */
#define CRUISE 0.2

typedef struct walk {
    int reached;          /* first frame within 5 % of the goal distance, -1 if never */
    double slip;          /* worst drift of a planted foot, over the mean leg length */
    double height;        /* mean body height over the ground while walking, over the scale */
    double lateral;       /* largest sideways excursion from the start-goal line, over the scale */
    double mean_anchored; /* mean number of planted feet */
} walk;

static walk run(sc_model *model, double scale)
{
    walk w = {-1, 0, 0, 0, 0};
    test_mesh mesh = test_flat_ground(2.0 * scale);
    sc_world *world = test_world(&mesh, 4);
    test_mesh_free(&mesh);
    if (!world)
        return w;
    char err[256];
    int id;
    sc_creature_def def = sc_default_creature_def();
    def.scale = scale;
    def.seed = 5;
    if (sc_world_add_creature(world, model, &def, &id, err, sizeof err) != SC_OK) {
        fprintf(stderr, "%s\n", err);
        sc_world_free(world);
        return w;
    }
    sc_vec3 goal = {GOAL_X * scale, 0, 0};
    /* a dynamically similar request: CRUISE at scale 1, times sqrt(scale) */
    sc_steering steer = {SC_STEER_GOAL, {0, 0, 0}, goal, CRUISE * sqrt(scale), 0.02 * scale};
    sc_world_set_steering(world, id, &steer, err, sizeof err);
    int bones = sc_model_bone_count(model), legs = sc_model_leg_count(model);
    double *rotations = calloc((size_t)bones * 4, sizeof(double));
    double *positions = calloc((size_t)bones * 3, sizeof(double));
    int32_t states[SC_MAX_LEGS], previous[SC_MAX_LEGS];
    double planted_at[SC_MAX_LEGS][3];
    sc_leg_info info[SC_MAX_LEGS];
    double mean_leg = 0;
    for (int l = 0; l < legs; l++) {
        sc_model_leg_info(model, l, &info[l]);
        mean_leg += info[l].length * scale / legs;
        previous[l] = -1;
    }
    sc_creature_output out = {0};
    out.bone_rotations = rotations;
    out.leg_states = states;
    int walking_frames = 0;
    for (int f = 0; f < FRAMES && rotations && positions; f++) {
        sc_world_step(world, 1.0 / FPS, err, sizeof err);
        sc_world_read_creature(world, id, &out);
        sc_vec3 root = {out.root_position[0], out.root_position[1], out.root_position[2]};
        sc_quat rot = {out.root_rotation[0], out.root_rotation[1], out.root_rotation[2],
                       out.root_rotation[3]};
        sc_model_forward_kinematics(model, &root, &rot, scale, rotations, positions);
        int anchored = 0;
        for (int l = 0; l < legs; l++) {
            const double *foot = positions + 3 * info[l].bones[info[l].joint_count];
            if (states[l] == SC_LEG_STANCE) {
                anchored++;
                if (previous[l] != SC_LEG_STANCE)
                    memcpy(planted_at[l], foot, sizeof planted_at[l]);
                double d =
                    sqrt(pow(foot[0] - planted_at[l][0], 2) + pow(foot[1] - planted_at[l][1], 2) +
                         pow(foot[2] - planted_at[l][2], 2));
                w.slip = fmax(w.slip, d / mean_leg);
            }
            previous[l] = states[l];
        }
        sc_body_state body;
        sc_world_body_state(world, id, &body);
        double to_goal = hypot(body.position.x - goal.x, body.position.y - goal.y);
        if (w.reached < 0) {
            w.height += body.position.z / scale;
            w.mean_anchored += anchored;
            walking_frames++;
            w.lateral = fmax(w.lateral, fabs(body.position.y) / scale);
            if (to_goal < 0.05 * GOAL_X * scale)
                w.reached = f;
        }
    }
    if (walking_frames) {
        w.height /= walking_frames;
        w.mean_anchored /= walking_frames;
    }
    free(rotations);
    free(positions);
    sc_world_free(world);
    return w;
}

int main(void)
{
    sc_model *model = test_load_model("huntsman");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("scale independence");
    walk small = run(model, 1.0), large = run(model, 10.0);
    printf("scale  reached  slip/leg  height/scale  lateral/scale  mean anchored\n");
    printf("%5.0f  %7d  %8.4f  %12.5f  %13.5f  %13.2f\n", 1.0, small.reached, small.slip,
           small.height, small.lateral, small.mean_anchored);
    printf("%5.0f  %7d  %8.4f  %12.5f  %13.5f  %13.2f\n", 10.0, large.reached, large.slip,
           large.height, large.lateral, large.mean_anchored);
    CHECKF(small.reached > 0 && large.reached > 0, "goal not reached (frames %d, %d)",
           small.reached, large.reached);
    /* times scale with sqrt(10) */
    double ratio = (double)large.reached / small.reached;
    printf("time ratio %.3f (sqrt(10) = %.3f)\n", ratio, sqrt(10.0));
    CHECKF(fabs(ratio / sqrt(10.0) - 1) < 0.15, "time to the goal scaled by %.3f, not sqrt(10)",
           ratio);
    /* distances scale with the creature */
    CHECKF(fabs(large.height / small.height - 1) < 0.1, "relative body height %.5f vs %.5f",
           small.height, large.height);
    CHECKF(fabs(large.lateral - small.lateral) < 0.02, "relative sideways excursion %.4f vs %.4f",
           small.lateral, large.lateral);
    CHECKF(small.slip < 0.01 && large.slip < 0.01, "relative slip %.4f, %.4f", small.slip,
           large.slip);
    CHECKF(fabs(large.mean_anchored - small.mean_anchored) < 0.5, "mean anchored %.2f vs %.2f",
           small.mean_anchored, large.mean_anchored);
    sc_model_free(model);
    return sc_test_finish("scale independence");
}
