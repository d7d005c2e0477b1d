/* Orientation module (paper §5.6): on a tilted plane, pitch and roll converge to the plane's. */
#include <math.h>
#include <stdio.h>

#include "scenes.h"
#include "testing.h"

#define PI 3.14159265358979323846

/* a 6 m square plane through the origin with the given unit normal */
static test_mesh tilted_plane(const double n[3])
{
    double u[3] = {n[2], 0, -n[0]};
    double lu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; k++)
        u[k] /= lu;
    double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
    double corner[4][3];
    for (int c = 0; c < 4; c++) {
        double su = (c == 1 || c == 2) ? 3 : -3, sv = c >= 2 ? 3 : -3;
        for (int k = 0; k < 3; k++)
            corner[c][k] = su * u[k] + sv * v[k];
    }
    test_mesh m = {0};
    test_mesh_quad(&m, corner[0], corner[1], corner[2], corner[3]);
    return m;
}

int main(void)
{
    char err[512];
    sc_model *model = test_load_model("tarantula");
    CHECK(model != NULL);
    if (!model)
        return sc_test_finish("orientation tilted plane");
    /* 14 degrees of pitch along x and 9 of roll along y */
    double pitch = 14 * PI / 180, roll = 9 * PI / 180;
    double n[3] = {-sin(pitch) * cos(roll), -sin(roll), cos(pitch) * cos(roll)};
    double ln = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++)
        n[k] /= ln;
    test_mesh plane = tilted_plane(n);
    sc_world *world = test_world(&plane, 4);
    test_mesh_free(&plane);
    CHECK(world != NULL);
    int id = -1;
    sc_creature_def def = sc_default_creature_def();
    /* start level, above the plane: the feet must tell the body how the ground lies */
    def.position = (sc_vec3){0, 0, 0.05};
    def.up = (sc_vec3){0, 0, 1};
    CHECK(world && sc_world_add_creature(world, model, &def, &id, err, sizeof err) == SC_OK);
    sc_steering steer = {SC_STEER_VELOCITY, {0.04, 0.03, 0}, {0, 0, 0}, 0, 0};
    sc_world_set_steering(world, id, &steer, err, sizeof err);
    double mean_error = 0;
    int samples = 0;
    for (int f = 0; f < 480 && world; f++) {
        CHECK(sc_world_step(world, 1.0 / 60, err, sizeof err) == SC_OK);
        if (f >= 360) {
            sc_body_state body;
            sc_world_body_state(world, id, &body);
            sc_quat q = body.rotation;
            /* body up = the rotation's z column */
            double up[3] = {2 * (q.x * q.z + q.w * q.y), 2 * (q.y * q.z - q.w * q.x),
                            1 - 2 * (q.x * q.x + q.y * q.y)};
            double d = up[0] * n[0] + up[1] * n[1] + up[2] * n[2];
            mean_error += acos(fmin(1, d)) * 180 / PI;
            samples++;
        }
    }
    if (samples)
        mean_error /= samples;
    printf("body up vs plane normal over the last 2 s: %.2f degrees (plane tilted %.1f degrees)\n",
           mean_error, acos(n[2]) * 180 / PI);
    CHECKF(samples > 0 && mean_error < 3.0, "body up is %.2f degrees off the plane normal",
           mean_error);
    sc_world_free(world);
    sc_model_free(model);
    return sc_test_finish("orientation tilted plane");
}
