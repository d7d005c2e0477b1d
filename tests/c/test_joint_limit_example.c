/* Paper §4.2: a femur at rest 45 degrees about its axis with limits +25/-11 may turn from 34 to 70.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scuttle/model.h"
#include "scuttle/skeleton.h"
#include "testing.h"

#define PI 3.14159265358979323846

/* a synthetic octopod: each leg a horizontal coxa whose local x is the leg's pitch axis, a femur
   turned 45 degrees about that axis (down toward the ground) and an end effector */
static sc_skeleton *make_octopod(void)
{
    const char *names[2 + 8 * 3];
    static char storage[8][3][16];
    int parents[2 + 8 * 3];
    double positions[3 * (2 + 8 * 3)], rotations[4 * (2 + 8 * 3)];
    memset(positions, 0, sizeof positions);
    names[0] = "cephalothorax";
    parents[0] = -1;
    positions[2] = 0.02;
    /* the root's +Y points forward along world +x: rotate -90 degrees about z */
    rotations[0] = cos(-PI / 4), rotations[1] = 0, rotations[2] = 0, rotations[3] = sin(-PI / 4);
    names[1] = "abdomen";
    parents[1] = 0;
    /* behind the root, whose +Y is forward */
    positions[3 * 1 + 1] = -0.01;
    /* the abdomen points backward: 180 degrees about the root's z */
    rotations[4] = 0, rotations[5] = 0, rotations[6] = 0, rotations[7] = 1;
    int b = 2;
    for (int side = 0; side < 2; side++) {
        for (int rank = 0; rank < 4; rank++) {
            /* the leg's outward direction in the root frame (root +Y forward, +X right) */
            double angle = (side == 0 ? 1 : -1) * (PI / 2 - (rank - 1.5) * 0.5);
            /* coxa: +Y along outward = rotate the root's +Y by angle about z */
            double half = 0.5 * angle;
            const char *segment[3] = {"coxa", "femur", "foot"};
            for (int k = 0; k < 3; k++) {
                snprintf(storage[side * 4 + rank][k], 16, "%c%d_%s", side ? 'R' : 'L', rank + 1,
                         segment[k]);
                names[b + k] = storage[side * 4 + rank][k];
                parents[b + k] = k == 0 ? 0 : b + k - 1;
            }
            rotations[4 * b] = cos(half), rotations[4 * b + 1] = 0, rotations[4 * b + 2] = 0,
                          rotations[4 * b + 3] = sin(half);
            /* femur: at the coxa's tip, turned 45 degrees about the coxa's local x */
            positions[3 * (b + 1) + 1] = 0.01;
            /* local x is minus the leg frame's pitch axis on both sides: -45 about x is +45 about
             * it */
            double tilt = -PI / 4;
            rotations[4 * (b + 1)] = cos(tilt / 2), rotations[4 * (b + 1) + 1] = sin(tilt / 2),
                               rotations[4 * (b + 1) + 2] = 0, rotations[4 * (b + 1) + 3] = 0;
            /* foot at the femur's tip */
            positions[3 * (b + 2) + 1] = 0.03;
            rotations[4 * (b + 2)] = 1, rotations[4 * (b + 2) + 1] = 0,
                               rotations[4 * (b + 2) + 2] = 0, rotations[4 * (b + 2) + 3] = 0;
            b += 3;
        }
    }
    sc_skeleton *skeleton = NULL;
    char err[256];
    if (sc_skeleton_from_arrays(b, names, parents, positions, rotations, &skeleton, err,
                                sizeof err) != SC_OK)
        fprintf(stderr, "%s\n", err);
    return skeleton;
}

int main(void)
{
    char err[512];
    sc_skeleton *skeleton = make_octopod();
    CHECK(skeleton != NULL);
    if (!skeleton)
        return sc_test_finish("joint limit example");
    sc_attributes a;
    CHECK(sc_attributes_default(8, &a, err, sizeof err) == SC_OK);
    for (int l = 0; l < 8; l++) {
        /* two joints: coxa yaw and femur pitch with the paper's limits */
        a.legs[l].joint_count = 2;
        snprintf(a.legs[l].joints[1].segment, sizeof a.legs[l].joints[1].segment, "femur");
        a.legs[l].joints[1].axis = (sc_vec3){0, 1, 0};
        a.legs[l].joints[1].limit_min = -11;
        a.legs[l].joints[1].limit_max = 25;
    }
    sc_model *model = NULL;
    sc_status st = sc_model_compile(skeleton, &a, NULL, &model, err, sizeof err);
    CHECKF(st == SC_OK, "%s", err);
    if (model) {
        for (int l = 0; l < 8; l++) {
            sc_joint_info femur;
            CHECK(sc_model_joint_info(model, l, 1, &femur) == SC_OK);
            CHECKF(fabs(femur.rest_deg - 45) < 1e-6, "leg %d rest %g", l, femur.rest_deg);
            CHECKF(fabs(femur.max_deg - 70) < 1e-6 && fabs(femur.min_deg - 34) < 1e-6,
                   "leg %d: %g..%g", l, femur.min_deg, femur.max_deg);
        }
        CHECK(sc_model_leg_detection(model) == SC_DETECT_NAMING);
        sc_model_free(model);
    }
    sc_skeleton_free(skeleton);
    return sc_test_finish("joint limit example");
}
