/* IK: reachable targets are met within 0.5 % of leg length, and joints stay inside their limits. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "scenes.h"
#include "scuttle/ik.h"
#include "testing.h"

#define PI 3.14159265358979323846

static double uniform(unsigned *state)
{
    *state = *state * 1664525u + 1013904223u;
    return (*state >> 8) / 16777216.0;
}

static void check_species(const char *name)
{
    sc_model *model = test_load_model(name);
    CHECKF(model != NULL, "%s", name);
    if (!model)
        return;
    unsigned rng = 12345;
    sc_vec3 parent_pos = {0.1, -0.2, 0.3};
    sc_quat parent_rot = {cos(0.3), 0, sin(0.3) * 0.6, sin(0.3) * 0.8};
    double worst = 0, worst_unreachable_violation = 0;
    int solved = 0;
    for (int leg = 0; leg < sc_model_leg_count(model); leg++) {
        sc_leg_info info;
        sc_model_leg_info(model, leg, &info);
        sc_joint_info joints[SC_MAX_LEG_JOINTS];
        for (int j = 0; j < info.joint_count; j++)
            sc_model_joint_info(model, leg, j, &joints[j]);
        for (int trial = 0; trial < 200; trial++) {
            /* a target made by forward kinematics of random angles within the limits */
            double truth[SC_MAX_LEG_JOINTS], angles[SC_MAX_LEG_JOINTS];
            for (int j = 0; j < info.joint_count; j++) {
                double lo = (joints[j].min_deg - joints[j].rest_deg) * PI / 180;
                double hi = (joints[j].max_deg - joints[j].rest_deg) * PI / 180;
                truth[j] = lo + (hi - lo) * uniform(&rng);
                /* warm start from a nearby pose, as the simulation does frame to frame */
                angles[j] = trial % 2 ? 0.0 : truth[j] + 0.3 * (uniform(&rng) - 0.5);
            }
            for (int j = 0; j < info.joint_count; j++)
                if (trial % 2 == 0)
                    angles[j] =
                        fmax(fmin(angles[j], (joints[j].max_deg - joints[j].rest_deg) * PI / 180),
                             (joints[j].min_deg - joints[j].rest_deg) * PI / 180);
            sc_vec3 target = sc_ik_leg_end(model, leg, &parent_pos, &parent_rot, 1.0, truth);
            sc_ik_result result;
            sc_ik_def def = sc_default_ik_def();
            def.max_iterations = 200;
            CHECK(sc_ik_solve_leg(model, leg, &parent_pos, &parent_rot, 1.0, &target, &def, angles,
                                  &result) == SC_OK);
            double relative = result.error / info.length;
            if (relative > worst)
                worst = relative;
            solved += relative < 0.005;
            for (int j = 0; j < info.joint_count; j++) {
                double deg = angles[j] * 180 / PI + joints[j].rest_deg;
                CHECKF(deg >= joints[j].min_deg - 1e-9 && deg <= joints[j].max_deg + 1e-9,
                       "%s leg %d joint %d at %g outside %g..%g", name, leg, j, deg,
                       joints[j].min_deg, joints[j].max_deg);
            }
            /* an unreachable target: twice the leg length away; limits still hold, nothing explodes
             */
            sc_vec3 far = {parent_pos.x + 2 * info.length, parent_pos.y,
                           parent_pos.z - info.length};
            CHECK(sc_ik_solve_leg(model, leg, &parent_pos, &parent_rot, 1.0, &far, &def, angles,
                                  &result) == SC_OK);
            CHECK(isfinite(result.error) && result.error > 0.5 * info.length);
            for (int j = 0; j < info.joint_count; j++) {
                double deg = angles[j] * 180 / PI + joints[j].rest_deg;
                double violation = fmax(joints[j].min_deg - deg, deg - joints[j].max_deg);
                if (violation > worst_unreachable_violation)
                    worst_unreachable_violation = violation;
            }
        }
    }
    int total = 200 * sc_model_leg_count(model);
    printf("%-13s reachable targets within 0.5%% of leg length: %d/%d, worst %.4f%%\n", name,
           solved, total, worst * 100);
    CHECKF(solved == total, "%s: %d of %d reachable targets missed (worst %.3f%%)", name,
           total - solved, total, worst * 100);
    CHECK(worst_unreachable_violation <= 1e-9);

    /* the solver's chain agrees with the model's forward kinematics */
    int bones = sc_model_bone_count(model);
    double *rotations = calloc((size_t)bones * 4, sizeof(double));
    double *positions = calloc((size_t)bones * 3, sizeof(double));
    for (int b = 0; b < bones; b++)
        rotations[4 * b] = 1;
    sc_leg_info info;
    sc_model_leg_info(model, 0, &info);
    double zero[SC_MAX_LEG_JOINTS] = {0};
    sc_vec3 root = {0, 0, 0};
    sc_quat identity = {1, 0, 0, 0};
    sc_model_forward_kinematics(model, &root, &identity, 1.0, rotations, positions);
    /* the coxa's parent is the root, placed at the origin with no rotation */
    sc_vec3 end = sc_ik_leg_end(model, 0, &root, &identity, 1.0, zero);
    const double *foot = positions + 3 * info.bones[info.joint_count];
    CHECKF(fabs(end.x - foot[0]) < 1e-12 && fabs(end.y - foot[1]) < 1e-12 &&
               fabs(end.z - foot[2]) < 1e-12,
           "%s: IK chain (%g %g %g) vs FK (%g %g %g)", name, end.x, end.y, end.z, foot[0], foot[1],
           foot[2]);
    free(rotations);
    free(positions);
    sc_model_free(model);
}

int main(void)
{
    check_species("huntsman");
    check_species("tarantula");
    check_species("house_spider");
    check_species("cockroach");
    return sc_test_finish("ik accuracy and limits");
}
